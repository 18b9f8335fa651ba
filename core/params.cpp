#include "core/params.h"

namespace core {
namespace {
bool positive(real x) { return is_finite(x) && x > 0; }
}  // namespace

ParamError validate(const MotorParams& m) {
  if (!positive(m.resistance_ohm)) return ParamError::kMotorResistance;
  if (!positive(m.inductance_h)) return ParamError::kMotorInductance;
  if (!positive(m.back_emf_vs_per_rad)) return ParamError::kMotorBackEmf;
  if (!positive(m.torque_nm_per_a)) return ParamError::kMotorTorqueConstant;
  if (!positive(m.inertia_kgm2)) return ParamError::kMotorInertia;
  if (!is_finite(m.viscous_nms_per_rad) || m.viscous_nms_per_rad < 0) return ParamError::kMotorViscous;
  if (!is_finite(m.gear_ratio) || m.gear_ratio < 1.0f) return ParamError::kMotorGearRatio;
  return ParamError::kOk;
}

ParamError validate(const RobotParams& p) {
  if (!positive(p.mass_kg)) return ParamError::kMass;
  if (!positive(p.width_m)) return ParamError::kWidth;
  if (!positive(p.length_m)) return ParamError::kLength;
  if (!positive(p.track_m) || p.track_m > p.width_m + p.wheel_width_m) return ParamError::kTrack;
  if (!positive(p.wheel_radius_m)) return ParamError::kWheelRadius;
  if (!positive(p.wheel_width_m)) return ParamError::kWheelWidth;
  if (!positive(p.axle_base_m) || p.axle_base_m > p.length_m) return ParamError::kAxleBase;
  if (!positive(p.cog_height_m)) return ParamError::kCogHeight;
  if (!positive(p.supply_voltage_v)) return ParamError::kSupplyVoltage;
  return validate(p.motor);
}

const char* param_error_name(ParamError e) {
  switch (e) {
    case ParamError::kOk: return "ok";
    case ParamError::kMass: return "mass_kg";
    case ParamError::kWidth: return "width_m";
    case ParamError::kLength: return "length_m";
    case ParamError::kTrack: return "track_m";
    case ParamError::kWheelRadius: return "wheel_radius_m";
    case ParamError::kWheelWidth: return "wheel_width_m";
    case ParamError::kAxleBase: return "axle_base_m";
    case ParamError::kCogHeight: return "cog_height_m";
    case ParamError::kSupplyVoltage: return "supply_voltage_v";
    case ParamError::kMotorResistance: return "motor.resistance_ohm";
    case ParamError::kMotorInductance: return "motor.inductance_h";
    case ParamError::kMotorBackEmf: return "motor.back_emf_vs_per_rad";
    case ParamError::kMotorTorqueConstant: return "motor.torque_nm_per_a";
    case ParamError::kMotorInertia: return "motor.inertia_kgm2";
    case ParamError::kMotorViscous: return "motor.viscous_nms_per_rad";
    case ParamError::kMotorGearRatio: return "motor.gear_ratio";
  }
  return "unknown";
}

}  // namespace core
