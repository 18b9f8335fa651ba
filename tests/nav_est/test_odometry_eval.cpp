// Tests of nav::OdometryEvalCompanion (nav/odometry_eval.h): its parameter checks, the route it follows, and
// short runs in the simulator with the in-process controller (the errors against the truth are computed here,
// outside the companion layer).
#include "nav/odometry_eval.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace {

nav::OdometryEvalParams params_for(const sim::Scenario& sc, std::vector<Eigen::Vector2d> waypoints) {
  const companion::RobotConfig robot = sim::robot_config(sc);
  nav::OdometryEvalParams p;
  p.send_gains = sc.controller.send_gains;
  p.kp = sc.speed_loop.pid.gains.kp;
  p.ki = sc.speed_loop.pid.gains.ki;
  p.kd = sc.speed_loop.pid.gains.kd;
  p.waypoints = std::move(waypoints);
  p.ekf.wheel_radius_m = robot.wheel_radius_m;
  p.ekf.track_m = robot.track_m;
  p.scanner.mount_x_m = sc.sensors.range_mount.x_m;
  p.scanner.mount_yaw_rad = sc.sensors.scanner.stepper.mount_yaw_rad;
  p.scanner.direction = sc.sensors.scanner.stepper.direction;
  p.beam.max_range_m = sc.sensors.scanner.ranger.max_range_m;
  return p;
}

nav::OdometryEvalParams valid_params() {
  nav::OdometryEvalParams p;
  p.waypoints = {Eigen::Vector2d(2, 0)};
  return p;
}

// Tests that validate() names the first bad field and accepts the defaults with a route.
TEST(OdometryEval, ValidateNamesTheBadField) {
  EXPECT_EQ(nav::validate(valid_params()), "");
  nav::OdometryEvalParams p = valid_params();
  p.waypoints.clear();
  EXPECT_EQ(nav::validate(p).rfind("waypoints:", 0), 0u) << nav::validate(p);
  p = valid_params();
  p.waypoints.emplace_back(NAN, 1.0);
  EXPECT_EQ(nav::validate(p).rfind("waypoints:", 0), 0u);
  p = valid_params();
  p.laps = 0;
  EXPECT_EQ(nav::validate(p).rfind("laps:", 0), 0u);
  p = valid_params();
  p.scanner.direction = 0.5;
  EXPECT_EQ(nav::validate(p).rfind("scanner:", 0), 0u);
  p = valid_params();
  p.ekf.slip.chi = NAN;
  EXPECT_EQ(nav::validate(p).rfind("ekf.", 0), 0u) << nav::validate(p);
  p = valid_params();
  p.match_gate_m = 0;
  EXPECT_EQ(nav::validate(p).rfind("match_gate_m:", 0), 0u);
  const companion::RobotConfig robot{0.075, 0.24, 180, 5.0, 1024};
  p = valid_params();
  p.laps = 0;
  EXPECT_THROW(nav::OdometryEvalCompanion(p, robot), std::invalid_argument);
}

// Tests that the route starts at the start pose, visits every waypoint in order on each lap, and is cut into
// pieces of at most 0.25 m (the follower's projection window relies on short segments).
TEST(OdometryEval, RouteIsTheWaypointsFromTheStartInShortPieces) {
  nav::OdometryEvalParams p = valid_params();
  p.waypoints = {Eigen::Vector2d(3, 0), Eigen::Vector2d(3, 2), Eigen::Vector2d(0, 0)};
  p.laps = 2;
  const companion::RobotConfig robot{0.075, 0.24, 180, 5.0, 1024};
  nav::OdometryEvalCompanion c(p, robot);
  const std::vector<Eigen::Vector2d>& path = c.path();
  ASSERT_GT(path.size(), 2u);
  EXPECT_EQ(path.front(), Eigen::Vector2d::Zero());
  EXPECT_EQ(path.back(), Eigen::Vector2d(0, 0));
  double length = 0;
  int visits = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const double d = (path[i] - path[i - 1]).norm();
    EXPECT_LE(d, 0.25 + 1e-12);
    length += d;
    if ((path[i] - Eigen::Vector2d(3, 2)).norm() < 1e-9) ++visits;
  }
  EXPECT_EQ(visits, 2);
  EXPECT_NEAR(length, 2 * (3 + 2 + std::sqrt(13.0)), 1e-9);
}

// Tests that without a scanner the companion never leaves HOLD and ends with kNoScan: the map correction and
// the safety check need the scan.
TEST(OdometryEval, WithoutAScanNothingMoves) {
  const sim::Scenario sc = sim::load_scenario_text(
      "[scenario]\nname = \"noscan\"\nduration_s = 1\nseed = 3\n[controller]\nsend_gains = true\n"
      "[terrain]\ntype = \"plane\"\n[sensors.scanner]\nenabled = false\n",
      "noscan");
  sim::CoreLoopController ctl(sim::core_loop_params(sc));
  nav::OdometryEvalParams p = params_for(sc, {Eigen::Vector2d(2, 0)});
  p.scan_wait_max_s = 10;
  nav::OdometryEvalCompanion comp(p, sim::robot_config(sc));
  sim::Simulation s(sc, sc.seed, &ctl, &comp);
  const double x0 = s.vehicle().state().x_m, y0 = s.vehicle().state().y_m;
  for (int k = 0; k < 20000 && !comp.finished(); ++k) s.step(nullptr);
  EXPECT_EQ(comp.result().status, nav::OdometryEvalStatus::kNoScan) << comp.result().message;
  EXPECT_LT(std::hypot(s.vehicle().state().x_m - x0, s.vehicle().state().y_m - y0), 0.01);
}

// Tests a short drive up the first straight of closed_course (8 m and back to 6 m, so it turns): the route is
// driven, every estimator that uses the slip model or the gyro ends within 0.15 m of the truth while the ideal
// differential drive is off by more (its yaw from the turn is χ times too large), the five estimators
// saw the same telemetry (equal before the turn), and the map the rover built holds the inner block's wall
// (y = 1 m in the world, 1 m left of the start) where the truth has it.
TEST(OdometryEval, ShortDriveOnTheClosedCourse) {
  const sim::Scenario sc = sim::load_scenario("closed_course");
  sim::CoreLoopController ctl(sim::core_loop_params(sc));
  nav::OdometryEvalParams p = params_for(sc, {Eigen::Vector2d(8, 0.2), Eigen::Vector2d(8.8, -0.2), Eigen::Vector2d(6, -0.2)});
  nav::OdometryEvalCompanion comp(p, sim::robot_config(sc));
  sim::Simulation s(sc, sc.seed, &ctl, &comp);
  const sim::VehicleState v0 = s.vehicle().state();
  bool compared_straight = false;
  for (int k = 0; k < 200000 && !comp.finished(); ++k) {
    s.step(nullptr);
    if (!compared_straight && comp.driving() && comp.estimate(nav::OdometryEstimator::kWheels).x_m > 1.0) {
      compared_straight = true;  // on the straight, before any turn and any fix: the same increments
      const nav::Pose2d a = comp.estimate(nav::OdometryEstimator::kWheels);
      for (int i = 1; i < nav::kOdometryEstimators; ++i)
        EXPECT_NEAR(comp.estimate(static_cast<nav::OdometryEstimator>(i)).x_m, a.x_m, 0.01) << i;
    }
  }
  ASSERT_EQ(comp.result().status, nav::OdometryEvalStatus::kDone) << comp.result().message;
  EXPECT_TRUE(compared_straight);
  EXPECT_EQ(s.summary().collisions, 0);
  const sim::VehicleState& v = s.vehicle().state();
  const double c = std::cos(v0.yaw_rad), sn = std::sin(v0.yaw_rad);
  const double tx = c * (v.x_m - v0.x_m) + sn * (v.y_m - v0.y_m), ty = -sn * (v.x_m - v0.x_m) + c * (v.y_m - v0.y_m);
  auto err = [&](nav::OdometryEstimator e) {
    const nav::Pose2d q = comp.result().final_pose[static_cast<size_t>(e)];
    return std::hypot(q.x_m - tx, q.y_m - ty);
  };
  for (auto e : {nav::OdometryEstimator::kWheelsSlip, nav::OdometryEstimator::kWheelsGyro, nav::OdometryEstimator::kWheelsGyroSlip,
                 nav::OdometryEstimator::kMapCorrected})
    EXPECT_LT(err(e), 0.15) << nav::to_string(e);
  EXPECT_GT(err(nav::OdometryEstimator::kWheels), 2 * err(nav::OdometryEstimator::kWheelsGyroSlip));
  EXPECT_GT(comp.result().map.sweeps, 2);
  // The inner block's lower wall: world y = 1.0, i.e. 1.0 m left of the start; some cell within 0.1 m of it
  // at 3 m ahead is occupied, and the gallery between the rover's track and that wall is free.
  const nav::OccupancyGrid& g = comp.map();
  bool wall = false;
  for (double y = 0.9; y <= 1.1; y += 0.025) {
    const nav::CellXY cell = g.geometry().cell_at(3.0, y);
    wall = wall || g.state(cell.cx, cell.cy) == nav::CellState::kOccupied;
  }
  EXPECT_TRUE(wall);
  const nav::CellXY mid = g.geometry().cell_at(3.0, 0.5);
  EXPECT_EQ(g.state(mid.cx, mid.cy), nav::CellState::kFree);
}

}  // namespace
