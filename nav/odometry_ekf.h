#pragma once
/// \file odometry_ekf.h
/// Dead reckoning of the skid-steered rover on the companion side: an extended Kalman filter on the planar
/// pose (x, y, yaw in the odometry frame, REP 103) plus the gyro's yaw-rate bias, optionally plus the ICR
/// coefficient χ of the skid-steer slip model (Mandow et al. 2007; estimated online as in Pentzer et al.
/// 2014, here from the gyro and external pose fixes).
///
/// Prediction: the wheel-angle increments of one telemetry interval through the ICR kinematics
///   V_l = R Δθ_l, V_r = R Δθ_r,  y_l = χC/2 + d,  y_r = −χC/2 + d,
///   Δs_x = (V_r y_l − V_l y_r)/(y_l − y_r),  Δs_y = x_v (V_l − V_r)/(y_l − y_r),  Δψ = (V_r − V_l)/(y_l − y_r)
/// applied as one constant-twist arc (the SE(2) exponential). χ = 1, d = x_v = 0 is the ideal differential
/// drive. Update: the gyro's yaw rate against the yaw increment of the same interval (the previous yaw is
/// cloned into the state for the update and marginalised after it) plus the bias; while the rover stands
/// still (wheel speeds and accelerometer variance below thresholds) the gyro measures the bias alone.
/// External pose fixes (x, y, yaw with covariance, e.g. from the scan matcher) are a third update.
/// Never includes sim/: it sees only what the robot sends.
#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <string>

#include "core/protocol.h"

namespace nav {

/// One telemetry interval as the filter needs it (SI units; NaN marks a missing IMU value).
struct OdometryInput {
  double dt_s = 0;                              ///< time since the previous input (s), > 0
  std::array<double, 2> wheel_delta_rad{0, 0};  ///< wheel-angle increments left, right (rad), + = forward
  std::array<double, 2> wheel_speed_radps{0, 0};  ///< measured wheel speeds left, right (rad/s)
  double gyro_z_radps = 0;                      ///< IMU yaw rate (rad/s), NaN when invalid
  std::array<double, 3> accel_mps2{0, 0, 0};    ///< IMU specific force, body x, y, z (m/s²), NaN when invalid
};

/// The filter's input from two consecutive Telemetry frames of the robot: Δt from time_ms (wrapping), the
/// wheel-angle increments from the cumulative encoder counts (wrapping int32 differences) × 2π /
/// counts_per_rev, the wheel speeds (0.01 rad/s), the gyro (mrad/s) and the accelerometer (mm/s²), NaN where
/// the robot sends kNotAvailableI16. counts_per_rev must be ≥ 1 (else std::invalid_argument).
OdometryInput odometry_input_from_telemetry(const core::proto::Telemetry& previous, const core::proto::Telemetry& current,
                                            int counts_per_rev);

/// Slip model: where the side ICRs are (body frame, REP 103). The ideal differential drive is χ = 1,
/// d = 0, x_v = 0.
struct SlipModel {
  double chi = 1.0;            ///< ICR coefficient (y_l − y_r)/C (-), in [0.5, 5]
  double icr_offset_y_m = 0;   ///< d = (y_l + y_r)/2: asymmetry of the side ICRs (m)
  double icr_x_m = 0;          ///< x_v: longitudinal position of the vehicle ICR (m)
};

/// Which sensors and models the filter uses (the comparison of issue 10 §1).
struct EkfVariant {
  bool use_slip_model = true;    ///< false: ideal differential drive (χ = 1, d = x_v = 0)
  bool use_gyro = true;          ///< fuse the gyro yaw rate
  bool estimate_bias = true;     ///< gyro bias in the state (else taken as EkfParams::initial_bias_radps)
  bool estimate_chi = false;     ///< χ in the state (needs use_slip_model and use_gyro or pose fixes)

  static EkfVariant wheels_ideal() { return {false, false, false, false}; }
  static EkfVariant wheels_gyro() { return {false, true, true, false}; }
  static EkfVariant wheels_slip() { return {true, false, false, false}; }
  static EkfVariant wheels_gyro_slip() { return {true, true, true, false}; }
  static EkfVariant wheels_gyro_slip_online() { return {true, true, true, true}; }
};

/// Constant configuration of the filter. Validate with validate(); the constructor throws on bad values.
struct EkfParams {
  double wheel_radius_m = 0.075;  ///< effective wheel radius R (m), Table 1
  double track_m = 0.24;          ///< left–right wheel distance C (m), Table 1
  /// Slip model used when variant.use_slip_model (the documented default χ before calibration).
  SlipModel slip = SlipModel{1.65, 0.0, 0.0};
  EkfVariant variant;
  /// Wheel increments: standard deviation per side proportional to the increment (rad per rad) plus a
  /// floor (rad) for the encoder's quantisation.
  double wheel_noise_rad_per_rad = 0.02;
  double wheel_noise_floor_rad = 0.01;
  /// Yaw increment from the wheels: extra standard deviation per metre of side-speed difference, for what
  /// the slip model does not capture (rad per m). The ideal model's yaw is wrong by a factor, so its noise
  /// is set large enough for the gyro to dominate.
  double wheel_yaw_noise_rad_per_m = 0.3;
  /// Yaw the wheels cannot see (sliding, being pushed, turning with locked wheels): a random walk of the
  /// heading while not standing still (rad/√s).
  double yaw_random_walk_rad_per_sqrt_s = 0.05;
  /// Sliding the wheels do not see: in a skid turn the four contacts scrub over the ground, their friction is
  /// saturated, and any side force (the downhill pull of gravity on a cross-fall, a bump) moves the body
  /// with it. The scrub is the mean slip path of the contacts at (±half_axle_base_m, ±track_m/2) in the
  /// ICR kinematics (m per step); the body position gets a random walk in the ground plane with standard
  /// deviation scrub · (slide_noise_per_scrub + slide_noise_per_scrub_per_slope · tan θ), θ the tilt from
  /// the accelerometer (0 when it is invalid). Straight rolling scrubs nothing.
  double half_axle_base_m = 0.10;               ///< a: front–rear contact offset from the centre (m)
  double slide_noise_per_scrub = 0.0;           ///< (m per m of scrub)
  double slide_noise_per_scrub_per_slope = 6;   ///< (m per m of scrub per unit tan θ)
  /// The mean of that slide: the body moves downhill (the direction of gravity in the ground plane, from the
  /// accelerometer) by slide_per_scrub_per_slope · tan θ · scrub per step (m per m of scrub per unit tan θ);
  /// with the gyro, none while it sees the body turn slower than 3 gyro_noise_radps, so that wheels pulsing
  /// back and forth under a standing body (the hill hold on a slope) slide it nowhere.
  double slide_per_scrub_per_slope = 6;
  /// With slide_saturation_per_scrub > 0 the mean slide per metre of scrub is instead
  ///   max(slide_per_scrub_per_slope · t, S · (1 − exp(−t / slide_knee_slope)) + slide_tail_per_scrub_per_slope · t),
  /// t = tan θ less the dead band, S = slide_saturation_per_scrub: a slow skid turn on a gentle slope already
  /// slides nearly as far as on a steep one (the contacts' friction is used up by the scrub; measured on the
  /// simulator: docs/estimation.md §1, *Sliding in skid turns*). 0: the linear law alone.
  double slide_saturation_per_scrub = 0.0;      ///< S (m per m of scrub), ≥ 0
  double slide_knee_slope = 0.027;              ///< (-), > 0
  double slide_tail_per_scrub_per_slope = 0.5;  ///< (m per m of scrub per unit tan θ), ≥ 0
  /// ... turned from downhill against the direction of the turn by this angle (rad): a skid turn to the
  /// left slides down and to the right of the fall line, and the other way.
  double slide_turn_angle_rad = 0.35;
  /// The tilt comes from the accelerometer low-passed with this time constant (s), so that the rover's own
  /// accelerations and vibration do not look like a slope.
  double tilt_filter_s = 1.0;
  /// > 0: the low-pass runs on the specific force turned into the (yaw-only) world frame, and only while the
  /// rover drives steadily — turning slower than this (rad/s) and its speed changing by less than
  /// tilt_steady_accel_mps2 — and the tilt used in a turn is that estimate turned back into the body. The
  /// ground's slope does not turn with the rover; what a turn adds to the accelerometer (the braking before
  /// it, the angular acceleration at an IMU off the centre of rotation) does not make a slope. 0: the
  /// body-frame low-pass of every reading.
  double tilt_steady_yaw_rate_radps = 0.0;
  double tilt_steady_accel_mps2 = 0.05;         ///< (m/s²), > 0
  /// tan θ below this counts as level, above it counts less by it (-): an accelerometer's bias and what is
  /// left of the rover's own acceleration do not make a slide on level ground.
  double tilt_deadband = 0.02;
  double gyro_noise_radps = 0.005;            ///< white noise of one gyro reading (rad/s)
  double bias_random_walk_radps_per_sqrt_s = 1e-4;  ///< bias drift (rad/s/√s)
  double initial_bias_radps = 0.0;            ///< bias at start (rad/s)
  double initial_bias_sigma_radps = 0.02;     ///< its standard deviation (rad/s)
  double chi_random_walk_per_sqrt_s = 1e-3;   ///< drift of χ when estimated (1/√s)
  double initial_chi_sigma = 0.2;             ///< standard deviation of χ at start (-)
  /// Zero-velocity detection: standing still when, for the last still_window consecutive inputs, the wheels
  /// did not turn and both wheel speeds were below still_wheel_speed_radps, and the variance of the
  /// accelerometer's magnitude over those inputs is below still_accel_variance_m2ps4.
  double still_wheel_speed_radps = 0.05;
  double still_accel_variance_m2ps4 = 0.01;
  int still_window = 10;
  /// Mahalanobis gate (χ² with 3 dof) for external pose fixes; larger innovations are rejected.
  double pose_gate_chi2 = 16.27;
};

/// Empty when p is valid, else "field: must be … (got …)" for the first bad field.
std::string validate(const EkfParams& p);

/// Result of an external pose update.
struct PoseUpdateResult {
  bool accepted = false;       ///< false: the innovation failed the gate (the state is unchanged)
  double mahalanobis2 = 0;     ///< squared Mahalanobis distance of the innovation (-)
};

/// The filter. Call predict() with each telemetry interval; the gyro update and the zero-velocity logic run
/// inside it as the variant says.
class OdometryEkf {
 public:
  static constexpr int kMaxStates = 5;
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates + 1, 1>;
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxStates + 1, kMaxStates + 1>;

  /// Throws std::invalid_argument with validate()'s message on bad parameters.
  explicit OdometryEkf(const EkfParams& params, double x_m = 0, double y_m = 0, double yaw_rad = 0);

  /// One telemetry interval: prediction from the wheels, then the gyro or zero-velocity update.
  /// Inputs with dt_s ≤ 0 or non-finite wheel values are ignored (returns false).
  bool predict(const OdometryInput& in);

  /// External pose fix (x, y, yaw) with its 3×3 covariance (m², m·rad, rad²). The yaw innovation is
  /// wrapped to [−π, π). Rejected (state unchanged) when gated out or when the covariance is not positive
  /// definite or not finite. gate_chi2 replaces EkfParams::pose_gate_chi2 for this fix when not NaN (+inf:
  /// no gate, e.g. for a loop closure the filter's own covariance is too confident to accept).
  PoseUpdateResult update_pose(double x_m, double y_m, double yaw_rad, const Eigen::Matrix3d& covariance,
                               double gate_chi2 = NAN);

  /// External position fix (x, y) with its 2×2 covariance (m²) that corrects the position alone: the gain's
  /// rows of the heading, the bias and χ are zero (a Schmidt "consider" update; the covariance follows the
  /// Joseph form for that gain), so a fix whose errors are not the filter's model of them cannot turn the
  /// heading through the position–heading correlation. Gate and rejection as update_pose (2 dof; NaN: the
  /// configured pose_gate_chi2).
  PoseUpdateResult update_position(double x_m, double y_m, const Eigen::Matrix2d& covariance, double gate_chi2);

  /// Loop closure: the pose becomes (x, y, yaw) with this covariance and its correlations with the other
  /// states are dropped (after a jump the filter's own covariance, too confident to explain it, says
  /// nothing). The heading keeps accumulating: it moves by the wrapped difference. False (state unchanged)
  /// for non-finite values or a covariance that is not positive definite.
  bool reset_pose(double x_m, double y_m, double yaw_rad, const Eigen::Matrix3d& covariance);

  double x_m() const { return x_(0); }
  double y_m() const { return x_(1); }
  double yaw_rad() const { return x_(2); }  ///< accumulates (not wrapped)
  double gyro_bias_radps() const;
  double chi() const;
  /// The ground's uphill gradient in the body frame as the slide model uses it (tan of the tilt along x and
  /// y, before the dead band); zero before the first accelerometer reading.
  Eigen::Vector2d ground_slope_B() const {
    return accel_lp_valid_ && accel_lp_.z() > 0.1 ? Eigen::Vector2d(accel_lp_.head<2>() / accel_lp_.z()) : Eigen::Vector2d::Zero();
  }
  /// True when the last input was classified as standing still (zero-velocity update applied).
  bool standing_still() const { return still_; }
  /// Number of states in use: 3 (pose) + bias + χ as the variant says.
  int state_size() const { return n_; }
  const Matrix& covariance() const { return P_; }
  /// The pose block of the covariance (x, y, yaw).
  Eigen::Matrix3d pose_covariance() const { return P_.topLeftCorner<3, 3>(); }
  const EkfParams& params() const { return params_; }

 private:
  void update_still_detector(const OdometryInput& in);
  void symmetrise();

  EkfParams params_;
  int n_ = 3;
  int bias_index_ = -1;
  int chi_index_ = -1;
  Vector x_;
  Matrix P_;
  // Zero-velocity detector: ring buffer of accelerometer magnitudes.
  std::array<double, 64> accel_norm_{};
  int accel_count_ = 0;
  int accel_head_ = 0;
  bool still_ = false;
  Eigen::Vector3d accel_lp_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_world_lp_ = Eigen::Vector3d::Zero();  ///< with tilt_steady_yaw_rate_radps > 0
  double speed_prev_mps_ = 0;
  bool accel_lp_valid_ = false;
};

}  // namespace nav
