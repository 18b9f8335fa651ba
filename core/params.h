#pragma once
/// \file params.h
/// The robot's parameters: Table 1 (geometry, mass) and §5.1 (DC motor) of the seed paper, in SI units,
/// as one validated struct. Defaults are the paper's values; where the paper gives none, the default is
/// an assumption and its comment says so.
#include "core/types.h"

namespace core {

/// DC motor parameters (§4.4, §5.1). The paper's motor model is written at the wheel shaft; `gear_ratio`
/// (motor turns per wheel turn) is 1 for the paper's model and > 1 for a geared motor.
struct MotorParams {
  real resistance_ohm = 2.0f;             ///< armature resistance R (Ω), §5.1
  real inductance_h = 0.5f;               ///< armature inductance L (H), §5.1
  real back_emf_vs_per_rad = 0.02f;       ///< back-EMF constant Ke (V·s/rad), §5.1
  real torque_nm_per_a = 0.02f;           ///< torque constant Kt (N·m/A), §5.1
  real inertia_kgm2 = 0.01f;              ///< rotor inertia J (kg·m²), §5.1
  /// Viscous friction B (N·m·s/rad). §5.1 prints the unit as "N·m/s"; the equation J ω̇ + B ω = Kt i
  /// needs N·m·s/rad.
  real viscous_nms_per_rad = 0.001f;
  real gear_ratio = 1.0f;                 ///< motor revolutions per wheel revolution (-), ≥ 1
};

/// Geometry and mass of the four-wheeled skid-steered robot (Table 1). Frames follow REP 103: body x
/// forward, y left, z up; the body origin is the chassis centre.
struct RobotParams {
  real mass_kg = 15.0f;          ///< robot mass M (kg), Table 1
  real width_m = 0.25f;          ///< chassis width B (m), Table 1
  real length_m = 0.35f;         ///< chassis length L (m), Table 1
  /// Left–right distance between wheel contact lines (m). Table 1 calls this "wheelbase C" = 0.24 m; it
  /// is used as the track in ω = R(ωR − ωL)/C (§4.3), so it is a track, not a front–rear wheelbase.
  real track_m = 0.24f;
  real wheel_radius_m = 0.075f;  ///< effective wheel radius R (m), Table 1
  real wheel_width_m = 0.05f;    ///< wheel width B_w (m), Table 1
  /// Front–rear axle distance (m). Not in the paper: assumed so that 0.15 m wheels fit a 0.35 m chassis.
  real axle_base_m = 0.20f;
  /// Height of the centre of gravity above the ground (m). Not in the paper: assumed.
  real cog_height_m = 0.12f;
  /// Motor supply voltage (V). Not in Table 1: §5.1 applies U = 2.5 V in its open-loop test; the TA6586
  /// driver accepts 3–14 V. Default: a 12 V battery.
  real supply_voltage_v = 12.0f;
  MotorParams motor;             ///< one motor per wheel, all four alike
};

/// Which parameter failed validation. `kOk` when all are valid.
enum class ParamError : uint8_t {
  kOk = 0,
  kMass,
  kWidth,
  kLength,
  kTrack,
  kWheelRadius,
  kWheelWidth,
  kAxleBase,
  kCogHeight,
  kSupplyVoltage,
  kMotorResistance,
  kMotorInductance,
  kMotorBackEmf,
  kMotorTorqueConstant,
  kMotorInertia,
  kMotorViscous,
  kMotorGearRatio,
};

/// Checks every field: finite, strictly positive (viscous friction may be 0), and geometrically
/// consistent (track ≤ width + wheel width, axle base ≤ length). Returns the first failure.
ParamError validate(const RobotParams& p);
ParamError validate(const MotorParams& m);

/// Name of the parameter behind an error, e.g. "track_m" (static string, never null).
const char* param_error_name(ParamError e);

}  // namespace core
