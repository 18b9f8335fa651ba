#pragma once
/// \file odometry_eval.h
/// nav::OdometryEvalCompanion — the companion that drives a route (a ring of waypoints given to it in its start
/// frame) and runs several dead-reckoning estimators side by side on the same telemetry, for the comparison of
/// issue 10 §1: ideal differential-drive wheel odometry, + gyro, + the skid-steer slip model, + scan-to-map
/// correction against the map it builds itself. It is a companion::Companion on companion::RobotLink: it sees
/// the robot only through the serial protocol and knows nothing of the simulator (the errors against the truth
/// are computed by the caller).
///
/// What steers it: the route is followed by nav::PathFollower on the gyro + slip estimate, or on the
/// map-corrected one (steer_on_map); each command is checked by nav::check_twist, from the map-corrected
/// pose, against the scan points of the last two sweeps placed with that estimate. Wheel speeds are
/// commanded through the slip model (nav::wheel_speeds_for).
///
/// Sequence: stand still in HOLD (the gyro bias, and a whole scan revolution that starts the map), follow the
/// route, stand still again until a whole revolution has been matched, done. The sweep taken standing at the
/// end is matched against the one taken standing at the start (loop closure), over a wide window and with a
/// looser gate than the filter's.
///
/// Map correction: scan points are placed in the odometry frame of the corrected estimate with the pose at the
/// time each was measured (interpolated between telemetry frames, the points of a batch spaced by the commanded
/// step period, the last one at the batch's arrival). At each revolution start the sweep is expressed in the
/// body frame of the pose at its last point and matched (nav::match_scan) against a likelihood field of the
/// occupancy grid built from the earlier sweeps; an accepted match is a pose fix of the EKF (as a rigid
/// correction of the pose at that time, carried to the present), and the sweep then goes into the grid with
/// the corrected poses.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "companion/companion.h"
#include "companion/robot_link.h"
#include "nav/follower.h"
#include "nav/occupancy_grid.h"
#include "nav/odometry_ekf.h"
#include "nav/safety.h"
#include "nav/scan_matcher.h"
#include "nav/se2.h"

namespace nav {

/// The estimators run side by side, in this order.
enum class OdometryEstimator : uint8_t {
  kWheels,          ///< ideal differential drive (χ = 1), wheels only
  kWheelsSlip,      ///< the slip model, wheels only (no gyro)
  kWheelsGyro,      ///< ideal differential drive + gyro (bias learnt standing)
  kWheelsGyroSlip,  ///< the slip model + gyro
  kMapCorrected,    ///< the slip model + gyro + scan-to-map pose fixes
};
constexpr int kOdometryEstimators = 5;
/// "wheels", "wheels+slip", "wheels+gyro", "wheels+gyro+slip", "wheels+gyro+slip+map".
const char* to_string(OdometryEstimator e);

/// Where the scanner sits and how its angle maps to a body bearing: bearing_B = mount_yaw_rad + direction ·
/// angle, measured from (mount_x_m, 0) in the body frame.
struct ScannerMount {
  double mount_x_m = 0.1;     ///< ahead of the body origin (m)
  double mount_yaw_rad = 0;   ///< body yaw of the index (rad)
  double direction = -1;      ///< +1 counter-clockwise, −1 clockwise seen from above
};

/// Settings of the evaluation companion.
struct OdometryEvalParams {
  double command_period_s = 0.05;      ///< follower / setpoint period (s), > 0
  double mode_retry_s = 0.25;          ///< SetMode / ScanControl repeat period while not in effect (s), > 0
  uint16_t scan_step_period_ms = 20;   ///< ScanControl step period (ms), 1..10000
  bool send_gains = false;             ///< send SetPidGains (kp, ki, kd) until acknowledged
  double kp = 0.5, ki = 0.1, kd = 0.05;
  double initial_still_s = 5.0;        ///< the first still phase lasts at least this long (s), ≥ 0
  double scan_wait_max_s = 30.0;       ///< no whole revolution by then: the run ends (kNoScan) (s)
  double link_timeout_s = 2.0;         ///< no telemetry for this long: the run ends (kLinkLost) (s)
  double final_still_max_s = 30.0;     ///< the final still phase ends after this even without a match (s)
  double stopped_timeout_s = 5.0;      ///< the safety check stopping every command this long ends the run (s)
  /// The route in the start frame (x ahead, y left of the start pose, m), ≥ 1 point; driven `laps` times.
  std::vector<Eigen::Vector2d> waypoints;
  int laps = 1;                        ///< 1..100
  EkfParams ekf;                       ///< geometry, slip model (calibration) and noise; the variant is set per estimator
  FollowerParams follower;             ///< its robot fields are overwritten from ekf
  SafetyParams safety;
  ScannerMount scanner;
  /// The matcher (its refinement from the correlative optimum alone, every point with a normal on the
  /// point-to-line residual: on the shipped closed course its fixes move the safety check's points).
  ScanMatchParams match = [] {
    ScanMatchParams m;
    m.correlative_gain = 1.0;
    m.min_normal_agreement = 0.0;
    return m;
  }();
  ConeBeamModel beam;                  ///< the ranger's cone for the grid (max range from the robot)
  OccupancyParams occupancy;
  double map_resolution_m = 0.05;      ///< grid cell (m)
  double map_margin_m = 5.0;           ///< the grid covers the route's bounds plus this (m)
  double field_half_size_m = 5.0;      ///< the likelihood field is built over ±this around the sweep's pose (m)
  double field_max_distance_m = 0.5;   ///< clamp of the likelihood field (m)
  int min_sweep_points = 15;           ///< sweeps with fewer valid points are not matched (still mapped)
  /// Only points within this of the map at the prior pose go to the matcher: the others see walls the map
  /// does not hold yet (m).
  double match_gate_m = 0.3;
  /// The VL53L0X reports the nearest surface in its cone, not the surface on its axis: a beam that meets a
  /// wall obliquely reads short, and its point placed on the axis lies in front of the wall. Only points
  /// whose sweep neighbours (two steps either side, within 0.25 m) run across the beam within this sine of
  /// the angle are matched and go into the matching map (-), in (0, 1].
  double max_apparent_incidence_sin = 0.25;
  /// The match covariance is multiplied by this before the fix (the points' errors are correlated, the
  /// matcher's covariance is optimistic), and a floor σ is added (m, rad).
  double fix_covariance_scale = 4.0;
  /// true: a fix (loop closure, or a sweep's with sweep_fixes) corrects the position alone — the heading, the gyro bias and χ keep
  /// their values (OdometryEkf::update_position, as navigate's match_position_only) — so that fixes against a
  /// map the rover drew itself, whose errors are not the filter's model of them, cannot turn the heading or
  /// the bias through their correlations with the position. Measured on `closed_course` seeds 11, 1–5 with
  /// full pose fixes: at 0.4 m/s 0.10 / 0.24 m (mean / max), at 0.2 m/s 2.52 / 4.84 m (a fix on the second
  /// straight changed the bias: the heading then drifted 0.0003 rad/s and the estimate left the gallery);
  /// position only: 0.035 / 0.076 m and 0.16 / 0.36 m.
  bool fix_position_only = true;
  /// false: the sweeps taken while driving are mapped but not matched; the map corrects the pose by the loop
  /// closure against the start's standing sweep alone. Their fixes are biased along the gallery (the correlative
  /// optimum pulls a sweep's wall ends onto where the map's walls end, 0.2–0.4 m back on every fix traced):
  /// measured on seeds 11, 1–5 at 0.2 m/s, where sweeps overlap and many are matched, map-corrected 1.25 / 2.26 m
  /// with position-only sweep fixes, 2.52 / 4.84 m as pose fixes, 0.16 / 0.36 m without them (at 0.4 m/s few are
  /// matched: 0.035 / 0.076 m either way).
  bool sweep_fixes = false;
  /// Loop closure: the correlative window (half-widths) of the final standing sweep's match against the
  /// start's standing sweep (m, rad), and the χ² gate of its fix — looser than the filter's, whose covariance
  /// after a long drive is too confident (it does not model longitudinal slip).
  double closure_search_xy_m = 1.5;
  double closure_search_yaw_rad = 0.15;
  double closure_gate_chi2 = 100.0;
  /// The loop closure's refinement (its windows are the closure's above): navigate's — normals from a 0.35 m
  /// fit, the point-to-line residual only where the start's wall runs along the sweep's line, the refinement
  /// from the prior unless the correlative optimum is clearly better. The start's standing sweep draws its
  /// walls only as far as the cone sees them (about ±1.1 m along a 2 m gallery from its centre), an end that
  /// moves with the rover: with p.match's settings the correlative optimum pulls the final sweep's wall ends
  /// onto the start's, i.e. puts the rover where it started, and the fix takes it (on `closed_course` the
  /// lengthwise error after the closure was +0.08 to +0.35 m on every one of seeds 11, 1–5, the truth always
  /// 0.2–0.5 m behind the start). With these the closure there is degenerate along the gallery and fixes
  /// the position across it and the heading.
  ScanMatchParams closure_match = [] {
    ScanMatchParams m;
    m.normal_radius_m = 0.35;
    return m;
  }();
  /// The first sweep closed after the route's end holds points measured while the rover was still braking
  /// (placed with an interpolated pose through a stop with longitudinal slip); false: it is mapped but not
  /// matched (the closure waits for the next, standing, sweep). Measured on seeds 11, 1–5: its fixes moved the
  /// estimate 0.1–0.3 m along the gallery, towards the start, with 16–38 points.
  bool match_braking_sweep = false;
  double fix_sigma_floor_m = 0.01;
  double fix_sigma_floor_rad = 0.005;
  /// A match whose weakest direction has a standard deviation above weak_sigma_m (m), or is degenerate, says
  /// nothing along it: that direction's standard deviation is raised to degenerate_sigma_m before the fix.
  double weak_sigma_m = 0.01;
  double degenerate_sigma_m = 5.0;
  bool use_map = true;                 ///< false: no map correction (the last estimator equals kWheelsGyroSlip)
  bool steer_on_map = false;           ///< true: steer on kMapCorrected instead of kWheelsGyroSlip
};

/// Empty when p is valid, else "field: must be … (got …)" for the first bad field.
std::string validate(const OdometryEvalParams& p);

/// How the run ended (kRunning until it has).
enum class OdometryEvalStatus : uint8_t {
  kRunning,
  kDone,      ///< the route was driven and the final sweep taken
  kStopped,   ///< the safety check stopped the rover for stopped_timeout_s: it holds where it is
  kNoScan,    ///< no whole scan revolution arrived at the start: nothing moved
  kLinkLost,  ///< telemetry stopped
};
const char* to_string(OdometryEvalStatus s);

/// Counters of the map correction.
struct MapCorrectionStats {
  int sweeps = 0;           ///< sweeps closed
  int matched = 0;          ///< sweeps given to the matcher
  int ok = 0;               ///< matches with status ok
  int degenerate = 0;       ///< matches with status degenerate (used, with their covariance)
  int poor = 0;             ///< rejected by the matcher (poor match / too few points)
  int gated = 0;            ///< refused by the EKF's gate
  int fixes = 0;            ///< pose fixes applied
  int closures = 0;         ///< loop-closure matches tried
  double max_correction_m = 0;   ///< largest applied position correction (m)
  double last_correction_m = 0;  ///< the last one (m)
};

/// One closed sweep and what the map correction made of it.
struct SweepRecord {
  double t_s = 0;           ///< time of its last point (s)
  int points = 0;           ///< valid points
  int status = -1;          ///< ScanMatchStatus of the match, −1 when not matched
  double inlier_fraction = 0;
  double correction_m = 0;  ///< applied position correction (m), 0 when none
  bool fixed = false;       ///< the fix was applied
  bool closure = false;     ///< matched as the loop closure (against the start's standing sweeps)
  Pose2d prior;             ///< the corrected estimate at its last point, before the match (start frame)
  Pose2d matched;           ///< the matcher's pose (equal to prior when not matched)
};

/// What the run measured (the estimates are in the start frame).
struct OdometryEvalResult {
  OdometryEvalStatus status = OdometryEvalStatus::kRunning;
  std::string message;
  std::array<Pose2d, kOdometryEstimators> final_pose{};  ///< each estimator's pose when the run ended
  double drive_start_s = -1;   ///< caller's time the route began (s)
  double drive_end_s = -1;     ///< caller's time the goal was reached (s)
  double odometry_distance_m = 0;  ///< path length of the corrected estimate while driving (m)
  double gyro_bias_radps = 0;  ///< the corrected estimator's gyro bias at the end (rad/s)
  MapCorrectionStats map;
  std::vector<SweepRecord> sweeps;
  uint64_t scan_points = 0;    ///< valid scan points placed
  int safety_slowed = 0;       ///< commands scaled down by the safety check
  int safety_stopped = 0;      ///< commands replaced by a stop
};

class OdometryEvalCompanion : public companion::Companion {
 public:
  /// Throws std::invalid_argument with validate()'s message or for an invalid robot.
  OdometryEvalCompanion(const OdometryEvalParams& params, const companion::RobotConfig& robot);
  ~OdometryEvalCompanion() override;

  void advance(double t_s) override;
  void take_tx(std::vector<uint8_t>& out) override;
  void receive(uint8_t byte, double t_s) override;

  bool finished() const { return result_.status != OdometryEvalStatus::kRunning; }
  const OdometryEvalResult& result() const { return result_; }
  /// The current estimate of one estimator (start frame).
  Pose2d estimate(OdometryEstimator e) const;
  /// True while the route is being driven.
  bool driving() const { return phase_ == Phase::kDrive; }
  /// The route as the follower drives it (start frame).
  const std::vector<Eigen::Vector2d>& path() const { return path_; }
  /// The map the rover built (start frame).
  const OccupancyGrid& map() const { return *grid_; }
  const companion::RobotLink& link() const { return link_; }

 private:
  enum class Phase : uint8_t { kStill, kDrive, kFinalStill, kDone };
  struct PlacedPoint {
    Pose2d sensor;   // sensor pose in the odometry frame of the corrected estimate at the measurement
    double range_m;
    uint8_t status;
    bool valid;      // a valid return (a hit)
  };
  struct PoseStamp {
    double t_s;
    Pose2d pose;
  };

  void send(const companion::RobotCommand& c);
  void on_telemetry();
  void on_scan();
  void close_sweep();
  void apply_match(const ScanMatchResult& m, const Pose2d& ref, SweepRecord& rec, Pose2d& correction, double gate_chi2 = NAN);
  Pose2d pose_at(double t_s) const;
  void finish(OdometryEvalStatus s, const std::string& message);
  void drive_step(double t_s);

  OdometryEvalParams p_;
  companion::RobotLink link_;
  std::vector<uint8_t> tx_;
  std::vector<OdometryEkf> ekfs_;
  PathFollower follower_;
  std::vector<Eigen::Vector2d> path_;
  std::unique_ptr<OccupancyGrid> grid_;       // the cone-model map
  std::unique_ptr<OccupancyGrid> match_grid_; // the near-normal points, for the matcher
  OdometryEvalResult result_;
  Phase phase_ = Phase::kStill;
  double now_s_ = 0;
  double phase_start_s_ = 0;
  bool started_ = false;
  double last_mode_request_s_ = -1e300, last_scan_request_s_ = -1e300, last_command_s_ = -1e300;
  double last_gains_request_s_ = -1e300;
  bool gains_acked_ = false;
  core::proto::Telemetry prev_{};
  bool have_prev_ = false;
  std::deque<PoseStamp> history_;        // the corrected estimate at each telemetry
  std::vector<PlacedPoint> sweep_;       // points since the last revolution start
  double sweep_end_t_s_ = 0;             // time of the sweep's last point
  int revolutions_ = 0;                  // revolution starts seen
  int sweeps_in_map_ = 0;
  std::vector<Eigen::Vector2d> anchor_W_;  // valid hits of the sweeps taken standing at the start
  int final_sweeps_ = 0;                 // sweeps closed in the final still phase
  std::deque<std::vector<Eigen::Vector2d>> recent_points_W_;  // valid points of the last sweeps, for safety
  std::vector<Eigen::Vector2d> safety_points_W_;
  double stopped_since_s_ = -1;
  Pose2d last_drive_pose_;
};

}  // namespace nav
