#include "nav/calibration_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace nav {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// The ideal differential-drive twist of a pair of wheel speeds.
Twist2d ideal_twist(const companion::RobotConfig& r, double left_radps, double right_radps) {
  return Twist2d{r.wheel_radius_m * (left_radps + right_radps) / 2, r.wheel_radius_m * (right_radps - left_radps) / r.track_m};
}

}  // namespace

const char* to_string(CalibrationStatus s) {
  switch (s) {
    case CalibrationStatus::kRunning: return "running";
    case CalibrationStatus::kDone: return "done";
    case CalibrationStatus::kAreaBlocked: return "area_blocked";
    case CalibrationStatus::kStopped: return "stopped";
    case CalibrationStatus::kNoScan: return "no_scan";
    case CalibrationStatus::kLinkLost: return "link_lost";
    case CalibrationStatus::kFitFailed: return "fit_failed";
  }
  return "unknown";
}

std::vector<CalibrationPhase> default_calibration_pattern(const companion::RobotConfig& robot) {
  using K = CalibrationPhase::Kind;
  std::vector<CalibrationPhase> p;
  auto still = [&](double t, const char* name) { p.push_back(CalibrationPhase{K::kStill, t, 0, 0, 0, 0, name}); };
  // A turn's time limit: the angle at the slowest yaw rate the χ range allows (χ = 2.5), plus 3 s to start.
  double heading = 0;
  auto turn = [&](double l, double r, double target, const char* name) {
    const double w_ideal = std::abs(ideal_twist(robot, l, r).omega_radps);
    p.push_back(CalibrationPhase{K::kTurn, 0, l, r, target, std::abs(target - heading) * 2.5 / w_ideal + 3.0, name});
    heading = target;
  };
  still(0, "stand still");  // the initial still phase: CalibrationRunParams::initial_still_s
  turn(-4, 4, 4 * kPi, "spin left");
  still(2, "stop");
  turn(4, -4, 0, "spin right");
  still(2, "stop");
  const double arcs[2][2] = {{2, 8}, {5, 9}};
  for (const auto& a : arcs) {
    turn(a[0], a[1], kPi / 2, "arc left forward");
    still(1.5, "stop");
    turn(-a[0], -a[1], 0, "arc left back");
    still(1.5, "stop");
    turn(a[1], a[0], -kPi / 2, "arc right forward");
    still(1.5, "stop");
    turn(-a[1], -a[0], 0, "arc right back");
    still(1.5, "stop");
  }
  p.back().duration_s = 3;
  p.back().name = "stand still";
  return p;
}

Eigen::Vector2d scan_point_body(const companion::ScanPoint& p, const ScannerGeometry& g) {
  if (!p.valid || !p.aligned || !std::isfinite(p.range_m) || !std::isfinite(p.angle_rad)) return {NAN, NAN};
  const double b = g.mount_yaw_rad + g.direction * p.angle_rad;
  return {p.range_m * std::cos(b), p.range_m * std::sin(b)};
}

CalibrationCompanion::CalibrationCompanion(const CalibrationRunParams& params, const companion::RobotConfig& robot)
    : p_(params),
      link_(robot),
      ekf_([&] {
        EkfParams e;
        e.wheel_radius_m = robot.wheel_radius_m;
        e.track_m = robot.track_m;
        return e;
      }()) {
  if (!(p_.command_period_s > 0) || !(p_.mode_retry_s > 0) || !(p_.link_timeout_s > 0) ||
      !(p_.initial_still_s >= 0) || !(p_.scan_wait_max_s >= p_.initial_still_s) || !std::isfinite(p_.scan_wait_max_s))
    throw std::invalid_argument("CalibrationCompanion: periods and timeouts must be positive and finite");
  if (p_.scan_step_period_ms < 1 || p_.scan_step_period_ms > core::proto::kMaxScanStepPeriodMs)
    throw std::invalid_argument("CalibrationCompanion: scan_step_period_ms must be in 1..10000");
  if (!(p_.chi_min > 0 && p_.chi_max >= p_.chi_min && std::isfinite(p_.chi_max) && p_.clearance_m >= 0 &&
        std::isfinite(p_.clearance_m) && p_.gyro_noise_radps > 0 && p_.drift_allowance_m >= 0 &&
        std::isfinite(p_.drift_allowance_m) && p_.transient_exclude_s >= 0 &&
        std::isfinite(p_.transient_exclude_s)))
    throw std::invalid_argument("CalibrationCompanion: chi range, clearance and gyro noise must be finite and positive");
  const std::string safety = validate(p_.safety);
  if (!safety.empty()) throw std::invalid_argument("CalibrationCompanion: safety: " + safety);
  pattern_ = p_.pattern.empty() ? default_calibration_pattern(robot) : p_.pattern;
  if (pattern_.front().kind != CalibrationPhase::Kind::kStill)
    throw std::invalid_argument("CalibrationCompanion: the pattern must begin by standing still");
  for (const CalibrationPhase& ph : pattern_)
    if (ph.kind == CalibrationPhase::Kind::kTurn &&
        !(std::isfinite(ph.left_radps) && std::isfinite(ph.right_radps) && ph.left_radps != ph.right_radps &&
          std::isfinite(ph.target_heading_rad) && ph.max_duration_s > 0 && std::isfinite(ph.max_duration_s)))
      throw std::invalid_argument("CalibrationCompanion: a turn needs different finite wheel speeds, a target and a time limit");
}

void CalibrationCompanion::send(const companion::RobotCommand& c) { link_.encode(c, tx_); }

void CalibrationCompanion::take_tx(std::vector<uint8_t>& out) {
  out.insert(out.end(), tx_.begin(), tx_.end());
  tx_.clear();
}

void CalibrationCompanion::finish(CalibrationStatus s, const std::string& message, double t_s) {
  if (finished()) return;
  result_.status = s;
  result_.message = message;
  if (recording_) result_.pattern_end_s = t_s;
  recording_ = false;
  phase_ = static_cast<int>(pattern_.size());
}

void CalibrationCompanion::begin_phase(int index, double t_s) {
  phase_ = index;
  phase_start_s_ = t_s;
  last_command_s_ = -1e300;  // a new phase's command goes out at once
  if (index >= static_cast<int>(pattern_.size())) {
    result_.pattern_end_s = t_s;
    recording_ = false;
    CalibrationFitOptions o;
    o.wheel_radius_m = link_.config().wheel_radius_m;
    o.track_m = link_.config().track_m;
    o.gyro_noise_radps = p_.gyro_noise_radps;
    try {
      result_.calibration = fit_calibration(result_.samples, o);
      result_.status = CalibrationStatus::kDone;
      result_.message = "calibrated";
    } catch (const CalibrationError& e) {
      result_.status = CalibrationStatus::kFitFailed;
      result_.message = e.what();
    }
  }
}

// The area the pattern can sweep, from the start pose, for χ across [chi_min, chi_max]: the footprint plus
// the clearance must stay clear of every valid point of the initial sweep.
bool CalibrationCompanion::area_clear(double t_s) {
  const double hl = p_.safety.footprint_length_m / 2, hw = p_.safety.footprint_width_m / 2;
  const int n_chi = 7;
  const int n_drift = std::max(1, static_cast<int>(std::ceil(p_.drift_allowance_m / 0.1))) + 1;
  for (int k = 0; k < n_chi; ++k) {
    const double chi = p_.chi_min + (p_.chi_max - p_.chi_min) * k / (n_chi - 1);
    Pose2d pose;  // where the phase begins, without drift
    double heading = 0;
    for (size_t i = 0; i < pattern_.size(); ++i) {
      const CalibrationPhase& ph = pattern_[i];
      if (ph.kind != CalibrationPhase::Kind::kTurn) continue;
      Twist2d tw = ideal_twist(link_.config(), ph.left_radps, ph.right_radps);
      tw.omega_radps /= chi;
      const double angle = std::abs(ph.target_heading_rad - heading);
      const double overshoot_rad = 0.1;  // the phase ends on telemetry, one command period late
      const double t_end = (angle + overshoot_rad) / std::abs(tw.omega_radps);
      const double step_t = std::min(0.02 / std::max(1e-9, std::abs(tw.v_mps)), 0.02 / std::abs(tw.omega_radps));
      for (int d = 0; d < n_drift; ++d) {
        Pose2d start = pose;
        start.x_m += n_drift > 1 ? p_.drift_allowance_m * d / (n_drift - 1) : 0.0;
        for (double t = 0; t <= t_end + 1e-9; t += step_t) {
          const Pose2d q = nav::advance(start, tw, t);
          const double c = std::cos(q.yaw_rad), s = std::sin(q.yaw_rad);
          for (const Eigen::Vector2d& w : points_W_) {
            const double dx = w.x() - q.x_m, dy = w.y() - q.y_m;
            if (rectangle_distance_m(c * dx + s * dy, -s * dx + c * dy, hl, hw) < p_.clearance_m) {
              result_.blocking_phase = static_cast<int>(i);
              result_.blocking_point_W = w;
              finish(CalibrationStatus::kAreaBlocked,
                     fmt("the scan shows a point at (%.2f, %.2f) m from the start, inside the area the pattern may "
                         "sweep (footprint + %.2f m clearance)",
                         w.x(), w.y(), p_.clearance_m) +
                         " in phase '" + ph.name + "'; nothing moved",
                     t_s);
              return false;
            }
          }
        }
      }
      pose = nav::advance(pose, tw, angle / std::abs(tw.omega_radps));
      heading = ph.target_heading_rad;
    }
  }
  return true;
}

void CalibrationCompanion::advance(double t_s) {
  using companion::RobotCommand;
  using core::proto::Mode;
  now_s_ = t_s;
  if (!started_) {
    started_ = true;
    begin_phase(0, t_s);
    recording_ = true;
    result_.pattern_start_s = t_s;
  }
  const bool done = finished();
  if (!done) {
    const double last_s = link_.has_state() ? link_.state().received_s : result_.pattern_start_s;
    if (t_s - last_s > p_.link_timeout_s)
      finish(CalibrationStatus::kLinkLost, fmt("no telemetry for %.1f s", t_s - last_s), t_s);
  }
  // Phase transitions that depend on time.
  if (!finished()) {
    const CalibrationPhase& ph = pattern_[static_cast<size_t>(phase_)];
    const double in_phase_s = t_s - phase_start_s_;
    if (ph.kind == CalibrationPhase::Kind::kStill) {
      if (phase_ == 0) {
        if (in_phase_s >= p_.initial_still_s && revolutions_seen_ >= 2) {
          result_.standing_bias_radps = still_gyro_t_ > 0 ? still_gyro_sum_ / still_gyro_t_ : 0;
          heading_rad_ = 0;
          if (area_clear(t_s)) begin_phase(1, t_s);
        } else if (in_phase_s >= p_.scan_wait_max_s) {
          finish(CalibrationStatus::kNoScan,
                 fmt("no whole scan revolution in %.0f s: the calibration area cannot be checked; nothing moved",
                     p_.scan_wait_max_s),
                 t_s);
        }
      } else if (in_phase_s >= ph.duration_s) {
        begin_phase(phase_ + 1, t_s);
      }
    } else if (in_phase_s >= ph.max_duration_s) {
      begin_phase(phase_ + 1, t_s);
    }
  }
  // What the robot should do now.
  const bool driving = !finished() && pattern_[static_cast<size_t>(phase_)].kind == CalibrationPhase::Kind::kTurn;
  const Mode want = driving ? Mode::kAuto : Mode::kHold;
  const bool have_t = link_.has_state();
  const Mode robot = have_t ? link_.state().mode : Mode::kBoot;
  if (robot != want && t_s - last_mode_request_s_ >= p_.mode_retry_s - 1e-9) {
    send(RobotCommand::set_mode(want));
    last_mode_request_s_ = t_s;
  }
  if (p_.send_gains && !gains_acked_ && t_s - last_gains_request_s_ >= p_.mode_retry_s - 1e-9) {
    send(RobotCommand::pid_gains(p_.kp, p_.ki, p_.kd));
    last_gains_request_s_ = t_s;
  }
  const bool scanning = have_t && (link_.state().status & core::proto::kStatusScanning);
  if (!scanning && t_s - last_scan_request_s_ >= p_.mode_retry_s - 1e-9) {
    send(RobotCommand::scan(true, p_.scan_step_period_ms * 1e-3));
    last_scan_request_s_ = t_s;
  }
  if (t_s - last_command_s_ >= p_.command_period_s - 1e-9) {
    if (driving) {
      const CalibrationPhase& ph = pattern_[static_cast<size_t>(phase_)];
      // The twist these wheel speeds give with the filter's slip model, checked against the scan points.
      Twist2d tw = ideal_twist(link_.config(), ph.left_radps, ph.right_radps);
      tw.omega_radps /= ekf_.params().slip.chi;
      const SafetyResult check = check_twist(p_.safety, pose(), tw, points_W_);
      // The pattern's wheel speeds are its measurement: a twist the check would slow cannot be driven as
      // planned, and slowing it would only delay the stop. So the pattern stops as soon as the rover could no
      // longer stop before the point at full speed (slowed), not when the point is already reached (stopped).
      if (check.action != SafetyAction::kClear) {
        result_.blocking_phase = phase_;
        if (check.blocking_point >= 0) result_.blocking_point_W = points_W_[static_cast<size_t>(check.blocking_point)];
        finish(CalibrationStatus::kStopped,
               fmt("stopped by the safety check: a scan point at (%.2f, %.2f) m would be reached in %.2f s",
                   result_.blocking_point_W.x(), result_.blocking_point_W.y(), check.time_to_contact_s) +
                   " during '" + ph.name + "'",
               t_s);
        send(RobotCommand::set_mode(Mode::kHold));
        last_mode_request_s_ = t_s;
      } else {
        send(RobotCommand::wheel_speeds(ph.left_radps, ph.right_radps));
      }
    } else {
      send(RobotCommand::heartbeat());
    }
    last_command_s_ = t_s;
  }
}

void CalibrationCompanion::on_telemetry() {
  const core::proto::Telemetry& cur = link_.telemetry();
  if (have_prev_) {
    const OdometryInput in =
        odometry_input_from_telemetry(prev_, cur, static_cast<int>(link_.config().encoder_counts_per_rev));
    ekf_.predict(in);
    if (recording_ && in.dt_s > 0) {
      CalibrationSample s;
      s.dt_s = in.dt_s;
      s.wheel_delta_rad = in.wheel_delta_rad;
      s.gyro_z_radps = now_s_ - phase_start_s_ < p_.transient_exclude_s ? NAN : in.gyro_z_radps;
      result_.samples.push_back(s);
    }
    if (!finished() && in.dt_s > 0 && std::isfinite(in.gyro_z_radps)) {
      if (phase_ == 0) {
        still_gyro_sum_ += in.gyro_z_radps * in.dt_s;
        still_gyro_t_ += in.dt_s;
      } else {
        heading_rad_ += (in.gyro_z_radps - result_.standing_bias_radps) * in.dt_s;
        const CalibrationPhase& ph = pattern_[static_cast<size_t>(phase_)];
        if (ph.kind == CalibrationPhase::Kind::kTurn) {
          const bool left = ph.right_radps > ph.left_radps;
          if (left ? heading_rad_ >= ph.target_heading_rad : heading_rad_ <= ph.target_heading_rad)
            begin_phase(phase_ + 1, now_s_);
        }
      }
    }
  }
  const companion::RobotState& st = link_.state();
  const double rate = std::isfinite(st.gyro_z_radps) ? st.gyro_z_radps - result_.standing_bias_radps : INFINITY;
  if (!(std::abs(rate) < p_.still_yaw_rate_radps)) moved_since_batch_ = true;
  prev_ = cur;
  have_prev_ = true;
}

void CalibrationCompanion::on_scan() {
  const Pose2d q = pose();
  // Standing: no yaw rate and (a hill hold may rock the wheels) hardly any travel since the previous batch.
  const bool moved = moved_since_batch_ || std::hypot(q.x_m - batch_pose_.x_m, q.y_m - batch_pose_.y_m) > p_.still_travel_m ||
                     std::abs(q.yaw_rad - batch_pose_.yaw_rad) > p_.still_yaw_rate_radps;
  moved_since_batch_ = false;
  batch_pose_ = q;
  const double c = std::cos(q.yaw_rad), s = std::sin(q.yaw_rad);
  for (const companion::ScanPoint& p : link_.last_scan()) {
    if (phase_ == 0 && p.revolution_start && p.aligned) ++revolutions_seen_;
    const Eigen::Vector2d b = scan_point_body(p, p_.scanner);
    if (moved || !std::isfinite(b.x())) continue;
    const Eigen::Vector2d w(q.x_m + c * b.x() - s * b.y(), q.y_m + s * b.x() + c * b.y());
    points_W_.push_back(w);
    ++result_.scan_points;
    if (phase_ == 0) result_.nearest_point_m = std::min(result_.nearest_point_m, w.norm());
  }
}

void CalibrationCompanion::receive(uint8_t byte, double t_s) {
  now_s_ = std::max(now_s_, t_s);
  switch (link_.receive(byte, t_s)) {
    case companion::LinkEvent::kTelemetry:
      on_telemetry();
      break;
    case companion::LinkEvent::kScanBatch:
      on_scan();
      break;
    case companion::LinkEvent::kAck: {
      const core::proto::Ack& a = link_.last_ack();
      if (a.result == static_cast<uint8_t>(core::proto::AckResult::kOk) &&
          a.acked_type == static_cast<uint8_t>(core::proto::MsgType::kSetPidGains))
        gains_acked_ = true;
      break;
    }
    default:
      break;
  }
}

}  // namespace nav
