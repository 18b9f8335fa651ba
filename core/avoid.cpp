#include "core/avoid.h"

namespace core {

ReactiveAvoider::ReactiveAvoider(const AvoidParams& p) : p_(p) {}

void ReactiveAvoider::set_line(real x0_m, real y0_m, real heading_rad) {
  x0_ = x0_m, y0_ = y0_m, heading_ = heading_rad;
  c_ = cosf(heading_rad), s_ = sinf(heading_rad);
  state_ = AvoidState::kFollow;
  target_offset_ = 0;
}

real ReactiveAvoider::cross_track_m(const Pose2& q) const { return -s_ * (q.x_m - x0_) + c_ * (q.y_m - y0_); }
real ReactiveAvoider::along_track_m(const Pose2& q) const { return c_ * (q.x_m - x0_) + s_ * (q.y_m - y0_); }

bool ReactiveAvoider::add_range(const Pose2& q, real beam_yaw_rad, real range_m, bool valid) {
  if (!valid || !is_finite(range_m) || range_m <= 0) return false;
  // The return in the body frame: ahead (x) and to the left (y).
  const real ahead = range_m * cosf(beam_yaw_rad);
  const real left = range_m * sinf(beam_yaw_rad);
  if (ahead <= 0) return false;
  // It matters if it lies on the path the robot will sweep towards its current target line; while
  // bypassing, only returns near the shifted corridor matter (the obstacle itself is now to the side).
  if (ahead > p_.trigger_range_m || abs_of(left) > p_.corridor_half_width_m) return false;
  // The return's position along and across the reference line.
  const real wx = q.x_m + cosf(q.yaw_rad) * ahead - sinf(q.yaw_rad) * left;
  const real wy = q.y_m + sinf(q.yaw_rad) * ahead + cosf(q.yaw_rad) * left;
  const real along = c_ * (wx - x0_) + s_ * (wy - y0_);
  const real across = -s_ * (wx - x0_) + c_ * (wy - y0_);
  if (state_ == AvoidState::kFollow) {
    // Pass on the side away from the obstacle's offset from the line (left if it is right of it or dead ahead).
    target_offset_ = across <= 0 ? p_.offset_m : -p_.offset_m;
    state_ = AvoidState::kBypass;
    ++bypasses_;
  } else if (abs_of(target_offset_) < 3.0f * p_.offset_m) {
    // Still something in the forward corridor while shifted: the way past is blocked too, shift further
    // to the same side (at most three offsets).
    target_offset_ += target_offset_ > 0 ? p_.corridor_half_width_m : -p_.corridor_half_width_m;
  }
  const real release = along + p_.pass_margin_m;
  if (release > clear_after_s_m_ || state_ == AvoidState::kFollow) clear_after_s_m_ = release;
  return true;
}

BodyTwist ReactiveAvoider::update(const Pose2& q) {
  if (state_ == AvoidState::kBypass && along_track_m(q) > clear_after_s_m_) {
    state_ = AvoidState::kFollow;
    target_offset_ = 0;
  }
  // Steer onto the target line: desired heading = line heading − atan-like intercept of the error.
  const real error = cross_track_m(q) - target_offset_;
  const real intercept = clamp(-p_.lateral_gain_per_m * error, -p_.max_intercept_rad, p_.max_intercept_rad);
  const real heading_error = wrap_angle(heading_ + intercept - q.yaw_rad);
  const real omega = clamp(p_.heading_gain_per_s * heading_error, -p_.max_yaw_rate_radps, p_.max_yaw_rate_radps);
  const real v = state_ == AvoidState::kBypass ? p_.avoid_speed_mps : p_.cruise_speed_mps;
  return BodyTwist{v, 0.0f, omega};
}

}  // namespace core
