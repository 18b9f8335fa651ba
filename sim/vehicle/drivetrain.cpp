#include "sim/vehicle/drivetrain.h"

#include <cmath>

namespace sim {

core::MotorParams DrivetrainParams::gearmotor_12v_motor() {
  core::MotorParams m;
  m.resistance_ohm = 1.5f;
  m.inductance_h = 1.5e-3f;
  m.back_emf_vs_per_rad = 0.012f;
  m.torque_nm_per_a = 0.012f;
  m.inertia_kgm2 = 5e-6f;
  m.viscous_nms_per_rad = 2e-6f;
  m.gear_ratio = 50.0f;
  return m;
}

DrivetrainParams DrivetrainParams::gearmotor_12v() { return DrivetrainParams{}; }

DrivetrainParams DrivetrainParams::paper_motor() {
  DrivetrainParams p;
  p.motor = core::MotorParams{};  // §5.1 defaults, gear_ratio 1
  return p;
}

std::string validate(const DrivetrainParams& p) {
  const core::ParamError e = core::validate(p.motor);
  if (e != core::ParamError::kOk) return std::string("drivetrain.") + core::param_error_name(e) + " is invalid";
  if (!std::isfinite(p.wheel_inertia_kgm2) || p.wheel_inertia_kgm2 < 0)
    return "drivetrain.wheel_inertia_kgm2 must be finite and >= 0";
  return "";
}

double wheel_side_inertia_kgm2(const DrivetrainParams& p) {
  const double g = p.motor.gear_ratio;
  return double(p.motor.inertia_kgm2) * g * g + p.wheel_inertia_kgm2;
}

double wheel_torque_nm(const DrivetrainParams& p, double voltage_v, double wheel_speed_radps) {
  const double g = p.motor.gear_ratio;
  const double motor_speed = g * wheel_speed_radps;
  const double current = (voltage_v - double(p.motor.back_emf_vs_per_rad) * motor_speed) / p.motor.resistance_ohm;
  return g * (double(p.motor.torque_nm_per_a) * current - double(p.motor.viscous_nms_per_rad) * motor_speed);
}

double wheel_stall_torque_nm(const DrivetrainParams& p, double voltage_v) {
  return double(p.motor.gear_ratio) * p.motor.torque_nm_per_a * voltage_v / p.motor.resistance_ohm;
}

double wheel_no_load_speed_radps(const DrivetrainParams& p, double voltage_v) {
  const double kt = p.motor.torque_nm_per_a, ke = p.motor.back_emf_vs_per_rad;
  const double r = p.motor.resistance_ohm, b = p.motor.viscous_nms_per_rad;
  return kt * voltage_v / (double(p.motor.gear_ratio) * (r * b + kt * ke));
}

DrivetrainDiscrete drivetrain_discretize(const DrivetrainParams& p, double dt_s) {
  core::MotorParams m = p.motor;
  const double g = m.gear_ratio;
  m.inertia_kgm2 = static_cast<core::real>(double(m.inertia_kgm2) + p.wheel_inertia_kgm2 / (g * g));
  const core::MotorDiscrete d = core::motor_discretize(m, static_cast<core::real>(dt_s));
  DrivetrainDiscrete out{};
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      out.phi[r][c] = d.phi[r][c];
      out.gamma[r][c] = d.gamma[r][c];
    }
  }
  out.locked_current_decay = std::exp(-double(m.resistance_ohm) * dt_s / m.inductance_h);
  out.dt_s = dt_s;
  return out;
}

}  // namespace sim
