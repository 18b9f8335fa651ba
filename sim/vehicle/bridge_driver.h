#pragma once
/// \file bridge_driver.h
/// The motor driver of one side: a TA6586 H-bridge (DIP8) whose output feeds that side's two motors in
/// parallel (FL + RL, or FR + RR). What the part does beyond the PWM-average voltage of core/hbridge.h:
///  - over-current limit: when the output current (the algebraic sum of the two motors' currents, which is
///    what flows through the output pins) would exceed the limit, the bridge chops and holds it at the
///    limit — modelled as a current-limited source: the side's terminal voltage is moved, within ±bus,
///    so that the predicted end-of-step output current is ±limit. It acts in every powered mode: forward,
///    reverse and brake (both inputs HIGH: the low sides short the motor and carry its current);
///  - thermal shutdown: a first-order junction temperature, heated by the output's conduction loss
///    I²·R_on through a junction-to-ambient thermal resistance and capacitance; above the shutdown
///    temperature the outputs open (the motors coast) until the junction has cooled by the hysteresis.
/// Numbers, sources and assumptions: docs/vehicle-model.md, "Motor driver". Not modelled: the output
/// stage's voltage drop (the motor's resistance stands for the whole loop), switching losses, the
/// short-circuit latch (a motor load never reaches it once the current is limited).
#include <string>

#include "sim/vehicle/drivetrain.h"
#include "sim/vehicle/vehicle.h"

namespace sim {

/// Constant parameters of one driver (both sides alike). Defaults: the TA6586 as far as its datasheet
/// figures could be found; the rest are stated, conservative assumptions (docs/vehicle-model.md).
struct BridgeDriverParams {
  /// false: the driver never limits or shuts down (an ideal bridge, for comparison runs); its current and
  /// junction temperature are still computed and reported.
  bool enabled = true;
  double current_limit_a = 5.0;            ///< output current limit (A), > 0
  double on_resistance_ohm = 0.3;          ///< high side + low side on-resistance in the current path (Ω), ≥ 0
  double thermal_resistance_c_per_w = 100.0;  ///< junction to ambient, DIP8 on a board (°C/W), > 0
  double thermal_capacitance_j_per_c = 0.1;   ///< lumped heat capacity of die + package (J/°C), > 0
  double shutdown_c = 150.0;               ///< junction temperature at which the outputs open (°C)
  double hysteresis_c = 30.0;              ///< the outputs come back below shutdown_c − this (°C), > 0
};

/// "" when valid, otherwise a message naming the first bad field and its allowed range.
std::string validate(const BridgeDriverParams& p);

/// Terminal voltage of an open-circuit (coasting) motor: its own back-EMF Ke·G·ω (V) for wheel speed ω
/// (rad/s). sim::VehicleInput has no open-circuit input: applying this makes the current decay to zero
/// through L/R instead of shorting the motor.
double open_circuit_voltage_v(const DrivetrainParams& p, double wheel_speed_radps);

/// One side's driver: constant parameters plus its junction temperature and shutdown latch.
/// Deterministic; no allocation.
class BridgeDriver {
 public:
  /// wheel_a, wheel_b: the side's two wheels in core::WheelIndex order (0, 1 left; 2, 3 right).
  /// Throws std::invalid_argument with validate()'s message, or for bad wheel indices / dt.
  BridgeDriver(const BridgeDriverParams& params, const VehicleParams& vehicle, int wheel_a, int wheel_b,
               double ambient_c, double dt_s);

  /// Before a vehicle step from state v: turns the commanded voltages of the side's wheels in `in` into
  /// what the driver applies. open_circuit: the bridge inputs ask for coast. In thermal shutdown the
  /// outputs are open whatever is commanded. Otherwise, unless disabled or a wheel is held, the output
  /// current predicted at the end of the step (the motors' exact ZOH step with the last step's load) is
  /// kept within ±current_limit_a by shifting both terminal voltages alike, within ±bus voltage.
  void actuate(VehicleInput& in, bool open_circuit, const VehicleState& v);

  /// After the vehicle step: the output current of the step (start → end, A) heats the junction toward
  /// ambient_c (°C) + P·R_th with P = R_on·(mean of I² over the step), exactly for the first-order model;
  /// then the shutdown latch is updated. No heating while the outputs are open.
  void heat(double current_start_a, double current_end_a, double ambient_c);

  /// The output current of a vehicle state: the algebraic sum of the side's two motor currents (A).
  double output_current_a(const VehicleState& v) const;

  double junction_c() const { return junction_c_; }  ///< junction temperature (°C)
  bool shutdown() const { return shutdown_; }        ///< outputs open by the thermal protection
  bool limiting() const { return limiting_; }        ///< the last actuate() limited the current
  uint64_t shutdowns() const { return shutdowns_; }  ///< times the thermal protection tripped
  const BridgeDriverParams& params() const { return p_; }

 private:
  BridgeDriverParams p_;
  DrivetrainParams drive_;
  DrivetrainDiscrete disc_;
  double rho_;  // wheel radius / gear ratio (m): contact force → motor-shaft torque
  int wheel_[2];
  double junction_c_;
  bool shutdown_ = false, limiting_ = false;
  // What the last actuate() gave each motor (current, motor speed, voltage), to infer that step's load.
  bool last_valid_ = false;
  double last_i_[2] = {0, 0}, last_omega_[2] = {0, 0}, last_u_[2] = {0, 0};
  uint64_t shutdowns_ = 0;
};

}  // namespace sim
