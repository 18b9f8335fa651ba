#pragma once
/// \file kinematics.h
/// Wheel ↔ body kinematics of the skid-steered robot: the ideal differential drive of §4.3, the
/// four-wheel Jacobian J(θ) of §4.1/§4.9, and the ICR-based skid-steer model of Mandow et al. (2007).
/// Frames (REP 103): body x forward, y left; yaw counter-clockwise positive; a positive yaw rate turns left.
#include "core/types.h"

namespace core {

/// Angular speeds of the left and right wheel sides (rad/s); positive drives the robot forward.
struct WheelSpeeds {
  real left_radps;
  real right_radps;
};

/// Planar body twist in the body frame B: forward speed, lateral speed (left positive), yaw rate.
struct BodyTwist {
  real vx_mps;
  real vy_mps;
  real omega_radps;
};

/// Kind of motion a twist describes.
enum class MotionKind : uint8_t {
  kStopped,      ///< v = 0 and ω = 0
  kStraight,     ///< ω = 0, v ≠ 0: the turning radius is infinite
  kSpinInPlace,  ///< v = 0, ω ≠ 0: the turning radius is 0
  kArc,          ///< both non-zero: radius v/ω (signed, positive = centre on the left)
};

/// A twist's turning radius. `radius_m` is meaningful only for kArc (signed) and kSpinInPlace (0).
struct TurnRadius {
  MotionKind kind;
  real radius_m;
};

/// Wheel geometry needed by the differential-drive relations.
struct DriveGeometry {
  real wheel_radius_m;  ///< effective wheel radius R (m)
  real track_m;         ///< left–right wheel distance C (m)
};

/// Longitudinal speed of a wheel's contact point, v_ix = R ω_i (§4.1) (m/s).
constexpr real wheel_linear_speed_mps(real wheel_radius_m, real omega_radps) { return wheel_radius_m * omega_radps; }

/// Forward differential drive (§4.3): v = R(ωR + ωL)/2, ω = R(ωR − ωL)/C; vy = 0.
BodyTwist diff_drive_forward(const DriveGeometry& g, WheelSpeeds w);

/// Inverse differential drive: the wheel speeds that produce (v, ω). Ignores twist.vy_mps.
WheelSpeeds diff_drive_inverse(const DriveGeometry& g, real v_mps, real omega_radps);

/// Classifies a twist and gives its turning radius R_t = v/ω. Speeds with |v| ≤ eps_mps count as zero
/// and yaw rates with |ω| ≤ eps_radps count as zero.
TurnRadius turning_radius(real v_mps, real omega_radps, real eps_mps = 1e-6f, real eps_radps = 1e-6f);

// ---------------------------------------------------------------------------------------------
// Four wheels and J(θ)

/// Wheel order used by every four-wheel array: front-left, rear-left, front-right, rear-right.
enum WheelIndex : uint8_t { kFrontLeft = 0, kRearLeft = 1, kFrontRight = 2, kRearRight = 3 };

/// Velocity of the body in the world frame: q̇ = (Ẋ, Ẏ, θ̇) (m/s, m/s, rad/s).
struct WorldVelocity {
  real x_dot_mps;
  real y_dot_mps;
  real theta_dot_radps;
};

/// The 3×4 Jacobian J(θ) of §4.1 mapping four wheel speeds (rad/s) to (Ẋ, Ẏ, θ̇) in the world frame,
/// under §4.8's assumptions (no longitudinal slip, each side's forward speed the mean of its two wheels).
struct Jacobian34 {
  real m[3][4];
};

/// J(θ) for the given geometry and heading θ (rad).
Jacobian34 four_wheel_jacobian(const DriveGeometry& g, real theta_rad);

/// q̇ = J(θ) ω for wheel speeds ω[4] in WheelIndex order (rad/s).
WorldVelocity apply(const Jacobian34& j, const real wheel_radps[4]);

/// A 2-vector (m or m/s, depending on use).
struct Vec2 {
  real x;
  real y;
};

/// Rotates a body-frame vector into the world frame (§4.9): [Ẋ Ẏ]ᵀ = Rot(θ)[vx vy]ᵀ.
Vec2 body_to_world(real theta_rad, Vec2 v_body);
/// Inverse of body_to_world.
Vec2 world_to_body(real theta_rad, Vec2 v_world);

// ---------------------------------------------------------------------------------------------
// ICR skid-steer kinematics (Mandow, Martínez, Morales, Blanco, García-Cerezo, González 2007)

/// ICR coordinates in the body frame: y of the left and right side ICRs (y_left > y_right) and the x of
/// the vehicle ICR (x_v; lateral slip point). The ideal differential drive is y_left = C/2,
/// y_right = −C/2, x_v = 0.
struct IcrParams {
  real y_icr_left_m;
  real y_icr_right_m;
  real x_icr_v_m;
};

/// The ideal (no-slip) ICRs of a drive with track C.
IcrParams icr_ideal(real track_m);
/// Symmetric ICRs with an ICR coefficient χ ≥ 1: effective track χ·C, x_v = 0.
IcrParams icr_symmetric(real track_m, real chi);

/// Forward ICR kinematics, with side speeds V_l = R ω_l and V_r = R ω_r:
/// vx = (V_r y_l − V_l y_r)/(y_l − y_r), vy = x_v (V_l − V_r)/(y_l − y_r), ω = (V_r − V_l)/(y_l − y_r).
/// Precondition: y_left > y_right.
BodyTwist icr_forward(const IcrParams& icr, real wheel_radius_m, WheelSpeeds w);

/// Inverse ICR kinematics: V_l = vx − ω y_l, V_r = vx − ω y_r, returned as wheel speeds (rad/s).
WheelSpeeds icr_inverse(const IcrParams& icr, real wheel_radius_m, real vx_mps, real omega_radps);

}  // namespace core
