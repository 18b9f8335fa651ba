#pragma once
/// \file navigate.h
/// nav::NavigateCompanion — the executive of `georover navigate`: a companion::Companion on
/// companion::RobotLink that drives the rover to goals in turn through ground it maps itself, starting from an
/// empty map. It sees the robot only through the serial protocol (the same code drives the in-process
/// controller, the firmware in simavr and a real robot) and never includes sim/.
///
/// Pipeline, per Telemetry: the odometry EKF (wheels + gyro + slip model, χ estimated online) predicts; the
/// body attitude from the accelerometer (low-passed) goes into the traversability layer under the footprint.
/// Per ScanBatch: each point is placed with the pose at the time it was measured. The wire carries no time
/// per point, so the companion reconstructs it: the points of a batch were measured one scanner loop apart,
/// the last one point_latency_s before the batch arrived; the loop period is estimated from the arrival times
/// and point counts of consecutive batches. The pose at that time is interpolated from the EKF poses of the
/// last telemetry frames; a point older than that history, or measured while the yaw rate exceeds
/// max_mapping_yaw_rate_radps, is dropped. Placed points update the occupancy grid (cone model) and, as
/// world points, the current sweep; every match_window_s the sweep is matched (nav::match_scan) against a
/// likelihood field built from the grid as it was when the sweep began (so the sweep is not matched against
/// itself), and an accepted match is a pose fix for the EKF.
///
/// Per command period (≥ 20 Hz): the costmap is rebuilt every costmap_period_s; the path is checked against
/// it (replanned when a segment became blocked) and replanned every replan_period_s; the regulated pure
/// pursuit follower gives a twist whose speed is also limited by how much of the path ahead the map knows
/// to be free (so the rover never drives faster into ground its slow scanner has not looked at than
/// visibility_horizon_s allows); the safety check sweeps the twist's arc against the occupied cells near the
/// rover and the short-range hits of the last seconds; the twist goes out as wheel speeds through the
/// current χ. Stuck (wheels commanded but stalled, or no progress towards the goal for no_progress_s) and a
/// tip-over margin or tilt beyond its limit (the ground ahead is marked as a keep-out) → back off and
/// replan. A goal outside the map is unreachable at once; one the planner cannot reach (inside an obstacle,
/// enclosed) for unreachable_confirm_s of retries while the rover holds and scans is unreachable; a goal
/// not reached within goal_timeout_s times out. Then the next goal; after the last the rover holds.
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "companion/companion.h"
#include "companion/robot_link.h"
#include "nav/calibration_run.h"
#include "nav/costmap.h"
#include "nav/follower.h"
#include "nav/grid.h"
#include "nav/occupancy_grid.h"
#include "nav/odometry_ekf.h"
#include "nav/planner.h"
#include "nav/safety.h"
#include "nav/scan_matcher.h"
#include "nav/se2.h"
#include "nav/stability.h"
#include "nav/traversability.h"

namespace nav {

/// A goal in the map (= world) frame: position (m) and optionally a heading (rad; NaN = any).
struct NavGoal {
  double x_m = 0;
  double y_m = 0;
  double yaw_rad = NAN;
};

enum class GoalStatus : uint8_t { kPending, kActive, kReached, kUnreachable, kTimeout, kCancelled };
/// "pending", "active", "reached", "unreachable", "timeout", "cancelled".
const char* to_string(GoalStatus s);

/// What became of one goal.
struct GoalResult {
  NavGoal goal;
  GoalStatus status = GoalStatus::kPending;
  double start_s = -1;          ///< caller's time the goal became active (s)
  double end_s = -1;            ///< caller's time it was decided (s)
  Pose2d estimated_pose;        ///< the companion's pose when it was decided
  std::string reason;           ///< one line: why (e.g. the planner's status)
  int plans = 0;                ///< plans made for it (the first and every replan)
};

/// A plan the companion made (for logs).
struct PlanRecord {
  double t_s = 0;
  int goal_index = 0;
  std::string status;           ///< nav::to_string(PlanStatus)
  std::string reason;           ///< "first", "blocked", "periodic", "retry", "after_backoff"
  double length_m = 0;
  std::vector<PointXY> path;
};

/// Something the executive did (for logs and the terminal).
struct NavEvent {
  double t_s = 0;
  std::string kind;             ///< "goal", "reached", "unreachable", "timeout", "stuck", "tilt", "backoff", "safety_stop", "link_lost"
  std::string detail;
};

/// Settings of the executive. Defaults are for the Table 1 robot with its VL53L0X scanner.
struct NavigateParams {
  // Link.
  double command_period_s = 0.05;      ///< follower, safety and setpoints period (s), in (0, 0.05]
  double mode_retry_s = 0.25;          ///< SetMode / ScanControl repeat period while not in effect (s), > 0
  uint16_t scan_step_period_ms = 20;   ///< ScanControl step period (ms), 1..10000
  bool send_gains = false;             ///< send SetPidGains (kp, ki, kd) until acknowledged
  double kp = 0.5, ki = 0.1, kd = 0.05;
  double link_timeout_s = 2.0;         ///< no telemetry this long: hold until it returns (s), > 0
  // Where the rover starts and what the map covers (world frame).
  Pose2d start;                        ///< the known start pose (m, rad)
  GridGeometry map;                    ///< the map's bounds and resolution (goals outside it are unreachable)
  // Scanner: the beam's body bearing is mount_yaw_rad + direction · angle, from (mount_x_m, 0) in the body.
  ScannerGeometry scanner;
  double scanner_mount_x_m = 0.10;
  double point_latency_s = 0.01;       ///< last point of a batch measured this long before it arrives (s)
  double initial_point_period_s = 0.045;  ///< scanner loop period before it is measured (s)
  double max_mapping_yaw_rate_radps = 1.0;  ///< points measured while turning faster are dropped (rad/s)
  double initial_scan_s = 10.0;        ///< hold and scan at least this long before the first plan (s)
  // Layers.
  EkfParams ekf;                       ///< with the calibration applied (apply_calibration) or the defaults
  OccupancyParams occupancy;
  ConeBeamModel beam;
  TraversabilityParams traversability;
  CostmapParams costmap;
  PlannerParams planner;
  FollowerParams follower;
  SafetyParams safety;
  ScanMatchParams matcher;
  std::vector<Polygon> keep_out;       ///< zones given from outside (world frame)
  // Scan matching.
  bool scan_matching = true;
  double match_window_s = 4.0;         ///< a sweep is matched after this long (s)
  int match_min_points = 40;           ///< ... and this many placed hits
  int match_min_map_cells = 60;        ///< the map needs this many occupied cells to match against
  double match_covariance_scale = 4.0; ///< the match's covariance is inflated by this for the EKF (-)
  /// Only sweep points within this of the map's occupied cells (at the prior pose) are matched (m).
  double match_prefilter_m = 0.3;
  /// A degenerate match (a corridor) still corrects the directions it constrains (the position across the
  /// corridor; the correction along its weakest direction is dropped). navigate_defaults() turns it off: with the
  /// heading held (matcher.estimate_yaw false) a guard on the whole covariance, whose heading variance is then
  /// 1e6 rad², had kept every degenerate match out; once the guard looked at the position block alone the
  /// missions changed (20 seeds, `georover mission`): `mine_mission` coverage ≥ 0.95 on 12 seeds (9 before) but
  /// home beyond 0.3 m on 5 (3), `gallery_loop` home beyond 0.3 m on 4 (2) — the repeated fixes hold the filter
  /// to the prior along the corridor; and with 5 m added along the weakest direction, aborts and home errors
  /// of 2–12 m. Off until that is understood.
  bool match_use_degenerate = true;
  /// The match's heading enters the filter with at least this standing deviation, uncorrelated with the
  /// position (rad); 0: as the matcher says.
  double match_yaw_sigma_floor_rad = 0.2;
  /// true: an accepted match corrects the position alone (OdometryEkf::update_position: the heading, bias
  /// and χ keep their values), with match_sigma_floor_m added to its standard deviation on each axis and
  /// the gate match_position_gate_chi2 (χ², 2 dof); false: the full pose (update_pose, the floors above).
  bool match_position_only = false;
  double match_sigma_floor_m = 0.10;          ///< (m), ≥ 0
  double match_position_gate_chi2 = 13.8;     ///< (-), > 0
  // Relocalisation against the map made at the start: a loop closure for the pose (the map drawn on the way
  // stays as it was drawn). The map as it is when the estimate first stands anchor_capture_m from the start
  // pose is kept — the pose was known while it was drawn. When the estimate is back within anchor_radius_m of
  // the start, the rover has driven anchor_min_travel_m since then and anchor_retry_travel_m since the last
  // anchor fix, a sweep is matched against that map over a wide window (relocalise_scan: its rivals reject
  // an ambiguous fit and make a corridor's fit degenerate along it). An accepted fit corrects the pose: a
  // Kalman update when the correction is below anchor_reset_m, else the pose is reset to it (the filter's
  // covariance after a long drive is too confident to take a loop closure). Its covariance is the match's
  // × match_covariance_scale, with anchor_sigma_floor_m and anchor_yaw_sigma_floor_rad as floors.
  bool anchor_relocalisation = true;
  double anchor_capture_m = 0.3;             ///< (m), > 0
  double anchor_radius_m = 3.0;              ///< (m), > 0
  double anchor_min_travel_m = 5.0;          ///< (m), ≥ 0
  double anchor_retry_travel_m = 1.0;        ///< (m), ≥ 0
  double anchor_reset_m = 0.1;               ///< (m), ≥ 0
  double anchor_sigma_floor_m = 0.05;        ///< (m), > 0
  double anchor_yaw_sigma_floor_rad = 0.03;  ///< (rad), > 0
  /// The search window (anchor.search_xy_m at most) is what the drift can have grown to since the anchor or the
  /// last anchor fix: anchor_drift_floor_m + anchor_drift_per_m × the distance driven since. A wider window
  /// only finds other places the sweep fits (two parallel 3 m drifts: one wall seen fits the other drift).
  double anchor_drift_floor_m = 0.3;         ///< (m), > 0
  double anchor_drift_per_m = 0.05;          ///< (m per m driven), ≥ 0
  /// A corridor's fit (degenerate along it) corrects across it by at most this, else it is refused (m), ≥ 0.
  double anchor_corridor_max_m = 1.0;
  /// Sweeps matched together by set_relocalise_every_sweep (≥ 1).
  int anchor_standing_sweeps = 3;
  RelocaliseParams anchor;
  // Executive.
  double costmap_period_s = 0.5;       ///< costmap rebuild period (s)
  double replan_period_s = 3.0;        ///< periodic replan (s)
  double visibility_horizon_s = 3.0;   ///< speed ≤ (free path ahead − visibility_margin_m) / this (s)
  double visibility_margin_m = 0.3;
  double safety_hit_max_range_m = 0.6; ///< raw hits closer than this count for the safety check ...
  double safety_hit_age_s = 3.0;       ///< ... for this long (s)
  double safety_map_radius_m = 1.6;    ///< occupied cells within this of the rover count (m)
  /// Closer than this to a point, only commands that open the gap go out (m).
  double min_clearance_m = 0.05;
  double goal_timeout_s = 600.0;       ///< per goal (s)
  double unreachable_confirm_s = 12.0; ///< the planner fails this long while holding and scanning (s)
  double stall_s = 1.5;                ///< wheels commanded ≥ 1 rad/s but turning < 25 % of it this long (s)
  double no_progress_s = 40.0;         ///< no 0.3 m of progress towards the goal this long: stuck (s)
  /// Wheel slip without motion (gyrodometry's test, Borenstein & Feng 1996: the wheels' yaw against the gyro's).
  /// Over the last slip_window_s of following, the yaw the wheel increments give (R Δ(ω_R − ω_L)/(χ C)) and the
  /// gyro's: when they differ by at least slip_min_yaw_rad and the body turned by less than 1 − slip_ratio of
  /// what the wheels say (or the other way), the wheels are slipping — one side spinning on a lifted or loose
  /// wheel, or turning against something the rover cannot move. The translation the wheels gave over the
  /// window is taken back from the estimate (the gyro's heading is kept), then back off and mark ahead, as for a
  /// stall. slip_window_s = 0: off.
  double slip_window_s = 2.0;
  double slip_min_yaw_rad = 0.3;
  double slip_ratio = 0.6;
  double backoff_distance_m = 0.25;    ///< back off this far (m) ...
  double backoff_speed_mps = 0.1;      ///< ... at this speed (m/s)
  double tilt_stop_rad = 0.40;         ///< measured tilt beyond this: back off, mark ahead (rad)
  double tip_margin_stop_rad = 0.15;   ///< static tip-over margin below this: back off, mark ahead (rad)
  double attitude_filter_s = 0.3;      ///< time constant of the attitude low-pass (s)
  double safety_stop_replan_s = 2.0;   ///< stopped by the safety check this long: replan (s)
  /// Stopped by the safety check while the lookahead point lies more than this off the heading: turn in place
  /// towards it instead, when the turn itself is safe (rad), ≥ 0; 0 = never.
  double safety_turn_min_rad = 0.15;
  int max_backoffs_per_goal = 6;       ///< more stuck/tilt events than this: the goal is unreachable
  // Gyro bias. By default the companion estimates it only while the rover stands in HOLD, from 1 s after the
  // wheels came to rest (the mean gyro
  // rate over those intervals, with initial_bias_radps as a prior worth bias_prior_weight_s of standing)
  // and removes it before the filter sees the gyro; the filter then does not estimate it (ekf.variant.
  // estimate_bias is ignored). true: the filter's own bias state, as ekf.variant says.
  bool ekf_estimates_bias = false;
  double initial_bias_radps = 0.0;     ///< prior (e.g. the calibration's) (rad/s)
  double bias_prior_weight_s = 2.0;    ///< (s), ≥ 0
  double bias_min_standing_s = 1.0;    ///< the standing mean is used from this much standing (s)
};

/// Empty when p is valid, else "field: must be … (got …)" for the first bad field.
std::string validate(const NavigateParams& p);

/// The centre of the costmap cell nearest to p (within radius_m of it) whose cost is below blocked_cost —
/// where a rover standing in an obstacle's inflated zone, or whose estimate has left the map by a little,
/// plans from. False when there is none (or p is not finite). It may lie beyond a thin obstacle (tried in
/// session 15: refusing cells across an obstacle's own cell took `hillside` from coverage 0.94 / 0.75 to
/// 0.84 / 0.58 over 20 seeds; why was not traced).
bool nearest_passable(const Costmap& map, const PointXY& p, uint8_t blocked_cost, double radius_m, PointXY& out);

/// The distance from an obstacle within which the planner may not put the rover's centre: midway between
/// the footprint's inscribed and circumscribed radii, plus 0.03 m (m).
double navigate_blocked_radius_m(const CostmapParams& c);

/// The defaults with the follower's speeds for a scanner that sweeps once in several seconds, and the
/// planner's impassable cost at navigate_blocked_radius_m() (start, map and goals still to be set).
NavigateParams navigate_defaults();

/// The companion.
class NavigateCompanion : public companion::Companion {
 public:
  /// Throws std::invalid_argument for invalid params (validate) or robot. With no goals it scans and holds
  /// until add_goal() gives it one (a mission executive chooses the goals as it goes).
  NavigateCompanion(const NavigateParams& params, const companion::RobotConfig& robot, std::vector<NavGoal> goals);

  /// Appends a goal. When every earlier goal is decided (the rover holds), it becomes the active goal at once
  /// (after the initial scan if that is still running). Returns its index in goals().
  int add_goal(const NavGoal& goal);
  /// Ends the active goal now as kCancelled with the reason (the rover stops; the next goal, if any, starts).
  /// False when no goal is active.
  bool cancel_goal(const std::string& reason);
  /// Adds a keep-out zone (world frame): the costmap is rebuilt with it at the next command period.
  void add_keep_out(const Polygon& zone);
  /// While paused the rover holds (HOLD) and keeps mapping; the active goal's timeout does not run, and on
  /// resuming it plans again from where it stands.
  void set_paused(bool paused);
  bool paused() const { return paused_; }
  /// For a rover standing at home (paused), whose sweeps there see what the start's map saw from where it was
  /// drawn: while set, every sweep taken within anchor_radius_m of the start is matched against the start's
  /// map whatever the rover drove since the last fix, together with the rover's last anchor_standing_sweeps
  /// sweeps since it was set (it stands: their points agree, and one sweep of a cone scanner often sees a
  /// single wall), in a window for the whole way driven since the start's map was kept (an earlier fix may
  /// have been wrong along a wall it could not see the end of). Clearing it forgets those sweeps.
  void set_relocalise_every_sweep(bool on);
  ~NavigateCompanion() override;

  void advance(double t_s) override;
  void take_tx(std::vector<uint8_t>& out) override;
  void receive(uint8_t byte, double t_s) override;

  /// Every goal decided.
  bool finished() const;
  const std::vector<GoalResult>& goals() const { return results_; }
  /// The goal being driven to (−1 before the first and after the last).
  int active_goal() const;
  /// The companion's own pose in the map frame.
  Pose2d pose() const;
  Twist2d last_command() const { return last_cmd_; }
  /// At the last command while following: the path ahead known free (m) and the nearest obstacle point to
  /// the footprint (m).
  double free_ahead_m() const { return last_free_m_; }
  double obstacle_distance_m() const { return last_obstacle_m_; }
  /// Path length left to the active goal along the plan (m), or the straight distance without one.
  double remaining_m() const { return remaining_m_; }
  const OccupancyGrid& grid() const { return grid_; }
  const Costmap& costmap() const { return costmap_; }
  const OdometryEkf& ekf() const { return ekf_; }
  const companion::RobotLink& link() const { return link_; }
  const std::vector<PointXY>& path() const { return path_; }
  /// Plans and events since the last call (the caller logs them), then forgotten.
  std::vector<PlanRecord> take_plans();
  std::vector<NavEvent> take_events();
  // Counters.
  int replans() const { return replans_; }
  int matches_accepted() const { return matches_accepted_; }
  int matches_tried() const { return matches_tried_; }
  /// Relocalisation against the map made at the start (see NavigateParams::anchor_relocalisation): whether
  /// that map was kept (false also before it is taken or when it has too few walls), sweeps tried against it
  /// and fixes taken from it.
  bool anchor_valid() const { return anchor_ != nullptr; }
  int anchor_tries() const { return anchor_tries_; }
  int anchor_fixes() const { return anchor_fixes_; }
  /// Anchor fits refused because their heading disagreed with the filter's beyond 3 σ.
  int anchor_heading_rejects() const { return anchor_heading_rejects_; }
  /// Matches tried by ScanMatchStatus (kOk, kTooFewPoints, kPoorMatch, kDegenerate).
  const std::array<int, 4>& match_status_counts() const { return match_status_; }
  uint64_t points_mapped() const { return points_mapped_; }
  uint64_t points_dropped() const { return points_dropped_; }
  int safety_stops() const { return safety_stops_; }
  int backoffs() const { return backoffs_total_; }
  /// The gyro bias the companion removes (rad/s; see NavigateParams::ekf_estimates_bias).
  double gyro_bias_radps() const { return p_.ekf_estimates_bias ? ekf_.gyro_bias_radps() : bias_radps_; }
  double point_period_s() const { return point_period_s_; }
  /// The body attitude (low-passed accelerometer, REP 103) and whether it is known yet.
  bool attitude_valid() const { return attitude_valid_; }
  double roll_rad() const { return roll_rad_; }
  double pitch_rad() const { return pitch_rad_; }
  /// The static tip-over margin at the measured attitude for this robot and payload (rad); NaN while the
  /// attitude is unknown.
  double tip_margin_rad() const { return attitude_valid_ ? static_tip_margin_rad(tip_model_, roll_rad_, pitch_rad_) : NAN; }
  /// Rebuilds the costmap from the map now (the executive does so while following; a caller that chooses
  /// goals from it while the rover stands calls this first).
  void refresh_costmap() { rebuild_costmap(); }

 private:
  enum class Phase : uint8_t { kInitialScan, kPlan, kFollow, kWaitBlocked, kBackOff, kDone };
  struct StampedPose {
    double t_s;
    Pose2d pose;
  };
  struct Hit {
    double t_s;
    Eigen::Vector2d p_W;
  };

  void send(const companion::RobotCommand& c);
  void on_telemetry();
  void on_scan();
  bool pose_at(double t_s, Pose2d& out) const;
  void try_match();
  /// Relocalises the current sweep against the start's map when the conditions hold; true when it corrected
  /// the pose (the sweep is not matched against the rover's own map then).
  bool try_anchor();
  /// Moves the pose history and the raw hits with a fix that took the pose from `before` to `after`.
  void move_recent_with_fix(const Pose2d& before, const Pose2d& after);
  void capture_anchor();
  /// The work window clipped to the grid, and the occupied cells in it.
  CellWindow grid_work_window(int& occupied) const;
  void rebuild_costmap();
  void grow_seen(double x_m, double y_m, double radius_m);
  CellWindow work_window() const;
  bool plan(const char* reason);
  void start_goal(double t_s);
  void finish_goal(GoalStatus s, const std::string& reason);
  /// The slip test of NavigateParams::slip_window_s on the steps gathered; backs off when it fires.
  void check_slip();
  void begin_backoff(const char* kind, const std::string& detail, bool mark_ahead);
  void event(const char* kind, const std::string& detail);
  double free_distance_ahead_m(const Pose2d& q) const;
  void safety_points(const Pose2d& q, std::vector<Eigen::Vector2d>& out) const;
  Twist2d drive_command(double t_s);
  double nearest_m(const Pose2d& q, const std::vector<Eigen::Vector2d>& pts) const;
  bool moves_away(const Pose2d& q, const Twist2d& tw, const std::vector<Eigen::Vector2d>& pts, double d_now) const;

  NavigateParams p_;
  companion::RobotLink link_;
  std::vector<NavGoal> goals_;
  std::vector<GoalResult> results_;
  std::vector<uint8_t> tx_;
  OdometryEkf ekf_;
  OccupancyGrid grid_;
  TraversabilityLayer trav_;
  Costmap costmap_;
  Planner planner_;
  Planner planner_tight_;              // the fallback with the inscribed radius alone
  uint8_t tight_blocked_cost_ = kCostInscribed;
  bool tight_path_ = false;
  PathFollower follower_;
  std::unique_ptr<LikelihoodField> field_;
  RectForceAngle tip_model_;
  CellWindow seen_;                    // cells any beam, measurement or zone may have touched
  CellWindow layers_changed_;          // traversability cells measured and zones added since the last costmap update
  bool costmap_built_ = false;         // costmap_ was built once and is since brought up to date in place
  size_t keep_out_seen_ = 0;
  std::vector<Polygon> keep_out_;      // given zones and the ones marked ahead after a tilt or a stall

  Phase phase_ = Phase::kInitialScan;
  int goal_ = -1;
  double now_s_ = 0;
  bool started_ = false;
  double start_s_ = 0;
  double phase_start_s_ = 0;
  double last_mode_request_s_ = -1e300, last_scan_request_s_ = -1e300, last_command_s_ = -1e300;
  double last_gains_request_s_ = -1e300;
  bool gains_acked_ = false;
  core::proto::Telemetry prev_{};
  bool have_prev_ = false;
  std::deque<StampedPose> history_;
  std::deque<Hit> hits_;
  int revolutions_seen_ = 0;
  double last_batch_s_ = -1;
  double point_period_s_;
  double yaw_rate_radps_ = 0;
  double bias_radps_ = 0;
  double still_gyro_sum_ = 0, still_gyro_t_ = 0;
  double rest_since_s_ = -1;
  // Attitude (low-passed), REP 103.
  double roll_rad_ = 0, pitch_rad_ = 0;
  bool attitude_valid_ = false;
  double last_trav_s_ = -1e300;
  // Sweep for matching.
  std::vector<Eigen::Vector2d> sweep_W_;
  double sweep_start_s_ = 0;
  // Planning and following.
  std::vector<PointXY> path_;
  double last_costmap_s_ = -1e300, last_plan_s_ = -1e300, last_retry_s_ = -1e300;
  double first_fail_s_ = -1;
  std::string fail_reason_;
  Twist2d last_cmd_;
  double last_free_m_ = 0, last_obstacle_m_ = INFINITY;
  double remaining_m_ = 0;
  double stall_since_s_ = -1;
  // Slip: per telemetry while following, the wheels' and the gyro's yaw increments and the pose before them.
  struct SlipStep {
    double t_s, wheel_yaw_rad, gyro_yaw_rad;
    Pose2d before;
  };
  std::deque<SlipStep> slip_steps_;
  int slips_ = 0;
  double best_remaining_m_ = INFINITY, best_remaining_s_ = 0;
  double safety_stop_since_s_ = -1;
  // Back-off.
  Pose2d backoff_from_;
  double backoff_start_s_ = 0;
  int backoffs_this_goal_ = 0;
  double backoff_dir_ = -1;
  int safety_replans_ = 0;
  // Logs.
  std::vector<PlanRecord> plans_;
  std::vector<NavEvent> events_;
  int replans_ = 0;
  int matches_accepted_ = 0, matches_tried_ = 0;
  // Relocalisation against the map made at the start.
  std::unique_ptr<LikelihoodField> anchor_;
  bool anchor_taken_ = false;
  double travelled_m_ = 0, anchor_travel_m_ = 0;
  Pose2d travel_last_;
  int anchor_tries_ = 0, anchor_fixes_ = 0;
  int anchor_heading_rejects_ = 0;  // anchor fits whose heading disagreed with the gyro's beyond 3 σ
  bool relocalise_every_sweep_ = false;
  std::deque<std::vector<Eigen::Vector2d>> standing_sweeps_B_;  ///< while relocalise_every_sweep_ (body frame)
  double anchor_capture_travel_m_ = 0;
  std::array<int, 4> match_status_{};
  uint64_t points_mapped_ = 0, points_dropped_ = 0;
  int safety_stops_ = 0;
  int backoffs_total_ = 0;
  bool link_lost_ = false;
  bool paused_ = false;
  double paused_since_s_ = 0;
};

}  // namespace nav
