#pragma once
/// \file drivetrain.h
/// One wheel's drive: a DC motor (core::MotorParams, written at the motor shaft) through a gearbox of
/// ratio G onto a wheel of inertia J_w. Motor speed Ω = G ω_wheel; a wheel load torque τ_w appears at the
/// motor shaft as τ_w / G, and the wheel inertia as J_w / G². The electrical and rotor dynamics are the
/// core model (§4.4): L di/dt + R i + Ke Ω = U,  J Ω̇ + B Ω = Kt i − τ_load.
///
/// Why not the paper's motor: §5.1's motor (R = 2 Ω, Kt = 0.02 N·m/A, J = 0.01 kg·m²) is written at the
/// wheel shaft; at 12 V its stall torque is Kt U / R = 0.12 N·m, while skid-turning the 15 kg robot on
/// μ = 0.8 needs about 1.4 N·m per wheel. The default is therefore a 12 V, 50:1 gearmotor (an explicit
/// assumption, numbers in docs/vehicle-model.md); the paper's motor stays selectable.
#include <string>

#include "core/motor.h"

namespace sim {

/// Constant drivetrain parameters (all four wheels alike).
struct DrivetrainParams {
  /// Motor at the motor shaft, with gear_ratio = motor turns per wheel turn. Default: 12 V gearmotor,
  /// R 1.5 Ω, L 1.5 mH, Kt = Ke = 0.012, rotor J 5e-6 kg·m², B 2e-6 N·m·s/rad, G 50 (an assumption).
  core::MotorParams motor = gearmotor_12v_motor();
  /// Wheel + hub + gearbox output inertia about the axle (kg·m²), ≥ 0. Default: a 0.3 kg, 75 mm-radius
  /// disc, ½ m r² = 8.4e-4 kg·m² (an assumption).
  double wheel_inertia_kgm2 = 8.4375e-4;

  /// The default motor (see above).
  static core::MotorParams gearmotor_12v_motor();
  /// The default drivetrain: gearmotor_12v_motor() and the 0.3 kg wheel.
  static DrivetrainParams gearmotor_12v();
  /// §5.1's motor exactly as the paper writes it (at the wheel shaft, G = 1) and the 0.3 kg wheel.
  static DrivetrainParams paper_motor();
};

/// "" when valid (core::validate(motor) ok, wheel inertia finite and ≥ 0), otherwise a message.
std::string validate(const DrivetrainParams& p);

/// Inertia of the rotating drive seen at the wheel: J_rotor G² + J_w (kg·m²).
double wheel_side_inertia_kgm2(const DrivetrainParams& p);

/// Steady (di/dt = 0) torque delivered at the wheel for terminal voltage U (V) and wheel speed ω (rad/s):
/// G (Kt (U − Ke G ω) / R − B G ω) (N·m).
double wheel_torque_nm(const DrivetrainParams& p, double voltage_v, double wheel_speed_radps);

/// Stall torque at the wheel for voltage U: G Kt U / R (N·m).
double wheel_stall_torque_nm(const DrivetrainParams& p, double voltage_v);

/// No-load wheel speed for voltage U: Kt U / (G (R B + Kt Ke)) (rad/s).
double wheel_no_load_speed_radps(const DrivetrainParams& p, double voltage_v);

/// The motor's exact zero-order-hold step for a fixed dt (core::motor_discretize with the wheel inertia
/// reflected onto the rotor), widened to double, plus the current decay of a locked rotor.
/// Motor state x = (i, Ω) at the motor shaft; inputs u = (U, τ_load at the motor shaft):
///     x⁺ = Φ x + Γ u.
struct DrivetrainDiscrete {
  double phi[2][2];
  double gamma[2][2];
  double locked_current_decay;  ///< e^{−R dt / L}: current factor per step with the rotor held (-)
  double dt_s;
};

/// Builds the discrete drivetrain. Preconditions: validate(p) == "" and dt_s > 0.
DrivetrainDiscrete drivetrain_discretize(const DrivetrainParams& p, double dt_s);

}  // namespace sim
