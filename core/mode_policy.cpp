#include "core/mode_policy.h"

namespace core {

using proto::AckResult;
using proto::Mode;

AckResult set_mode_verdict(uint8_t mode, bool params_ok, uint16_t faults_latched) {
  if (mode < static_cast<uint8_t>(Mode::kManual) || mode > static_cast<uint8_t>(Mode::kHold)) return AckResult::kBadValue;
  if (static_cast<Mode>(mode) != Mode::kHold && (!params_ok || (faults_latched & proto::kFaultTilt))) return AckResult::kRefused;
  return AckResult::kOk;
}

ModeStep mode_step(Mode mode, const ControllerParams& p, uint16_t since_command_ms, bool stick_centred) {
  ModeStep r = {mode, false, false};
  if (mode == Mode::kAuto && since_command_ms >= p.command_timeout_ms) {
    r.next = Mode::kHold;
    r.command_timeout = true;
  } else if (mode == Mode::kBoot && p.boot_to_manual && stick_centred) {
    r.next = Mode::kManual;
  }
  r.arm_manual = r.next == Mode::kManual && stick_centred;
  return r;
}

bool hold_brakes_on_entry(const ControllerParams& p, Mode from, Mode to, bool tilted) {
  return to == Mode::kHold && from != Mode::kHold && (p.hold_reverse_duty != 0 || p.hold_position_duty_max != 0) && !tilted;
}

}  // namespace core
