#include "nav/odometry_ekf.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/kinematics.h"
#include "nav/navigate.h"
#include "sim/world/ground.h"
#include "sim/run/speed_loop.h"
#include "sim/vehicle/vehicle.h"
#include "synthetic.h"

namespace {

using nav::EkfParams;
using nav::EkfVariant;
using nav::OdometryEkf;
using nav::OdometryInput;
using nav_test::DriveConfig;
using nav_test::Segment;

EkfParams params_for(EkfVariant v, double chi = 1.65) {
  EkfParams p;
  p.variant = v;
  p.slip.chi = chi;
  return p;
}

// Tests that on a drive whose wheels really slip (χ = 1.65), the slip model's dead reckoning ends at least
// 3× closer to the truth than the ideal differential drive (issue 10 §1's goal), with and without the gyro.
TEST(OdometryEkf, SlipModelBeatsIdealOdometry) {
  DriveConfig c;
  const auto drive = nav_test::make_drive(nav_test::mixed_course(), c);
  ASSERT_GT(drive.distance_m, 25.0);
  const double e_ideal = nav_test::final_error_m(nav_test::run(drive, params_for(EkfVariant::wheels_ideal())),
                                                 drive.truth.back());
  const double e_slip = nav_test::final_error_m(nav_test::run(drive, params_for(EkfVariant::wheels_slip())),
                                                drive.truth.back());
  const double e_gyro = nav_test::final_error_m(nav_test::run(drive, params_for(EkfVariant::wheels_gyro())),
                                                drive.truth.back());
  const double e_gyro_slip = nav_test::final_error_m(
      nav_test::run(drive, params_for(EkfVariant::wheels_gyro_slip())), drive.truth.back());
  std::printf("final error over %.1f m: ideal %.3f m, slip %.3f m, gyro %.3f m, gyro+slip %.3f m\n",
              drive.distance_m, e_ideal, e_slip, e_gyro, e_gyro_slip);
  EXPECT_GT(e_ideal, 3.0);  // the ideal model over-turns every bend by 65 %
  EXPECT_LT(e_slip * 3, e_ideal) << "slip " << e_slip << " ideal " << e_ideal;
  EXPECT_LT(e_gyro * 3, e_ideal) << "gyro " << e_gyro << " ideal " << e_ideal;
  EXPECT_LT(e_gyro_slip * 3, e_ideal);
  EXPECT_LT(e_gyro_slip, 0.01 * drive.distance_m) << e_gyro_slip;
}

// Tests that the hill hold's pulses on a slope do not move the estimate: the sides turn back and forth a few
// counts (opposite ways, the pattern a skid turn's increments have) while the body stands and the gyro sees no
// turn. The slide model moves the body only as far as the gyro confirms the turn (found on the hillside
// mission: 2.5 m of estimated downhill slide in 500 s of HOLD on a 0.35 rad flank, the rover standing).
TEST(OdometryEkf, HillHoldPulsesOnASlopeDoNotSlideTheEstimate) {
  OdometryEkf ekf(params_for(EkfVariant::wheels_gyro_slip()), 2.0, 3.0, 0.5);
  const double count_rad = 2 * M_PI / 180;
  const double tilt = 0.35, g = 9.80665;
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0, 1);
  for (int k = 0; k < 20 * 600; ++k) {
    OdometryInput in;
    in.dt_s = 0.05;
    const double sgn = (k / 3) % 2 ? 1.0 : -1.0;  // three ticks one way, three the other
    in.wheel_delta_rad = {sgn * 2 * count_rad, -sgn * 2 * count_rad};
    in.wheel_speed_radps = {in.wheel_delta_rad[0] / in.dt_s, in.wheel_delta_rad[1] / in.dt_s};
    in.gyro_z_radps = 0.003 * n01(rng);
    // Nose up the fall line's 0.35 rad, shaking from the pulses.
    in.accel_mps2 = {g * std::sin(tilt) + 0.1 * n01(rng), 0.1 * n01(rng), g * std::cos(tilt) + 0.1 * n01(rng)};
    ekf.predict(in);
  }
  EXPECT_LT(std::hypot(ekf.x_m() - 2.0, ekf.y_m() - 3.0), 0.05) << ekf.x_m() << ", " << ekf.y_m();
}

// Tests that with tilt_steady_yaw_rate_radps the slope estimate is the ground's, not the turn's: the rover
// stands nose up a 2 % grade, drives up it, brakes and turns a quarter left on the spot while the accelerometer
// sees what a turn adds (the braking before it, ±0.6 m/s² of angular acceleration at an IMU off the centre); afterwards the uphill
// gradient lies to its right (−y in the body) at 0.02. The body-frame low-pass of every reading (the old
// filter) is thrown off by the turn's accelerations instead.
TEST(OdometryEkf, TheSlopeEstimateTurnsWithTheHeadingAndIgnoresTheTurnsAccelerations) {
  const double g = 9.80665, grade = 0.02, count_rad = 2 * M_PI / 180;
  for (const bool world : {true, false}) {
    EkfParams p = params_for(EkfVariant::wheels_gyro_slip());
    p.tilt_steady_yaw_rate_radps = world ? 0.15 : 0.0;
    OdometryEkf ekf(p);
    double yaw = 0, worst_level_error = 0;
    const auto step = [&](double wl, double wr, double omega, const Eigen::Vector2d& extra_B) {
      OdometryInput in;
      in.dt_s = 0.05;
      in.wheel_delta_rad = {std::round(wl * in.dt_s / count_rad) * count_rad, std::round(wr * in.dt_s / count_rad) * count_rad};
      in.wheel_speed_radps = {wl, wr};
      in.gyro_z_radps = omega;
      yaw += omega * in.dt_s;
      // Gravity's share in the body frame: uphill is world +x.
      const Eigen::Vector2d up_B(std::cos(yaw) * grade * g, -std::sin(yaw) * grade * g);
      in.accel_mps2 = {up_B.x() + extra_B.x(), up_B.y() + extra_B.y(), g};
      ekf.predict(in);
      const Eigen::Vector2d want(std::cos(yaw) * grade, -std::sin(yaw) * grade);
      worst_level_error = std::max(worst_level_error, (ekf.ground_slope_B() - want).norm());
    };
    for (int k = 0; k < 100; ++k) step(0, 0, 0, Eigen::Vector2d::Zero());            // 5 s standing
    for (int k = 0; k < 40; ++k) step(5, 5, 0, Eigen::Vector2d::Zero());             // 2 s straight up the grade
    for (int k = 0; k < 10; ++k) step(5 - 0.5 * (k + 1), 5 - 0.5 * (k + 1), 0, Eigen::Vector2d(-0.8, 0));  // braking
    const double omega = 0.6;
    const int turn_steps = int(std::lround(M_PI / 2 / omega / 0.05));
    for (int k = 0; k < turn_steps; ++k) {
      const double spike = (k % 4 < 2 ? 0.6 : -0.6);
      step(-2.5, 2.5, omega, Eigen::Vector2d(spike, -spike));
    }
    for (int k = 0; k < 5; ++k) step(0, 0, 0, Eigen::Vector2d::Zero());
    const Eigen::Vector2d s = ekf.ground_slope_B();
    if (world) {
      EXPECT_NEAR(s.x(), std::cos(yaw) * grade, 0.002) << s.transpose();
      EXPECT_NEAR(s.y(), -std::sin(yaw) * grade, 0.002) << s.transpose();
      EXPECT_LT(worst_level_error, 0.004);
    } else {
      EXPECT_GT(worst_level_error, 0.01);
    }
  }
}

// Tests that reset_pose puts the pose where the loop closure says with its covariance, drops the pose's
// correlations with the other states, keeps the heading accumulating, and refuses bad input unchanged.
TEST(OdometryEkf, ResetPoseForALoopClosure) {
  OdometryEkf ekf(params_for(EkfVariant::wheels_gyro_slip_online()), 0, 0, 6.2);
  const auto drive = nav_test::make_drive(nav_test::mixed_course(), DriveConfig{});
  for (size_t k = 0; k < 400 && k < drive.inputs.size(); ++k) ekf.predict(drive.inputs[k]);
  const double yaw0 = ekf.yaw_rad();
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.02, 0.001).asDiagonal();
  ASSERT_TRUE(ekf.reset_pose(1.5, -2.0, yaw0 + 0.1 - 2 * M_PI, cov));
  EXPECT_DOUBLE_EQ(ekf.x_m(), 1.5);
  EXPECT_DOUBLE_EQ(ekf.y_m(), -2.0);
  EXPECT_NEAR(ekf.yaw_rad(), yaw0 + 0.1, 1e-12);  // by the wrapped difference
  EXPECT_TRUE(ekf.pose_covariance().isApprox(cov));
  EXPECT_EQ(ekf.covariance().block(0, 3, 3, ekf.state_size() - 3).norm(), 0.0);
  Eigen::Matrix3d bad = cov;
  bad(0, 0) = -1;
  EXPECT_FALSE(ekf.reset_pose(0, 0, 0, bad));
  EXPECT_FALSE(ekf.reset_pose(NAN, 0, 0, cov));
  EXPECT_DOUBLE_EQ(ekf.x_m(), 1.5);
  // The filter goes on from there.
  for (size_t k = 400; k < 600 && k < drive.inputs.size(); ++k) ekf.predict(drive.inputs[k]);
  EXPECT_TRUE(std::isfinite(ekf.x_m()) && ekf.covariance().allFinite());
}

// Tests that a wrong χ (the ideal 1) is worse than the right one in the same filter: the slip model is what
// brings the improvement, not the code path.
TEST(OdometryEkf, WrongChiInTheSlipModelIsWorse) {
  const auto drive = nav_test::make_drive(nav_test::mixed_course(), DriveConfig{});
  const double e_right = nav_test::final_error_m(
      nav_test::run(drive, params_for(EkfVariant::wheels_slip(), 1.65)), drive.truth.back());
  const double e_wrong = nav_test::final_error_m(
      nav_test::run(drive, params_for(EkfVariant::wheels_slip(), 1.3)), drive.truth.back());
  EXPECT_LT(e_right * 2, e_wrong);
}

// Tests that a gyro bias of 0.02 rad/s is learnt while the rover stands (to 1 mrad/s within 5 s), that the
// heading does not drift meanwhile, and that the bias variance shrinks.
TEST(OdometryEkf, BiasConvergesWhileStanding) {
  DriveConfig c;
  c.gyro_bias_radps = 0.02;
  const auto drive = nav_test::make_drive({{5.0, 0, 0}}, c);
  EkfParams p = params_for(EkfVariant::wheels_gyro_slip());
  OdometryEkf ekf(p);
  const double var0 = ekf.covariance()(3, 3);
  double yaw_before_detection = 0, yaw_max_after = 0;
  bool detected = false;
  for (const auto& in : drive.inputs) {
    ekf.predict(in);
    detected = detected || ekf.standing_still();
    if (!detected) yaw_before_detection = ekf.yaw_rad();
    if (detected) yaw_max_after = std::max(yaw_max_after, std::abs(ekf.yaw_rad()));
  }
  EXPECT_TRUE(ekf.standing_still());
  EXPECT_NEAR(ekf.gyro_bias_radps(), 0.02, 1e-3);
  EXPECT_LT(ekf.covariance()(3, 3), 0.01 * var0);
  // Before the detector's window is full (0.5 s) the bias turns the heading (by about bias × 0.45 s); once
  // still, the learnt bias explains that drift through their correlation and the heading goes back to
  // within a quarter of it, and stays there.
  EXPECT_GT(yaw_before_detection, 0.5 * 0.02 * 0.45);
  EXPECT_LT(yaw_max_after, 0.25 * 0.02 * 0.5);
}

// Tests that with the accelerometer vibrating (variance above the threshold) stopped wheels are not taken
// as standing still: the rover may be turning without its wheels (sliding, pushed), so the gyro's reading
// is allowed to turn the heading instead of being taken as bias alone.
TEST(OdometryEkf, VibrationPreventsTheStillDetection) {
  DriveConfig c;
  c.gyro_bias_radps = 0.0;
  c.accel_noise_mps2 = 0.5;  // machinery shaking the chassis
  auto drive = nav_test::make_drive({{5.0, 0, 0}}, c);
  for (auto& in : drive.inputs) in.gyro_z_radps += 0.2;  // turned on the spot, wheels locked
  OdometryEkf ekf(params_for(EkfVariant::wheels_gyro_slip()));
  for (const auto& in : drive.inputs) ekf.predict(in);
  EXPECT_FALSE(ekf.standing_still());
  EXPECT_GT(ekf.yaw_rad(), 0.5 * 0.2 * 5.0);
  // The same readings on a quiet chassis: still, and the heading holds.
  c.accel_noise_mps2 = 0.02;
  auto quiet = nav_test::make_drive({{5.0, 0, 0}}, c);
  for (auto& in : quiet.inputs) in.gyro_z_radps += 0.02;
  OdometryEkf q(params_for(EkfVariant::wheels_gyro_slip()));
  for (const auto& in : quiet.inputs) q.predict(in);
  EXPECT_TRUE(q.standing_still());
  EXPECT_LT(std::abs(q.yaw_rad()), 0.02 * 0.5);
}

// Tests that a bias learnt at the start keeps the heading of a long drive: with the bias learnt, the final
// heading error is far below bias × time.
TEST(OdometryEkf, LearntBiasKeepsTheHeading) {
  DriveConfig c;
  c.gyro_bias_radps = 0.02;
  auto segs = nav_test::mixed_course();
  segs.front().duration_s = 4.0;
  const auto drive = nav_test::make_drive(segs, c);
  const double t_total = drive.inputs.size() * c.telemetry_period_s;
  EkfParams with = params_for(EkfVariant::wheels_gyro_slip());
  with.wheel_yaw_noise_rad_per_m = 3.0;  // trust the gyro's heading, so the bias shows
  EkfParams without = with;
  without.variant.estimate_bias = false;
  const auto a = nav_test::run(drive, with);
  const auto b = nav_test::run(drive, without);
  const double yaw_true = drive.truth.back().yaw_rad;
  EXPECT_LT(std::abs(a.yaw_rad() - yaw_true), 0.05);
  EXPECT_GT(std::abs(b.yaw_rad() - yaw_true), 0.3 * 0.02 * t_total);
}

// Tests that χ estimated online from the gyro converges from the ideal-ish 1.3 to the true 1.65.
TEST(OdometryEkf, OnlineChiConverges) {
  DriveConfig c;
  const auto drive = nav_test::make_drive(nav_test::mixed_course(), c);
  EkfParams p = params_for(EkfVariant::wheels_gyro_slip_online(), 1.3);
  const auto ekf = nav_test::run(drive, p);
  EXPECT_NEAR(ekf.chi(), 1.65, 0.05);
}

// Tests that an external pose fix pulls the estimate to it and shrinks the pose covariance, and that a fix
// far outside the gate is refused without changing the state.
TEST(OdometryEkf, PoseUpdateCorrectsAndGates) {
  const auto drive = nav_test::make_drive(nav_test::mixed_course(), DriveConfig{});
  OdometryEkf ekf = nav_test::run(drive, params_for(EkfVariant::wheels_gyro_slip()));
  const auto& t = drive.truth.back();
  const double e0 = nav_test::final_error_m(ekf, t);
  const double tr0 = ekf.pose_covariance().trace();
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  R.diagonal() << 0.01 * 0.01, 0.01 * 0.01, 0.005 * 0.005;
  const auto res = ekf.update_pose(t.x_m, t.y_m, t.yaw_rad + 2 * M_PI, R);  // a yaw 2π off is the same heading
  EXPECT_TRUE(res.accepted);
  EXPECT_LT(nav_test::final_error_m(ekf, t), 0.3 * e0 + 0.02);
  EXPECT_LT(ekf.pose_covariance().trace(), tr0);
  EXPECT_NEAR(std::remainder(ekf.yaw_rad() - t.yaw_rad, 2 * M_PI), 0.0, 0.02);
  const double x_before = ekf.x_m();
  const auto bad = ekf.update_pose(t.x_m + 50, t.y_m, t.yaw_rad, R);
  EXPECT_FALSE(bad.accepted);
  EXPECT_GT(bad.mahalanobis2, 1000);
  EXPECT_EQ(ekf.x_m(), x_before);
  // A per-fix gate replaces the configured one: the same fix refused at the default passes with a gate above
  // its Mahalanobis distance, and a tighter one refuses a fix the default accepts.
  const auto loose = ekf.update_pose(t.x_m + 50, t.y_m, t.yaw_rad, R, 2 * bad.mahalanobis2);
  EXPECT_TRUE(loose.accepted);
  EXPECT_GT(ekf.x_m(), x_before + 20);  // P and R are both about 1 cm: it moves about half-way
  const double x_loose = ekf.x_m();
  EXPECT_FALSE(ekf.update_pose(ekf.x_m() + 0.02, ekf.y_m(), ekf.yaw_rad(), R, 1e-9).accepted);
  EXPECT_EQ(ekf.x_m(), x_loose);
  Eigen::Matrix3d not_pd = Eigen::Matrix3d::Zero();
  EXPECT_FALSE(ekf.update_pose(t.x_m, t.y_m, t.yaw_rad, not_pd).accepted);
}

// Tests that the ideal variant reproduces the firmware's differential-drive arc exactly: a spin of the
// right wheel by 1 rad turns R/C rad.
TEST(OdometryEkf, IdealVariantIsDifferentialDrive) {
  OdometryEkf ekf(params_for(EkfVariant::wheels_ideal()));
  OdometryInput in;
  in.dt_s = 0.05;
  in.wheel_delta_rad = {0.0, 1.0};
  in.wheel_speed_radps = {0, 20};
  ASSERT_TRUE(ekf.predict(in));
  const double dpsi = 0.075 / 0.24;
  EXPECT_NEAR(ekf.yaw_rad(), dpsi, 1e-12);
  const double ds = 0.075 * 0.5;
  EXPECT_NEAR(ekf.x_m(), ds * std::sin(dpsi) / dpsi, 1e-12);
  EXPECT_NEAR(ekf.y_m(), ds * (1 - std::cos(dpsi)) / dpsi, 1e-12);
}

// Tests the conversion from two Telemetry frames: wrapping time and counts, scales, missing IMU values.
TEST(OdometryEkf, InputFromTelemetry) {
  core::proto::Telemetry a{}, b{};
  a.time_ms = 0xFFFFFFF0u;
  b.time_ms = 0x00000022u;  // 50 ms later, across the wrap
  a.encoder_counts[0] = 2147483640;
  b.encoder_counts[0] = -2147483646;  // +10 counts across the int32 wrap
  a.encoder_counts[1] = 100;
  b.encoder_counts[1] = 91;
  b.wheel_speed_crad_s[0] = 350;
  b.wheel_speed_crad_s[1] = -310;
  b.gyro_z_mrad_s = -125;
  b.accel_mm_s2[0] = 120;
  b.accel_mm_s2[1] = core::proto::kNotAvailableI16;
  b.accel_mm_s2[2] = 9807;
  const OdometryInput in = nav::odometry_input_from_telemetry(a, b, 180);
  EXPECT_DOUBLE_EQ(in.dt_s, 0.05);
  EXPECT_NEAR(in.wheel_delta_rad[0], 10 * 2 * M_PI / 180, 1e-12);
  EXPECT_NEAR(in.wheel_delta_rad[1], -9 * 2 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(in.wheel_speed_radps[0], 3.5);
  EXPECT_DOUBLE_EQ(in.wheel_speed_radps[1], -3.1);
  EXPECT_DOUBLE_EQ(in.gyro_z_radps, -0.125);
  EXPECT_DOUBLE_EQ(in.accel_mps2[0], 0.12);
  EXPECT_TRUE(std::isnan(in.accel_mps2[1]));
  b.gyro_z_mrad_s = core::proto::kNotAvailableI16;
  EXPECT_TRUE(std::isnan(nav::odometry_input_from_telemetry(a, b, 180).gyro_z_radps));
  EXPECT_THROW(nav::odometry_input_from_telemetry(a, b, 0), std::invalid_argument);
}

// Tests that bad inputs are ignored and bad parameters are refused naming the field and its range.
TEST(OdometryEkf, RejectsBadInputsAndParameters) {
  OdometryEkf ekf(EkfParams{});
  OdometryInput in;
  in.dt_s = 0;
  EXPECT_FALSE(ekf.predict(in));
  in.dt_s = 0.05;
  in.wheel_delta_rad = {NAN, 0};
  EXPECT_FALSE(ekf.predict(in));
  EkfParams p;
  p.slip.chi = NAN;
  EXPECT_EQ(nav::validate(p), "slip.chi: must be a number in [0.5, 5] (got nan)");
  p = EkfParams{};
  p.track_m = -1;
  EXPECT_THROW(OdometryEkf{p}, std::invalid_argument);
  p = EkfParams{};
  p.variant = EkfVariant::wheels_ideal();
  p.variant.estimate_chi = true;
  EXPECT_FALSE(nav::validate(p).empty());
}

bool positive_definite(const OdometryEkf::Matrix& P) {
  if (!P.allFinite()) return false;
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1 + P.cwiseAbs().maxCoeff())) return false;
  Eigen::LLT<Eigen::MatrixXd> llt{Eigen::MatrixXd(P)};
  return llt.info() == Eigen::Success;
}

// Tests that the covariance stays symmetric positive definite for every variant under random wheel
// increments, gyro readings (some missing), standing periods and pose fixes.
RC_GTEST_PROP(OdometryEkfProperty, CovarianceStaysPositiveDefinite, ()) {
  const int variant = *rc::gen::inRange(0, 5);
  const EkfVariant variants[] = {EkfVariant::wheels_ideal(), EkfVariant::wheels_gyro(), EkfVariant::wheels_slip(),
                                 EkfVariant::wheels_gyro_slip(), EkfVariant::wheels_gyro_slip_online()};
  EkfParams p;
  p.variant = variants[variant];
  OdometryEkf ekf(p);
  const int steps = *rc::gen::inRange(1, 400);
  for (int k = 0; k < steps; ++k) {
    OdometryInput in;
    in.dt_s = *rc::gen::inRange(1, 200) * 1e-3;
    const bool stand = *rc::gen::inRange(0, 4) == 0;
    for (int s = 0; s < 2; ++s) {
      const double w = stand ? 0.0 : *rc::gen::inRange(-2000, 2000) * 0.01;
      in.wheel_speed_radps[static_cast<size_t>(s)] = w;
      in.wheel_delta_rad[static_cast<size_t>(s)] = w * in.dt_s;
    }
    in.gyro_z_radps = *rc::gen::inRange(0, 10) == 0 ? NAN : *rc::gen::inRange(-3000, 3000) * 1e-3;
    in.accel_mps2 = {0.0, 0.0, 9.8 + *rc::gen::inRange(-10, 10) * 1e-3};
    ekf.predict(in);
    if (*rc::gen::inRange(0, 20) == 0) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      R.diagonal() << 1e-4, 1e-4, 1e-5;
      ekf.update_pose(ekf.x_m() + *rc::gen::inRange(-100, 100) * 1e-3, ekf.y_m(), ekf.yaw_rad(), R);
    }
    RC_ASSERT(positive_definite(ekf.covariance()));
  }
  RC_ASSERT(std::isfinite(ekf.x_m()) && std::isfinite(ekf.yaw_rad()));
}

}  // namespace

// --- The odometry EKF on the physics simulator's skid-steer vehicle (sim::Vehicle with its per-side speed
// loops on isotropic ground, μ = 0.8): the slip is whatever the contact model gives — χ varies with speed
// and curvature (docs/vehicle-model.md §6) — not the filter's own model. The companion code (nav/) sees
// only what the robot would send: quantised encoder angles, a noisy biased gyro and the accelerometer.
namespace {

struct Leg {
  double duration_s, left_radps, right_radps;
};

struct Result {
  double ideal_m, gyro_m, slip_m, gyro_slip_m, online_m, online_chi, distance_m;
};

struct DeadReckoning {
  std::vector<double> final_error_m;  ///< per filter, against the truth
  std::vector<double> chi;            ///< per filter
  double distance_m = 0;
};

// Drives the simulated vehicle on `ground` through the legs and runs one OdometryEkf per parameter set on what
// the robot would send (20 Hz).
DeadReckoning dead_reckon(const sim::Ground& ground, const std::vector<Leg>& legs, unsigned seed,
                          const std::vector<nav::EkfParams>& filters) {
  sim::Vehicle v(sim::VehicleParams{}, ground);
  sim::SpeedLoop loop;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  const double cpr = 180, rad_per_count = 2 * M_PI / cpr, bias = 0.01;
  std::vector<nav::OdometryEkf> ekfs;
  for (const auto& p : filters) ekfs.emplace_back(p);
  long prev[2] = {0, 0};
  DeadReckoning out;
  int ms = 0;
  for (const Leg& leg : legs) {
    const int steps = static_cast<int>(std::lround(leg.duration_s / 1e-3));
    for (int k = 0; k < steps; ++k, ++ms) {
      v.step(loop.update(sim::side_setpoints(leg.left_radps, leg.right_radps), v.state(), 1e-3));
      out.distance_m += std::hypot(v.state().vx_mps, v.state().vy_mps) * 1e-3;
      if (ms % 50 != 49) continue;
      const auto& s = v.state();
      nav::OdometryInput in;
      in.dt_s = 0.05;
      // The side's encoder as the simulator's controller sees it: the mean of its two wheels.
      const double ang[2] = {0.5 * (s.wheel_angle_rad[core::kFrontLeft] + s.wheel_angle_rad[core::kRearLeft]),
                             0.5 * (s.wheel_angle_rad[core::kFrontRight] + s.wheel_angle_rad[core::kRearRight])};
      for (int j = 0; j < 2; ++j) {
        const long c = std::lround(std::floor(ang[j] / rad_per_count));
        in.wheel_delta_rad[static_cast<size_t>(j)] = (c - prev[j]) * rad_per_count;
        prev[j] = c;
      }
      in.wheel_speed_radps = {0.5 * (s.wheel_speed_radps[core::kFrontLeft] + s.wheel_speed_radps[core::kRearLeft]),
                              0.5 * (s.wheel_speed_radps[core::kFrontRight] + s.wheel_speed_radps[core::kRearRight])};
      in.gyro_z_radps = s.omega_radps + bias + 0.003 * n01(rng);
      for (int j = 0; j < 3; ++j) in.accel_mps2[static_cast<size_t>(j)] = s.specific_force_B_mps2[static_cast<size_t>(j)] + 0.02 * n01(rng);
      for (auto& e : ekfs) e.predict(in);
    }
  }
  const auto& s = v.state();
  for (const auto& e : ekfs) {
    out.final_error_m.push_back(std::hypot(e.x_m() - s.x_m, e.y_m() - s.y_m));
    out.chi.push_back(e.chi());
  }
  return out;
}

Result drive(const std::vector<Leg>& legs, unsigned seed) {
  const sim::PlaneGround ground(0.8, 0.02);
  nav::EkfParams base;
  const auto with = [&](EkfVariant variant, double chi) {
    auto p = base;
    p.variant = variant;
    p.slip.chi = chi;
    return p;
  };
  const DeadReckoning d = dead_reckon(ground, legs, seed,
                                      {with(EkfVariant::wheels_ideal(), base.slip.chi), with(EkfVariant::wheels_gyro(), base.slip.chi),
                                       with(EkfVariant::wheels_slip(), base.slip.chi), with(EkfVariant::wheels_gyro_slip(), base.slip.chi),
                                       with(EkfVariant::wheels_gyro_slip_online(), 1.3)});  // online: a poor start, learnt from the gyro
  return Result{d.final_error_m[0], d.final_error_m[1], d.final_error_m[2], d.final_error_m[3], d.final_error_m[4], d.chi[4], d.distance_m};
}

// Tests that on the simulated vehicle a drive with arcs and spins both ways (about 30 m) ends at least 3×
// closer to the truth with the slip model (documented default χ = 1.65) than with ideal differential-drive
// odometry, and that the gyro (its 0.01 rad/s bias learnt in the first 2 s) does as well.
TEST(OdometryOnVehicle, SlipModelBeatsIdealOdometryOnTheSimulator) {
  std::vector<Leg> legs{{2.0, 0, 0}};
  for (int lap = 0; lap < 2; ++lap) {
    legs.push_back({6.0, 8, 8});
    legs.push_back({3.0, 6, 10});
    legs.push_back({4.0, 8, 8});
    legs.push_back({2.0, -5, 5});
    legs.push_back({5.0, 8, 8});
    legs.push_back({3.0, 10, 6});
    legs.push_back({3.0, 8, 8});
    legs.push_back({1.5, 5, -5});
  }
  legs.push_back({2.0, 0, 0});
  const Result r = drive(legs, 5);
  std::printf("simulator, %.1f m: final error ideal %.3f m, +gyro %.3f m, slip model %.3f m, gyro + slip %.3f m, "
              "online chi (from 1.3) %.3f m, chi %.3f\n",
              r.distance_m, r.ideal_m, r.gyro_m, r.slip_m, r.gyro_slip_m, r.online_m, r.online_chi);
  EXPECT_GT(r.distance_m, 25);
  EXPECT_LT(3 * r.slip_m, r.ideal_m);
  EXPECT_LT(3 * r.gyro_m, r.ideal_m);
  EXPECT_LT(3 * r.gyro_slip_m, r.ideal_m);
  EXPECT_LT(3 * r.online_m, r.ideal_m);
  EXPECT_GT(r.online_chi, 1.55);  // the simulated robot's χ is 1.50–1.69 over these turns
  EXPECT_LT(r.online_chi, 1.75);
}

// Tests the slide law of skid turns on a gentle slope (docs/estimation.md §1, *Sliding in skid turns*): on a
// 2 % grade (μ 0.7, the mine drift's), eight slow turns on the spot, alternately left and right (about
// 0.75 rad/s, the mission's; 4 s each), with short drives between them. The turns slide the rover down the
// grade, which the wheels do not see: 0.58 m in all without a slide model. The navigation's filter (the
// saturating law, the tilt from steady driving) ends at most half as far from the truth as the linear law with
// the body-frame tilt it replaced (measured: 0.006 and 0.017 m against 0.32 m for seeds 2 and 3).
TEST(OdometryOnVehicle, TurnsOnTheSpotOnAGentleSlopeSlideAsTheSaturatingLawSays) {
  const sim::PlaneGround ground(0.7, 0.03, 0.02, 0.0);
  std::vector<Leg> legs{{3.0, 0, 0}};
  for (int k = 0; k < 8; ++k) {
    legs.push_back({4.0, k % 2 ? 2.5 : -2.5, k % 2 ? -2.5 : 2.5});  // a turn on the spot, left then right
    legs.push_back({0.5, 0, 0});
    legs.push_back({2.0, 5, 5});
    legs.push_back({0.5, 0, 0});
  }
  legs.push_back({2.0, 0, 0});
  nav::EkfParams now = nav::navigate_defaults().ekf;
  nav::EkfParams before = now;
  before.slide_saturation_per_scrub = 0;
  before.slide_turn_angle_rad = 0.35;
  before.tilt_steady_yaw_rate_radps = 0;
  before.tilt_deadband = 0.005;
  nav::EkfParams none = now;
  none.slide_saturation_per_scrub = 0;
  none.slide_per_scrub_per_slope = 0;
  for (unsigned seed : {2u, 3u}) {
    const DeadReckoning d = dead_reckon(ground, legs, seed, {now, before, none});
    std::printf("2 %% grade, %.1f m: final error saturating law %.3f m, linear law %.3f m, no slide %.3f m\n", d.distance_m,
                d.final_error_m[0], d.final_error_m[1], d.final_error_m[2]);
    EXPECT_LT(2 * d.final_error_m[0], d.final_error_m[1]) << seed;
    EXPECT_LT(2 * d.final_error_m[0], d.final_error_m[2]) << seed;
  }
}

}  // namespace
