#include "nav/odometry_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>


namespace nav {

namespace {

std::string fmt(const char* f, double a, double b = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

// T_a · T_b.
Pose2d compose(const Pose2d& a, const Pose2d& b) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  return Pose2d{a.x_m + c * b.x_m - s * b.y_m, a.y_m + s * b.x_m + c * b.y_m, a.yaw_rad + b.yaw_rad};
}

// T⁻¹.
Pose2d inverse(const Pose2d& a) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  return Pose2d{-(c * a.x_m + s * a.y_m), -(-s * a.x_m + c * a.y_m), -a.yaw_rad};
}

EkfVariant variant_of(OdometryEstimator e) {
  switch (e) {
    case OdometryEstimator::kWheels: return EkfVariant::wheels_ideal();
    case OdometryEstimator::kWheelsSlip: return EkfVariant::wheels_slip();
    case OdometryEstimator::kWheelsGyro: return EkfVariant::wheels_gyro();
    case OdometryEstimator::kWheelsGyroSlip:
    case OdometryEstimator::kMapCorrected: return EkfVariant::wheels_gyro_slip();
  }
  return EkfVariant::wheels_gyro_slip();
}

bool finite_positive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

const char* to_string(OdometryEstimator e) {
  switch (e) {
    case OdometryEstimator::kWheels: return "wheels";
    case OdometryEstimator::kWheelsSlip: return "wheels+slip";
    case OdometryEstimator::kWheelsGyro: return "wheels+gyro";
    case OdometryEstimator::kWheelsGyroSlip: return "wheels+gyro+slip";
    case OdometryEstimator::kMapCorrected: return "wheels+gyro+slip+map";
  }
  return "unknown";
}

const char* to_string(OdometryEvalStatus s) {
  switch (s) {
    case OdometryEvalStatus::kRunning: return "running";
    case OdometryEvalStatus::kDone: return "done";
    case OdometryEvalStatus::kStopped: return "stopped";
    case OdometryEvalStatus::kNoScan: return "no_scan";
    case OdometryEvalStatus::kLinkLost: return "link_lost";
  }
  return "unknown";
}

std::string validate(const OdometryEvalParams& p) {
  if (!finite_positive(p.command_period_s)) return fmt("command_period_s: must be a positive number (got %g)", p.command_period_s);
  if (!finite_positive(p.mode_retry_s)) return fmt("mode_retry_s: must be a positive number (got %g)", p.mode_retry_s);
  if (p.scan_step_period_ms < 1 || p.scan_step_period_ms > core::proto::kMaxScanStepPeriodMs)
    return fmt("scan_step_period_ms: must be in [1, 10000] (got %g)", p.scan_step_period_ms);
  if (!(std::isfinite(p.initial_still_s) && p.initial_still_s >= 0))
    return fmt("initial_still_s: must be a number >= 0 (got %g)", p.initial_still_s);
  if (!(std::isfinite(p.scan_wait_max_s) && p.scan_wait_max_s >= p.initial_still_s))
    return fmt("scan_wait_max_s: must be a number >= initial_still_s (got %g)", p.scan_wait_max_s);
  if (!finite_positive(p.link_timeout_s)) return fmt("link_timeout_s: must be a positive number (got %g)", p.link_timeout_s);
  if (!finite_positive(p.final_still_max_s)) return fmt("final_still_max_s: must be a positive number (got %g)", p.final_still_max_s);
  if (!finite_positive(p.stopped_timeout_s)) return fmt("stopped_timeout_s: must be a positive number (got %g)", p.stopped_timeout_s);
  if (p.waypoints.empty()) return "waypoints: must hold at least one point";
  for (const Eigen::Vector2d& w : p.waypoints)
    if (!(std::isfinite(w.x()) && std::isfinite(w.y()) && std::abs(w.x()) <= 1e4 && std::abs(w.y()) <= 1e4))
      return fmt("waypoints: every coordinate must be a number in [-10000, 10000] m (got %g, %g)", w.x(), w.y());
  if (p.laps < 1 || p.laps > 100) return fmt("laps: must be in [1, 100] (got %g)", p.laps);
  if (!(p.map_resolution_m >= 0.01 && p.map_resolution_m <= 1)) return fmt("map_resolution_m: must be in [0.01, 1] m (got %g)", p.map_resolution_m);
  if (!(std::isfinite(p.map_margin_m) && p.map_margin_m >= 0 && p.map_margin_m <= 100))
    return fmt("map_margin_m: must be in [0, 100] m (got %g)", p.map_margin_m);
  if (!(p.field_half_size_m >= 1 && p.field_half_size_m <= 50)) return fmt("field_half_size_m: must be in [1, 50] m (got %g)", p.field_half_size_m);
  if (!(p.field_max_distance_m > 0 && p.field_max_distance_m <= 5))
    return fmt("field_max_distance_m: must be in (0, 5] m (got %g)", p.field_max_distance_m);
  if (p.min_sweep_points < 1) return fmt("min_sweep_points: must be >= 1 (got %g)", p.min_sweep_points);
  if (!(p.max_apparent_incidence_sin > 0 && p.max_apparent_incidence_sin <= 1))
    return fmt("max_apparent_incidence_sin: must be in (0, 1] (got %g)", p.max_apparent_incidence_sin);
  if (!(p.closure_search_xy_m >= p.match.search_xy_m && p.closure_search_xy_m <= 5 &&
        p.closure_search_yaw_rad >= p.match.search_yaw_rad && p.closure_search_yaw_rad <= 1))
    return "closure_search_xy_m, closure_search_yaw_rad: must be in [match.search_*, 5 m / 1 rad]";
  if (!(p.closure_gate_chi2 > 0)) return fmt("closure_gate_chi2: must be a positive number or inf (got %g)", p.closure_gate_chi2);
  if (!(std::isfinite(p.degenerate_sigma_m) && p.degenerate_sigma_m >= 0 && p.weak_sigma_m > 0))
    return "degenerate_sigma_m: must be a number >= 0; weak_sigma_m: > 0";
  if (!(p.match_gate_m > 0 && p.match_gate_m <= 5)) return fmt("match_gate_m: must be in (0, 5] m (got %g)", p.match_gate_m);
  if (!(p.fix_covariance_scale >= 1 && p.fix_covariance_scale <= 1e6))
    return fmt("fix_covariance_scale: must be in [1, 1e6] (got %g)", p.fix_covariance_scale);
  if (!(finite_positive(p.fix_sigma_floor_m) && finite_positive(p.fix_sigma_floor_rad)))
    return "fix_sigma_floor_m, fix_sigma_floor_rad: must be positive numbers";
  if (!(std::isfinite(p.scanner.mount_x_m) && std::abs(p.scanner.mount_x_m) <= 2 && std::isfinite(p.scanner.mount_yaw_rad) &&
        (p.scanner.direction == 1 || p.scanner.direction == -1)))
    return "scanner: mount_x_m must be in [-2, 2] m, mount_yaw_rad finite, direction +1 or -1";
  std::string e = validate(p.ekf);
  if (!e.empty()) return "ekf." + e;
  e = validate(p.safety);
  if (!e.empty()) return "safety." + e;
  e = validate(p.match);
  if (!e.empty()) return "match." + e;
  e = validate(p.closure_match);
  if (!e.empty()) return "closure_match." + e;
  try {
    validate(p.beam);
    validate(p.occupancy);
  } catch (const std::invalid_argument& x) {
    return std::string("map: ") + x.what();
  }
  return "";
}

OdometryEvalCompanion::OdometryEvalCompanion(const OdometryEvalParams& params, const companion::RobotConfig& robot)
    : p_(params),
      link_(robot),
      follower_([&] {
        FollowerParams f = params.follower;
        f.wheel_radius_m = params.ekf.wheel_radius_m;
        f.track_m = params.ekf.track_m;
        f.chi = params.ekf.slip.chi;
        f.icr_offset_y_m = params.ekf.slip.icr_offset_y_m;
        return f;
      }()) {
  const std::string e = validate(p_);
  if (!e.empty()) throw std::invalid_argument("OdometryEvalCompanion: " + e);
  for (int i = 0; i < kOdometryEstimators; ++i) {
    EkfParams ep = p_.ekf;
    ep.variant = variant_of(static_cast<OdometryEstimator>(i));
    ekfs_.emplace_back(ep);
  }
  // The route from the start, each segment cut into pieces of at most 0.25 m (the follower searches its
  // projection over a window of vertices).
  path_.push_back(Eigen::Vector2d::Zero());
  for (int lap = 0; lap < p_.laps; ++lap)
    for (const Eigen::Vector2d& w : p_.waypoints) {
      const Eigen::Vector2d a = path_.back();
      const int n = std::max(1, static_cast<int>(std::ceil((w - a).norm() / 0.25)));
      for (int k = 1; k <= n; ++k) path_.push_back(a + (w - a) * (static_cast<double>(k) / n));
    }
  follower_.set_path(path_);
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  for (const Eigen::Vector2d& w : path_) {
    x0 = std::min(x0, w.x()), x1 = std::max(x1, w.x());
    y0 = std::min(y0, w.y()), y1 = std::max(y1, w.y());
  }
  const double m = p_.map_margin_m + p_.beam.max_range_m, r = p_.map_resolution_m;
  const int w = static_cast<int>(std::ceil((x1 - x0 + 2 * m) / r)), h = static_cast<int>(std::ceil((y1 - y0 + 2 * m) / r));
  if (w > 8192 || h > 8192) throw std::invalid_argument("OdometryEvalCompanion: the route is too large for the map (> 8192 cells a side)");
  grid_ = std::make_unique<OccupancyGrid>(make_grid(x0 - m, y0 - m, r, w, h), p_.occupancy);
  match_grid_ = std::make_unique<OccupancyGrid>(make_grid(x0 - m, y0 - m, r, w, h), p_.occupancy);
}

OdometryEvalCompanion::~OdometryEvalCompanion() = default;

Pose2d OdometryEvalCompanion::estimate(OdometryEstimator e) const {
  const OdometryEkf& k = ekfs_[static_cast<size_t>(e)];
  return Pose2d{k.x_m(), k.y_m(), k.yaw_rad()};
}

void OdometryEvalCompanion::send(const companion::RobotCommand& c) { link_.encode(c, tx_); }

void OdometryEvalCompanion::take_tx(std::vector<uint8_t>& out) {
  out.insert(out.end(), tx_.begin(), tx_.end());
  tx_.clear();
}

void OdometryEvalCompanion::finish(OdometryEvalStatus s, const std::string& message) {
  if (finished()) return;
  result_.status = s;
  result_.message = message;
  for (int i = 0; i < kOdometryEstimators; ++i) result_.final_pose[static_cast<size_t>(i)] = estimate(static_cast<OdometryEstimator>(i));
  result_.gyro_bias_radps = ekfs_[static_cast<size_t>(OdometryEstimator::kMapCorrected)].gyro_bias_radps();
  if (phase_ == Phase::kDrive) result_.drive_end_s = now_s_;
  phase_ = Phase::kDone;
}

void OdometryEvalCompanion::advance(double t_s) {
  using companion::RobotCommand;
  using core::proto::Mode;
  now_s_ = t_s;
  if (!started_) {
    started_ = true;
    phase_start_s_ = t_s;
  }
  if (!finished()) {
    const double last_s = link_.has_state() ? link_.state().received_s : phase_start_s_;
    if (t_s - last_s > p_.link_timeout_s) finish(OdometryEvalStatus::kLinkLost, fmt("no telemetry for %.1f s", t_s - last_s));
  }
  const double in_phase_s = t_s - phase_start_s_;
  if (phase_ == Phase::kStill) {
    if (in_phase_s >= p_.initial_still_s && sweeps_in_map_ >= 1) {
      phase_ = Phase::kDrive;
      phase_start_s_ = t_s;
      result_.drive_start_s = t_s;
      last_command_s_ = -1e300;
      last_drive_pose_ = estimate(OdometryEstimator::kMapCorrected);
    } else if (in_phase_s >= p_.scan_wait_max_s) {
      finish(OdometryEvalStatus::kNoScan, fmt("no whole scan revolution in %.0f s; nothing moved", p_.scan_wait_max_s));
    }
  } else if (phase_ == Phase::kFinalStill) {
    // The first sweep closed after stopping may hold points measured while moving: wait for a second one.
    if (final_sweeps_ >= 2) {
      finish(OdometryEvalStatus::kDone, "route driven");
    }
    else if (in_phase_s >= p_.final_still_max_s)
      finish(OdometryEvalStatus::kDone, "route driven (no whole standing sweep at the end)");
  }
  const bool drive = phase_ == Phase::kDrive;
  const Mode want = drive ? Mode::kAuto : Mode::kHold;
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
    if (drive)
      drive_step(t_s);
    else
      send(RobotCommand::heartbeat());
    last_command_s_ = t_s;
  }
}

void OdometryEvalCompanion::drive_step(double t_s) {
  using companion::RobotCommand;
  // Steering on the chosen estimate; the scan points were placed with the map-corrected one, so the
  // obstacle distance and the safety check use that.
  const Pose2d steer = estimate(p_.steer_on_map ? OdometryEstimator::kMapCorrected : OdometryEstimator::kWheelsGyroSlip);
  const Pose2d pose = estimate(OdometryEstimator::kMapCorrected);
  FollowerInput in;
  in.pose = steer;
  in.dt_s = p_.command_period_s;
  const double c = std::cos(pose.yaw_rad), s = std::sin(pose.yaw_rad);
  const double hl = p_.safety.footprint_length_m / 2, hw = p_.safety.footprint_width_m / 2;
  for (const Eigen::Vector2d& w : safety_points_W_) {
    const double dx = w.x() - pose.x_m, dy = w.y() - pose.y_m;
    in.obstacle_distance_m = std::min(in.obstacle_distance_m, rectangle_distance_m(c * dx + s * dy, -s * dx + c * dy, hl, hw));
  }
  const FollowerOutput out = follower_.step(in);
  if (out.status == FollowerStatus::kGoalReached) {
    result_.drive_end_s = t_s;
    phase_ = Phase::kFinalStill;
    phase_start_s_ = t_s;
    final_sweeps_ = 0;
    send(RobotCommand::set_mode(core::proto::Mode::kHold));
    last_mode_request_s_ = t_s;
    return;
  }
  const SafetyResult check = check_twist(p_.safety, pose, out.cmd, safety_points_W_);
  if (check.action == SafetyAction::kStopped) {
    ++result_.safety_stopped;
    if (stopped_since_s_ < 0) stopped_since_s_ = t_s;
    send(RobotCommand::wheel_speeds(0, 0));
    if (t_s - stopped_since_s_ >= p_.stopped_timeout_s) {
      Eigen::Vector2d b(NAN, NAN);
      if (check.blocking_point >= 0) b = safety_points_W_[static_cast<size_t>(check.blocking_point)];
      finish(OdometryEvalStatus::kStopped,
             fmt("the safety check stopped every command for %.1f s (a scan point at (%.2f, ", p_.stopped_timeout_s, b.x()) +
                 fmt("%.2f) m of the start frame)", b.y()));
      send(RobotCommand::set_mode(core::proto::Mode::kHold));
    }
    return;
  }
  stopped_since_s_ = -1;
  if (check.action == SafetyAction::kSlowed) ++result_.safety_slowed;
  const Eigen::Vector2d wheels = wheel_speeds_for(follower_.params(), check.twist);
  send(RobotCommand::wheel_speeds(wheels.x(), wheels.y()));
}

Pose2d OdometryEvalCompanion::pose_at(double t_s) const {
  if (history_.empty()) return estimate(OdometryEstimator::kMapCorrected);
  if (t_s <= history_.front().t_s) return history_.front().pose;
  if (t_s >= history_.back().t_s) return history_.back().pose;
  auto it = std::lower_bound(history_.begin(), history_.end(), t_s, [](const PoseStamp& a, double t) { return a.t_s < t; });
  const PoseStamp& b = *it;
  const PoseStamp& a = *(it - 1);
  const double f = b.t_s > a.t_s ? (t_s - a.t_s) / (b.t_s - a.t_s) : 1.0;
  return Pose2d{a.pose.x_m + f * (b.pose.x_m - a.pose.x_m), a.pose.y_m + f * (b.pose.y_m - a.pose.y_m),
                a.pose.yaw_rad + f * (b.pose.yaw_rad - a.pose.yaw_rad)};
}

void OdometryEvalCompanion::on_telemetry() {
  const core::proto::Telemetry& cur = link_.telemetry();
  if (have_prev_) {
    const OdometryInput in = odometry_input_from_telemetry(prev_, cur, static_cast<int>(link_.config().encoder_counts_per_rev));
    for (OdometryEkf& k : ekfs_) k.predict(in);
  }
  prev_ = cur;
  have_prev_ = true;
  const Pose2d q = estimate(OdometryEstimator::kMapCorrected);
  if (phase_ == Phase::kDrive) {
    result_.odometry_distance_m += std::hypot(q.x_m - last_drive_pose_.x_m, q.y_m - last_drive_pose_.y_m);
    last_drive_pose_ = q;
  }
  history_.push_back(PoseStamp{now_s_, q});
  while (history_.size() > 2 && history_.front().t_s < now_s_ - 5.0) history_.pop_front();
}

void OdometryEvalCompanion::on_scan() {
  const std::vector<companion::ScanPoint>& batch = link_.last_scan();
  const double period = p_.scan_step_period_ms * 1e-3;
  const int n = static_cast<int>(batch.size());
  for (int i = 0; i < n; ++i) {
    const companion::ScanPoint& sp = batch[static_cast<size_t>(i)];
    if (!sp.aligned || !std::isfinite(sp.angle_rad)) continue;
    if (sp.revolution_start) {
      close_sweep();
      ++revolutions_;
    }
    const double t = now_s_ - (n - 1 - i) * period;
    const Pose2d body = pose_at(t);
    const double c = std::cos(body.yaw_rad), s = std::sin(body.yaw_rad);
    PlacedPoint pp;
    pp.sensor = Pose2d{body.x_m + c * p_.scanner.mount_x_m, body.y_m + s * p_.scanner.mount_x_m,
                       body.yaw_rad + p_.scanner.mount_yaw_rad + p_.scanner.direction * sp.angle_rad};
    pp.status = sp.range_status;
    pp.valid = sp.valid && std::isfinite(sp.range_m) && sp.range_m > 0;
    pp.range_m = pp.valid ? sp.range_m : p_.beam.max_range_m;
    sweep_.push_back(pp);
    sweep_end_t_s_ = t;
    if (pp.valid) {
      ++result_.scan_points;
      safety_points_W_.emplace_back(pp.sensor.x_m + pp.range_m * std::cos(pp.sensor.yaw_rad),
                                    pp.sensor.y_m + pp.range_m * std::sin(pp.sensor.yaw_rad));
    }
  }
}

void OdometryEvalCompanion::apply_match(const ScanMatchResult& m, const Pose2d& ref, SweepRecord& rec, Pose2d& correction,
                                        double gate_chi2) {
  OdometryEkf& ekf = ekfs_[static_cast<size_t>(OdometryEstimator::kMapCorrected)];
  const Pose2d inv_ref = inverse(ref);
  if (m.status == ScanMatchStatus::kOk || m.status == ScanMatchStatus::kDegenerate) {
    (m.status == ScanMatchStatus::kOk ? result_.map.ok : result_.map.degenerate) += 1;
    // The fix at the present: the correction found at the sweep's end carried to the current pose.
    const Pose2d now{ekf.x_m(), ekf.y_m(), ekf.yaw_rad()};
    const Pose2d fix = compose(compose(m.pose, inv_ref), now);
    Eigen::Matrix3d cov = m.covariance * p_.fix_covariance_scale;
    cov(0, 0) += p_.fix_sigma_floor_m * p_.fix_sigma_floor_m;
    cov(1, 1) += p_.fix_sigma_floor_m * p_.fix_sigma_floor_m;
    cov(2, 2) += p_.fix_sigma_floor_rad * p_.fix_sigma_floor_rad;
    if (m.status == ScanMatchStatus::kDegenerate || m.weakest_sigma_m > p_.weak_sigma_m) {
      // A straight gallery: nothing along the weakest direction (x, y, yaw·r; r taken as 1 m), whatever the
      // correlative search picked there.
      const Eigen::Vector3d d = m.degenerate_direction;
      cov += (p_.degenerate_sigma_m * p_.degenerate_sigma_m) * d * d.transpose();
    }
    const PoseUpdateResult u =
        p_.fix_position_only ? ekf.update_position(fix.x_m, fix.y_m, Eigen::Matrix2d(cov.topLeftCorner<2, 2>()), gate_chi2)
                             : ekf.update_pose(fix.x_m, fix.y_m, fix.yaw_rad, cov, gate_chi2);
    if (u.accepted) {
      ++result_.map.fixes;
      const Pose2d after{ekf.x_m(), ekf.y_m(), ekf.yaw_rad()};
      correction = compose(after, inverse(now));
      const double moved = std::hypot(after.x_m - now.x_m, after.y_m - now.y_m);
      result_.map.last_correction_m = moved;
      rec.correction_m = moved;
      rec.fixed = true;
      result_.map.max_correction_m = std::max(result_.map.max_correction_m, moved);
    } else {
      ++result_.map.gated;
    }
  } else {
    ++result_.map.poor;
  }
}

void OdometryEvalCompanion::close_sweep() {
  if (sweep_.empty()) return;
  ++result_.map.sweeps;
  SweepRecord rec;
  rec.t_s = sweep_end_t_s_;
  const Pose2d ref = pose_at(sweep_end_t_s_);
  rec.prior = ref;
  rec.matched = ref;
  const Pose2d inv_ref = inverse(ref);
  // World hits of the valid points, and which of them meet their surface square-on (see the parameter).
  const size_t n = sweep_.size();
  std::vector<Eigen::Vector2d> hit_W(n, Eigen::Vector2d(NAN, NAN));
  for (size_t i = 0; i < n; ++i) {
    const PlacedPoint& pp = sweep_[i];
    if (pp.valid)
      hit_W[i] = Eigen::Vector2d(pp.sensor.x_m + pp.range_m * std::cos(pp.sensor.yaw_rad), pp.sensor.y_m + pp.range_m * std::sin(pp.sensor.yaw_rad));
  }
  std::vector<char> square(n, 0);
  for (size_t i = 2; i + 2 < n; ++i) {
    if (!sweep_[i].valid || !sweep_[i - 2].valid || !sweep_[i + 2].valid) continue;
    const Eigen::Vector2d t = hit_W[i + 2] - hit_W[i - 2];
    const double len = t.norm();
    if (!(len > 1e-6 && len < 0.25)) continue;
    const Eigen::Vector2d u(std::cos(sweep_[i].sensor.yaw_rad), std::sin(sweep_[i].sensor.yaw_rad));
    square[i] = std::abs(u.dot(t) / len) < p_.max_apparent_incidence_sin;
  }
  std::vector<Eigen::Vector2d> points_B;
  for (size_t i = 0; i < n; ++i) {
    if (!square[i]) continue;
    const Pose2d b = compose(inv_ref, Pose2d{hit_W[i].x(), hit_W[i].y(), 0});
    points_B.emplace_back(b.x_m, b.y_m);
  }
  Pose2d correction;  // applied to the sweep and the pose history: T_new = correction · T_old
  // Loop closure: the sweep taken standing at the end of the route against the sweeps taken standing at the
  // start, every valid point, over the closure window (closure_search_*), with the closure's own gate.
  const bool closing = p_.use_map && phase_ == Phase::kFinalStill && final_sweeps_ >= 1 && !anchor_W_.empty();
  if (closing) {
    std::vector<Eigen::Vector2d> all_B;
    for (size_t i = 0; i < n; ++i)
      if (sweep_[i].valid) {
        const Pose2d b = compose(inv_ref, Pose2d{hit_W[i].x(), hit_W[i].y(), 0});
        all_B.emplace_back(b.x_m, b.y_m);
      }
    const double r = p_.map_resolution_m, half = p_.field_half_size_m;
    const int side = static_cast<int>(std::ceil(2 * half / r));
    const double ox = ref.x_m - half, oy = ref.y_m - half;
    auto raster = std::make_shared<std::vector<char>>(static_cast<size_t>(side) * static_cast<size_t>(side), 0);
    int anchor_points = 0;
    for (const Eigen::Vector2d& w : anchor_W_) {
      const int ix = static_cast<int>(std::floor((w.x() - ox) / r)), iy = static_cast<int>(std::floor((w.y() - oy) / r));
      if (ix < 0 || iy < 0 || ix >= side || iy >= side) continue;
      (*raster)[static_cast<size_t>(iy) * static_cast<size_t>(side) + static_cast<size_t>(ix)] = 1;
      ++anchor_points;
    }
    if (anchor_points >= p_.min_sweep_points && static_cast<int>(all_B.size()) >= p_.min_sweep_points) {
      OccupancyGridView view;
      view.resolution_m = r;
      view.origin_x_m = ox;
      view.origin_y_m = oy;
      view.width = side;
      view.height = side;
      view.occupied = [raster, side](int ix, int iy) {
        return (*raster)[static_cast<size_t>(iy) * static_cast<size_t>(side) + static_cast<size_t>(ix)] != 0;
      };
      const LikelihoodField field(view, p_.field_max_distance_m);
      ScanMatchParams mp = p_.closure_match;
      // The filter's covariance after a long drive is too confident (it does not model the longitudinal
      // slip): the window is the configured one, and the fix is not gated.
      mp.search_xy_m = p_.closure_search_xy_m;
      mp.search_yaw_rad = p_.closure_search_yaw_rad;
      mp.max_correction_m = std::max(mp.max_correction_m, 1.5 * mp.search_xy_m);
      mp.max_correction_rad = std::max(mp.max_correction_rad, 1.5 * mp.search_yaw_rad);
      ++result_.map.matched;
      ++result_.map.closures;
      const ScanMatchResult m = match_scan(field, all_B, ref, mp);
      rec.status = static_cast<int>(m.status);
      rec.inlier_fraction = m.inlier_fraction;
      rec.matched = m.pose;
      rec.closure = true;
      apply_match(m, ref, rec, correction, p_.closure_gate_chi2);
    }
  } else if (p_.use_map && p_.sweep_fixes && sweeps_in_map_ > 0 && static_cast<int>(points_B.size()) >= p_.min_sweep_points &&
             (p_.match_braking_sweep || phase_ != Phase::kFinalStill || final_sweeps_ > 0)) {
    const GridGeometry& g = grid_->geometry();
    const CellXY lo = g.cell_at(ref.x_m - p_.field_half_size_m, ref.y_m - p_.field_half_size_m);
    const int side = static_cast<int>(std::ceil(2 * p_.field_half_size_m / g.resolution_m));
    OccupancyGridView view;
    view.resolution_m = g.resolution_m;
    view.origin_x_m = g.origin_x_m + lo.cx * g.resolution_m;
    view.origin_y_m = g.origin_y_m + lo.cy * g.resolution_m;
    view.width = side;
    view.height = side;
    const OccupancyGrid* grid = match_grid_.get();
    view.occupied = [grid, lo](int ix, int iy) { return grid->state(ix + lo.cx, iy + lo.cy) == CellState::kOccupied; };
    const LikelihoodField field(view, p_.field_max_distance_m);
    // Points that see walls the map does not hold yet are left out of the match.
    std::vector<Eigen::Vector2d> known_B;
    const double c = std::cos(ref.yaw_rad), s = std::sin(ref.yaw_rad);
    for (const Eigen::Vector2d& b : points_B)
      if (field.distance_m(ref.x_m + c * b.x() - s * b.y(), ref.y_m + s * b.x() + c * b.y()) < p_.match_gate_m) known_B.push_back(b);
    if (field.occupied_cells() > 0 && static_cast<int>(known_B.size()) >= p_.min_sweep_points) {
      ++result_.map.matched;
      const ScanMatchResult m = match_scan(field, known_B, ref, p_.match);
      rec.status = static_cast<int>(m.status);
      rec.inlier_fraction = m.inlier_fraction;
      rec.matched = m.pose;
      apply_match(m, ref, rec, correction);
    }
  }
  // The sweep goes into the map with the corrected poses; the history follows the correction.
  std::vector<Eigen::Vector2d> hits;
  for (size_t i = 0; i < n; ++i) {
    const PlacedPoint& pp = sweep_[i];
    const Pose2d sensor = compose(correction, pp.sensor);
    RangeBeam beam{sensor.x_m, sensor.y_m, sensor.yaw_rad, pp.range_m, pp.status};
    grid_->update(beam, p_.beam);
    if (!pp.valid) continue;
    const Eigen::Vector2d h(sensor.x_m + pp.range_m * std::cos(sensor.yaw_rad), sensor.y_m + pp.range_m * std::sin(sensor.yaw_rad));
    hits.push_back(h);
    if (square[i]) {
      const CellXY cell = match_grid_->geometry().cell_at(h.x(), h.y());
      match_grid_->add_log_odds(cell.cx, cell.cy, p_.occupancy.log_odds_max);
    }
  }
  for (PoseStamp& h : history_) h.pose = compose(correction, h.pose);
  last_drive_pose_ = compose(correction, last_drive_pose_);
  ++sweeps_in_map_;
  if (phase_ == Phase::kStill) anchor_W_.insert(anchor_W_.end(), hits.begin(), hits.end());
  recent_points_W_.push_back(std::move(hits));
  while (recent_points_W_.size() > 2) recent_points_W_.pop_front();
  safety_points_W_.clear();
  for (const auto& sweep : recent_points_W_) safety_points_W_.insert(safety_points_W_.end(), sweep.begin(), sweep.end());
  if (phase_ == Phase::kFinalStill) ++final_sweeps_;
  rec.points = static_cast<int>(points_B.size());
  result_.sweeps.push_back(rec);
  sweep_.clear();
}

void OdometryEvalCompanion::receive(uint8_t byte, double t_s) {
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
