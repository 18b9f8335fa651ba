#include "core/kinematics.h"

namespace core {

BodyTwist diff_drive_forward(const DriveGeometry& g, WheelSpeeds w) {
  const real vl = wheel_linear_speed_mps(g.wheel_radius_m, w.left_radps);
  const real vr = wheel_linear_speed_mps(g.wheel_radius_m, w.right_radps);
  return BodyTwist{(vr + vl) * 0.5f, 0.0f, (vr - vl) / g.track_m};
}

WheelSpeeds diff_drive_inverse(const DriveGeometry& g, real v_mps, real omega_radps) {
  const real half = omega_radps * g.track_m * 0.5f;
  return WheelSpeeds{(v_mps - half) / g.wheel_radius_m, (v_mps + half) / g.wheel_radius_m};
}

TurnRadius turning_radius(real v_mps, real omega_radps, real eps_mps, real eps_radps) {
  const bool moving = abs_of(v_mps) > eps_mps;
  const bool turning = abs_of(omega_radps) > eps_radps;
  if (!moving && !turning) return TurnRadius{MotionKind::kStopped, 0.0f};
  if (!turning) return TurnRadius{MotionKind::kStraight, 0.0f};
  if (!moving) return TurnRadius{MotionKind::kSpinInPlace, 0.0f};
  return TurnRadius{MotionKind::kArc, v_mps / omega_radps};
}

Jacobian34 four_wheel_jacobian(const DriveGeometry& g, real theta_rad) {
  const real c = cosf(theta_rad);
  const real s = sinf(theta_rad);
  const real r4 = g.wheel_radius_m * 0.25f;         // each wheel contributes a quarter of vx
  const real rw = g.wheel_radius_m / (2.0f * g.track_m);  // and ±R/(2C) of the yaw rate
  Jacobian34 j{};
  for (int k = 0; k < 4; ++k) {
    j.m[0][k] = r4 * c;
    j.m[1][k] = r4 * s;
  }
  j.m[2][kFrontLeft] = -rw;
  j.m[2][kRearLeft] = -rw;
  j.m[2][kFrontRight] = rw;
  j.m[2][kRearRight] = rw;
  return j;
}

WorldVelocity apply(const Jacobian34& j, const real wheel_radps[4]) {
  real out[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 4; ++k) out[r] += j.m[r][k] * wheel_radps[k];
  return WorldVelocity{out[0], out[1], out[2]};
}

Vec2 body_to_world(real theta_rad, Vec2 v) {
  const real c = cosf(theta_rad);
  const real s = sinf(theta_rad);
  return Vec2{c * v.x - s * v.y, s * v.x + c * v.y};
}

Vec2 world_to_body(real theta_rad, Vec2 v) {
  const real c = cosf(theta_rad);
  const real s = sinf(theta_rad);
  return Vec2{c * v.x + s * v.y, -s * v.x + c * v.y};
}

IcrParams icr_ideal(real track_m) { return IcrParams{track_m * 0.5f, -track_m * 0.5f, 0.0f}; }

IcrParams icr_symmetric(real track_m, real chi) {
  return IcrParams{chi * track_m * 0.5f, -chi * track_m * 0.5f, 0.0f};
}

BodyTwist icr_forward(const IcrParams& icr, real wheel_radius_m, WheelSpeeds w) {
  const real vl = wheel_radius_m * w.left_radps;
  const real vr = wheel_radius_m * w.right_radps;
  const real inv = 1.0f / (icr.y_icr_left_m - icr.y_icr_right_m);
  return BodyTwist{(vr * icr.y_icr_left_m - vl * icr.y_icr_right_m) * inv, icr.x_icr_v_m * (vl - vr) * inv,
                   (vr - vl) * inv};
}

WheelSpeeds icr_inverse(const IcrParams& icr, real wheel_radius_m, real vx_mps, real omega_radps) {
  return WheelSpeeds{(vx_mps - omega_radps * icr.y_icr_left_m) / wheel_radius_m,
                     (vx_mps - omega_radps * icr.y_icr_right_m) / wheel_radius_m};
}

}  // namespace core
