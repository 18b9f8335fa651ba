#pragma once
/// \file avoid.h
/// Sensor-triggered reactive obstacle avoidance by differential speed control (§4.13 of the paper): the
/// robot follows a reference line; when the range sensor sees an obstacle in its forward path it shifts
/// its target line sideways (towards the freer side), drives past, and returns to the original line.
/// Portable (no heap, float): it can run on the Uno or on the companion. Frames: REP 103; the line and
/// the pose are in the odometry frame; beam angles are in the body frame (counter-clockwise positive).
#include "core/pose.h"

namespace core {

/// Tunables of the avoider.
struct AvoidParams {
  real cruise_speed_mps = 0.3f;      ///< forward speed while following the line (m/s)
  real avoid_speed_mps = 0.2f;       ///< forward speed while shifted (m/s)
  real trigger_range_m = 1.0f;       ///< a return closer than this inside the forward corridor triggers (m)
  real corridor_half_width_m = 0.3f; ///< half width of the swept path that must stay clear (m)
  real offset_m = 0.7f;              ///< sideways shift of the target line while bypassing (m)
  real pass_margin_m = 0.6f;         ///< keep the offset until this far past the last obstacle return (m)
  real lateral_gain_per_m = 1.2f;    ///< line following: heading command per metre of cross-track error (rad/m)
  real heading_gain_per_s = 1.5f;    ///< yaw rate per radian of heading error (1/s)
  real max_yaw_rate_radps = 0.8f;    ///< yaw-rate command limit (rad/s)
  real max_intercept_rad = 0.9f;     ///< largest heading offset used to reach the target line (rad)
};

/// Avoider state.
enum class AvoidState : uint8_t {
  kFollow,   ///< on the reference line
  kBypass,   ///< shifted sideways past an obstacle
};

/// The avoider. Feed every range reading with add_range(), then call update() each control period.
class ReactiveAvoider {
 public:
  explicit ReactiveAvoider(const AvoidParams& p = AvoidParams{});

  /// The reference line: through (x0, y0) with heading `heading_rad` (odometry frame).
  void set_line(real x0_m, real y0_m, real heading_rad);

  /// One range reading taken at `pose` along body-frame beam angle beam_yaw_rad; `valid` false for no
  /// return (out of range). Returns true if this reading triggered (or extended) a bypass.
  bool add_range(const Pose2& pose, real beam_yaw_rad, real range_m, bool valid);

  /// The (v, ω) command for the current pose (m/s, rad/s).
  BodyTwist update(const Pose2& pose);

  AvoidState state() const { return state_; }
  /// Signed lateral shift currently targeted (m, left positive).
  real target_offset_m() const { return target_offset_; }
  /// Signed cross-track distance of `pose` from the reference line (m, left positive).
  real cross_track_m(const Pose2& pose) const;
  /// Distance of `pose` along the reference line from its origin (m).
  real along_track_m(const Pose2& pose) const;
  /// How many bypasses were started.
  uint16_t bypasses() const { return bypasses_; }

 private:
  AvoidParams p_;
  real x0_ = 0, y0_ = 0, heading_ = 0, c_ = 1, s_ = 0;
  AvoidState state_ = AvoidState::kFollow;
  real target_offset_ = 0;
  real clear_after_s_m_ = 0;  // along-track position after which the offset is released
  uint16_t bypasses_ = 0;
};

}  // namespace core
