#pragma once
/// \file mode_policy.h
/// core::Controller's mode machine as free functions (tests/core/test_mode_policy.cpp): which SetMode
/// requests are taken, which transitions the loop makes by itself, and when entering a mode starts HOLD's
/// braking. The Controller applies the result (core/hold_policy.h does the braking).
///
///   BOOT ──SetMode──▶ MANUAL / AUTO / HOLD      (BOOT ─▶ MANUAL by itself with boot_to_manual, stick centred)
///   any  ──SetMode HOLD, tilt fault──▶ HOLD     (MANUAL / AUTO ─▶ HOLD on a tilt)
///   AUTO ──no valid command for command_timeout_ms──▶ HOLD + kFaultCommandTimeout
/// MANUAL and AUTO are refused with invalid parameters and while a tilt is latched; MANUAL drives only once
/// the stick has been seen centred (armed).
#include "core/controller_params.h"

namespace core {

/// The answer to SetMode(mode): kBadValue outside MANUAL..HOLD; kRefused for MANUAL or AUTO with invalid
/// parameters or a latched tilt; else kOk (HOLD is always taken).
proto::AckResult set_mode_verdict(uint8_t mode, bool params_ok, uint16_t faults_latched);

/// The loop's own transition this step.
struct ModeStep {
  proto::Mode next;      ///< the mode to be in (the current one when nothing changes)
  bool command_timeout;  ///< AUTO timed out: raise kFaultCommandTimeout
  bool arm_manual;       ///< in MANUAL with the stick centred: the stick drives from now on (and a stall is acknowledged)
};

/// since_command_ms: time since the last valid command; stick_centred: both joystick axes in the dead zone
/// (looked at only in BOOT and MANUAL).
ModeStep mode_step(proto::Mode mode, const ControllerParams& p, uint16_t since_command_ms, bool stick_centred);

/// True when entering `to` from `from` starts HOLD's braking and hill hold: HOLD entered from another mode
/// (BOOT too: a rover parked on a slope at power-up must stand), with braking or the hill hold on, and
/// never on a tilt (then the motors go off at once).
bool hold_brakes_on_entry(const ControllerParams& p, proto::Mode from, proto::Mode to, bool tilted);

}  // namespace core
