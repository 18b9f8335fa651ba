#include "companion/teleop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace companion {

const char* to_string(TeleopKey k) {
  switch (k) {
    case TeleopKey::kNone: return "none";
    case TeleopKey::kFaster: return "faster";
    case TeleopKey::kSlower: return "slower";
    case TeleopKey::kLeft: return "left";
    case TeleopKey::kRight: return "right";
    case TeleopKey::kStop: return "stop";
    case TeleopKey::kEStop: return "estop";
    case TeleopKey::kResume: return "resume";
    case TeleopKey::kClearFaults: return "clear_faults";
    case TeleopKey::kQuit: return "quit";
  }
  return "?";
}

TeleopKey KeyDecoder::feed(uint8_t b) {
  if (state_ == 1) {
    state_ = (b == '[' || b == 'O') ? 2 : 0;
    return TeleopKey::kNone;
  }
  if (state_ == 2) {
    state_ = 0;
    switch (b) {
      case 'A': return TeleopKey::kFaster;
      case 'B': return TeleopKey::kSlower;
      case 'C': return TeleopKey::kRight;
      case 'D': return TeleopKey::kLeft;
      default: return TeleopKey::kNone;
    }
  }
  switch (b) {
    case 0x1b: state_ = 1; return TeleopKey::kNone;
    case 'w': case 'W': return TeleopKey::kFaster;
    case 'x': case 'X': return TeleopKey::kSlower;
    case 'a': case 'A': return TeleopKey::kLeft;
    case 'd': case 'D': return TeleopKey::kRight;
    case 's': case 'S': return TeleopKey::kStop;
    case ' ': case 'e': case 'E': return TeleopKey::kEStop;
    case 'r': case 'R': return TeleopKey::kResume;
    case 'c': case 'C': return TeleopKey::kClearFaults;
    case 'q': case 'Q': case 0x03: return TeleopKey::kQuit;
    default: return TeleopKey::kNone;
  }
}

namespace {
void check(bool ok, const char* field, const char* range, double v) {
  if (!ok) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s: must be %s (got %g)", field, range, v);
    throw std::invalid_argument(buf);
  }
}
}  // namespace

void validate(const TeleopParams& p) {
  check(std::isfinite(p.max_speed_mps) && p.max_speed_mps > 0 && p.max_speed_mps <= 2, "max_speed_mps", "in (0, 2] m/s", p.max_speed_mps);
  check(std::isfinite(p.max_yaw_rate_radps) && p.max_yaw_rate_radps > 0 && p.max_yaw_rate_radps <= 5, "max_yaw_rate_radps",
        "in (0, 5] rad/s", p.max_yaw_rate_radps);
  check(std::isfinite(p.speed_step_mps) && p.speed_step_mps > 0 && p.speed_step_mps <= p.max_speed_mps, "speed_step_mps",
        "in (0, max_speed_mps] m/s", p.speed_step_mps);
  check(std::isfinite(p.yaw_rate_step_radps) && p.yaw_rate_step_radps > 0 && p.yaw_rate_step_radps <= p.max_yaw_rate_radps,
        "yaw_rate_step_radps", "in (0, max_yaw_rate_radps] rad/s", p.yaw_rate_step_radps);
  check(std::isfinite(p.command_period_s) && p.command_period_s >= 0.02 && p.command_period_s <= 0.4, "command_period_s",
        "in [0.02, 0.4] s", p.command_period_s);
  for (double g : {p.kp, p.ki, p.kd}) check(std::isfinite(g) && g >= 0 && g <= 65.535, "kp/ki/kd", "in [0, 65.535]", g);
}

TeleopCompanion::TeleopCompanion(const TeleopParams& params, const RobotConfig& robot) : p_(params), link_(robot) {
  validate(p_);
}

void TeleopCompanion::send(const RobotCommand& c) { link_.encode(c, tx_); }

void TeleopCompanion::key(TeleopKey k, double t_s) {
  if (k == TeleopKey::kNone) return;
  ++keys_;
  const auto clamp = [](double v, double lim) { return std::clamp(v, -lim, lim); };
  // Rounded to the step so that repeated presses land on round values.
  const auto stepped = [](double v, double step, int dir) { return std::round(v / step + dir) * step; };
  switch (k) {
    case TeleopKey::kFaster: speed_mps_ = clamp(stepped(speed_mps_, p_.speed_step_mps, +1), p_.max_speed_mps); break;
    case TeleopKey::kSlower: speed_mps_ = clamp(stepped(speed_mps_, p_.speed_step_mps, -1), p_.max_speed_mps); break;
    case TeleopKey::kLeft: yaw_rate_radps_ = clamp(stepped(yaw_rate_radps_, p_.yaw_rate_step_radps, +1), p_.max_yaw_rate_radps); break;
    case TeleopKey::kRight: yaw_rate_radps_ = clamp(stepped(yaw_rate_radps_, p_.yaw_rate_step_radps, -1), p_.max_yaw_rate_radps); break;
    case TeleopKey::kStop: speed_mps_ = yaw_rate_radps_ = 0; break;
    case TeleopKey::kEStop:
      speed_mps_ = yaw_rate_radps_ = 0;
      if (!estop_) {
        double sum = 0;
        for (const auto& q : recent_speeds_) sum += q.second;
        estops_.push_back({t_s, recent_speeds_.empty() ? NAN : sum / double(recent_speeds_.size()), -1});
      }
      estop_ = true;
      send(RobotCommand::hold());  // at once, not at the next period
      next_cmd_s_ = t_s + p_.command_period_s;
      break;
    case TeleopKey::kResume:
      speed_mps_ = yaw_rate_radps_ = 0;
      estop_ = false;
      break;
    case TeleopKey::kClearFaults: clear_pending_ = true; break;
    case TeleopKey::kQuit:
      speed_mps_ = yaw_rate_radps_ = 0;
      if (!quitting_) {
        quitting_ = true;
        quit_s_ = t_s;
        send(RobotCommand::hold());
        next_cmd_s_ = t_s + p_.command_period_s;
      }
      break;
    case TeleopKey::kNone: break;
  }
}

void TeleopCompanion::receive(uint8_t byte, double t_s) {
  if (link_.receive(byte, t_s) != LinkEvent::kTelemetry) return;
  const RobotState& s = link_.state();
  max_speed_seen_mps_ = std::max(max_speed_seen_mps_, std::fabs(s.body_speed_mps));
  recent_speeds_.emplace_back(t_s, s.body_speed_mps);
  while (!recent_speeds_.empty() && recent_speeds_.front().first < t_s - 1.0) recent_speeds_.erase(recent_speeds_.begin());
  if (s.mode == core::proto::Mode::kHold) {
    for (EStop& e : estops_)
      if (e.hold_seen_s < 0) e.hold_seen_s = t_s;
    if (quitting_) finished_ = true;
  }
}

void TeleopCompanion::advance(double t_s) {
  if (quitting_ && t_s - quit_s_ > 1.0) finished_ = true;
  if (!link_.has_state() || t_s < next_cmd_s_) return;
  next_cmd_s_ = t_s + p_.command_period_s;
  const core::proto::Mode mode = link_.state().mode;
  if (p_.send_gains && !gains_sent_) {
    send(RobotCommand::pid_gains(p_.kp, p_.ki, p_.kd));
    gains_sent_ = true;
  }
  if (clear_pending_) {
    send(RobotCommand::clear_faults(link_.state().faults_latched));
    clear_pending_ = false;
  }
  if (quitting_ || estop_) {
    if (mode != core::proto::Mode::kHold) send(RobotCommand::hold());
    else send(RobotCommand::heartbeat());
    return;
  }
  if (mode != core::proto::Mode::kAuto) send(RobotCommand::set_mode(core::proto::Mode::kAuto));
  send(RobotCommand::twist(speed_mps_, yaw_rate_radps_));
}

void TeleopCompanion::take_tx(std::vector<uint8_t>& out) {
  out.insert(out.end(), tx_.begin(), tx_.end());
  tx_.clear();
}

}  // namespace companion
