#include "analysis/avoidance.h"

#include <cmath>

#include "core/kinematics.h"
#include "sim/world/geometry.h"
#include "sim/sensors/sensor_imu.h"
#include "sim/sensors/sensor_range.h"
#include "sim/run/speed_loop.h"
#include "sim/vehicle/vehicle.h"

namespace analysis {
namespace {

// Distance between an oriented rectangle (chassis) and a circle; negative when they overlap (m).
double rect_circle_distance(double cx, double cy, double yaw, double half_len, double half_wid, double ox, double oy,
                            double r) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double bx = c * (ox - cx) + s * (oy - cy), by = -s * (ox - cx) + c * (oy - cy);
  const double qx = std::fmax(std::fabs(bx) - half_len, 0.0), qy = std::fmax(std::fabs(by) - half_wid, 0.0);
  const double outside = std::hypot(qx, qy);
  const double inside = std::fmin(std::fmax(std::fabs(bx) - half_len, std::fabs(by) - half_wid), 0.0);
  return outside + inside - r;
}

}  // namespace

AvoidanceResult run_avoidance_trial(const AvoidanceTrial& tr) {
  AvoidanceResult res;
  const double dt = 1e-3;
  sim::VehicleParams vp;
  const sim::PlaneGround ground(0.8, 0.02);
  sim::Vehicle vehicle(vp, ground, 0.0, 0.0, 0.0);
  sim::SpeedLoop loop;
  sim::Obstacles obstacles;
  obstacles.add_circle(sim::Vec2(tr.obstacle_x_m, tr.obstacle_y_m), tr.obstacle_radius_m);
  sim::Vl53l0x ranger(sim::Vl53l0xParams{}, tr.seed, 30);
  sim::Imu imu(sim::ImuParams{}, tr.seed, 20);
  core::ReactiveAvoider avoider(tr.params);
  avoider.set_line(0, 0, 0);
  const core::DriveGeometry g{vp.robot.wheel_radius_m, vp.robot.track_m};
  const double half_len = 0.5 * vp.robot.length_m, half_wid = 0.5 * vp.robot.width_m;
  constexpr double kScannerX_m = 0.10;  // sensor ahead of the chassis centre (m)

  // The stepper sweeps back and forth in 1.8° steps; each loop is one step (2 ms) and one 33 ms
  // single-shot measurement, as in the §4.13 sketch.
  const double step_rad = 2.0 * M_PI / 200.0;
  const double loop_s = 0.002 + sim::Vl53l0xParams{}.timing_budget_s;
  double beam = 0.0, beam_dir = 1.0, next_loop_s = loop_s;
  core::Pose2 est{0, 0, 0};  // odometry: wheel speeds + gyro
  double gyro_z = 0.0;
  core::BodyTwist cmd{0, 0, 0};
  double next_control_s = 0.0, next_log_s = 0.0;
  res.min_clearance_m = 1e9;
  const size_t n = static_cast<size_t>(std::llround(tr.duration_s / dt));
  for (size_t k = 0; k < n; ++k) {
    const sim::VehicleState& v = vehicle.state();
    const double t = v.time_s;
    if (t >= next_control_s) {  // 50 Hz avoider
      cmd = avoider.update(est);
      next_control_s += 0.02;
    }
    const core::WheelSpeeds w = core::diff_drive_inverse(g, cmd.vx_mps, cmd.omega_radps);
    vehicle.step(loop.update(sim::side_setpoints(w.left_radps, w.right_radps), v, dt), dt);
    const sim::VehicleState& s = vehicle.state();
    // Sensing: gyro at its rate, wheel speeds every step (as encoder differences would give), range loops.
    sim::ImuTruth it;
    it.omega_B_radps = Eigen::Vector3d(0, 0, s.omega_radps);
    it.specific_force_B_mps2 = Eigen::Vector3d(s.specific_force_B_mps2[0], s.specific_force_B_mps2[1], s.specific_force_B_mps2[2]);
    if (imu.step(s.time_s, it) && imu.reading().gyro_valid) gyro_z = imu.reading().gyro_radps.z();
    const double wheel_v = 0.25 * vp.robot.wheel_radius_m *
                           (s.wheel_speed_radps[0] + s.wheel_speed_radps[1] + s.wheel_speed_radps[2] + s.wheel_speed_radps[3]);
    est = core::integrate_exact(est, core::BodyTwist{static_cast<core::real>(wheel_v), 0.0f, static_cast<core::real>(gyro_z)},
                                static_cast<core::real>(dt));
    if (s.time_s >= next_loop_s) {
      next_loop_s += loop_s;
      beam += beam_dir * step_rad;
      if (std::fabs(beam) > tr.sweep_half_angle_rad) beam_dir = -beam_dir, beam += 2 * beam_dir * step_rad;
      const sim::Vec2 origin(s.x_m + kScannerX_m * s.cos_yaw, s.y_m + kScannerX_m * s.sin_yaw);
      const sim::RayHit hit = obstacles.ray_cast(origin, s.yaw_rad + beam, 3.0);
      const sim::RangeReading& r = ranger.measure(s.time_s, hit.hit ? hit.distance_m : INFINITY);
      ++res.range_readings;
      const bool valid = r.valid && r.status == sim::RangeStatus::kValid;
      // The avoider knows where the sensor sits: shift the estimated pose to the sensor.
      core::Pose2 sensor = est;
      sensor.x_m += static_cast<core::real>(kScannerX_m * std::cos(est.yaw_rad));
      sensor.y_m += static_cast<core::real>(kScannerX_m * std::sin(est.yaw_rad));
      avoider.add_range(sensor, static_cast<core::real>(beam), static_cast<core::real>(r.distance_m), valid);
    }
    const double clearance =
        rect_circle_distance(s.x_m, s.y_m, s.yaw_rad, half_len, half_wid, tr.obstacle_x_m, tr.obstacle_y_m, tr.obstacle_radius_m);
    res.min_clearance_m = std::fmin(res.min_clearance_m, clearance);
    if (clearance <= 0) res.collided = true;
    res.max_cross_track_m = std::fmax(res.max_cross_track_m, std::fabs(s.y_m));
    const double past = s.x_m - tr.obstacle_x_m;
    if (past > 2.0) res.passed = true;
    if (past > 0 && res.rejoin_after_m < 0 && avoider.state() == core::AvoidState::kFollow && std::fabs(s.y_m) < 0.05)
      res.rejoin_after_m = past;
    if (s.time_s >= next_log_s) {
      res.t_s.push_back(s.time_s), res.x_m.push_back(s.x_m), res.y_m.push_back(s.y_m);
      next_log_s += 0.05;
    }
  }
  const sim::VehicleState& s = vehicle.state();
  res.final_cross_track_m = s.y_m;
  res.odometry_error_m = std::hypot(double(est.x_m) - s.x_m, double(est.y_m) - s.y_m);
  res.bypasses = avoider.bypasses();
  return res;
}

}  // namespace analysis
