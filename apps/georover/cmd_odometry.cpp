// georover odometry — drive a route given as waypoints with nav::OdometryEvalCompanion (companion layer), which
// runs the dead-reckoning estimators side by side; the errors against the simulator's truth are computed here.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "apps/georover/controller_arg.h"
#include "apps/georover/options.h"
#include "apps/georover/scenario_arg.h"
#include "apps/georover/stop_signals.h"
#include "nav/calibration.h"
#include "nav/odometry_eval.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace georover_cli {
namespace {

struct OdometryArgs {
  std::string scenario;
  std::string waypoints;
  std::string calibration;
  std::string controller = "core";
  std::string firmware;
  std::optional<uint64_t> seed;
  int laps = 1;
  double speed_mps = 0.4;
  bool steer_on_map = false;
  bool no_map = false;
  bool json = false;
};

const NumericSpec kCoordinateSpec{-10000, 10000, false, false, false, "m"};

// "X,Y X,Y …" (separated by spaces or ';') into points; false and *why on the first bad one.
bool parse_waypoints(const std::string& text, std::vector<Eigen::Vector2d>* out, std::string* why) {
  std::string t = text;
  for (char& c : t)
    if (c == ';' || c == '\t' || c == '\n') c = ' ';
  std::istringstream in(t);
  std::string item;
  out->clear();
  while (in >> item) {
    const size_t comma = item.find(',');
    if (comma == std::string::npos || item.find(',', comma + 1) != std::string::npos) {
      *why = "'" + item + "': must be X,Y (two numbers in metres, separated by a comma)";
      return false;
    }
    const std::string xs = item.substr(0, comma), ys = item.substr(comma + 1);
    std::string w;
    const auto x = parse_number(kCoordinateSpec, xs, &w);
    if (!x) {
      *why = "'" + item + "': x " + w;
      return false;
    }
    const auto y = parse_number(kCoordinateSpec, ys, &w);
    if (!y) {
      *why = "'" + item + "': y " + w;
      return false;
    }
    out->emplace_back(x->real, y->real);
  }
  if (out->empty()) {
    *why = "must give at least one point X,Y (m, in the start frame: x ahead, y left)";
    return false;
  }
  return true;
}

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The pose b in the frame of a (a⁻¹ · b).
nav::Pose2d relative(const nav::Pose2d& a, const nav::Pose2d& b) {
  const double c = std::cos(a.yaw_rad), s = std::sin(a.yaw_rad);
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  return nav::Pose2d{c * dx + s * dy, -s * dx + c * dy, b.yaw_rad - a.yaw_rad};
}

}  // namespace

void register_odometry(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<OdometryArgs>();
  auto* cmd = app.add_subcommand(
      "odometry",
      "Drive a route of waypoints (given in the start frame) and compare dead reckoning side by side: ideal "
      "diff-drive wheel odometry, + slip model, + gyro, + gyro and slip, + scan-to-map correction; final "
      "errors against the simulator's truth");
  cmd->add_option("scenario", a->scenario, "Scenario file, or the name of an embedded one (e.g. closed_course)")->required();
  cmd->add_option("--waypoints", a->waypoints,
                  "The route: \"X,Y X,Y ...\" in metres in the start frame (x ahead of the start pose, y to its left); "
                  "driven from the start, --laps times")
      ->required();
  add_integer(*cmd, "--laps", &a->laps, NumericSpec{1, 100, false, false, true, ""}, "How many times the route is driven");
  add_number(*cmd, "--speed", &a->speed_mps, NumericSpec{0.05, 1.0, false, false, false, "m/s"},
             "Cruise speed of the route (m/s); the scanner's revolution takes about 8 s, so a slower drive gives "
             "consecutive sweeps more overlap");
  cmd->add_option("--calibration", a->calibration,
                  "Calibration file (georover calibrate) with the slip model chi and the gyro bias; default: the "
                  "documented defaults (chi 1.65, bias 0)");
  cmd->add_option("--controller", a->controller,
                  "What the companion talks to: core (core::Controller in process, default) or hil (the firmware "
                  ".elf in simavr)")
      ->check(CLI::IsMember({"core", "hil"}));
  const std::string def = default_firmware();
  cmd->add_option("--firmware", a->firmware,
                  "Firmware .elf for --controller hil" + (def.empty() ? std::string() : std::string("; default: ") + def));
  add_integer(*cmd, "--seed", &a->seed, scenario_key_spec("scenario.seed"), "Seed of the sensor noise; default: the scenario's");
  cmd->add_flag("--no-map", a->no_map, "No scan-to-map correction");
  cmd->add_flag("--steer-on-map", a->steer_on_map,
                "Steer on the map-corrected estimate (default: on gyro + slip; on one lap of the shipped course the map "
                "corrects mostly at the end, and its few fixes on the way can be wrong; see the README)");
  cmd->add_flag("--json", a->json, "Print the result as JSON");
  cmd->callback([a, exit_code] {
    const char* who = "georover odometry";
    std::vector<Eigen::Vector2d> waypoints;
    std::string why;
    if (!parse_waypoints(a->waypoints, &waypoints, &why)) {
      std::cerr << who << ": --waypoints: " << why << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    sim::Scenario sc;
    try {
      sc = load_scenario_arg(a->scenario, who);
    } catch (const sim::ScenarioError& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    std::optional<nav::Calibration> cal;
    if (!a->calibration.empty()) {
      try {
        cal = nav::read_calibration(a->calibration);
      } catch (const nav::CalibrationError& e) {
        std::cerr << who << ": --calibration: " << e.what() << "\n";
        *exit_code = kExitBadInput;
        return;
      }
    }
    if (!sc.sensors.scanner_enabled) {
      std::cerr << who << ": the scenario has no scanner ([sensors.scanner] enabled = false): the map correction needs one\n";
      *exit_code = kExitBadInput;
      return;
    }
    std::unique_ptr<sim::RobotController> ctl = make_controller(sc, a->controller, a->firmware, who, exit_code);
    if (!ctl) return;

    // The companion gets what a companion of this robot is configured with: the link constants, the
    // scanner's mount, the scenario's PID gains; the calibration (or the defaults) for the slip model.
    const companion::RobotConfig robot = sim::robot_config(sc);
    nav::OdometryEvalParams p;
    p.send_gains = true;  // always, as navigate (navigate_params_for)
    p.kp = sc.speed_loop.pid.gains.kp;
    p.ki = sc.speed_loop.pid.gains.ki;
    p.kd = sc.speed_loop.pid.gains.kd;
    p.waypoints = waypoints;
    p.laps = a->laps;
    p.follower.desired_speed_mps = a->speed_mps;
    p.use_map = !a->no_map;
    p.steer_on_map = a->steer_on_map && !a->no_map;
    p.ekf.wheel_radius_m = robot.wheel_radius_m;
    p.ekf.track_m = robot.track_m;
    if (cal) nav::apply_calibration(*cal, p.ekf);
    p.scanner.mount_x_m = sc.sensors.range_mount.x_m;
    p.scanner.mount_yaw_rad = sc.sensors.scanner.stepper.mount_yaw_rad;
    p.scanner.direction = sc.sensors.scanner.stepper.direction;
    p.beam.max_range_m = sc.sensors.scanner.ranger.max_range_m;
    std::unique_ptr<nav::OdometryEvalCompanion> comp;
    try {
      comp = std::make_unique<nav::OdometryEvalCompanion>(p, robot);
    } catch (const std::invalid_argument& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    const uint64_t seed = a->seed.value_or(sc.seed);
    sim::Simulation simulation(sc, seed, ctl.get(), comp.get());

    double route_m = 0;
    for (size_t i = 1; i < comp->path().size(); ++i) route_m += (comp->path()[i] - comp->path()[i - 1]).norm();
    // The longest the run may take: the wait for the scan, the route at 0.1 m/s, the final sweep, a margin.
    const double bound_s = p.scan_wait_max_s + route_m / 0.1 + p.final_still_max_s + 10.0;
    const sim::VehicleState& v0 = simulation.vehicle().state();
    const nav::Pose2d start{v0.x_m, v0.y_m, v0.yaw_rad};
    double distance_m = 0, px = v0.x_m, py = v0.y_m;
    sim::RunOptions opt;
    opt.duration_s = bound_s;
    opt.on_step = [&] {
      const sim::VehicleState& v = simulation.vehicle().state();
      distance_m += std::hypot(v.x_m - px, v.y_m - py);
      px = v.x_m, py = v.y_m;
    };
    const StopSignals stop_signals;
    opt.stop_requested = [&] { return comp->finished() || StopSignals::signal() != 0; };
    const sim::RunSummary s = simulation.run(opt, nullptr);
    const int stopped_by = StopSignals::signal();
    const nav::OdometryEvalResult& r = comp->result();
    const sim::VehicleState& v = simulation.vehicle().state();
    const nav::Pose2d truth = relative(start, nav::Pose2d{v.x_m, v.y_m, v.yaw_rad});

    const bool done = r.status == nav::OdometryEvalStatus::kDone;
    nlohmann::json j;
    j["status"] = stopped_by ? "interrupted"
                             : (r.status == nav::OdometryEvalStatus::kRunning ? "timeout" : nav::to_string(r.status));
    j["message"] = stopped_by ? std::string(stopped_by == SIGINT ? "SIGINT" : "SIGTERM")
                              : (r.status == nav::OdometryEvalStatus::kRunning
                                     ? "the route was not driven within " + std::to_string(bound_s) + " s"
                                     : r.message);
    j["scenario"] = sc.name;
    j["controller"] = a->controller;
    j["seed"] = seed;
    j["laps"] = a->laps;
    j["speed_mps"] = a->speed_mps;
    j["steered_on"] = nav::to_string(p.steer_on_map ? nav::OdometryEstimator::kMapCorrected : nav::OdometryEstimator::kWheelsGyroSlip);
    j["chi"] = p.ekf.slip.chi;
    j["calibration"] = cal ? nlohmann::json(a->calibration) : nlohmann::json(nullptr);
    j["route_m"] = route_m;
    j["distance_m"] = distance_m;
    j["odometry_distance_m"] = r.odometry_distance_m;
    j["drive_s"] = r.drive_end_s >= 0 && r.drive_start_s >= 0 ? nlohmann::json(r.drive_end_s - r.drive_start_s) : nlohmann::json(nullptr);
    j["truth"] = {{"x_m", truth.x_m}, {"y_m", truth.y_m}, {"yaw_rad", truth.yaw_rad}, {"collisions", s.collisions}};
    nlohmann::json est = nlohmann::json::array();
    // A run that did not end has no final pose from the companion: take its estimates now.
    for (int i = 0; i < nav::kOdometryEstimators; ++i) {
      const auto e = static_cast<nav::OdometryEstimator>(i);
      const nav::Pose2d q = r.status == nav::OdometryEvalStatus::kRunning ? comp->estimate(e) : r.final_pose[static_cast<size_t>(i)];
      const double err = std::hypot(q.x_m - truth.x_m, q.y_m - truth.y_m);
      est.push_back({{"name", nav::to_string(e)},
                     {"x_m", q.x_m},
                     {"y_m", q.y_m},
                     {"yaw_rad", q.yaw_rad},
                     {"error_m", num_or_null(err)},
                     {"yaw_error_rad", num_or_null(nav::wrap_angle_rad(q.yaw_rad - truth.yaw_rad))},
                     {"error_percent", distance_m > 0 ? num_or_null(100 * err / distance_m) : nlohmann::json(nullptr)}});
    }
    j["estimators"] = est;
    j["map"] = {{"sweeps", r.map.sweeps}, {"matched", r.map.matched}, {"ok", r.map.ok},
                {"degenerate", r.map.degenerate}, {"poor", r.map.poor}, {"gated", r.map.gated},
                {"fixes", r.map.fixes}, {"closures", r.map.closures},
                {"max_correction_m", r.map.max_correction_m}};
    j["gyro_bias_radps"] = r.gyro_bias_radps;
    j["scan_points"] = r.scan_points;
    j["safety_slowed"] = r.safety_slowed;
    j["safety_stopped"] = r.safety_stopped;
    j["sim_time_s"] = s.sim_time_s;
    j["wall_s"] = s.wall_s;
    if (a->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("scenario %s (%s), seed %llu, controller %s, chi %.4f%s\n", sc.name.c_str(), sc.source.c_str(),
                  static_cast<unsigned long long>(seed), a->controller.c_str(), p.ekf.slip.chi,
                  cal ? (" from " + a->calibration).c_str() : " (default)");
      std::printf("  status      %s: %s\n", j["status"].get<std::string>().c_str(), j["message"].get<std::string>().c_str());
      std::printf("  route       %.1f m planned, %.2f m driven (truth), %.1f s simulated in %.2f s wall, %d collisions\n",
                  route_m, distance_m, s.sim_time_s, s.wall_s, s.collisions);
      std::printf("  final position error against the truth (start frame):\n");
      for (const auto& e : est)
        std::printf("    %-22s %8.3f m  (%.2f %% of distance), yaw %+.4f rad\n", e["name"].get<std::string>().c_str(),
                    e["error_m"].is_null() ? NAN : e["error_m"].get<double>(),
                    e["error_percent"].is_null() ? NAN : e["error_percent"].get<double>(),
                    e["yaw_error_rad"].is_null() ? NAN : e["yaw_error_rad"].get<double>());
      std::printf("  map         %d sweeps, %d matched: %d ok, %d degenerate, %d poor, %d gated; %d fixes, largest %.3f m\n",
                  r.map.sweeps, r.map.matched, r.map.ok, r.map.degenerate, r.map.poor, r.map.gated, r.map.fixes,
                  r.map.max_correction_m);
    }
    std::fflush(stdout);
    if (stopped_by) {
      *exit_code = 128 + stopped_by;
      return;
    }
    if (!done) {
      std::cerr << who << ": " << j["status"].get<std::string>() << ": " << j["message"].get<std::string>() << "\n";
      *exit_code = r.status == nav::OdometryEvalStatus::kNoScan || r.status == nav::OdometryEvalStatus::kStopped
                       ? kExitInfeasible
                       : kExitFailure;
      return;
    }
    *exit_code = kExitOk;
  });
}

}  // namespace georover_cli
