#include "companion/operator_gate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace companion {

const char* to_string(OperatorMode m) {
  switch (m) {
    case OperatorMode::kAutonomy: return "autonomy";
    case OperatorMode::kEStop: return "estop";
    case OperatorMode::kManual: return "manual";
  }
  return "?";
}

namespace {
void require(bool ok, const char* field, const char* range, double v) {
  if (ok) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s: must be %s (got %g)", field, range, v);
  throw std::invalid_argument(buf);
}
}  // namespace

void validate(const OperatorGateParams& p) {
  require(std::isfinite(p.command_period_s) && p.command_period_s >= 0.02 && p.command_period_s <= 0.4, "command_period_s",
          "in [0.02, 0.4] s", p.command_period_s);
  require(std::isfinite(p.joystick_timeout_s) && p.joystick_timeout_s >= 0.1 && p.joystick_timeout_s <= 5, "joystick_timeout_s",
          "in [0.1, 5] s", p.joystick_timeout_s);
  require(std::isfinite(p.max_speed_mps) && p.max_speed_mps > 0 && p.max_speed_mps <= 2, "max_speed_mps", "in (0, 2] m/s",
          p.max_speed_mps);
  require(std::isfinite(p.max_yaw_rate_radps) && p.max_yaw_rate_radps > 0 && p.max_yaw_rate_radps <= 5, "max_yaw_rate_radps",
          "in (0, 5] rad/s", p.max_yaw_rate_radps);
}

OperatorGate::OperatorGate(Companion& inner, const OperatorGateParams& params, const RobotConfig& robot)
    : inner_(inner), p_(params), link_(robot) {
  validate(p_);
}

void OperatorGate::set_mode(OperatorMode m, double t_s) {
  if (m == OperatorMode::kEStop) {
    if (mode_ != OperatorMode::kEStop) {
      estop_s_ = t_s;
      hold_seen_s_ = -1;
    }
    send(RobotCommand::hold());  // at once, whatever the period
    next_cmd_s_ = t_s + p_.command_period_s;
  }
  if (m == OperatorMode::kManual && mode_ != OperatorMode::kManual) v_mps_ = w_radps_ = 0;
  mode_ = m;
}

void OperatorGate::set_twist(double speed_mps, double yaw_rate_radps, double t_s) {
  if (!std::isfinite(speed_mps) || !std::isfinite(yaw_rate_radps)) return;
  v_mps_ = std::clamp(speed_mps, -p_.max_speed_mps, p_.max_speed_mps);
  w_radps_ = std::clamp(yaw_rate_radps, -p_.max_yaw_rate_radps, p_.max_yaw_rate_radps);
  twist_s_ = t_s;
}

void OperatorGate::receive(uint8_t byte, double t_s) {
  inner_.receive(byte, t_s);
  if (link_.receive(byte, t_s) == LinkEvent::kTelemetry && mode_ == OperatorMode::kEStop && hold_seen_s_ < 0 &&
      link_.state().mode == core::proto::Mode::kHold)
    hold_seen_s_ = t_s;
}

bool OperatorGate::passes(const core::proto::Message& m) const {
  if (mode_ == OperatorMode::kAutonomy) return true;
  using core::proto::MsgType;
  if (m.type == MsgType::kSetTwist || m.type == MsgType::kSetWheelSpeeds) return false;
  if (m.type == MsgType::kSetMode) return false;  // the operator owns the mode now
  return true;
}

void OperatorGate::advance(double t_s) {
  inner_.advance(t_s);
  inner_tx_.clear();
  inner_.take_tx(inner_tx_);
  core::proto::Message m;
  for (uint8_t b : inner_tx_) {
    frame_.push_back(b);
    const core::proto::DecodeStatus st = split_.feed(b, m);
    if (st == core::proto::DecodeStatus::kMessage) {
      if (passes(m))
        out_.insert(out_.end(), frame_.begin(), frame_.end());
      else
        ++dropped_;
      frame_.clear();
    } else if (st != core::proto::DecodeStatus::kNone) {
      frame_.clear();  // not a frame of ours: the inner companion's encoder never writes one
    }
  }
  if (mode_ != OperatorMode::kAutonomy && link_.has_state() && t_s >= next_cmd_s_) {
    next_cmd_s_ = t_s + p_.command_period_s;
    const core::proto::Mode robot = link_.state().mode;
    if (mode_ == OperatorMode::kEStop) {
      send(robot == core::proto::Mode::kHold ? RobotCommand::heartbeat() : RobotCommand::hold());
    } else {
      if (robot != core::proto::Mode::kAuto) send(RobotCommand::set_mode(core::proto::Mode::kAuto));
      const bool fresh = t_s - twist_s_ <= p_.joystick_timeout_s;
      send(RobotCommand::twist(fresh ? v_mps_ : 0.0, fresh ? w_radps_ : 0.0));
    }
  }
}

void OperatorGate::take_tx(std::vector<uint8_t>& out) {
  // The operator's own frames first: an e-stop overtakes whatever the inner companion queued.
  out.insert(out.end(), own_.begin(), own_.end());
  out.insert(out.end(), out_.begin(), out_.end());
  own_.clear();
  out_.clear();
}

}  // namespace companion
