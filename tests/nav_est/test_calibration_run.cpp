#include "nav/calibration_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/kinematics.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

// A plane scenario with the scanner on, the companion's PID gains, and `extra` TOML appended.
sim::Scenario plane(const std::string& extra) {
  return sim::load_scenario_text("[scenario]\nname = \"cal\"\nduration_s = 1\nseed = 3\n[controller]\nsend_gains = true\n"
                                 "[terrain]\ntype = \"plane\"\nfriction_coeff = 0.8\n[sensors.scanner]\nenabled = true\n" +
                                     extra,
                                 "cal.toml");
}

// What the test measures of one run from the simulator's truth, independently of the companion.
struct Measured {
  nav::CalibrationRunResult result;
  double chi_truth = NAN;        // Σu² / Σu·Δψ over the physics steps whose gyro the fit uses
  double max_from_start_m = 0;   // farthest the chassis centre got from the start
  double moved_m = 0;            // path length
  int collisions = 0;
};

Measured drive(const sim::Scenario& sc, nav::CalibrationRunParams params = {}) {
  sim::CoreLoopController ctl(sim::core_loop_params(sc));
  params.send_gains = sc.controller.send_gains;
  params.kp = sc.speed_loop.pid.gains.kp;
  params.ki = sc.speed_loop.pid.gains.ki;
  params.kd = sc.speed_loop.pid.gains.kd;
  const companion::RobotConfig robot = sim::robot_config(sc);
  nav::CalibrationCompanion comp(params, robot);
  sim::Simulation s(sc, sc.seed, &ctl, &comp);
  Measured out;
  const auto side = [](const sim::VehicleState& v, int a, int b) {
    return 0.5 * (v.wheel_angle_rad[static_cast<size_t>(a)] + v.wheel_angle_rad[static_cast<size_t>(b)]);
  };
  double su2 = 0, supsi = 0;
  sim::VehicleState prev = s.vehicle().state();
  const double x0 = prev.x_m, y0 = prev.y_m;
  for (int k = 0; k < 200000 && !comp.finished(); ++k) {
    s.step(nullptr);
    const sim::VehicleState& v = s.vehicle().state();
    const double u = robot.wheel_radius_m *
                     ((side(v, core::kFrontRight, core::kRearRight) - side(prev, core::kFrontRight, core::kRearRight)) -
                      (side(v, core::kFrontLeft, core::kRearLeft) - side(prev, core::kFrontLeft, core::kRearLeft))) /
                     robot.track_m;
    if (comp.gyro_in_fit()) {
      su2 += u * u;
      supsi += u * (v.yaw_rad - prev.yaw_rad);
    }
    out.max_from_start_m = std::fmax(out.max_from_start_m, std::hypot(v.x_m - x0, v.y_m - y0));
    out.moved_m += std::hypot(v.x_m - prev.x_m, v.y_m - prev.y_m);
    prev = v;
  }
  out.result = comp.result();
  out.chi_truth = su2 / supsi;
  out.collisions = s.summary().collisions;
  return out;
}

// Tests that the calibration companion, driving the in-process core controller over the serial protocol,
// recovers the χ the simulator's skid-steer physics gives over the same pattern (measured here from the
// truth: the yaw increments against the ideal ones of the true wheel angles) within 0.5 %, and a 0.02 rad/s
// gyro bias injected through sensors.imu.gyro_bias_z_radps within 0.5 mrad/s, with 1-σ figures that cover
// the bias error at 3 σ; the pattern stays within 2 m of the start and touches nothing.
TEST(CalibrationRun, RecoversTheSimulatorsChiAndAnInjectedGyroBias) {
  for (const double bias : {0.0, 0.02}) {
    const Measured r = drive(plane("[sensors.imu]\ngyro_bias_z_radps = " + std::to_string(bias) + "\n"));
    ASSERT_EQ(r.result.status, nav::CalibrationStatus::kDone) << r.result.message;
    const nav::Calibration& c = r.result.calibration;
    std::printf("bias %.3f: chi %.4f ± %.4f (truth %.4f), bias %.5f ± %.5f rad/s, rms %.5f rad/s, %.1f s, %.2f m from "
                "the start at most, %.1f m driven\n",
                bias, c.chi, c.chi_sigma, r.chi_truth, c.gyro_bias_radps, c.gyro_bias_sigma_radps, c.rms_residual_radps,
                r.result.pattern_end_s - r.result.pattern_start_s, r.max_from_start_m, r.moved_m);
    EXPECT_GT(r.chi_truth, 1.5);  // the physics does slip: the truth is not the ideal 1
    EXPECT_NEAR(c.chi, r.chi_truth, 0.005 * r.chi_truth);
    EXPECT_NEAR(c.gyro_bias_radps, bias, 5e-4);
    EXPECT_LT(std::abs(c.gyro_bias_radps - bias), 3 * c.gyro_bias_sigma_radps + 1e-4);
    EXPECT_LT(r.max_from_start_m, 2.0);
    EXPECT_EQ(r.collisions, 0);
    EXPECT_NEAR(r.result.standing_bias_radps, bias, 5e-4);
  }
}

// Tests that something inside the area the pattern would sweep stops it before it moves: a box 0.5 m to
// the left is found by the initial scan (the blocking point on the box's near face, so the scan points are
// placed on the correct side), the status says so and the rover has not moved. A wall 1.8 m to the right,
// outside the area, does not stop it, and its points land at y ≈ −1.8 m (the nearest of them: the ranger's
// noise is 8 cm at that range).
TEST(CalibrationRun, RefusesToDriveWhenTheScanShowsSomethingInTheWay) {
  const Measured blocked = drive(plane("[[obstacle]]\nkind = \"polygon\"\npoints = [[-0.2, 0.5], [0.4, 0.5], [0.4, 0.9], [-0.2, 0.9]]\n"));
  EXPECT_EQ(blocked.result.status, nav::CalibrationStatus::kAreaBlocked) << blocked.result.message;
  EXPECT_LT(blocked.moved_m, 0.01);
  EXPECT_GT(blocked.result.scan_points, 5u);
  EXPECT_NEAR(blocked.result.blocking_point_W.y(), 0.5, 0.08) << blocked.result.message;
  EXPECT_NE(blocked.result.message.find("nothing moved"), std::string::npos);

  const Measured clear = drive(plane("[[obstacle]]\nkind = \"wall\"\npoints = [[-3.0, -1.8], [3.0, -1.8]]\n"));
  ASSERT_EQ(clear.result.status, nav::CalibrationStatus::kDone) << clear.result.message;
  EXPECT_NEAR(clear.result.nearest_point_m, 1.8, 0.25);
  EXPECT_EQ(clear.collisions, 0);
}

// Tests the check while moving: told (wrongly) that χ is at most 1.05, the area check allows a wall the
// real arcs reach (χ ≈ 1.68 makes them wider); the per-command safety check then stops the rover before it
// touches the wall — as soon as the rover could not stop before it at full speed (a twist the check would
// slow), with time to spare: stopping only once the point was reached (0.00 s), the truth came within 4 mm of
// the wall, and touched it under the firmware's 8 A bridge current limit.
TEST(CalibrationRun, TheSafetyCheckStopsAPatternThatWouldTouchSomething) {
  nav::CalibrationRunParams p;
  p.chi_min = 1.0;
  p.chi_max = 1.05;
  p.clearance_m = 0.0;
  p.drift_allowance_m = 0.0;
  // The big left arc with χ 1.05 ends near (0.40, 0.40); with χ 1.68, near (0.7, 0.7).
  const Measured r = drive(plane("[[obstacle]]\nkind = \"wall\"\npoints = [[1.05, -3.0], [1.05, 3.0]]\n"), p);
  EXPECT_EQ(r.result.status, nav::CalibrationStatus::kStopped) << r.result.message;
  std::printf("%s: %s (phase %d)\n", nav::to_string(r.result.status), r.result.message.c_str(), r.result.blocking_phase);
  EXPECT_GT(r.moved_m, 1.0);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.result.message.find("reached in 0.00 s"), std::string::npos) << "stopped ahead of the point";
}

// Tests that without a scanner the companion does not move: it cannot check the area.
TEST(CalibrationRun, WithoutAScanItDoesNotMove) {
  sim::Scenario sc = plane("");
  sc.sensors.scanner_enabled = false;
  nav::CalibrationRunParams p;
  p.scan_wait_max_s = 12;
  const Measured r = drive(sc, p);
  EXPECT_EQ(r.result.status, nav::CalibrationStatus::kNoScan) << r.result.message;
  EXPECT_LT(r.moved_m, 0.01);
}

// Tests the default pattern: it begins standing, turns at least π each way (what the fit needs) and comes
// back to the start heading; bad parameters are refused.
TEST(CalibrationRun, DefaultPatternAndParameterChecks) {
  const companion::RobotConfig robot{0.075, 0.24, 180, 5.0, 1023};
  const auto pat = nav::default_calibration_pattern(robot);
  ASSERT_FALSE(pat.empty());
  EXPECT_EQ(pat.front().kind, nav::CalibrationPhase::Kind::kStill);
  double heading = 0, left = 0, right = 0;
  for (const auto& ph : pat) {
    if (ph.kind != nav::CalibrationPhase::Kind::kTurn) continue;
    const double d = ph.target_heading_rad - heading;
    EXPECT_EQ(d > 0, ph.right_radps > ph.left_radps) << ph.name;
    (d > 0 ? left : right) += std::abs(d);
    heading = ph.target_heading_rad;
  }
  EXPECT_GE(left, kPi);
  EXPECT_GE(right, kPi);
  EXPECT_DOUBLE_EQ(heading, 0.0);
  nav::CalibrationRunParams bad;
  bad.command_period_s = NAN;
  EXPECT_THROW(nav::CalibrationCompanion(bad, robot), std::invalid_argument);
  bad = {};
  bad.chi_max = 0.5;
  EXPECT_THROW(nav::CalibrationCompanion(bad, robot), std::invalid_argument);
  bad = {};
  bad.pattern = {nav::CalibrationPhase{nav::CalibrationPhase::Kind::kTurn, 0, 1, 2, 1, 5, "turn first"}};
  EXPECT_THROW(nav::CalibrationCompanion(bad, robot), std::invalid_argument);
  // The scan point conversion: the stepper turns clockwise from the index at the body's x axis.
  companion::ScanPoint sp{kPi / 2, 1.0, 0, true, false, true};
  const Eigen::Vector2d b = nav::scan_point_body(sp, nav::ScannerGeometry{});
  EXPECT_NEAR(b.x(), 0.0, 1e-12);
  EXPECT_NEAR(b.y(), -1.0, 1e-12);
  sp.aligned = false;
  EXPECT_FALSE(std::isfinite(nav::scan_point_body(sp, nav::ScannerGeometry{}).x()));
}

}  // namespace
