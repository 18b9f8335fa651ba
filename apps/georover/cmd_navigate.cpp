// georover navigate — drive to goals in turn with nav::NavigateCompanion (companion layer: it maps, plans and
// follows from what the robot sends); what needs the simulator's truth (goal errors, pose errors) is computed
// here, outside the companion layer.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "apps/georover/cmd_navigate.h"
#include "apps/georover/commands.h"
#include "apps/georover/controller_arg.h"
#include "apps/georover/dashboard_feed.h"
#include "apps/georover/options.h"
#include "apps/georover/port_arg.h"
#include "apps/georover/scenario_arg.h"
#include "apps/georover/sim_log.h"
#include "apps/georover/stop_signals.h"
#include "nav/calibration.h"
#include "nav/map_server.h"
#include "nav/navigate.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"
#include "telemetry/csv_writer.h"

namespace georover_cli {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct NavigateArgs {
  std::string scenario;
  std::vector<std::string> goals;
  std::string controller = "core";
  std::string calibration;
  std::string out;
  std::string firmware;
  std::optional<uint64_t> seed;
  double goal_timeout_s = 600;
  bool json = false;
  bool no_log = false;
  std::string port;  // a real robot's serial port; empty: the simulator
  std::string serve;       // [ADDR:]PORT of the live dashboard; empty: none
  bool real_time = false;  // pace the simulation at wall-clock speed
  int baud = 115200;
};

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

NavigateMapBounds navigate_map_bounds(const sim::Scenario& sc) {
  NavigateMapBounds b;
  if (sc.terrain) {
    const sim::GridSpec& g = sc.terrain->grid();
    b.bounded = true;
    b.min_x_m = g.origin_x_m;
    b.min_y_m = g.origin_y_m;
    b.max_x_m = g.origin_x_m + (g.cols - 1) * g.cell_m;
    b.max_y_m = g.origin_y_m + (g.rows - 1) * g.cell_m;
  } else {
    b.min_x_m = sc.start_x_m - kNavigateMaxReach_m;
    b.max_x_m = sc.start_x_m + kNavigateMaxReach_m;
    b.min_y_m = sc.start_y_m - kNavigateMaxReach_m;
    b.max_y_m = sc.start_y_m + kNavigateMaxReach_m;
  }
  return b;
}

std::optional<nav::NavGoal> parse_goal(const std::string& text, const NavigateMapBounds& b, std::string* why) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) parts.push_back(item);
  if (!text.empty() && text.back() == ',') parts.push_back("");
  if (parts.size() < 2 || parts.size() > 3) {
    *why = "must be X,Y or X,Y,YAW (m, m, rad) (got '" + text + "')";
    return std::nullopt;
  }
  const std::string where = b.bounded ? "the terrain" : "the reach of the map";
  const NumericSpec sx{b.min_x_m, b.max_x_m, false, false, false, "m"};
  const NumericSpec sy{b.min_y_m, b.max_y_m, false, false, false, "m"};
  const NumericSpec syaw{-6.2832, 6.2832, false, false, false, "rad"};  // ±2π, rounded up
  nav::NavGoal g;
  std::string w;
  auto x = parse_number(sx, parts[0], &w);
  if (!x) {
    *why = "X " + w + " (" + where + ")";
    return std::nullopt;
  }
  auto y = parse_number(sy, parts[1], &w);
  if (!y) {
    *why = "Y " + w + " (" + where + ")";
    return std::nullopt;
  }
  g.x_m = x->real;
  g.y_m = y->real;
  if (parts.size() == 3) {
    auto yaw = parse_number(syaw, parts[2], &w);
    if (!yaw) {
      *why = "YAW " + w;
      return std::nullopt;
    }
    g.yaw_rad = yaw->real;
  }
  return g;
}

nav::GridGeometry navigate_map_geometry(const sim::Scenario& sc, const std::vector<nav::NavGoal>& goals,
                                        double resolution_m) {
  const NavigateMapBounds b = navigate_map_bounds(sc);
  if (b.bounded) return nav::grid_from_bounds(b.min_x_m, b.min_y_m, b.max_x_m, b.max_y_m, resolution_m);
  // Unbounded ground: the start and the goals with a margin.
  double x0 = sc.start_x_m, x1 = sc.start_x_m, y0 = sc.start_y_m, y1 = sc.start_y_m;
  for (const nav::NavGoal& g : goals) {
    x0 = std::min(x0, g.x_m), x1 = std::max(x1, g.x_m);
    y0 = std::min(y0, g.y_m), y1 = std::max(y1, g.y_m);
  }
  const double m = kNavigateMapMargin_m;
  return nav::grid_from_bounds(x0 - m, y0 - m, x1 + m, y1 + m, resolution_m);
}

nav::NavigateParams navigate_params_for(const sim::Scenario& sc, const std::vector<nav::NavGoal>& goals) {
  nav::NavigateParams p = nav::navigate_defaults();
  const companion::RobotConfig robot = sim::robot_config(sc);
  // The companion always sets the robot's wheel-speed gains (the scenario's kp, ki, kd): with the firmware's
  // paper gains (Kp 0.5, Ki 0.1) a turn in place on mu 0.6 ground does not break away in 10 s (docs/protocol.md).
  p.send_gains = true;
  p.kp = sc.speed_loop.pid.gains.kp;
  p.ki = sc.speed_loop.pid.gains.ki;
  p.kd = sc.speed_loop.pid.gains.kd;
  p.start = nav::Pose2d{sc.start_x_m, sc.start_y_m, sc.start_yaw_rad};
  p.map = navigate_map_geometry(sc, goals, 0.05);
  // The robot as its owner configures the companion: geometry, payload, scanner mounting.
  const core::RobotParams& r = sc.vehicle.robot;
  p.ekf.wheel_radius_m = robot.wheel_radius_m;
  p.ekf.track_m = robot.track_m;
  p.ekf.variant = nav::EkfVariant::wheels_gyro_slip();
  p.follower.wheel_radius_m = robot.wheel_radius_m;
  p.follower.track_m = robot.track_m;
  p.scanner.direction = sc.sensors.scanner.stepper.direction;
  p.scanner.mount_yaw_rad = sc.sensors.scanner.stepper.mount_yaw_rad;
  p.scanner_mount_x_m = sc.sensors.range_mount.x_m;
  p.beam.max_range_m = sc.sensors.scanner.maxdist_mm * 1e-3;
  if (sc.sensors.scanner.ranger.fov_rad > 0.01) p.beam.field_of_view_rad = std::min(sc.sensors.scanner.ranger.fov_rad, kPi / 2);
  p.traversability.support = nav::SupportGeometry{0.5 * r.axle_base_m, 0.5 * r.track_m, sc.vehicle.cog_offset_x_m,
                                                  sc.vehicle.cog_offset_y_m, r.cog_height_m};
  p.traversability.footprint_length_m = p.costmap.footprint_length_m = p.safety.footprint_length_m = r.length_m;
  p.traversability.footprint_width_m = p.costmap.footprint_width_m = p.safety.footprint_width_m = r.width_m;
  p.planner.blocked_cost = std::max<uint8_t>(1, nav::inflation_cost(p.costmap, nav::navigate_blocked_radius_m(p.costmap)));
  return p;
}

bool apply_calibration_arg(const std::string& path, nav::NavigateParams& p, std::string* note, const char* who,
                           int* exit_code) {
  *note = "defaults (chi 1.65, gyro bias from standing still)";
  if (path.empty()) return true;
  try {
    const nav::Calibration c = nav::read_calibration(path);
    nav::apply_calibration(c, p.ekf);
    p.ekf.variant = nav::EkfVariant::wheels_gyro_slip();
    p.follower.chi = std::max(1.0, c.chi);
    *note = path;
    return true;
  } catch (const nav::CalibrationError& e) {
    std::cerr << who << ": --calibration: " << e.what() << "\n";
    *exit_code = kExitBadInput;
    return false;
  }
}

void register_navigate(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<NavigateArgs>();
  auto* cmd = app.add_subcommand("navigate",
                                 "Drive to goals in turn through ground the rover maps itself (starting from an empty "
                                 "map): localise, map, plan, follow, with a safety check under every command");
  cmd->add_option("scenario", a->scenario, "Scenario file, or the name of an embedded one (e.g. pillar_maze)")->required();
  cmd->add_option("--goal", a->goals,
                  "A goal X,Y[,YAW] in the scenario's world frame (m, m, rad); repeat for several, driven in turn. "
                  "X and Y must lie on the terrain")
      ->required()
      ->allow_extra_args(false)
      ->take_last()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--controller", a->controller,
                  "What the navigation companion talks to: core (core::Controller in process, default) or hil (the "
                  "firmware .elf in simavr)")
      ->check(CLI::IsMember({"core", "hil"}));
  cmd->add_option("--calibration", a->calibration,
                  "Calibration file from `georover calibrate` (chi, gyro bias); default: chi 1.65 and the gyro bias measured while standing");
  cmd->add_option("--out", a->out, "Output folder (default out/navigate/<scenario name>)");
  cmd->add_flag("--no-log", a->no_log, "Write no output files");
  const std::string def = default_firmware();
  cmd->add_option("--firmware", a->firmware,
                  "Firmware .elf for --controller hil" + (def.empty() ? std::string() : std::string("; default: ") + def));
  add_integer(*cmd, "--seed", &a->seed, scenario_key_spec("scenario.seed"), "Seed of the sensor noise; default: the scenario's");
  add_number(*cmd, "--goal-timeout", &a->goal_timeout_s, NumericSpec{1, 86400, false, false, false, "s"},
             "Simulated time allowed per goal (s); a goal not reached by then is 'timeout'");
  cmd->add_flag("--json", a->json, "Print the result as JSON");
  add_port_options(*cmd, &a->port, &a->baud,
                   "Drive a real robot on this serial port (e.g. /dev/ttyACM0, or the path `georover hil --pty` prints) at "
                   "wall-clock pace instead of the simulator; the scenario describes the robot and its ground's bounds, and "
                   "the truth-based figures are absent (null)");
  cmd->add_option("--serve", a->serve,
                  "Serve the live dashboard on [ADDR:]PORT (default address 127.0.0.1; PORT 0 = any free port; the URL is "
                  "printed), with the operator's E-STOP, MANUAL joystick and AUTONOMY; on any address but a loopback one, "
                  "commands need the printed token");
  cmd->add_flag("--real-time", a->real_time, "Pace the simulation at wall-clock speed (to watch it on the dashboard)");
  cmd->callback([a, exit_code] {
    const char* who = "georover navigate";
    sim::Scenario sc;
    try {
      sc = load_scenario_arg(a->scenario, who);
    } catch (const sim::ScenarioError& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    const NavigateMapBounds bounds = navigate_map_bounds(sc);
    std::vector<nav::NavGoal> goals;
    for (const std::string& text : a->goals) {
      std::string why;
      const auto g = parse_goal(text, bounds, &why);
      if (!g) {
        std::cerr << who << ": --goal: " << why << "\n";
        *exit_code = kExitBadInput;
        return;
      }
      goals.push_back(*g);
    }
    nav::NavigateParams np = navigate_params_for(sc, goals);
    np.goal_timeout_s = a->goal_timeout_s;
    std::string calibration_note;
    if (!apply_calibration_arg(a->calibration, np, &calibration_note, who, exit_code)) return;
    const bool real = !a->port.empty();
    std::unique_ptr<companion::SerialPort> port;
    std::unique_ptr<sim::RobotController> ctl;
    if (real) {
      port = open_port_arg(a->port, a->baud, who, "--port", exit_code);
      if (!port) return;
    } else {
      ctl = make_controller(sc, a->controller, a->firmware, who, exit_code);
      if (!ctl) return;
    }

    std::unique_ptr<nav::NavigateCompanion> comp;
    try {
      comp = std::make_unique<nav::NavigateCompanion>(np, sim::robot_config(sc), goals);
    } catch (const std::invalid_argument& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    const uint64_t seed = a->seed.value_or(sc.seed);
    // The live dashboard: the operator's gate stands between the navigation and the robot.
    ServedRun served;
    if (!serve_run(a->serve, who, "navigate " + sc.name, *comp, *comp, nullptr, sim::robot_config(sc), real, goals, exit_code, &served))
      return;
    companion::Companion* driven = served.driven;
    DashboardFeed* feed = served.feed.get();
    std::unique_ptr<sim::Simulation> simulation;
    if (!real) simulation = std::make_unique<sim::Simulation>(sc, seed, ctl.get(), driven);

    // Output folder and logs.
    namespace fs = std::filesystem;
    const std::string dir = a->out.empty() ? "out/navigate/" + sc.name : a->out;
    std::unique_ptr<LogObserver> log;
    std::unique_ptr<telemetry::CsvWriter> est_csv, goals_csv, plans_csv;
    int t_est = 0, t_plans = 0, t_events = 0, t_maps = 0, t_goals = 0;
    try {
      if (!a->no_log) {
        log = std::make_unique<LogObserver>(dir, sc, seed);
        fs::create_directories(fs::path(dir) / "map_snapshots");
        telemetry::SqliteLog& db = log->db();
        t_est = db.create_table("est_pose", {{"t_s", "REAL"}, {"x_m", "REAL"}, {"y_m", "REAL"}, {"yaw_rad", "REAL"},
                                             {"true_x_m", "REAL"}, {"true_y_m", "REAL"}, {"true_yaw_rad", "REAL"},
                                             {"error_m", "REAL"}, {"chi", "REAL"}, {"gyro_bias_radps", "REAL"},
                                             {"goal", "INTEGER"}, {"cmd_v_mps", "REAL"}, {"cmd_omega_radps", "REAL"},
                                             {"free_ahead_m", "REAL"}, {"obstacle_m", "REAL"}});
        t_plans = db.create_table("plans", {{"t_s", "REAL"}, {"goal", "INTEGER"}, {"status", "TEXT"}, {"reason", "TEXT"},
                                            {"length_m", "REAL"}, {"points", "TEXT"}});
        t_events = db.create_table("nav_events", {{"t_s", "REAL"}, {"kind", "TEXT"}, {"detail", "TEXT"}});
        t_maps = db.create_table("map_snapshots", {{"t_s", "REAL"}, {"file", "TEXT"}, {"occupied_cells", "INTEGER"},
                                                   {"free_cells", "INTEGER"}});
        t_goals = db.create_table("goals", {{"goal", "INTEGER"}, {"x_m", "REAL"}, {"y_m", "REAL"}, {"yaw_rad", "REAL"},
                                            {"status", "TEXT"}, {"time_s", "REAL"}, {"error_m", "REAL"}, {"reason", "TEXT"}});
        est_csv = std::make_unique<telemetry::CsvWriter>(
            (fs::path(dir) / "est_pose.csv").string(),
            std::vector<std::string>{"t_s", "x_m", "y_m", "yaw_rad", "true_x_m", "true_y_m", "true_yaw_rad", "error_m", "chi",
                                     "gyro_bias_radps", "goal", "cmd_v_mps", "cmd_omega_radps", "free_ahead_m", "obstacle_m"});
        plans_csv = std::make_unique<telemetry::CsvWriter>(
            (fs::path(dir) / "plans.csv").string(),
            std::vector<std::string>{"t_s", "goal", "status", "reason", "length_m", "points"});
        goals_csv = std::make_unique<telemetry::CsvWriter>(
            (fs::path(dir) / "goals.csv").string(),
            std::vector<std::string>{"goal", "x_m", "y_m", "yaw_rad", "status", "time_s", "error_m", "reason"});
      }
    } catch (const std::exception& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitFailure;
      return;
    }

    auto snapshot = [&](double t_s, const std::string& base) {
      const nav::OccupancyGrid& g = comp->grid();
      int64_t occ = 0, fre = 0;
      for (int cy = 0; cy < g.geometry().height_cells; ++cy)
        for (int cx = 0; cx < g.geometry().width_cells; ++cx) {
          const nav::CellState s = g.state(cx, cy);
          occ += s == nav::CellState::kOccupied;
          fre += s == nav::CellState::kFree;
        }
      nav::write_map_server(g, (fs::path(dir) / base).string());
      log->db().insert_mixed(t_maps, {t_s, 0, double(occ), double(fre)}, {nullptr, (base + ".pgm").c_str(), nullptr, nullptr});
    };

    // Truth, outside the companion layer.
    const size_t n_goals = goals.size();
    std::vector<double> goal_error(n_goals, NAN);
    std::vector<bool> goal_seen(n_goals, false);
    double pose_error_max = 0, pose_error_now = 0, t_s = 0, next_est_s = 0, next_snapshot_s = 30;
    const bool tty = isatty(STDERR_FILENO) && !a->json;
    auto wall0 = std::chrono::steady_clock::now();
    auto next_draw = wall0;
    bool drawn = false;
    double bound_s = np.initial_scan_s + 40.0;
    for (size_t i = 0; i < n_goals; ++i) bound_s += np.goal_timeout_s + 1.0;
    sim::RunOptions opt;
    opt.duration_s = bound_s;
    std::string io_error;
    // One tick of progress and logging at time t_s; truth = the simulator's pose (NaN on a real robot).
    auto tick = [&](double truth_x, double truth_y, double truth_yaw) {
      if (feed) feed->tick(t_s);
      const nav::Pose2d e = comp->pose();
      if (tty && std::chrono::steady_clock::now() >= next_draw) {
        next_draw = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
        const int k = comp->active_goal();
        if (k >= 0)
          std::fprintf(stderr, "\r  goal %d/%zu (%.2f, %.2f): %.1f m left, %.2f m/s, %.0f s %s   ", k + 1, n_goals,
                       goals[size_t(k)].x_m, goals[size_t(k)].y_m, comp->remaining_m(), comp->last_command().v_mps, t_s,
                       real ? "on the robot" : "simulated");
        else
          std::fprintf(stderr, "\r  scanning, %.0f s %s                                        ", t_s, real ? "on the robot" : "simulated");
        drawn = true;
      }
      if (!log || !io_error.empty()) return;
      try {
        if (t_s >= next_est_s) {
          next_est_s += 0.1;
          const nav::Twist2d c = comp->last_command();
          const double row[15] = {t_s, e.x_m, e.y_m, e.yaw_rad, truth_x, truth_y, truth_yaw, real ? NAN : pose_error_now, comp->ekf().chi(),
                                  comp->gyro_bias_radps(), double(comp->active_goal() + 1), c.v_mps, c.omega_radps,
                                  comp->free_ahead_m(), std::min(comp->obstacle_distance_m(), 99.0)};
          log->db().insert(t_est, row, 15);
          est_csv->row(row, 15);
        }
        for (const nav::PlanRecord& pr : comp->take_plans()) {
          std::string pts;
          char buf[48];
          for (const nav::PointXY& q : pr.path) {
            std::snprintf(buf, sizeof buf, "%s%.3f %.3f", pts.empty() ? "" : ";", q.x_m, q.y_m);
            pts += buf;
          }
          log->db().insert_mixed(t_plans, {pr.t_s, double(pr.goal_index + 1), 0, 0, pr.length_m, 0},
                                 {nullptr, nullptr, pr.status.c_str(), pr.reason.c_str(), nullptr, pts.c_str()});
          char t[32], g[16], l[32];
          std::snprintf(t, sizeof t, "%.3f", pr.t_s);
          std::snprintf(g, sizeof g, "%d", pr.goal_index + 1);
          std::snprintf(l, sizeof l, "%.3f", pr.length_m);
          plans_csv->row_text({t, g, pr.status, pr.reason, l, pts});
        }
        for (const nav::NavEvent& ev : comp->take_events())
          log->db().insert_mixed(t_events, {ev.t_s, 0, 0}, {nullptr, ev.kind.c_str(), ev.detail.c_str()});
        if (t_s >= next_snapshot_s) {
          char base[64];
          std::snprintf(base, sizeof base, "map_snapshots/map_%05.0fs", next_snapshot_s);
          snapshot(t_s, base);
          next_snapshot_s += 30;
        }
      } catch (const std::exception& x) {
        io_error = x.what();
      }
    };
    opt.on_step = [&] {
      t_s += sc.step_s;
      if (a->real_time) pace_to_wall_clock(wall0, t_s);  // simulated time never runs ahead of the wall clock
      const sim::VehicleState& v = simulation->vehicle().state();
      const nav::Pose2d e = comp->pose();
      pose_error_now = std::hypot(e.x_m - v.x_m, e.y_m - v.y_m);
      pose_error_max = std::max(pose_error_max, pose_error_now);
      for (size_t i = 0; i < n_goals; ++i) {
        const nav::GoalResult& r = comp->goals()[i];
        if (!goal_seen[i] && r.end_s >= 0) {
          goal_seen[i] = true;
          goal_error[i] = std::hypot(v.x_m - goals[i].x_m, v.y_m - goals[i].y_m);
        }
      }
      tick(v.x_m, v.y_m, v.yaw_rad);
    };
    const StopSignals stop_signals;
    opt.stop_requested = [&] { return comp->finished() || StopSignals::signal() != 0 || !io_error.empty(); };
    sim::RunSummary s;
    companion::PortRunResult link_run;
    if (real) {
      companion::PortRunParams pp;
      pp.max_duration_s = bound_s;
      const auto on_event = link_event_sink(log ? &log->db() : nullptr, t_events, &io_error, a->json, &drawn);
      link_run = companion::run_over_port(*driven, *port, pp,
                                          [&](double t) {
                                            t_s = t;
                                            tick(NAN, NAN, NAN);
                                            return opt.stop_requested();
                                          },
                                          on_event);
      s.sim_time_s = link_run.wall_s;
      s.distance_m = NAN;
    } else {
      s = simulation->run(opt, log.get());
    }
    if (drawn) std::fprintf(stderr, "\n");
    if (feed) feed->publish(s.sim_time_s);
    const int stopped_by = StopSignals::signal();
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    nlohmann::json j;
    j["status"] = stopped_by ? "interrupted" : comp->finished() ? "done" : real && link_run.end != companion::PortRunEnd::kDurationLimit ? "link_failed" : "time_limit";
    j["scenario"] = sc.name;
    j["controller"] = real ? "port" : a->controller;
    j["seed"] = seed;
    j["calibration"] = calibration_note;
    nlohmann::json jg = nlohmann::json::array();
    int reached = 0;
    for (size_t i = 0; i < n_goals; ++i) {
      const nav::GoalResult& r = comp->goals()[i];
      const std::string st = r.status == nav::GoalStatus::kActive || r.status == nav::GoalStatus::kPending
                                 ? "timeout"
                                 : nav::to_string(r.status);
      reached += r.status == nav::GoalStatus::kReached;
      const double time_s = r.start_s >= 0 ? (r.end_s >= 0 ? r.end_s : s.sim_time_s) - r.start_s : 0.0;
      jg.push_back({{"x_m", goals[i].x_m},
                    {"y_m", goals[i].y_m},
                    {"yaw_rad", num_or_null(goals[i].yaw_rad)},
                    {"status", st},
                    {"time_s", time_s},
                    {"error_m", num_or_null(goal_error[i])},
                    {"plans", r.plans},
                    {"reason", r.reason}});
    }
    j["goals"] = jg;
    j["goals_reached"] = reached;
    j["sim_time_s"] = s.sim_time_s;
    j["wall_s"] = wall_s;
    if (real) {
      // A real robot: no truth, so nothing of it is reported.
      for (const char* k : {"distance_m", "collisions", "tipped_over", "max_tilt_deg", "pose_error_final_m", "pose_error_max_m"})
        j[k] = nullptr;
      j["port"] = a->port;
      j["link"] = link_json(link_run);
    } else {
      j["distance_m"] = s.distance_m;
      j["collisions"] = s.collisions;
      j["tipped_over"] = s.tipped_over;
      j["max_tilt_deg"] = s.max_tilt_deg;
      j["pose_error_final_m"] = pose_error_now;
      j["pose_error_max_m"] = pose_error_max;
    }
    j["replans"] = comp->replans();
    j["safety_stops"] = comp->safety_stops();
    j["backoffs"] = comp->backoffs();
    j["scan_matches"] = {{"tried", comp->matches_tried()},
                         {"accepted", comp->matches_accepted()},
                         {"too_few_points", comp->match_status_counts()[1]},
                         {"poor", comp->match_status_counts()[2]},
                         {"degenerate", comp->match_status_counts()[3]}};
    j["scan_points"] = {{"mapped", comp->points_mapped()}, {"dropped", comp->points_dropped()}};
    j["chi_estimated"] = comp->ekf().chi();
    j["gyro_bias_estimated_radps"] = comp->gyro_bias_radps();
    j["point_period_s"] = comp->point_period_s();
    j["frame_errors"] = comp->link().health().frame_errors;
    if (served.dash) j["dashboard"] = served.summary();
    j["interrupted"] = stopped_by == SIGINT ? nlohmann::json("SIGINT") : stopped_by == SIGTERM ? nlohmann::json("SIGTERM") : nlohmann::json(nullptr);
    if (log) {
      try {
        for (const nav::PlanRecord& pr : comp->take_plans()) (void)pr;
        for (const nav::NavEvent& ev : comp->take_events())
          log->db().insert_mixed(t_events, {ev.t_s, 0, 0}, {nullptr, ev.kind.c_str(), ev.detail.c_str()});
        for (size_t i = 0; i < n_goals; ++i) {
          const nlohmann::json& g = jg[i];
          const std::string st = g["status"].get<std::string>(), reason = g["reason"].get<std::string>();
          log->db().insert_mixed(t_goals, {double(i + 1), goals[i].x_m, goals[i].y_m, goals[i].yaw_rad, 0, g["time_s"].get<double>(), goal_error[i], 0},
                                 {nullptr, nullptr, nullptr, nullptr, st.c_str(), nullptr, nullptr, reason.c_str()});
          char b[5][40];
          std::snprintf(b[0], 40, "%zu", i + 1);
          std::snprintf(b[1], 40, "%.3f", goals[i].x_m);
          std::snprintf(b[2], 40, "%.3f", goals[i].y_m);
          std::snprintf(b[3], 40, "%.4f", goals[i].yaw_rad);
          std::snprintf(b[4], 40, "%.3f", g["time_s"].get<double>());
          char e[40];
          std::snprintf(e, 40, "%.4f", goal_error[i]);
          goals_csv->row_text({b[0], b[1], b[2], b[3], st, b[4], e, reason});
        }
        snapshot(s.sim_time_s, "map");
        est_csv->close();
        plans_csv->close();
        goals_csv->close();
        j["files"] = {dir + "/log.sqlite", dir + "/map.pgm", dir + "/map.yaml", dir + "/est_pose.csv", dir + "/plans.csv",
                      dir + "/goals.csv", dir + "/samples.csv", dir + "/map_snapshots/"};
        log->finish(j.dump());
      } catch (const std::exception& x) {
        io_error = x.what();
      }
    }
    if (!io_error.empty()) {
      std::cerr << who << ": " << io_error << "\n";
      *exit_code = kExitFailure;
      return;
    }
    if (a->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("scenario %s (%s), seed %llu, controller %s, calibration %s\n", sc.name.c_str(), sc.source.c_str(),
                  static_cast<unsigned long long>(seed), real ? "port" : a->controller.c_str(), calibration_note.c_str());
      for (size_t i = 0; i < n_goals; ++i) {
        const nlohmann::json& g = jg[i];
        std::printf("  goal %zu (%.2f, %.2f)  %-11s  %6.1f s  error %.3f m  %s\n", i + 1, goals[i].x_m, goals[i].y_m,
                    g["status"].get<std::string>().c_str(), g["time_s"].get<double>(), goal_error[i],
                    g["reason"].get<std::string>().c_str());
      }
      if (real) {
        std::printf("  run             %s: %.1f s on the robot on %s; link %s%s%s; %llu telemetry frames, %d losses, %d reconnects\n",
                    j["status"].get<std::string>().c_str(), s.sim_time_s, a->port.c_str(), companion::to_string(link_run.end),
                    link_run.message.empty() ? "" : ": ", link_run.message.c_str(),
                    static_cast<unsigned long long>(link_run.telemetry_frames), link_run.link_losses, link_run.reconnects);
        std::printf("  localisation    chi %.3f; %d of %d scan matches accepted (no truth on a real robot)\n", comp->ekf().chi(),
                    comp->matches_accepted(), comp->matches_tried());
      } else {
        std::printf("  run             %s: %.1f s simulated in %.2f s wall; %.2f m driven; %d collisions; %s\n",
                    j["status"].get<std::string>().c_str(), s.sim_time_s, wall_s, s.distance_m, s.collisions,
                    s.tipped_over ? "TIPPED OVER" : "upright");
        std::printf("  localisation    pose error final %.3f m, max %.3f m; chi %.3f; %d of %d scan matches accepted\n",
                    pose_error_now, pose_error_max, comp->ekf().chi(), comp->matches_accepted(), comp->matches_tried());
      }
      std::printf("  planning        %d replans, %d safety stops, %d back-offs\n", comp->replans(), comp->safety_stops(),
                  comp->backoffs());
      if (log) std::printf("  outputs         %s/{log.sqlite,map.pgm,map.yaml,est_pose.csv,plans.csv,goals.csv,...}\n", dir.c_str());
    }
    std::fflush(stdout);
    *exit_code = stopped_by ? 128 + stopped_by : kExitOk;
    if (real && !stopped_by && (link_run.end == companion::PortRunEnd::kNoTelemetry || link_run.end == companion::PortRunEnd::kLinkLost)) {
      std::cerr << who << ": " << link_run.message << "\n";
      *exit_code = kExitFailure;
    }
  });
}

}  // namespace georover_cli
