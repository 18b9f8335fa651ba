#include "core/pose.h"

namespace core {

Pose2 integrate_exact(const Pose2& p, const BodyTwist& t, real dt_s) {
  const real dtheta = t.omega_radps * dt_s;
  // Body-frame displacement: ∫ Rot(ω τ) [vx vy]ᵀ dτ = [S −K; K S][vx vy]ᵀ dt with S = sin(a)/a and
  // K = (1 − cos a)/a, a = ω dt.
  real s_over, k_over;
  if (abs_of(dtheta) < 1e-3f) {
    const real a2 = dtheta * dtheta;
    s_over = 1.0f - a2 / 6.0f;
    k_over = dtheta * (0.5f - a2 / 24.0f);
  } else {
    s_over = sinf(dtheta) / dtheta;
    // 1 − cos a = 2 sin²(a/2): in float, 1 − cosf(a) keeps few digits for small a (5 % error at 1e-3).
    const real sh = sinf(0.5f * dtheta);
    k_over = 2.0f * sh * sh / dtheta;
  }
  const Vec2 d_body{(s_over * t.vx_mps - k_over * t.vy_mps) * dt_s, (k_over * t.vx_mps + s_over * t.vy_mps) * dt_s};
  const Vec2 d_world = body_to_world(p.yaw_rad, d_body);
  return Pose2{p.x_m + d_world.x, p.y_m + d_world.y, p.yaw_rad + dtheta};
}

Pose2 integrate_euler(const Pose2& p, const BodyTwist& t, real dt_s) {
  const Vec2 v_world = body_to_world(p.yaw_rad, Vec2{t.vx_mps, t.vy_mps});
  return Pose2{p.x_m + v_world.x * dt_s, p.y_m + v_world.y * dt_s, p.yaw_rad + t.omega_radps * dt_s};
}

Pose2 circle_pose(real v_mps, real omega_radps, real t_s) {
  if (abs_of(omega_radps) < 1e-9f) return Pose2{v_mps * t_s, 0.0f, 0.0f};
  const real r = v_mps / omega_radps;
  const real th = omega_radps * t_s;
  const real sh = sinf(0.5f * th);
  return Pose2{r * sinf(th), 2.0f * r * sh * sh, th};  // 1 − cos θ = 2 sin²(θ/2), accurate for small θ
}

}  // namespace core
