#include "core/hbridge.h"

namespace core {

namespace {
constexpr int32_t kDutyMax = 255;
}  // namespace

uint8_t deadband_compensate(uint16_t magnitude, uint8_t deadband_duty) {
  if (magnitude == 0) return 0;
  const int32_t m = magnitude > kDutyMax ? kDutyMax : magnitude;
  const int32_t db = deadband_duty;
  // Integer division truncates (m·(255 − db) ≥ 0): 1 → db, 255 → 255.
  return static_cast<uint8_t>(db + m * (kDutyMax - db) / kDutyMax);
}

BridgeOutput bridge_encode(int16_t command, bool brake_at_zero, uint8_t deadband_duty) {
  const int32_t c = clamp_i32(command, -kDutyMax, kDutyMax);
  if (c > 0) {
    return BridgeOutput{deadband_compensate(static_cast<uint16_t>(c), deadband_duty), 0, BridgeMode::kForward};
  }
  if (c < 0) {
    return BridgeOutput{0, deadband_compensate(static_cast<uint16_t>(-c), deadband_duty), BridgeMode::kReverse};
  }
  if (brake_at_zero) return BridgeOutput{255, 255, BridgeMode::kBrake};
  return BridgeOutput{0, 0, BridgeMode::kCoast};
}

BridgeOutput decode_pins(uint8_t in1_duty, uint8_t in2_duty) {
  BridgeMode mode;
  if (in1_duty == 0 && in2_duty == 0) {
    mode = BridgeMode::kCoast;
  } else if (in1_duty > in2_duty) {
    mode = BridgeMode::kForward;
  } else if (in2_duty > in1_duty) {
    mode = BridgeMode::kReverse;
  } else {
    mode = BridgeMode::kBrake;
  }
  return BridgeOutput{in1_duty, in2_duty, mode};
}

int16_t bridge_signed_duty(const BridgeOutput& out) {
  if (out.mode != BridgeMode::kForward && out.mode != BridgeMode::kReverse) return 0;
  return static_cast<int16_t>(static_cast<int16_t>(out.in1_duty) - static_cast<int16_t>(out.in2_duty));
}

real bridge_voltage_v(const BridgeOutput& out, real supply_v) {
  if (!is_finite(supply_v) || supply_v <= 0) return 0;
  return static_cast<real>(bridge_signed_duty(out)) / static_cast<real>(kDutyMax) * supply_v;
}

bool bridge_is_open_circuit(const BridgeOutput& out) { return out.mode == BridgeMode::kCoast; }

int16_t slew_limit(int16_t current, int16_t target, int16_t max_step) {
  if (max_step <= 0) return target;
  const int32_t delta = static_cast<int32_t>(target) - static_cast<int32_t>(current);
  if (delta > max_step) return static_cast<int16_t>(current + max_step);
  if (delta < -max_step) return static_cast<int16_t>(current - max_step);
  return target;
}

}  // namespace core
