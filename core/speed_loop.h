#pragma once
/// \file speed_loop.h
/// The wheel-speed loop's own rules, as plain state and free functions (tests/core/test_speed_loop.cpp):
/// the speed estimate from encoder counts, the stall watch, and the link slowdown that brings AUTO to a
/// stop when the companion falls silent. core::Controller runs them at each control tick, between them its
/// PID (core/pid.h) and slew limit.
#include "core/controller_params.h"

namespace core {

/// |a − b| of two wrapping counters, without signed overflow.
uint32_t count_distance(int32_t a, int32_t b);

/// Constants of the speed estimate, derived once from ControllerParams.
struct WheelSpeedConstants {
  real rad_per_count;     ///< 2π / encoder_counts_per_rev
  real inv_speed_tau;     ///< 1 / speed_filter_tau_s, 0 = unfiltered
  real max_counts_per_s;  ///< encoder_max_radps in counts per second
};

WheelSpeedConstants wheel_speed_constants(const ControllerParams& p);

/// One tick of the speed estimate: each side's count difference since the last tick over dt_us, through a
/// first-order low-pass (speed_filter_tau_s), into speed_radps; last_counts takes the new counts. A
/// difference faster than encoder_max_radps is a glitch: that side's speed is left as it was and its bit
/// (1 = left, 2 = right) is returned (the Controller raises kFaultEncoderJump).
uint8_t wheel_speed_tick(real speed_radps[2], int32_t last_counts[2], const int32_t counts[2],
                         const WheelSpeedConstants& k, uint32_t dt_us);

/// The stall watch of one side: a command of at least stall_duty while the encoder moves fewer than
/// stall_min_counts for stall_time_ms.
struct StallWatch {
  bool timing;
  uint16_t since_ms;
  int32_t ref_counts;
};

/// Feeds one tick's command and count; true when the side has just stalled (the watch restarts).
bool stall_tick(StallWatch& w, const ControllerParams& p, int16_t cmd, int32_t counts, uint16_t now_ms);

/// The link slowdown's factor on both setpoints after dt_s more of silence: it falls so that the faster
/// side decelerates at decel_radps2 (the path's curvature holds), and stays ≥ 0; 0 when both are 0.
real link_slowdown_scale(real scale, const real setpoint_radps[2], real decel_radps2, real dt_s);

}  // namespace core
