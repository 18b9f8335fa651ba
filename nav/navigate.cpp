#include "nav/navigate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "nav/param_check.h"

namespace nav {

namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// The body-frame point (x, y) of pose q in the world.
Eigen::Vector2d to_world(const Pose2d& q, double x, double y) {
  const double c = std::cos(q.yaw_rad), s = std::sin(q.yaw_rad);
  return {q.x_m + c * x - s * y, q.y_m + s * x + c * y};
}

// Closest point of a polyline to p: the segment index and the distance along the path to that point.
void project_on_path(const std::vector<PointXY>& path, const Eigen::Vector2d& p, size_t& segment, double& along_m) {
  segment = 0;
  along_m = 0;
  double best = INFINITY, cum = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector2d a(path[i].x_m, path[i].y_m), b(path[i + 1].x_m, path[i + 1].y_m);
    const Eigen::Vector2d d = b - a;
    const double len = d.norm();
    const double u = len > 1e-9 ? std::clamp((p - a).dot(d) / (len * len), 0.0, 1.0) : 0.0;
    const double dist = (a + u * d - p).norm();
    if (dist < best) {
      best = dist;
      segment = i;
      along_m = cum + u * len;
    }
    cum += len;
  }
}

// The point at arc length s along the path (clamped to its ends), and the unit direction there.
bool point_along(const std::vector<PointXY>& path, double s, Eigen::Vector2d& point, Eigen::Vector2d& dir) {
  double cum = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector2d a(path[i].x_m, path[i].y_m), b(path[i + 1].x_m, path[i + 1].y_m);
    const double len = (b - a).norm();
    if (len < 1e-9) continue;
    if (s <= cum + len) {
      dir = (b - a) / len;
      point = a + dir * std::max(0.0, s - cum);
      return true;
    }
    cum += len;
  }
  return false;
}

double path_length(const std::vector<PointXY>& path) {
  double l = 0;
  for (size_t i = 0; i + 1 < path.size(); ++i) l += std::hypot(path[i + 1].x_m - path[i].x_m, path[i + 1].y_m - path[i].y_m);
  return l;
}

}  // namespace

double navigate_blocked_radius_m(const CostmapParams& c) { return 0.5 * (inscribed_radius_m(c) + circumscribed_radius_m(c)) + 0.03; }

NavigateParams navigate_defaults() {
  NavigateParams p;
  p.follower.desired_speed_mps = 0.3;
  p.follower.rotate_speed_radps = 0.6;
  p.follower.max_yaw_rate_radps = 0.8;
  p.follower.goal_xy_tolerance_m = 0.08;
  // Impassable: the centre closer to an obstacle than midway between the footprint's inscribed and
  // circumscribed radii (a 0.6 m passage leaves a 0.26 m wide band for the centre).
  p.safety.margin_m = 0.08;
  // Status 4 ("no return") frees 80 % of the range: the simulated VL53L0X (and a white target) returns to the
  // full 2 m, so open ground ahead is otherwise never known free beyond 1 m.
  p.beam.no_return_free_fraction = 0.8;
  p.visibility_horizon_s = 2.0;
  // The raw near hits stay in the safety check for one scanner revolution (8.0 s measured: 200 points 40 ms
  // apart) and a second: the cone looks in any one direction once per revolution, and with 3 s the rover
  // crept on towards a wall the map had lost (its face cleared by no-returns) once the hits were 3 s old.
  p.safety_hit_age_s = 9.0;
  // Ground is lethal when its worst-heading tip-over margin for this robot falls below 0.10 rad, costs from
  // 0.30 rad down; the payload decides what the rover's own trail on a hillside costs.
  p.costmap.lethal_tip_margin_rad = 0.10;
  p.costmap.comfortable_tip_margin_rad = 0.30;
  p.max_mapping_yaw_rate_radps = 0.3;
  p.bias_prior_weight_s = 0.0;
  // Scan matching against the rover's own map: the heading stays the gyro's (a half-revolution sweep of the
  // cone scanner against a map drawn with the same heading says little about it), the match corrects the
  // position alone, and the sweep's line normals come from neighbours up to 0.35 m apart (the scanner's
  // points are 0.1–0.2 m apart on a wall 1–2 m away; with fewer than three neighbours a point has none).
  // Sliding in skid turns: a little even on level ground (the map matches take it back), and the slope's
  // share from a smaller tilt than the filter's default dead band (the rover corrects against its map).
  p.ekf.slide_noise_per_scrub = 0.1;
  // The gyro: the Telemetry's rate is the mean of the control ticks' samples since the previous frame (about
  // 0.2 mrad/s of white noise for the MPU-6050 default, plus the 1 mrad/s quantisation's 0.3 mrad/s), so it
  // counts for far more than one reading's 5 mrad/s default: with 0.7 mrad/s the pose error's max fell on
  // seeds 1–6 of every mission scenario (mine 0.65 → 0.53 m, gallery 0.28 → 0.22, rubble 0.32 → 0.19,
  // hillside 1–10 1.88 → 1.21 m, medians).
  p.ekf.gyro_noise_radps = 0.0007;
  // The slide of a slow skid turn saturates on gentle slopes (docs/estimation.md §1, *Sliding in skid turns*):
  // the saturating law, its direction as measured, and the tilt from steady driving only, turned with the
  // heading through a turn — with it the tilt on level ground stays below the 0.01 dead band (99th percentile
  // 0.009 on gallery_loop), so the steep onset of the law does not slide the rover there.
  p.ekf.slide_saturation_per_scrub = 0.8;
  p.ekf.slide_knee_slope = 0.027;
  p.ekf.slide_tail_per_scrub_per_slope = 0.5;
  p.ekf.slide_turn_angle_rad = 0.9;
  p.ekf.tilt_steady_yaw_rate_radps = 0.15;
  p.ekf.tilt_steady_accel_mps2 = 0.05;
  p.ekf.tilt_deadband = 0.01;
  p.matcher.estimate_yaw = false;
  p.matcher.normal_radius_m = 0.35;
  p.match_use_degenerate = false;  // measured: see NavigateParams::match_use_degenerate
  p.match_position_only = true;
  p.anchor.refine.normal_radius_m = 0.35;
  // The drift to take back can be metres (3 m after 780 s on an unseen T junction, where the map then shut the
  // rover off from a home it stood next to): the window reaches beyond the radius within which it is tried.
  p.anchor.search_xy_m = 4.0;
  const double r = navigate_blocked_radius_m(p.costmap);
  p.planner.blocked_cost = std::max<uint8_t>(1, inflation_cost(p.costmap, r));
  return p;
}

const char* to_string(GoalStatus s) {
  switch (s) {
    case GoalStatus::kPending: return "pending";
    case GoalStatus::kActive: return "active";
    case GoalStatus::kReached: return "reached";
    case GoalStatus::kUnreachable: return "unreachable";
    case GoalStatus::kTimeout: return "timeout";
    case GoalStatus::kCancelled: return "cancelled";
  }
  return "unknown";
}

std::string validate(const NavigateParams& p) {
  std::string e = first_out_of_range({
      {"command_period_s", p.command_period_s, 1e-3, 0.05},
      {"mode_retry_s", p.mode_retry_s, 1e-3, 10},
      {"scan_step_period_ms", double(p.scan_step_period_ms), 1, 10000},
      {"link_timeout_s", p.link_timeout_s, 0.01, 60},
      {"start.x_m", p.start.x_m, -1e6, 1e6},
      {"start.y_m", p.start.y_m, -1e6, 1e6},
      {"start.yaw_rad", p.start.yaw_rad, -100, 100},
      {"scanner.direction", std::abs(p.scanner.direction), 1, 1},
      {"scanner.mount_yaw_rad", p.scanner.mount_yaw_rad, -10, 10},
      {"scanner_mount_x_m", p.scanner_mount_x_m, -2, 2},
      {"point_latency_s", p.point_latency_s, 0, 1},
      {"initial_point_period_s", p.initial_point_period_s, 1e-3, 1},
      {"max_mapping_yaw_rate_radps", p.max_mapping_yaw_rate_radps, 0, 100},
      {"initial_scan_s", p.initial_scan_s, 0, 600},
      {"match_window_s", p.match_window_s, 0.1, 600},
      {"match_min_points", double(p.match_min_points), 3, 1e6},
      {"match_min_map_cells", double(p.match_min_map_cells), 1, 1e9},
      {"match_covariance_scale", p.match_covariance_scale, 1e-3, 1e6},
      {"match_prefilter_m", p.match_prefilter_m, 0.01, 100},
      {"match_yaw_sigma_floor_rad", p.match_yaw_sigma_floor_rad, 0, 100},
      {"match_sigma_floor_m", p.match_sigma_floor_m, 0, 10},
      {"match_position_gate_chi2", p.match_position_gate_chi2, 0.1, 1e9},
      {"costmap_period_s", p.costmap_period_s, 0.01, 60},
      {"replan_period_s", p.replan_period_s, 0.1, 3600},
      {"visibility_horizon_s", p.visibility_horizon_s, 0.1, 100},
      {"visibility_margin_m", p.visibility_margin_m, 0, 10},
      {"safety_hit_max_range_m", p.safety_hit_max_range_m, 0, 100},
      {"safety_hit_age_s", p.safety_hit_age_s, 0, 100},
      {"safety_map_radius_m", p.safety_map_radius_m, 0.3, 20},
      {"goal_timeout_s", p.goal_timeout_s, 1, 1e7},
      {"unreachable_confirm_s", p.unreachable_confirm_s, 0, 3600},
      {"stall_s", p.stall_s, 0.1, 600},
      {"no_progress_s", p.no_progress_s, 1, 1e6},
      {"slip_window_s", p.slip_window_s, 0, 60},
      {"slip_min_yaw_rad", p.slip_min_yaw_rad, 0.01, 10},
      {"slip_ratio", p.slip_ratio, 0.05, 1},
      {"backoff_distance_m", p.backoff_distance_m, 0, 5},
      {"backoff_speed_mps", p.backoff_speed_mps, 0.01, 2},
      {"tilt_stop_rad", p.tilt_stop_rad, 0.01, 1.5},
      {"tip_margin_stop_rad", p.tip_margin_stop_rad, -1, 1.5},
      {"attitude_filter_s", p.attitude_filter_s, 0, 100},
      {"safety_stop_replan_s", p.safety_stop_replan_s, 0.1, 600},
      {"safety_turn_min_rad", p.safety_turn_min_rad, 0, 3.2},
      {"max_backoffs_per_goal", double(p.max_backoffs_per_goal), 0, 1e6},
      {"min_clearance_m", p.min_clearance_m, 0, 1},
      {"initial_bias_radps", p.initial_bias_radps, -10, 10},
      {"bias_prior_weight_s", p.bias_prior_weight_s, 0, 1e6},
      {"bias_min_standing_s", p.bias_min_standing_s, 0, 1e6},
      {"anchor_capture_m", p.anchor_capture_m, 1e-3, 100},
      {"anchor_radius_m", p.anchor_radius_m, 1e-3, 1000},
      {"anchor_min_travel_m", p.anchor_min_travel_m, 0, 1e6},
      {"anchor_retry_travel_m", p.anchor_retry_travel_m, 0, 1e6},
      {"anchor_reset_m", p.anchor_reset_m, 0, 100},
      {"anchor_sigma_floor_m", p.anchor_sigma_floor_m, 1e-4, 10},
      {"anchor_yaw_sigma_floor_rad", p.anchor_yaw_sigma_floor_rad, 1e-4, 10},
      {"anchor_drift_floor_m", p.anchor_drift_floor_m, 1e-3, 100},
      {"anchor_drift_per_m", p.anchor_drift_per_m, 0, 10},
      {"anchor_corridor_max_m", p.anchor_corridor_max_m, 0, 100},
      {"anchor_standing_sweeps", double(p.anchor_standing_sweeps), 1, 100},
  });
  if (!e.empty()) return e;
  if (!(p.map.width_cells >= 1 && p.map.height_cells >= 1 && p.map.resolution_m > 0 && std::isfinite(p.map.origin_x_m) &&
        std::isfinite(p.map.origin_y_m)))
    return "map: must be a valid grid geometry";
  if (!(e = validate(p.ekf)).empty()) return "ekf." + e;
  if (!(e = validate(p.follower)).empty()) return "follower." + e;
  if (!(e = validate(p.safety)).empty()) return "safety." + e;
  if (!(e = validate(p.matcher)).empty()) return "matcher." + e;
  if (!(e = validate(p.anchor)).empty()) return "anchor." + e;
  try {
    validate(p.occupancy);
    validate(p.beam);
    validate(p.traversability);
    validate(p.costmap);
    validate(p.planner);
  } catch (const std::invalid_argument& x) {
    return x.what();
  }
  return {};
}

NavigateCompanion::NavigateCompanion(const NavigateParams& params, const companion::RobotConfig& robot,
                                     std::vector<NavGoal> goals)
    : p_(params),
      link_(robot),
      goals_(std::move(goals)),
      ekf_([&] {
        const std::string e = validate(params);
        if (!e.empty()) throw std::invalid_argument("NavigateCompanion: " + e);
        EkfParams k = params.ekf;
        if (!params.ekf_estimates_bias) {
          // The companion removes the bias itself before the filter sees the gyro.
          k.variant.estimate_bias = false;
          k.initial_bias_radps = 0;
        }
        return k;
      }(),
           params.start.x_m, params.start.y_m, params.start.yaw_rad),
      grid_(params.map, params.occupancy),
      trav_(params.map, params.traversability),
      planner_(params.planner),
      planner_tight_([&] {
        PlannerParams t = params.planner;
        t.blocked_cost = std::max<uint8_t>(
            params.planner.blocked_cost,
            std::min<uint8_t>(kCostInscribed, inflation_cost(params.costmap, inscribed_radius_m(params.costmap) + 0.015)));
        return t;
      }()),
      follower_(params.follower),
      tip_model_(params.traversability.support),
      keep_out_(params.keep_out),
      point_period_s_(params.initial_point_period_s),
      bias_radps_(params.initial_bias_radps) {
  for (const NavGoal& g : goals_)
    if (!std::isfinite(g.x_m) || !std::isfinite(g.y_m) || std::isinf(g.yaw_rad))
      throw std::invalid_argument("NavigateCompanion: a goal must be finite");
  tight_blocked_cost_ = planner_tight_.params().blocked_cost;
  results_.resize(goals_.size());
  for (size_t i = 0; i < goals_.size(); ++i) results_[i].goal = goals_[i];
  costmap_ = Costmap(params.map, kCostFree);
  travel_last_ = params.start;
}

NavigateCompanion::~NavigateCompanion() = default;

bool NavigateCompanion::finished() const { return phase_ == Phase::kDone; }

int NavigateCompanion::active_goal() const {
  return phase_ == Phase::kDone || goal_ < 0 || goal_ >= int(goals_.size()) ? -1 : goal_;
}

Pose2d NavigateCompanion::pose() const { return Pose2d{ekf_.x_m(), ekf_.y_m(), ekf_.yaw_rad()}; }

std::vector<PlanRecord> NavigateCompanion::take_plans() {
  std::vector<PlanRecord> out;
  out.swap(plans_);
  return out;
}

std::vector<NavEvent> NavigateCompanion::take_events() {
  std::vector<NavEvent> out;
  out.swap(events_);
  return out;
}

void NavigateCompanion::event(const char* kind, const std::string& detail) { events_.push_back(NavEvent{now_s_, kind, detail}); }

void NavigateCompanion::send(const companion::RobotCommand& c) { link_.encode(c, tx_); }

void NavigateCompanion::take_tx(std::vector<uint8_t>& out) {
  out.insert(out.end(), tx_.begin(), tx_.end());
  tx_.clear();
}

// --- goals -------------------------------------------------------------------------------------------------

int NavigateCompanion::add_goal(const NavGoal& goal) {
  if (!std::isfinite(goal.x_m) || !std::isfinite(goal.y_m))
    throw std::invalid_argument("NavigateCompanion::add_goal: the goal must be finite");
  goals_.push_back(goal);
  results_.emplace_back();
  results_.back().goal = goal;
  const int index = int(goals_.size()) - 1;
  // Every earlier goal decided: start this one now (start_goal moves goal_ on by one).
  if (phase_ == Phase::kDone) {
    goal_ = index - 1;
    start_goal(now_s_);
  }
  return index;
}

bool NavigateCompanion::cancel_goal(const std::string& reason) {
  if (active_goal() < 0) return false;
  finish_goal(GoalStatus::kCancelled, reason);
  return true;
}

void NavigateCompanion::add_keep_out(const Polygon& zone) {
  keep_out_.push_back(zone);
  last_costmap_s_ = -1e300;
}

void NavigateCompanion::set_paused(bool paused) {
  if (paused == paused_) return;
  paused_ = paused;
  if (paused) {
    paused_since_s_ = now_s_;
    event("paused", "");
    return;
  }
  // The goal's clock does not run while paused; the rover plans again from where it stands.
  if (goal_ >= 0 && goal_ < int(results_.size()) && results_[size_t(goal_)].status == GoalStatus::kActive)
    results_[size_t(goal_)].start_s += now_s_ - paused_since_s_;
  if (phase_ == Phase::kFollow || phase_ == Phase::kWaitBlocked || phase_ == Phase::kBackOff) phase_ = Phase::kPlan;
  event("resumed", "");
}

void NavigateCompanion::start_goal(double t_s) {
  ++goal_;
  path_.clear();
  follower_.clear_path();
  if (goal_ >= int(goals_.size())) {
    phase_ = Phase::kDone;
    return;
  }
  GoalResult& r = results_[size_t(goal_)];
  r.status = GoalStatus::kActive;
  r.start_s = t_s;
  backoffs_this_goal_ = 0;
  first_fail_s_ = -1;
  best_remaining_m_ = INFINITY;
  best_remaining_s_ = t_s;
  safety_stop_since_s_ = -1;
  stall_since_s_ = -1;
  const NavGoal& g = goals_[size_t(goal_)];
  event("goal", fmt("goal %.0f: (%.2f, %.2f) m", goal_ + 1.0, g.x_m, g.y_m));
  CellXY c;
  if (!grid_.geometry().cell_of(g.x_m, g.y_m, c)) {
    finish_goal(GoalStatus::kUnreachable, "outside the map");
    return;
  }
  phase_ = Phase::kPlan;
  phase_start_s_ = t_s;
}

void NavigateCompanion::finish_goal(GoalStatus s, const std::string& reason) {
  GoalResult& r = results_[size_t(goal_)];
  r.status = s;
  r.end_s = now_s_;
  r.estimated_pose = pose();
  r.reason = reason;
  event(to_string(s), fmt("goal %.0f ", goal_ + 1.0) + reason);
  start_goal(now_s_);
}

// --- estimation and mapping ----------------------------------------------------------------------------------

bool NavigateCompanion::pose_at(double t_s, Pose2d& out) const {
  if (history_.empty() || t_s < history_.front().t_s) return false;
  if (t_s >= history_.back().t_s) {
    if (t_s - history_.back().t_s > 0.2) return false;
    // Extrapolate the last yaw rate (the points of a batch can be newer than the last telemetry).
    out = history_.back().pose;
    out.yaw_rad += yaw_rate_radps_ * (t_s - history_.back().t_s);
    return true;
  }
  auto it = std::upper_bound(history_.begin(), history_.end(), t_s,
                             [](double t, const StampedPose& s) { return t < s.t_s; });
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double u = b.t_s > a.t_s ? (t_s - a.t_s) / (b.t_s - a.t_s) : 1.0;
  out.x_m = a.pose.x_m + u * (b.pose.x_m - a.pose.x_m);
  out.y_m = a.pose.y_m + u * (b.pose.y_m - a.pose.y_m);
  out.yaw_rad = a.pose.yaw_rad + u * (b.pose.yaw_rad - a.pose.yaw_rad);
  return true;
}

void NavigateCompanion::on_telemetry() {
  const core::proto::Telemetry& cur = link_.telemetry();
  const companion::RobotState& st = link_.state();
  if (have_prev_) {
    OdometryInput in = odometry_input_from_telemetry(prev_, cur, int(link_.config().encoder_counts_per_rev));
    // The gyro bias from standing still only (see the header): the mean rate while the wheels and the
    // accelerometer say the rover stands.
    // Standing: in HOLD with the wheels at rest for at least a second (the body settles after a stop).
    // The measured wheel speeds jitter in HOLD (the hill hold pulses), so the encoder increments decide:
    // at most two counts a side per telemetry interval.
    const double count_rad = 2 * 3.14159265358979323846 / double(link_.config().encoder_counts_per_rev);
    const bool at_rest = st.mode == core::proto::Mode::kHold && std::abs(in.wheel_delta_rad[0]) <= 2.5 * count_rad &&
                         std::abs(in.wheel_delta_rad[1]) <= 2.5 * count_rad;
    if (!at_rest) rest_since_s_ = -1;
    else if (rest_since_s_ < 0) rest_since_s_ = now_s_;
    const bool standing = at_rest && now_s_ - rest_since_s_ >= 1.0;
    if (standing && in.dt_s > 0 && in.dt_s < 0.5 && std::isfinite(in.gyro_z_radps)) {
      still_gyro_sum_ += in.gyro_z_radps * in.dt_s;
      still_gyro_t_ += in.dt_s;
      if (still_gyro_t_ >= p_.bias_min_standing_s)
        bias_radps_ = (still_gyro_sum_ + p_.bias_prior_weight_s * p_.initial_bias_radps) /
                      (still_gyro_t_ + p_.bias_prior_weight_s);
    }
    if (std::isfinite(in.gyro_z_radps)) in.gyro_z_radps -= bias_radps_;
    const Pose2d before = pose();
    ekf_.predict(in);
    if (phase_ == Phase::kFollow && p_.slip_window_s > 0 && std::isfinite(in.gyro_z_radps) && in.dt_s > 0 && in.dt_s < 0.5) {
      const double wheel_yaw = p_.ekf.wheel_radius_m * (in.wheel_delta_rad[1] - in.wheel_delta_rad[0]) / (ekf_.chi() * p_.ekf.track_m);
      slip_steps_.push_back(SlipStep{now_s_, wheel_yaw, (in.gyro_z_radps - ekf_.gyro_bias_radps()) * in.dt_s, before});
      while (!slip_steps_.empty() && slip_steps_.front().t_s < now_s_ - p_.slip_window_s) slip_steps_.pop_front();
      check_slip();
    } else if (phase_ != Phase::kFollow) {
      slip_steps_.clear();
    }
    {
      const Pose2d now = pose();
      travelled_m_ += std::hypot(now.x_m - travel_last_.x_m, now.y_m - travel_last_.y_m);
      travel_last_ = now;
      if (!anchor_taken_ && p_.anchor_relocalisation &&
          std::hypot(now.x_m - p_.start.x_m, now.y_m - p_.start.y_m) >= p_.anchor_capture_m)
        capture_anchor();
    }
    if (std::isfinite(in.gyro_z_radps)) yaw_rate_radps_ = in.gyro_z_radps - ekf_.gyro_bias_radps();
    // Attitude from the specific force (at the rover's low accelerations, gravity): REP 103 roll and pitch.
    if (in.dt_s > 0 && std::isfinite(in.accel_mps2[0]) && std::isfinite(in.accel_mps2[1]) && std::isfinite(in.accel_mps2[2])) {
      const double ax = in.accel_mps2[0], ay = in.accel_mps2[1], az = in.accel_mps2[2];
      const double roll = std::atan2(ay, az), pitch = std::atan2(-ax, std::hypot(ay, az));
      const double a = p_.attitude_filter_s > 0 ? std::min(1.0, in.dt_s / p_.attitude_filter_s) : 1.0;
      if (!attitude_valid_) roll_rad_ = roll, pitch_rad_ = pitch;
      roll_rad_ += a * (roll - roll_rad_);
      pitch_rad_ += a * (pitch - pitch_rad_);
      attitude_valid_ = true;
    }
  }
  prev_ = cur;
  have_prev_ = true;
  const Pose2d q = pose();
  history_.push_back(StampedPose{st.received_s, q});
  while (history_.size() > 2 && history_.front().t_s < st.received_s - 3.0) history_.pop_front();
  if (attitude_valid_ && now_s_ - last_trav_s_ >= 0.2) {
    trav_.add_measurement(q.x_m, q.y_m, q.yaw_rad, roll_rad_, pitch_rad_);
    const double r = p_.traversability.footprint_length_m + p_.traversability.footprint_width_m;
    grow_seen(q.x_m, q.y_m, r);
    const GridGeometry& g = grid_.geometry();
    const CellXY lo = g.cell_at(q.x_m - r, q.y_m - r), hi = g.cell_at(q.x_m + r, q.y_m + r);
    layers_changed_.include(CellWindow{lo.cx, lo.cy, hi.cx, hi.cy});
    last_trav_s_ = now_s_;
  }
  // Stall: wheels commanded but hardly turning.
  const double sp = std::max(std::abs(st.wheel_setpoint_radps[0]), std::abs(st.wheel_setpoint_radps[1]));
  const bool stalled = sp >= 1.0 && std::abs(st.wheel_speed_radps[0]) < 0.25 * std::abs(st.wheel_setpoint_radps[0]) + 0.05 &&
                       std::abs(st.wheel_speed_radps[1]) < 0.25 * std::abs(st.wheel_setpoint_radps[1]) + 0.05;
  if (phase_ == Phase::kFollow && stalled) {
    if (stall_since_s_ < 0) stall_since_s_ = now_s_;
    if (now_s_ - stall_since_s_ >= p_.stall_s) {
      stall_since_s_ = -1;
      begin_backoff("stuck", "wheels commanded but stalled", true);
    }
  } else {
    stall_since_s_ = -1;
  }
  // Tilt and tip-over margin while driving.
  if (phase_ == Phase::kFollow && attitude_valid_) {
    const double tilt = std::acos(std::clamp(std::cos(roll_rad_) * std::cos(pitch_rad_), -1.0, 1.0));
    const double margin = static_tip_margin_rad(tip_model_, roll_rad_, pitch_rad_);
    if (tilt > p_.tilt_stop_rad || margin < p_.tip_margin_stop_rad)
      begin_backoff("tilt", fmt("tilt %.2f rad, tip-over margin %.2f rad", tilt, margin), true);
  }
}

void NavigateCompanion::on_scan() {
  const std::vector<companion::ScanPoint>& pts = link_.last_scan();
  const double t_rx = now_s_;
  const size_t n = pts.size();
  if (n == 0) return;
  if (last_batch_s_ >= 0 && t_rx - last_batch_s_ < 0.6) {
    const double est = (t_rx - last_batch_s_) / double(n);
    point_period_s_ += 0.1 * (std::clamp(est, 0.005, 0.3) - point_period_s_);
  }
  last_batch_s_ = t_rx;
  for (size_t i = 0; i < n; ++i) {
    const companion::ScanPoint& sp = pts[i];
    if (sp.revolution_start && sp.aligned) ++revolutions_seen_;
    if (!sp.aligned || !std::isfinite(sp.angle_rad)) {
      ++points_dropped_;
      continue;
    }
    const double t_i = t_rx - p_.point_latency_s - double(n - 1 - i) * point_period_s_;
    Pose2d q;
    if (!pose_at(t_i, q)) {
      ++points_dropped_;
      continue;
    }
    const Eigen::Vector2d s = to_world(q, p_.scanner_mount_x_m, 0);
    RangeBeam beam;
    beam.sensor_x_m = s.x();
    beam.sensor_y_m = s.y();
    beam.sensor_yaw_rad = q.yaw_rad + p_.scanner.mount_yaw_rad + p_.scanner.direction * sp.angle_rad;
    beam.status = sp.range_status;
    beam.range_m = std::isfinite(sp.range_m) ? sp.range_m : p_.beam.max_range_m;
    if (!sp.valid && beam.status == 0) beam.status = 15;  // not valid and no status: mark nothing
    if (std::abs(yaw_rate_radps_) > p_.max_mapping_yaw_rate_radps) {
      // Turning too fast for the map, but a near surface is still a surface: its direction is off by the yaw
      // rate times the point's time error (a few mrad at 0.5 rad/s), millimetres at the safety check's ranges.
      // Turns in place next to a wall would otherwise leave the wall out of the safety check.
      ++points_dropped_;
      if (classify_beam(beam, p_.beam) == BeamKind::kHit && beam.range_m < p_.safety_hit_max_range_m)
        hits_.push_back(Hit{t_i, s + beam.range_m * Eigen::Vector2d(std::cos(beam.sensor_yaw_rad),
                                                                    std::sin(beam.sensor_yaw_rad))});
      continue;
    }
    grow_seen(s.x(), s.y(), p_.beam.max_range_m + 2 * grid_.geometry().resolution_m);
    const BeamKind kind = grid_.update(beam, p_.beam);
    if (kind == BeamKind::kIgnored) {
      ++points_dropped_;
      continue;
    }
    ++points_mapped_;
    if (kind == BeamKind::kHit) {
      const Eigen::Vector2d w =
          s + beam.range_m * Eigen::Vector2d(std::cos(beam.sensor_yaw_rad), std::sin(beam.sensor_yaw_rad));
      sweep_W_.push_back(w);
      if (beam.range_m < p_.safety_hit_max_range_m) hits_.push_back(Hit{t_i, w});
    }
  }
  while (!hits_.empty() && hits_.front().t_s < now_s_ - p_.safety_hit_age_s) hits_.pop_front();
  if (now_s_ - sweep_start_s_ >= p_.match_window_s && int(sweep_W_.size()) >= p_.match_min_points) try_match();
}

CellWindow NavigateCompanion::grid_work_window(int& occupied) const {
  const GridGeometry& g = grid_.geometry();
  CellWindow w = work_window();
  w.cx0 = std::max(w.cx0, 0), w.cy0 = std::max(w.cy0, 0);
  w.cx1 = std::min(w.cx1, g.width_cells - 1), w.cy1 = std::min(w.cy1, g.height_cells - 1);
  occupied = 0;
  for (int cy = w.cy0; cy <= w.cy1; ++cy)
    for (int cx = w.cx0; cx <= w.cx1; ++cx) occupied += grid_.state(cx, cy) == CellState::kOccupied;
  return w;
}

void NavigateCompanion::set_relocalise_every_sweep(bool on) {
  relocalise_every_sweep_ = on;
  if (!on) standing_sweeps_B_.clear();
}

void NavigateCompanion::capture_anchor() {
  anchor_taken_ = true;
  anchor_travel_m_ = anchor_capture_travel_m_ = travelled_m_;
  const GridGeometry& g = grid_.geometry();
  int occupied = 0;
  const CellWindow w = grid_work_window(occupied);
  if (w.cx1 < w.cx0 || w.cy1 < w.cy0 || occupied < p_.match_min_map_cells) {
    event("anchor", fmt("no relocalisation against the start's map: %.0f occupied cells seen from the start (fewer than %.0f)",
                        occupied, p_.match_min_map_cells));
    return;
  }
  // A copy of the occupied cells: the grid goes on changing.
  const int w_cells = w.cx1 - w.cx0 + 1;
  auto cells = std::make_shared<std::vector<uint8_t>>(size_t(w_cells) * size_t(w.cy1 - w.cy0 + 1), 0);
  for (int cy = w.cy0; cy <= w.cy1; ++cy)
    for (int cx = w.cx0; cx <= w.cx1; ++cx)
      (*cells)[size_t(cy - w.cy0) * w_cells + size_t(cx - w.cx0)] = grid_.state(cx, cy) == CellState::kOccupied;
  OccupancyGridView view;
  view.resolution_m = g.resolution_m;
  view.origin_x_m = g.origin_x_m + w.cx0 * g.resolution_m;
  view.origin_y_m = g.origin_y_m + w.cy0 * g.resolution_m;
  view.width = w_cells;
  view.height = w.cy1 - w.cy0 + 1;
  view.occupied = [cells, w_cells](int ix, int iy) { return (*cells)[size_t(iy) * w_cells + size_t(ix)] != 0; };
  anchor_ = std::make_unique<LikelihoodField>(view, 0.5);
  event("anchor", fmt("the map seen from the start kept for relocalisation: %.0f occupied cells", occupied));
}

void NavigateCompanion::move_recent_with_fix(const Pose2d& before, const Pose2d& after) {
  // The recent poses (for placing the next scan points) and the safety check's raw hits were placed with the
  // pose before the fix: they move with it, rigidly about the rover. Left where they were, 9 s of hits
  // placed by poses the fixes had since moved narrowed a 0.6 m passage (the nearest point 0.05 m from the
  // footprint where the truth had 0.16 m) until the safety check had stopped the rover in it seven times
  // (pillar_maze seed 3).
  const double dyaw = wrap_angle_rad(after.yaw_rad - before.yaw_rad);
  const double cd = std::cos(dyaw), sd = std::sin(dyaw);
  const auto move = [&](double x, double y) {
    const double dx = x - before.x_m, dy = y - before.y_m;
    return Eigen::Vector2d(after.x_m + cd * dx - sd * dy, after.y_m + sd * dx + cd * dy);
  };
  for (StampedPose& h : history_) {
    const Eigen::Vector2d p = move(h.pose.x_m, h.pose.y_m);
    h.pose = Pose2d{p.x(), p.y(), h.pose.yaw_rad + dyaw};
  }
  for (Hit& h : hits_) h.p_W = move(h.p_W.x(), h.p_W.y());
}

bool NavigateCompanion::try_anchor() {
  if (!anchor_) return false;
  const Pose2d prior = pose();
  if (std::hypot(prior.x_m - p_.start.x_m, prior.y_m - p_.start.y_m) > p_.anchor_radius_m) return false;
  const double since = travelled_m_ - anchor_travel_m_;
  if (!relocalise_every_sweep_ && since < (anchor_fixes_ ? p_.anchor_retry_travel_m : p_.anchor_min_travel_m)) return false;
  const double c = std::cos(prior.yaw_rad), s = std::sin(prior.yaw_rad);
  std::vector<Eigen::Vector2d> pts_B;
  pts_B.reserve(sweep_W_.size());
  for (const Eigen::Vector2d& w : sweep_W_) {
    const Eigen::Vector2d d = w - Eigen::Vector2d(prior.x_m, prior.y_m);
    pts_B.emplace_back(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  }
  ++anchor_tries_;
  RelocaliseParams rp = p_.anchor;
  double drift_since = since;
  if (relocalise_every_sweep_) {
    standing_sweeps_B_.push_back(pts_B);
    while (int(standing_sweeps_B_.size()) > p_.anchor_standing_sweeps) standing_sweeps_B_.pop_front();
    pts_B.clear();
    for (const auto& sweep : standing_sweeps_B_) pts_B.insert(pts_B.end(), sweep.begin(), sweep.end());
    drift_since = travelled_m_ - anchor_capture_travel_m_;
  }
  rp.search_xy_m = std::clamp(p_.anchor_drift_floor_m + p_.anchor_drift_per_m * drift_since, rp.step_xy_m, p_.anchor.search_xy_m);
  const RelocaliseResult r = relocalise_scan(*anchor_, pts_B, prior, rp);
  const ScanMatchResult& m = r.match;
  if (m.status != ScanMatchStatus::kOk && m.status != ScanMatchStatus::kDegenerate) return false;
  Pose2d fix = m.pose;
  Eigen::Vector2d line = Eigen::Vector2d::Zero();
  if (m.status == ScanMatchStatus::kDegenerate) {
    // Along a corridor: the translation across the line of rivals (or the weakest direction's ground-plane
    // part) only, the heading as matched (parallel walls fix it); nothing when the weakest direction turns as
    // much as it moves. And only a small one: a corridor's fit moved the rover 2.0–2.3 m the wrong way on 4 of
    // 12 runs measured (a sweep of one wall laid on the start map's other wall, a corridor's width away).
    if (std::abs(m.degenerate_direction.z()) > 0.3) return false;
    line = m.degenerate_direction.head<2>();
    if (!(line.norm() > 1e-6)) return false;
    line.normalize();
    Eigen::Vector2d d(m.pose.x_m - prior.x_m, m.pose.y_m - prior.y_m);
    d -= line.dot(d) * line;
    if (d.norm() > p_.anchor_corridor_max_m) return false;
    fix = Pose2d{prior.x_m + d.x(), prior.y_m + d.y(), m.pose.yaw_rad};
  }
  Eigen::Matrix3d cov = m.covariance * p_.match_covariance_scale;
  if (!cov.allFinite() || cov.maxCoeff() > 1e5) cov = Eigen::Matrix3d::Identity();
  cov(0, 0) += p_.anchor_sigma_floor_m * p_.anchor_sigma_floor_m;
  cov(1, 1) += p_.anchor_sigma_floor_m * p_.anchor_sigma_floor_m;
  cov(2, 2) = std::max(cov(2, 2), p_.anchor_yaw_sigma_floor_rad * p_.anchor_yaw_sigma_floor_rad);
  // Nothing is known along a corridor's line: a large variance there.
  if (line.squaredNorm() > 0) cov.topLeftCorner<2, 2>() += 100.0 * line * line.transpose();
  // The heading the match gives must agree with the filter's within 3 σ of both, or the fit is wrong (one
  // wall of a sweep laid on another).
  const double dyaw_fix = wrap_angle_rad(fix.yaw_rad - prior.yaw_rad);
  const double yaw_var = ekf_.pose_covariance()(2, 2) + cov(2, 2);
  if (dyaw_fix * dyaw_fix > 9.0 * yaw_var) {
    ++anchor_heading_rejects_;
    return false;
  }
  const double corr = std::hypot(fix.x_m - prior.x_m, fix.y_m - prior.y_m);
  bool applied;
  if (corr < p_.anchor_reset_m) {
    applied = ekf_.update_pose(fix.x_m, fix.y_m, fix.yaw_rad, cov, INFINITY).accepted;
  } else {
    // A reset takes the position, but the heading only as far as the match is surer of it than the filter:
    // the Kalman weight P / (P + R). Reset to the match's heading outright, a corridor fit whose heading had
    // σ 0.067 rad turned a gyro heading good to 0.002 rad by −0.124 rad (pillar_maze seed 19, the pose error
    // then grew from 0.06 to 1.25 m).
    const double p_yaw = ekf_.pose_covariance()(2, 2);
    const double yaw = prior.yaw_rad + p_yaw / (p_yaw + cov(2, 2)) * dyaw_fix;
    cov(2, 2) = p_yaw * cov(2, 2) / (p_yaw + cov(2, 2));
    applied = ekf_.reset_pose(fix.x_m, fix.y_m, yaw, cov);
  }
  if (!applied) return false;
  ++anchor_fixes_;
  anchor_travel_m_ = travelled_m_;
  const Pose2d now = pose();
  const double dyaw = wrap_angle_rad(now.yaw_rad - prior.yaw_rad);
  move_recent_with_fix(prior, now);
  travel_last_ = now;
  event("relocalised", fmt("against the map made at the start: moved %.2f m, turned %.3f rad, score %.2f",
                           std::hypot(now.x_m - prior.x_m, now.y_m - prior.y_m), dyaw, r.best_score) +
                           (line.squaredNorm() > 0 ? " (across a corridor only)" : ""));
  return true;
}

void NavigateCompanion::try_match() {
  if (p_.scan_matching && !try_anchor() && field_) {
    const Pose2d prior = pose();
    const double c = std::cos(prior.yaw_rad), s = std::sin(prior.yaw_rad);
    std::vector<Eigen::Vector2d> pts_B;
    pts_B.reserve(sweep_W_.size());
    for (const Eigen::Vector2d& w : sweep_W_) {
      // Only points that fall near a wall the map already has: the rest see ground mapped for the first
      // time and say nothing about the pose.
      if (field_->distance_nearest_m(w.x(), w.y()) > p_.match_prefilter_m) continue;
      const Eigen::Vector2d d = w - Eigen::Vector2d(prior.x_m, prior.y_m);
      pts_B.emplace_back(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
    }
    ++matches_tried_;
    const ScanMatchResult r = match_scan(*field_, pts_B, prior, p_.matcher);
    ++match_status_[std::min<size_t>(size_t(r.status), 3)];
    Pose2d fix = r.pose;
    bool use = r.status == ScanMatchStatus::kOk;
    // Information across the weakest direction: with the heading held (estimate_yaw false) the matcher gives
    // its variance as 1e6 rad², so the position block alone says whether the sweep constrained anything.
    const double cov_max = p_.matcher.estimate_yaw ? r.covariance.maxCoeff() : r.covariance.topLeftCorner<2, 2>().maxCoeff();
    if (r.status == ScanMatchStatus::kDegenerate && p_.match_use_degenerate && r.covariance.allFinite() && cov_max < 1e5) {
      // A corridor: the sweep fixes the pose across it and the heading, not along it. Keep the correction's
      // part across the weakest direction (x, y, yaw·r scaled as the matcher's) only; the covariance is
      // large along it, so the filter moves little there anyway.
      double r2 = 0;
      for (const Eigen::Vector2d& b : pts_B) r2 += b.squaredNorm();
      const double radius = std::max(0.1, std::sqrt(r2 / double(std::max<size_t>(1, pts_B.size()))));
      Eigen::Vector3d d(r.pose.x_m - prior.x_m, r.pose.y_m - prior.y_m, wrap_angle_rad(r.pose.yaw_rad - prior.yaw_rad) * radius);
      const Eigen::Vector3d u = r.degenerate_direction.normalized();
      d -= u.dot(d) * u;
      fix = Pose2d{prior.x_m + d.x(), prior.y_m + d.y(), prior.yaw_rad + d.z() / radius};
      use = true;
    }
    if (use) {
      Eigen::Matrix3d cov = r.covariance * p_.match_covariance_scale;
      if (p_.match_yaw_sigma_floor_rad > 0) {
        // The gyro keeps the heading better than a match against a map the rover built itself (whose
        // small rotations the matches would otherwise feed back): the match's heading counts little.
        cov(2, 2) = std::max(cov(2, 2), p_.match_yaw_sigma_floor_rad * p_.match_yaw_sigma_floor_rad);
        cov(0, 2) = cov(2, 0) = cov(1, 2) = cov(2, 1) = 0;
      }
      PoseUpdateResult u;
      if (p_.match_position_only) {
        // The position alone, with the floor for what one sweep's points share (the map's cells, the cone).
        Eigen::Matrix2d c2 = cov.topLeftCorner<2, 2>();
        c2 += p_.match_sigma_floor_m * p_.match_sigma_floor_m * Eigen::Matrix2d::Identity();
        u = ekf_.update_position(fix.x_m, fix.y_m, c2, p_.match_position_gate_chi2);
      } else {
        u = ekf_.update_pose(fix.x_m, fix.y_m, fix.yaw_rad, cov);
      }
      if (u.accepted) {
        ++matches_accepted_;
        move_recent_with_fix(prior, pose());
      }
    }
  }
  sweep_W_.clear();
  sweep_start_s_ = now_s_;
  // The field of the map as it is now, for the next sweep.
  const GridGeometry& g = grid_.geometry();
  int occupied = 0;
  const CellWindow w = grid_work_window(occupied);
  if (!p_.scan_matching || occupied < p_.match_min_map_cells) {
    field_.reset();
    return;
  }
  OccupancyGridView view;
  view.resolution_m = g.resolution_m;
  view.origin_x_m = g.origin_x_m + w.cx0 * g.resolution_m;
  view.origin_y_m = g.origin_y_m + w.cy0 * g.resolution_m;
  view.width = w.cx1 - w.cx0 + 1;
  view.height = w.cy1 - w.cy0 + 1;
  view.occupied = [this, w](int ix, int iy) { return grid_.state(ix + w.cx0, iy + w.cy0) == CellState::kOccupied; };
  field_ = std::make_unique<LikelihoodField>(view, 0.5);
}

// --- planning ----------------------------------------------------------------------------------------------

void NavigateCompanion::grow_seen(double x_m, double y_m, double radius_m) {
  const GridGeometry& g = grid_.geometry();
  const CellXY lo = g.cell_at(x_m - radius_m, y_m - radius_m), hi = g.cell_at(x_m + radius_m, y_m + radius_m);
  if (seen_.cx1 < seen_.cx0) {
    seen_ = CellWindow{lo.cx, lo.cy, hi.cx, hi.cy};
  } else {
    seen_.cx0 = std::min(seen_.cx0, lo.cx), seen_.cy0 = std::min(seen_.cy0, lo.cy);
    seen_.cx1 = std::max(seen_.cx1, hi.cx), seen_.cy1 = std::max(seen_.cy1, hi.cy);
  }
}

CellWindow NavigateCompanion::work_window() const {
  // Everything seen, measured or kept out, grown by the inflation radius (build_costmap_window's condition).
  CellWindow w = seen_;
  const int m = int(std::ceil(p_.costmap.inflation_radius_m / grid_.geometry().resolution_m)) + 2;
  w.cx0 -= m, w.cy0 -= m, w.cx1 += m, w.cy1 += m;
  return w;
}

void NavigateCompanion::rebuild_costmap() {
  const GridGeometry& g = grid_.geometry();
  for (size_t i = keep_out_seen_; i < keep_out_.size(); ++i)
    for (const PointXY& v : keep_out_[i].vertices) {
      grow_seen(v.x_m, v.y_m, 0.0);
      const CellXY c = g.cell_at(v.x_m, v.y_m);
      layers_changed_.include(c.cx, c.cy);
    }
  keep_out_seen_ = keep_out_.size();
  // Built once, then redone only where the grid's cell states, the traversability or the zones changed
  // (update_costmap: equal to a new build, at a cost that scales with the change).
  CellWindow changed = grid_.take_state_changes();
  changed.include(layers_changed_);
  layers_changed_ = CellWindow{};
  if (!costmap_built_) {
    costmap_ = build_costmap(grid_, &trav_, keep_out_, p_.costmap);
    costmap_built_ = true;
  } else {
    update_costmap(costmap_, grid_, &trav_, keep_out_, p_.costmap, changed);
  }
  last_costmap_s_ = now_s_;
}

bool nearest_passable(const Costmap& map, const PointXY& p, uint8_t blocked_cost, double radius_m, PointXY& out) {
  const GridGeometry& geo = map.geometry();
  if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !(radius_m >= 0) || geo.width_cells <= 0 || geo.height_cells <= 0)
    return false;
  const CellXY c = geo.cell_at(p.x_m, p.y_m);
  // A point outside the grid searches from the grid's nearest cell (the search is bounded by the radius anyway).
  const CellXY c0{std::clamp(c.cx, 0, geo.width_cells - 1), std::clamp(c.cy, 0, geo.height_cells - 1)};
  const int rad = int(std::ceil(radius_m / geo.resolution_m)) + 1;
  double best = INFINITY;
  for (int dy = -rad; dy <= rad; ++dy)
    for (int dx = -rad; dx <= rad; ++dx) {
      const int cx = c0.cx + dx, cy = c0.cy + dy;
      if (!geo.contains(cx, cy) || map.cost(cx, cy) >= blocked_cost) continue;
      const PointXY e = geo.center(cx, cy);
      const double d = std::hypot(e.x_m - p.x_m, e.y_m - p.y_m);
      if (d <= radius_m && d < best) best = d, out = e;
    }
  return std::isfinite(best);
}

bool NavigateCompanion::plan(const char* reason) {
  if (now_s_ - last_costmap_s_ > 1e-9) rebuild_costmap();
  const NavGoal& g = goals_[size_t(goal_)];
  const Pose2d q = pose();
  PointXY start{q.x_m, q.y_m};
  const PointXY goal{g.x_m, g.y_m};
  PlanResult r = planner_.plan(costmap_, start, goal);
  bool prepend = false;
  bool tight = false;
  // A goal in the wider blocked band but clear of the tight one (a goal in the middle of a 1 m corridor whose
  // walls the cone's smearing and the pose error draw a little thick) is tried with the tight planner too; a
  // goal inside an obstacle or within the footprint's inscribed radius of one stays goal_in_lethal.
  const bool goal_in_band = r.status == PlanStatus::kGoalInLethal && costmap_.cost_at(goal) < tight_blocked_cost_;
  if (r.status == PlanStatus::kNoPath || r.status == PlanStatus::kStartInLethal || r.status == PlanStatus::kSearchLimit ||
      goal_in_band) {
    // No way with the usual clearance: a passage that the cone's smearing makes look narrower than it is
    // from afar (not a goal inside an obstacle's inflated zone: that one stays unreachable). Plan with the footprint's inscribed radius alone; the safety check
    // keeps the real footprint clear, and the map sharpens as the rover gets closer.
    const PlanResult t = planner_tight_.plan(costmap_, start, goal);
    if (t.status == PlanStatus::kOk || r.status == PlanStatus::kStartInLethal || goal_in_band) r = t, tight = true;
  }
  if (r.status == PlanStatus::kStartInLethal || r.status == PlanStatus::kStartOutOfBounds) {
    // The rover stands in the inflated zone (next to a wall it now sees), or its estimate has left the map
    // by a little (a pose error at the map's edge, near home at an area's corner): plan from the nearest
    // passable cell within 0.5 m and drive there first. Out of bounds, before, every plan failed and the
    // rover stood there for the rest of the mission (hillside seed 18: 1 cm outside, for 740 s).
    PointXY from;
    const uint8_t blocked = tight ? tight_blocked_cost_ : p_.planner.blocked_cost;
    if (nearest_passable(costmap_, PointXY{q.x_m, q.y_m}, blocked, 0.5, from)) {
      start = from;
      r = (tight ? planner_tight_ : planner_).plan(costmap_, start, goal);
      prepend = true;
    }
  }
  GoalResult& gr = results_[size_t(goal_)];
  if (gr.plans > 0) ++replans_;
  ++gr.plans;
  last_plan_s_ = now_s_;
  PlanRecord rec;
  rec.t_s = now_s_;
  rec.goal_index = goal_;
  rec.status = to_string(r.status);
  rec.reason = tight ? std::string(reason) + ",tight" : std::string(reason);
  if (r.status != PlanStatus::kOk) {
    fail_reason_ = to_string(r.status);
    plans_.push_back(rec);
    return false;
  }
  path_ = r.path;
  tight_path_ = tight;
  if (prepend) path_.insert(path_.begin(), PointXY{q.x_m, q.y_m});
  rec.length_m = path_length(path_);
  rec.path = path_;
  plans_.push_back(rec);
  std::vector<Eigen::Vector2d> pts;
  for (const PointXY& p : path_) pts.emplace_back(p.x_m, p.y_m);
  follower_.set_path(pts, g.yaw_rad);
  first_fail_s_ = -1;
  remaining_m_ = rec.length_m;
  return true;
}

// Path length ahead of the rover over cells the map knows to be free (centre line and ±0.1 m), from
// 0.25 m ahead of the chassis centre, up to 3 m; the rest of the path when it ends first.
double NavigateCompanion::free_distance_ahead_m(const Pose2d& q) const {
  if (path_.size() < 2) return 0;
  size_t seg;
  double along;
  project_on_path(path_, Eigen::Vector2d(q.x_m, q.y_m), seg, along);
  const double total = path_length(path_);
  const double step = 0.5 * grid_.geometry().resolution_m;
  for (double s = 0.25; s <= 3.0; s += step) {
    Eigen::Vector2d pt, dir;
    if (along + s >= total || !point_along(path_, along + s, pt, dir)) return 1e3;
    const Eigen::Vector2d nrm(-dir.y(), dir.x());
    for (double off : {-0.1, 0.0, 0.1}) {
      const Eigen::Vector2d c = pt + off * nrm;
      const CellXY cell = grid_.geometry().cell_at(c.x(), c.y());
      if (grid_.state(cell.cx, cell.cy) != CellState::kFree) return s;
    }
  }
  return 3.0;
}

void NavigateCompanion::safety_points(const Pose2d& q, std::vector<Eigen::Vector2d>& out) const {
  out.clear();
  const GridGeometry& g = grid_.geometry();
  const CellXY c0 = g.cell_at(q.x_m, q.y_m);
  const int rad = int(std::ceil(p_.safety_map_radius_m / g.resolution_m));
  for (int dy = -rad; dy <= rad; ++dy)
    for (int dx = -rad; dx <= rad; ++dx) {
      if (dx * dx + dy * dy > rad * rad) continue;
      const int cx = c0.cx + dx, cy = c0.cy + dy;
      if (!g.contains(cx, cy) || grid_.state(cx, cy) != CellState::kOccupied) continue;
      const PointXY c = g.center(cx, cy);
      out.emplace_back(c.x_m, c.y_m);
    }
  for (const Hit& h : hits_) out.push_back(h.p_W);
}

void NavigateCompanion::check_slip() {
  // A full window only: a turn that has just begun lags the wheels by the body's own spin-up.
  if (slip_steps_.empty() || slip_steps_.back().t_s - slip_steps_.front().t_s < 0.9 * p_.slip_window_s) return;
  double wheel = 0, gyro = 0;
  for (const SlipStep& s : slip_steps_) wheel += s.wheel_yaw_rad, gyro += s.gyro_yaw_rad;
  const double residual = std::abs(wheel - gyro);
  if (residual < p_.slip_min_yaw_rad || residual < p_.slip_ratio * std::max(std::abs(wheel), std::abs(gyro))) return;
  // Take back the translation of the window: the wheels were not carrying the body (its heading is the gyro's).
  const Pose2d from = slip_steps_.front().before, now = pose();
  const double taken_m = std::hypot(now.x_m - from.x_m, now.y_m - from.y_m);
  Eigen::Matrix3d cov = ekf_.pose_covariance();
  cov(0, 0) += taken_m * taken_m;
  cov(1, 1) += taken_m * taken_m;
  ekf_.reset_pose(from.x_m, from.y_m, now.yaw_rad, cov);
  travel_last_ = pose();
  ++slips_;
  const double window_s = slip_steps_.back().t_s - slip_steps_.front().t_s;
  slip_steps_.clear();
  begin_backoff("slip", fmt("wheels turned the rover %.2f rad in %.1f s, the gyro %.2f rad: slipping", wheel, window_s, gyro) +
                            fmt("; %.2f m taken back", taken_m),
                true);
}

void NavigateCompanion::begin_backoff(const char* kind, const std::string& detail, bool mark_ahead) {
  const Pose2d q = pose();
  const double dir = last_cmd_.v_mps < 0 ? -1.0 : 1.0;
  if (mark_ahead) {
    // What stopped the rover is just ahead of it (in the direction it drove): a keep-out zone there.
    const double hl = 0.5 * p_.costmap.footprint_length_m, hw = 0.5 * p_.costmap.footprint_width_m + 0.1;
    Polygon z;
    for (const auto& v : {std::pair<double, double>{hl + 0.05, -hw}, {hl + 0.45, -hw}, {hl + 0.45, hw}, {hl + 0.05, hw}}) {
      const Eigen::Vector2d w = to_world(q, dir * v.first, v.second);
      z.vertices.push_back(PointXY{w.x(), w.y()});
    }
    keep_out_.push_back(z);
  }
  event(kind, detail);
  ++backoffs_total_;
  if (++backoffs_this_goal_ > p_.max_backoffs_per_goal) {
    finish_goal(GoalStatus::kUnreachable, fmt("stuck or too steep %.0f times", backoffs_this_goal_));
    return;
  }
  backoff_from_ = q;
  backoff_start_s_ = now_s_;
  backoff_dir_ = -dir;
  phase_ = Phase::kBackOff;
  event("backoff", fmt("%.2f m at %.2f m/s", p_.backoff_distance_m, p_.backoff_speed_mps));
}

double NavigateCompanion::nearest_m(const Pose2d& q, const std::vector<Eigen::Vector2d>& pts) const {
  double d = INFINITY;
  const double c = std::cos(q.yaw_rad), s = std::sin(q.yaw_rad);
  for (const Eigen::Vector2d& w : pts) {
    const double dx = w.x() - q.x_m, dy = w.y() - q.y_m;
    d = std::min(d, rectangle_distance_m(c * dx + s * dy, -s * dx + c * dy, 0.5 * p_.safety.footprint_length_m,
                                         0.5 * p_.safety.footprint_width_m));
  }
  return d;
}

// True when holding the twist for 0.3 s leaves the footprint no closer to the nearest point than d_now.
bool NavigateCompanion::moves_away(const Pose2d& q, const Twist2d& tw, const std::vector<Eigen::Vector2d>& pts,
                                   double d_now) const {
  if (std::abs(tw.v_mps) < 1e-6 && std::abs(tw.omega_radps) < 1e-6) return true;
  return nearest_m(nav::advance(q, tw, 0.3), pts) >= d_now - 1e-4;
}

Twist2d NavigateCompanion::drive_command(double t_s) {
  const Pose2d q = pose();
  std::vector<Eigen::Vector2d> pts;
  safety_points(q, pts);
  if (phase_ == Phase::kBackOff) {
    const double moved = std::hypot(q.x_m - backoff_from_.x_m, q.y_m - backoff_from_.y_m);
    const double limit_s = 2.0 * p_.backoff_distance_m / p_.backoff_speed_mps + 2.0;
    if (moved >= p_.backoff_distance_m || t_s - backoff_start_s_ > limit_s) {
      phase_ = Phase::kPlan;
      return Twist2d{};
    }
    const double d = nearest_m(q, pts);
    // Back off the way that opens the gap when the rover is too close (the last command may have been a turn).
    if (d < p_.min_clearance_m && !moves_away(q, Twist2d{backoff_dir_ * p_.backoff_speed_mps, 0}, pts, d + 1e-3))
      backoff_dir_ = -backoff_dir_;
    const SafetyResult s = check_twist(p_.safety, q, Twist2d{backoff_dir_ * p_.backoff_speed_mps, 0}, pts);
    if (d < p_.min_clearance_m && !moves_away(q, s.twist, pts, d)) return Twist2d{};
    return s.twist;
  }
  if (phase_ != Phase::kFollow) return Twist2d{};
  // Proximity: the nearest point to the footprint; visibility: the free path ahead, as a distance that the
  // follower's proximity rule turns into speed ≤ (free − margin) / horizon.
  double d_obs = INFINITY;
  const double c = std::cos(q.yaw_rad), s = std::sin(q.yaw_rad);
  for (const Eigen::Vector2d& w : pts) {
    const double dx = w.x() - q.x_m, dy = w.y() - q.y_m;
    d_obs = std::min(d_obs, rectangle_distance_m(c * dx + s * dy, -s * dx + c * dy, 0.5 * p_.safety.footprint_length_m,
                                                 0.5 * p_.safety.footprint_width_m));
  }
  const double d_free = free_distance_ahead_m(q);
  last_free_m_ = d_free;
  last_obstacle_m_ = d_obs;
  const double k = p_.follower.proximity_slow_distance_m / (p_.follower.desired_speed_mps * p_.visibility_horizon_s);
  FollowerInput in;
  in.pose = q;
  in.dt_s = p_.command_period_s;
  in.obstacle_distance_m = std::min(d_obs, k * std::max(0.0, d_free - p_.visibility_margin_m));
  in.pitch_rad = attitude_valid_ ? pitch_rad_ : 0;
  in.roll_rad = attitude_valid_ ? roll_rad_ : 0;
  const FollowerOutput out = follower_.step(in);
  remaining_m_ = out.remaining_m;
  if (out.status == FollowerStatus::kGoalReached) {
    finish_goal(GoalStatus::kReached, fmt("within %.2f m of the goal (own estimate)",
                                          std::hypot(q.x_m - goals_[size_t(goal_)].x_m, q.y_m - goals_[size_t(goal_)].y_m)));
    return Twist2d{};
  }
  if (remaining_m_ < best_remaining_m_ - 0.3 || remaining_m_ > best_remaining_m_ + 0.5) {
    // Progress, or a new route (the map showed a wall on the old one): the clock starts again.
    best_remaining_m_ = remaining_m_;
    best_remaining_s_ = t_s;
  } else if (t_s - best_remaining_s_ > p_.no_progress_s) {
    best_remaining_m_ = remaining_m_;
    best_remaining_s_ = t_s;
    begin_backoff("stuck", fmt("no progress towards the goal in %.0f s", p_.no_progress_s), false);
    return Twist2d{};
  }
  SafetyResult sr = check_twist(p_.safety, q, out.cmd, pts);
  if (sr.action != SafetyAction::kStopped && d_obs < p_.min_clearance_m && !moves_away(q, sr.twist, pts, d_obs)) {
    // Already closer than the hard clearance: only a command that opens the gap may go out (the check's
    // approach tolerance, step after step, would let the rover creep onto the obstacle).
    sr.twist = Twist2d{};
    sr.action = SafetyAction::kStopped;
    sr.time_to_contact_s = 0;
  }
  if (sr.action == SafetyAction::kStopped && p_.safety_turn_min_rad > 0 && out.status == FollowerStatus::kFollowing) {
    // Stopped near a point while the path bends away from the heading (a passage met obliquely): turn in place
    // towards the lookahead point when the turn is safe. Creeping on, the rover stopped, backed off and came
    // back the same way until the goal was given up (pillar_maze seed 7 at a 0.6 m passage's wall end).
    const double herr = wrap_angle_rad(std::atan2(out.lookahead_point.y() - q.y_m, out.lookahead_point.x() - q.x_m) - q.yaw_rad);
    if (std::abs(herr) > p_.safety_turn_min_rad) {
      const SafetyResult st = check_twist(p_.safety, q, Twist2d{0, std::copysign(0.5 * p_.follower.rotate_speed_radps, herr)}, pts);
      if (st.action != SafetyAction::kStopped && (d_obs >= p_.min_clearance_m || moves_away(q, st.twist, pts, d_obs))) sr = st;
    }
  }
  if (sr.action == SafetyAction::kStopped) {
    if (safety_stop_since_s_ < 0) {
      safety_stop_since_s_ = t_s;
      ++safety_stops_;
      std::string at;
      if (sr.blocking_point >= 0 && size_t(sr.blocking_point) < pts.size()) {
        const Eigen::Vector2d& b = pts[size_t(sr.blocking_point)];
        const bool mapped = size_t(sr.blocking_point) + hits_.size() < pts.size();  // the map's cells come first
        at = fmt(" by a point at (%.2f, %.2f), costmap %.0f", b.x(), b.y(), double(costmap_.cost_at(PointXY{b.x(), b.y()}))) +
             (mapped ? " (a mapped cell)" : " (a recent hit)");
      }
      event("safety_stop", fmt("contact in %.2f s at v %.2f m/s, w %.2f rad/s", sr.time_to_contact_s, out.cmd.v_mps,
                               out.cmd.omega_radps) + at);
    } else if (t_s - safety_stop_since_s_ >= p_.safety_stop_replan_s) {
      safety_stop_since_s_ = -1;
      if (!plan("blocked")) {
        phase_ = Phase::kWaitBlocked;
        first_fail_s_ = t_s;
        last_retry_s_ = t_s;
      } else if (++safety_replans_ >= 2) {
        safety_replans_ = 0;
        begin_backoff("safety_stop", "the safety check keeps stopping the rover", false);
      }
    }
  } else {
    safety_stop_since_s_ = -1;
    if (std::abs(sr.twist.v_mps) > 0.02) safety_replans_ = 0;
  }
  return sr.twist;
}

// --- the loop ------------------------------------------------------------------------------------------------

void NavigateCompanion::advance(double t_s) {
  using companion::RobotCommand;
  using core::proto::Mode;
  now_s_ = t_s;
  if (!started_) {
    started_ = true;
    start_s_ = t_s;
    phase_start_s_ = t_s;
    sweep_start_s_ = t_s;
  }
  const bool link_ok = link_.has_state() && link_.telemetry_age_s(t_s) <= p_.link_timeout_s;
  if (link_.has_state() && !link_ok && !link_lost_) {
    link_lost_ = true;
    event("link_lost", fmt("no telemetry for %.1f s", link_.telemetry_age_s(t_s)));
  }
  if (link_ok) link_lost_ = false;

  if (!paused_ && phase_ != Phase::kDone && phase_ != Phase::kInitialScan && goal_ >= 0 &&
      t_s - results_[size_t(goal_)].start_s > p_.goal_timeout_s)
    finish_goal(GoalStatus::kTimeout, fmt("not reached in %.0f s", p_.goal_timeout_s));

  switch (paused_ && phase_ != Phase::kInitialScan ? Phase::kDone : phase_) {
    case Phase::kInitialScan:
      if ((t_s - start_s_ >= p_.initial_scan_s && revolutions_seen_ >= 2) || t_s - start_s_ >= p_.initial_scan_s + 30.0)
        start_goal(t_s);
      break;
    case Phase::kPlan:
      if (plan(results_[size_t(goal_)].plans == 0 ? "first" : "after_backoff")) {
        phase_ = Phase::kFollow;
      } else {
        phase_ = Phase::kWaitBlocked;
        if (first_fail_s_ < 0) first_fail_s_ = t_s;
        last_retry_s_ = t_s;
      }
      break;
    case Phase::kWaitBlocked:
      if (t_s - last_retry_s_ >= 1.0) {
        last_retry_s_ = t_s;
        if (plan("retry")) {
          phase_ = Phase::kFollow;
        } else if (t_s - first_fail_s_ >= p_.unreachable_confirm_s) {
          finish_goal(GoalStatus::kUnreachable, std::string("the planner says ") + fail_reason_ + " for " +
                                                     fmt("%.0f s", t_s - first_fail_s_));
        }
      }
      break;
    case Phase::kFollow:
      if (t_s - last_costmap_s_ >= p_.costmap_period_s) {
        rebuild_costmap();
        // The path ahead of the rover (from 0.2 m on) through a cell that became impassable: replan.
        const Pose2d q = pose();
        size_t seg;
        double along;
        project_on_path(path_, Eigen::Vector2d(q.x_m, q.y_m), seg, along);
        const double total = path_length(path_);
        bool blocked = false;
        for (double s = along + 0.2; s < total && !blocked; s += 0.5 * costmap_.geometry().resolution_m) {
          Eigen::Vector2d pt, dir;
          if (!point_along(path_, s, pt, dir)) break;
          blocked = costmap_.cost_at(PointXY{pt.x(), pt.y()}) >= (tight_path_ ? tight_blocked_cost_ : p_.planner.blocked_cost);
        }
        const bool periodic = t_s - last_plan_s_ >= p_.replan_period_s;
        if (blocked || periodic) {
          if (!plan(blocked ? "blocked" : "periodic")) {
            phase_ = Phase::kWaitBlocked;
            first_fail_s_ = t_s;
            last_retry_s_ = t_s;
          }
        }
      }
      break;
    case Phase::kBackOff:
    case Phase::kDone:
      break;
  }

  // What the robot should do now.
  const bool driving = link_ok && !paused_ && (phase_ == Phase::kFollow || phase_ == Phase::kBackOff);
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
    last_command_s_ = t_s;
    Twist2d cmd = driving ? drive_command(t_s) : Twist2d{};
    const bool still_driving = link_ok && (phase_ == Phase::kFollow || phase_ == Phase::kBackOff);
    if (!still_driving) cmd = Twist2d{};
    last_cmd_ = cmd;
    if (driving) {
      // The wheel speeds the slip model needs for this twist, with the filter's current χ.
      const double chi = std::clamp(ekf_.chi(), 1.0, 2.5);
      const double r = link_.config().wheel_radius_m, half = 0.5 * chi * link_.config().track_m;
      send(RobotCommand::wheel_speeds((cmd.v_mps - cmd.omega_radps * half) / r, (cmd.v_mps + cmd.omega_radps * half) / r));
    } else {
      send(RobotCommand::heartbeat());
    }
  }
}

void NavigateCompanion::receive(uint8_t byte, double t_s) {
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
