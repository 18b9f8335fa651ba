#pragma once
/// \file rigid_body.h
/// Planar Newton–Euler dynamics of the chassis (§4.2): F = M v̇, τ = I_z ω̇.
#include "core/params.h"

namespace core {

/// Yaw moment of inertia of a uniform rectangular chassis, I_z = M (L² + W²)/12 (kg·m²).
constexpr real yaw_inertia_box_kgm2(real mass_kg, real length_m, real width_m) {
  return mass_kg * (length_m * length_m + width_m * width_m) / 12.0f;
}

/// I_z of the Table 1 robot as a uniform box of its length and width (kg·m²).
constexpr real yaw_inertia_kgm2(const RobotParams& p) { return yaw_inertia_box_kgm2(p.mass_kg, p.length_m, p.width_m); }

/// Planar accelerations of the body: linear (m/s²) along the force and angular (rad/s²).
struct PlanarAccel {
  real linear_mps2;
  real angular_radps2;
};

/// Newton–Euler forward dynamics: v̇ = F/M, ω̇ = τ/I_z. Preconditions: mass and I_z > 0.
constexpr PlanarAccel newton_euler_accel(real mass_kg, real yaw_inertia_kgm2_, real force_n, real torque_nm) {
  return PlanarAccel{force_n / mass_kg, torque_nm / yaw_inertia_kgm2_};
}

/// Inverse dynamics: the resultant force (N) and yaw torque (N·m) that give accelerations a.
struct PlanarWrench {
  real force_n;
  real torque_nm;
};
constexpr PlanarWrench newton_euler_wrench(real mass_kg, real yaw_inertia_kgm2_, PlanarAccel a) {
  return PlanarWrench{mass_kg * a.linear_mps2, yaw_inertia_kgm2_ * a.angular_radps2};
}

/// Wheel torque (N·m per wheel) that four equally loaded wheels of radius R must apply to give the
/// chassis a forward acceleration a (no slip, no resistance): τ_w = M a R / 4.
constexpr real wheel_torque_for_accel_nm(real mass_kg, real wheel_radius_m, real accel_mps2) {
  return mass_kg * accel_mps2 * wheel_radius_m * 0.25f;
}

}  // namespace core
