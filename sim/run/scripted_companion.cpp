#include "sim/run/scripted_companion.h"

#include <stdexcept>
#include <utility>

namespace sim {

// ---------------------------------------------------------------------------------------------------
// The drive's schedule

DriveSchedule::DriveSchedule(const std::vector<DriveSegment>* drive) : drive_(drive) { begin(0.0); }

void DriveSchedule::begin(double t_s) {
  end_s_ = index_ < drive_->size() ? t_s + (*drive_)[index_].duration_s : 1e300;
}

bool DriveSchedule::advance(double t_s) {
  if (t_s + 1e-12 < end_s_) return false;
  ++index_;
  begin(t_s);
  return true;
}

// ---------------------------------------------------------------------------------------------------
// The scripted companion

ScriptedCompanion::ScriptedCompanion(const Params& p, const companion::RobotConfig& robot, std::vector<DriveSegment> drive)
    : p_(p), link_(robot), drive_(std::move(drive)), schedule_(&drive_) {
  if (!(p.command_period_s > 0) || !(p.mode_retry_s > 0))
    throw std::invalid_argument("ScriptedCompanion: command_period_s and mode_retry_s must be > 0");
  if (p.scan_step_period_ms < 1 || p.scan_step_period_ms > core::proto::kMaxScanStepPeriodMs)
    throw std::invalid_argument("ScriptedCompanion: scan_step_period_ms must be in 1..10000");
}

void ScriptedCompanion::advance(double t_s) {
  schedule_.advance(t_s);
  tick(t_s, schedule_.segment(), pending_);
}

void ScriptedCompanion::take_tx(std::vector<uint8_t>& out) {
  out.insert(out.end(), pending_.begin(), pending_.end());
  pending_.clear();
}

void ScriptedCompanion::inject(const std::vector<uint8_t>& bytes) { inject_.insert(inject_.end(), bytes.begin(), bytes.end()); }

void ScriptedCompanion::send(const companion::RobotCommand& c, std::vector<uint8_t>& out) {
  const size_t before = out.size();
  link_.encode(c, out);
  bytes_sent_ += out.size() - before;
}

void ScriptedCompanion::tick(double t_s, const DriveSegment* seg, std::vector<uint8_t>& out) {
  using companion::RobotCommand;
  using core::proto::Mode;
  now_s_ = t_s;
  const bool changed = !started_ || seg != segment_;
  started_ = true;
  segment_ = seg;
  // What the segment wants.
  Mode want = Mode::kAuto;
  setpoint_[0] = setpoint_[1] = 0;
  if (!seg) {
    want = Mode::kHold;  // after the script: hold (AUTO at zero only shorts the motors: it rolls down a slope)
  } else if (seg->kind == DriveSegment::Kind::kJoystick) {
    want = Mode::kManual;
  } else if (seg->kind == DriveSegment::Kind::kHold) {
    want = Mode::kHold;  // "stop with brakes on": the robot's HOLD (active braking, then the hill hold)
  } else if (seg->kind == DriveSegment::Kind::kWheelSpeeds) {
    setpoint_[0] = seg->omega_left_radps;
    setpoint_[1] = seg->omega_right_radps;
  } else if (seg->kind == DriveSegment::Kind::kTwist) {
    const companion::WheelSpeedsRadps w = companion::wheel_speeds_for_twist(link_.config(), seg->speed_mps, seg->yaw_rate_radps);
    setpoint_[0] = w.left_radps;
    setpoint_[1] = w.right_radps;
  }
  const bool want_changed = want != want_;
  want_ = want;
  if (silent_) return;
  if (!inject_.empty()) {
    out.insert(out.end(), inject_.begin(), inject_.end());
    bytes_sent_ += inject_.size();
    inject_.clear();
  }
  const bool have_t = link_.has_state();
  const Mode robot = have_t ? link_.state().mode : Mode::kBoot;
  if (robot != want && (want_changed || changed || t_s - last_mode_request_s_ >= p_.mode_retry_s - 1e-9)) {
    send(RobotCommand::set_mode(want), out);
    last_mode_request_s_ = t_s;
  }
  if (p_.send_gains && !gains_acked_ && t_s - last_gains_request_s_ >= p_.mode_retry_s - 1e-9) {
    send(RobotCommand::pid_gains(p_.kp, p_.ki, p_.kd), out);
    last_gains_request_s_ = t_s;
  }
  const bool scanning = have_t && (link_.state().status & core::proto::kStatusScanning);
  if (p_.scan && !scanning && (changed || t_s - last_scan_request_s_ >= p_.mode_retry_s - 1e-9)) {
    send(RobotCommand::scan(true, p_.scan_step_period_ms * 1e-3), out);
    last_scan_request_s_ = t_s;
  }
  if (changed || want_changed || t_s - last_command_s_ >= p_.command_period_s - 1e-9) {
    if (want == Mode::kAuto && seg && seg->kind == DriveSegment::Kind::kTwist)
      send(RobotCommand::twist(seg->speed_mps, seg->yaw_rate_radps), out);
    else if (want == Mode::kAuto)
      send(RobotCommand::wheel_speeds(setpoint_[0], setpoint_[1]), out);
    else
      send(RobotCommand::heartbeat(), out);
    last_command_s_ = t_s;
  }
}

void ScriptedCompanion::receive(uint8_t byte, double t_s) {
  const companion::LinkEvent e = link_.receive(byte, t_s);
  if (e == companion::LinkEvent::kTelemetry) board_.motion_hint_from(link_.state());
  if (e != companion::LinkEvent::kAck) return;
  const core::proto::Ack& a = link_.last_ack();
  const bool ok = a.result == static_cast<uint8_t>(core::proto::AckResult::kOk);
  if (!ok) ++acks_refused_;
  if (ok && a.acked_type == static_cast<uint8_t>(core::proto::MsgType::kSetPidGains)) gains_acked_ = true;
}

}  // namespace sim
