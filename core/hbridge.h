#pragma once
/// \file hbridge.h
/// Logic of the TA6586 H-bridge (§4.13: IN1 on D9, IN2 on D10, both PWM). Truth table of the driver:
///
///   IN1   IN2   mode      outputs
///   PWM   LOW   forward   OUT1 = PWM·V, OUT2 = 0
///   LOW   PWM   reverse   OUT1 = 0, OUT2 = PWM·V
///   LOW   LOW   coast     both off (high impedance): the motor is open-circuit and free-wheels
///   HIGH  HIGH  brake     both low side on: the motor terminals are shorted (dynamic braking)
///
/// Duties are analogWrite values 0..255, 255 = always HIGH. A signed command −255..255 (+ = forward) becomes
/// pin duties with optional deadband compensation; pin duties decode back to a mode and an average voltage,
/// which is what the simulator applies to the motor model.
#include "core/types.h"

namespace core {

/// What the bridge does to the motor.
enum class BridgeMode : uint8_t {
  kCoast,    ///< both inputs LOW: outputs off, motor open-circuit
  kForward,  ///< IN1 driven, IN2 LOW: positive terminal voltage
  kReverse,  ///< IN1 LOW, IN2 driven: negative terminal voltage
  kBrake,    ///< both inputs HIGH (or equal nonzero duties): motor shorted
};

/// The two input duties of the bridge and the mode they put it in.
struct BridgeOutput {
  uint8_t in1_duty;  ///< analogWrite duty on IN1 (0..255, 255 = always HIGH)
  uint8_t in2_duty;  ///< analogWrite duty on IN2
  BridgeMode mode;
};

/// A typical duty below which a small gearmotor does not start (static friction); not applied by default.
constexpr uint8_t kTypicalDeadbandDuty = 30;

/// Deadband compensation of a command magnitude 0..255 (larger values are clamped to 255):
/// 0 → 0, m ≥ 1 → deadband + floor(m·(255 − deadband)/255). Rounding is toward zero, so 1 → deadband exactly
/// and 255 → 255; the map is non-decreasing. deadband = 0 is the identity (the paper's sketch).
uint8_t deadband_compensate(uint16_t magnitude, uint8_t deadband_duty);

/// Pin duties for a signed command −255..255 (+ = forward; outside the range it is clamped):
///  c > 0 → forward, IN1 = deadband_compensate(c), IN2 = 0;
///  c < 0 → reverse, IN1 = 0, IN2 = deadband_compensate(|c|);
///  c = 0 → brake (255, 255) if brake_at_zero, else coast (0, 0), as the paper's "Stop".
/// With the defaults this is exactly the paper's sketch (analogWrite(IN1, speed) / analogWrite(IN2, |speed|)).
BridgeOutput bridge_encode(int16_t command, bool brake_at_zero = false, uint8_t deadband_duty = 0);

/// Classifies the duties found on the pins (e.g. read back from OCR1A/OCR1B by the HIL bridge):
///  (0, 0) → coast; in1 > in2 → forward; in2 > in1 → reverse; in1 == in2 > 0 → brake.
/// The duties are returned unchanged. Both inputs driven with unequal duties (not produced by
/// bridge_encode) count as the direction of the larger: Arduino's Timer1 PWM on D9/D10 is centre-aligned,
/// so the shorter HIGH pulse lies inside the longer and the overlap is brake time.
BridgeOutput decode_pins(uint8_t in1_duty, uint8_t in2_duty);

/// Signed duty −255..255 the output applies: in1 − in2 for forward/reverse, 0 for coast and brake.
/// decode_pins(bridge_encode(c)) round-trips, and with deadband 0 bridge_signed_duty(bridge_encode(c)) == c.
int16_t bridge_signed_duty(const BridgeOutput& out);

/// Average terminal voltage (V) the bridge applies across the motor (OUT1 − OUT2), for a supply voltage
/// supply_v (V, ≥ 0; negative or non-finite gives 0):
///  forward/reverse → (in1 − in2)/255 · supply_v, i.e. +duty/255·V forward and −duty/255·V reverse;
///  brake → 0 V with the terminals shorted (current flows, the motor is braked through its resistance);
///  coast → 0, but the motor is open-circuit: no current flows and its terminal voltage is its own back-EMF.
///  Check bridge_is_open_circuit() and model coast as zero current, not as 0 V applied.
/// This is the PWM-average model. During the LOW part of forward PWM the TA6586 coasts (fast decay), so
/// while inductor current still flows the terminals see about −supply_v; the average equals duty·V when the
/// current dies out within the off time and lies nearer (2·duty − 1)·V when it stays continuous.
real bridge_voltage_v(const BridgeOutput& out, real supply_v);

/// True when the bridge leaves the motor open-circuit (coast): the simulator should force zero current.
bool bridge_is_open_circuit(const BridgeOutput& out);

/// Moves current toward target by at most max_step per call (command units per update) and returns the new
/// command. Arithmetic is in 32 bits, so no overflow for any int16 inputs. max_step ≤ 0 disables the limit
/// (returns target): a limiter that can never reach its target would leave the motor stuck on.
int16_t slew_limit(int16_t current, int16_t target, int16_t max_step);

}  // namespace core
