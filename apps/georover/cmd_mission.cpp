// georover mission — the main job: mission::MissionCompanion (companion layer) explores, measures, decides,
// returns and reports; the figures that need the simulator's truth (coverage, pose and home errors, the
// hazards' true errors) are computed here, outside the companion layer.
#include "apps/georover/cmd_mission.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <deque>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "apps/georover/cmd_navigate.h"
#include "apps/georover/commands.h"
#include "apps/georover/controller_arg.h"
#include "apps/georover/options.h"
#include "apps/georover/scenario_arg.h"
#include "apps/georover/sim_log.h"
#include "apps/georover/stop_signals.h"
#include "apps/georover/dashboard_feed.h"
#include "apps/georover/mission_log_report.h"
#include "apps/georover/port_arg.h"
#include "nav/calibration.h"
#include "nav/map_server.h"
#include "nav/traversability.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"
#include "telemetry/csv_writer.h"
#include "telemetry/mission_report.h"

namespace georover_cli {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct MissionArgs {
  std::string scenario;
  std::string controller = "core";
  std::string calibration;
  std::string out;
  std::string firmware;
  std::optional<uint64_t> seed;
  std::optional<double> duration_s;
  std::string gas_r0;
  bool json = false;
  bool no_log = false;
  bool no_report = false;
  std::string port;        // a real robot's serial port; empty: the simulator
  std::string board_port;  // the sensor board's serial port (with --port)
  int baud = 115200;
  std::string serve;       // [ADDR:]PORT of the live dashboard; empty: none
  bool real_time = false;  // pace the simulation at wall-clock speed
};

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string timestamp() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y%m%dT%H%M%SZ", &tm);
  return b;
}

}  // namespace

nav::GridGeometry mission_map_geometry(const sim::Scenario& sc, double resolution_m) {
  if (sc.mission.area.size() >= 3) {
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const auto& v : sc.mission.area) {
      x0 = std::min(x0, v.first), x1 = std::max(x1, v.first);
      y0 = std::min(y0, v.second), y1 = std::max(y1, v.second);
    }
    x0 = std::min(x0, sc.start_x_m), x1 = std::max(x1, sc.start_x_m);
    y0 = std::min(y0, sc.start_y_m), y1 = std::max(y1, sc.start_y_m);
    const double m = 1.0;
    return nav::grid_from_bounds(x0 - m, y0 - m, x1 + m, y1 + m, resolution_m);
  }
  if (!sc.terrain && sc.obstacles) {
    // What the walls enclose: their bounding box (with the start) and the same margin.
    sim::Vec2 lo, hi;
    if (sc.obstacles->bounds(&lo, &hi)) {
      const double m = 1.0;
      return nav::grid_from_bounds(std::min(lo.x(), sc.start_x_m) - m, std::min(lo.y(), sc.start_y_m) - m,
                                   std::max(hi.x(), sc.start_x_m) + m, std::max(hi.y(), sc.start_y_m) + m, resolution_m);
    }
  }
  return navigate_map_geometry(sc, {}, resolution_m);
}

mission::MissionParams mission_params_for(const sim::Scenario& sc) {
  mission::MissionParams p;
  p.nav = navigate_params_for(sc, {});
  p.nav.map = mission_map_geometry(sc, 0.05);
  // A mission turns on the spot at every goal it is given (frontiers, samples, anomalies, home): its paths keep
  // the footprint's circumscribed radius + 0.03 m clear of what the map shows, so that a turn on the spot
  // anywhere on them is clear (navigate's radius, midway between the inscribed and circumscribed radii, let
  // such a turn swing a corner into a block's edge). Narrower passages take the planner's tight fallback.
  p.nav.planner.blocked_cost = std::max<uint8_t>(
      1, nav::inflation_cost(p.nav.costmap, nav::circumscribed_radius_m(p.nav.costmap) + 0.03));
  p.spec = sc.mission;
  p.battery_capacity_ah = sc.vehicle.battery.capacity_ah;
  p.initial_state_of_charge = 1.0;
  p.tube.sensitivity_cps_per_usv_h = sc.sensors.geiger.sensitivity_cps_per_usv_h;
  p.tube.dead_time_s = sc.sensors.geiger.dead_time_s;
  p.tube.tube_background_cps = sc.sensors.geiger.background_cps;
  p.hazards.radiation.sensitivity_cps_per_usv_h = p.tube.sensitivity_cps_per_usv_h;
  p.hazards.radiation.dead_time_s = p.tube.dead_time_s;
  p.hazards.radiation.tube_background_cps = p.tube.tube_background_cps;
  // The gas boards as built (load resistor, supply); R0 is measured in clean air at the start.
  p.methane_curve.load_ohm = sc.sensors.methane.load_ohm;
  p.methane_curve.supply_v = sc.sensors.methane.supply_v;
  p.co_curve.load_ohm = sc.sensors.co.load_ohm;
  p.co_curve.supply_v = sc.sensors.co.supply_v;
  p.temperature_tau_s = sc.sensors.temperature.tau_s;
  p.gas_warmup_s = std::max(sc.sensors.methane.warmup_s + sc.sensors.methane.power_on_s,
                            sc.sensors.co.warmup_s + sc.sensors.co.power_on_s);
  return p;
}

namespace {

// Slope (rad) of the ground at (x, y).
double ground_slope_rad(const sim::Scenario& sc, double x, double y) {
  const Eigen::Vector3d n = sc.ground->at(x, y).normal_W;
  return std::acos(std::clamp(n.z(), -1.0, 1.0));
}

}  // namespace

std::vector<uint8_t> reachable_free_mask(const sim::Scenario& sc, const mission::MissionParams& p) {
  const nav::GridGeometry& g = p.nav.map;
  const size_t n = size_t(g.width_cells) * size_t(g.height_cells);
  nav::Polygon area;
  for (const auto& v : p.spec.area) area.vertices.push_back(nav::PointXY{v.first, v.second});
  const double blocked_r = nav::navigate_blocked_radius_m(p.nav.costmap);
  // The steepest ground the rover may stand on in any heading: the worst-heading margin above the stop margin.
  const nav::RectForceAngle model(p.nav.traversability.support);
  double max_slope = 0;
  for (double s = 0; s < 1.2; s += 0.005)
    if (nav::worst_heading_tip_margin_rad(model, s) > p.nav.tip_margin_stop_rad) max_slope = s;
  std::vector<uint8_t> free(n, 0), centre_ok(n, 0);
  for (int cy = 0; cy < g.height_cells; ++cy)
    for (int cx = 0; cx < g.width_cells; ++cx) {
      const double x = g.origin_x_m + (cx + 0.5) * g.resolution_m, y = g.origin_y_m + (cy + 0.5) * g.resolution_m;
      if (area.vertices.size() >= 3 && !nav::point_in_polygon(area, nav::PointXY{x, y})) continue;
      if (sc.terrain) {
        const sim::GridSpec& t = sc.terrain->grid();
        if (x < t.origin_x_m || y < t.origin_y_m || x > t.origin_x_m + (t.cols - 1) * t.cell_m ||
            y > t.origin_y_m + (t.rows - 1) * t.cell_m)
          continue;
      }
      const sim::Vec2 q(x, y);
      const double d = sc.obstacles && !sc.obstacles->empty() ? (sc.obstacles->inside(q) ? 0.0 : sc.obstacles->distance_m(q)) : 1e9;
      if (d <= 0.5 * g.resolution_m) continue;
      free[g.index(cx, cy)] = 1;
      if (d >= blocked_r && ground_slope_rad(sc, x, y) <= max_slope) centre_ok[g.index(cx, cy)] = 1;
    }
  // Flood from the start over cells the centre may occupy, then 0.5 m further through free cells.
  std::vector<float> dist(n, INFINITY);
  std::deque<int> queue;
  nav::CellXY s;
  if (!g.cell_of(sc.start_x_m, sc.start_y_m, s)) return std::vector<uint8_t>(n, 0);
  const int si = g.index(s.cx, s.cy);
  dist[size_t(si)] = 0;
  queue.push_back(si);
  // Label-correcting relaxation over the 8 neighbours: step(i, j, k) is the distance j gets from i (k < 4: a
  // side step), infinite where it may not be entered.
  const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  auto relax = [&](auto step) {
    while (!queue.empty()) {
      const int i = queue.front();
      queue.pop_front();
      const int cx = i % g.width_cells, cy = i / g.width_cells;
      for (int k = 0; k < 8; ++k) {
        const int nx = cx + dx[k], ny = cy + dy[k];
        if (!g.contains(nx, ny)) continue;
        const int j = g.index(nx, ny);
        const float nd = step(i, j, k);
        if (nd < dist[size_t(j)]) {
          dist[size_t(j)] = nd;
          queue.push_back(j);
        }
      }
    }
  };
  relax([&](int, int j, int) { return centre_ok[size_t(j)] ? 0.0f : INFINITY; });
  // Then the 0.5 m growth through free cells, by step lengths.
  const double grow = 0.5;
  for (size_t i = 0; i < n; ++i)
    if (dist[i] == 0) queue.push_back(int(i));
  relax([&](int i, int j, int k) {
    if (!free[size_t(j)]) return float(INFINITY);
    const float nd = dist[size_t(i)] + float((k < 4 ? 1.0 : std::sqrt(2.0)) * g.resolution_m);
    return nd <= grow ? nd : float(INFINITY);
  });
  std::vector<uint8_t> mask(n, 0);
  for (size_t i = 0; i < n; ++i) mask[i] = free[i] && std::isfinite(dist[i]);
  return mask;
}

double coverage_fraction(const std::vector<uint8_t>& mask, const mission::MissionCompanion& m) {
  const nav::OccupancyGrid& grid = m.navigation().grid();
  const nav::GridGeometry& g = grid.geometry();
  int64_t total = 0, seen = 0;
  for (int cy = 0; cy < g.height_cells; ++cy)
    for (int cx = 0; cx < g.width_cells; ++cx) {
      if (!mask[size_t(g.index(cx, cy))]) continue;
      ++total;
      seen += grid.state(cx, cy) != nav::CellState::kUnknown;
    }
  return total ? double(seen) / double(total) : NAN;
}

std::vector<TrueSource> true_sources(const sim::Scenario& sc) {
  std::vector<TrueSource> out;
  if (!sc.fields) return out;
  const sim::Fields& f = *sc.fields;
  for (const sim::GasPlume& g : f.plumes()) {
    const char* k = g.gas == sim::Gas::kMethane ? "methane" : g.gas == sim::Gas::kCarbonMonoxide ? "co" : "h2s";
    out.push_back({k, g.position_W_m.x(), g.position_W_m.y()});
  }
  for (const sim::OxygenDepletion& o : f.oxygen_depletions()) out.push_back({"oxygen", o.position_W_m.x(), o.position_W_m.y()});
  for (const sim::RadiationSource& r : f.radiation_sources()) out.push_back({"radiation", r.position_W_m.x(), r.position_W_m.y()});
  for (const sim::HotSpot& h : f.hot_spots())
    if (h.excess_c > 0) out.push_back({"temperature", h.position_W_m.x(), h.position_W_m.y()});
  for (const sim::SeismicEvent& e : f.seismic_events()) out.push_back({"seismic", e.hypocentre_W_m.x(), e.hypocentre_W_m.y()});
  return out;
}

void register_mission(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<MissionArgs>();
  auto* cmd = app.add_subcommand(
      "mission",
      "The main job: explore the area on its own, measure every hazard where it is, decide, come home and report "
      "(report.html, SQLite log, map, CSVs)");
  cmd->add_option("scenario", a->scenario,
                  std::string("Scenario file, or the name of an embedded one; default: the embedded ") + kDefaultMissionScenario);
  cmd->add_option("--controller", a->controller,
                  "What the companion talks to: core (core::Controller in process, default) or hil (the firmware .elf in simavr)")
      ->check(CLI::IsMember({"core", "hil"}));
  cmd->add_option("--calibration", a->calibration, "Calibration file from `georover calibrate` (chi, gyro bias)");
  cmd->add_option("--out", a->out, "Output folder (default ./georover-out/<scenario>-<UTC time>/)");
  cmd->add_flag("--no-log", a->no_log, "Write no output files");
  const std::string def = default_firmware();
  cmd->add_option("--firmware", a->firmware,
                  "Firmware .elf for --controller hil" + (def.empty() ? std::string() : std::string("; default: ") + def));
  add_integer(*cmd, "--seed", &a->seed, scenario_key_spec("scenario.seed"), "Seed of the sensor noise; default: the scenario's");
  add_number(*cmd, "--duration", &a->duration_s, NumericSpec{1, 86400, false, false, false, "s"},
             "Longest simulated time (s); default: the mission's time budget plus the warm-up and the way home");
  cmd->add_option("--gas-r0", a->gas_r0,
                  "R0 of the MQ-4 and MQ-7 measured beforehand in clean air, METHANE_OHM,CO_OHM (each in [1, 1e8] ohm); "
                  "default: measured standing at home after the heaters' warm-up, which assumes the air there is clean");
  cmd->add_flag("--json", a->json, "Print the result as JSON");
  add_port_options(*cmd, &a->port, &a->baud,
                  "Run the mission on a real robot on this serial port (e.g. /dev/ttyACM0, or the path `georover hil --pty` "
                  "prints) at wall-clock pace instead of the simulator; the scenario describes the robot, its area and "
                  "mission; the truth-based figures (coverage, collisions, home and pose errors, hazards' true errors) are "
                  "absent (null)");
  cmd->add_option("--board-port", a->board_port,
                  "With --port: the sensor board's serial port (gas, O2/H2S, Geiger, seismic, probe, battery; "
                  "core/board_protocol.h), e.g. /dev/ttyUSB0 or the second path `georover hil --pty` prints; its bit rate "
                  "is the scenario's [sensor_board] baud");
  cmd->add_option("--serve", a->serve,
                  "Serve the live dashboard on [ADDR:]PORT (default address 127.0.0.1; PORT 0 = any free port; the URL is "
                  "printed): map, track, hazards, state, sensors, decisions, link, and the operator's E-STOP, MANUAL "
                  "joystick and AUTONOMY buttons. On any address but a loopback one, commands need the printed token");
  cmd->add_flag("--real-time", a->real_time, "Pace the simulation at wall-clock speed (to watch it on the dashboard)");
  cmd->callback([a, exit_code] {
    const char* who = "georover mission";
    sim::Scenario sc;
    try {
      sc = load_scenario_arg(a->scenario.empty() ? kDefaultMissionScenario : a->scenario, who);
    } catch (const sim::ScenarioError& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    if (!sc.sensors.scanner_enabled) {
      std::cerr << who << ": the scenario has no scanner ([sensors.scanner] enabled = false): exploration needs one\n";
      *exit_code = kExitBadInput;
      return;
    }
    mission::MissionParams mp = mission_params_for(sc);
    std::string calibration_note;
    if (!apply_calibration_arg(a->calibration, mp.nav, &calibration_note, who, exit_code)) return;
    if (!a->gas_r0.empty()) {
      const size_t comma = a->gas_r0.find(',');
      const NumericSpec r0{1, 1e8, false, false, false, "ohm"};
      std::string why;
      const auto m = comma == std::string::npos ? std::nullopt : parse_number(r0, a->gas_r0.substr(0, comma), &why);
      const auto c = comma == std::string::npos || !m ? std::nullopt : parse_number(r0, a->gas_r0.substr(comma + 1), &why);
      if (!m || !c) {
        std::cerr << who << ": --gas-r0: " << (why.empty() ? "must be METHANE_OHM,CO_OHM (got '" + a->gas_r0 + "')" : why) << "\n";
        *exit_code = kExitBadInput;
        return;
      }
      mp.methane_r0_ohm = m->real;
      mp.co_r0_ohm = c->real;
    }
    const bool real = !a->port.empty();
    if (!a->board_port.empty() && !real) {
      std::cerr << who << ": --board-port: needs --port (the simulator has its own sensor board)\n";
      *exit_code = kExitBadInput;
      return;
    }
    std::unique_ptr<companion::SerialPort> port, board_port;
    std::unique_ptr<sim::RobotController> ctl;
    if (real) {
      port = open_port_arg(a->port, a->baud, who, "--port", exit_code);
      if (!port) return;
      if (!a->board_port.empty()) {
        board_port = open_port_arg(a->board_port, int(sc.sensor_board.baud), who, "--board-port", exit_code);
        if (!board_port) return;
      } else if (sc.sensor_board.enabled && !a->json) {
        std::fprintf(stderr, "%s: no --board-port: the sensor board's quantities (gas, O2, H2S, dose rate, seismic, probe, "
                             "battery) will be missing and flagged\n", who);
      }
    } else {
      ctl = make_controller(sc, a->controller, a->firmware, who, exit_code);
      if (!ctl) return;
    }
    std::unique_ptr<mission::MissionCompanion> comp;
    try {
      comp = std::make_unique<mission::MissionCompanion>(mp, sim::robot_config(sc));
    } catch (const std::invalid_argument& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    const uint64_t seed = a->seed.value_or(sc.seed);
    // The live dashboard: the operator's gate stands between the mission and the robot.
    ServedRun served;
    if (!serve_run(a->serve, who, "mission " + sc.name, *comp, comp->navigation(), comp.get(), sim::robot_config(sc), real, {}, exit_code, &served))
      return;
    companion::Companion* driven = served.driven;
    DashboardFeed* feed = served.feed.get();
    std::unique_ptr<sim::Simulation> simulation;
    if (!real) simulation = std::make_unique<sim::Simulation>(sc, seed, ctl.get(), driven);
    // Truth, outside the companion layer (none on a real robot).
    const std::vector<uint8_t> mask = real ? std::vector<uint8_t>() : reachable_free_mask(sc, mp);
    const std::vector<TrueSource> sources = real ? std::vector<TrueSource>() : true_sources(sc);

    // Outputs.
    namespace fs = std::filesystem;
    const std::string dir = a->out.empty() ? "georover-out/" + sc.name + "-" + timestamp() : a->out;
    std::unique_ptr<LogObserver> log;
    std::unique_ptr<telemetry::CsvWriter> readings_csv, decisions_csv;
    int t_readings = 0, t_decisions = 0, t_hazards = 0, t_probe = 0, t_maps = 0, t_nav_events = 0;
    const std::vector<std::string> reading_cols = {
        "t_s", "x_m", "y_m", "yaw_rad", "true_x_m", "true_y_m", "pose_error_m", "state", "methane_raw_ppm", "methane_ppm",
        "co_raw_ppm", "co_ppm", "h2s_ppm", "oxygen_vol_pct", "dose_usv_h", "temperature_c", "tilt_rad", "tip_margin_rad",
        "battery_v", "battery_a", "soc", "energy_wh", "accel_rms_mps2", "cmd_v_mps", "cmd_omega_radps", "coverage"};
    try {
      if (!a->no_log) {
        log = std::make_unique<LogObserver>(dir, sc, seed);
        std::vector<telemetry::Column> cols;
        for (const std::string& c : reading_cols) cols.push_back({c, "REAL"});
        t_readings = log->db().create_table("mission_readings", cols);
        t_decisions = log->db().create_table("decisions", {{"t_s", "REAL"}, {"from_state", "TEXT"}, {"to_state", "TEXT"},
                                                           {"reason", "TEXT"}, {"x_m", "REAL"}, {"y_m", "REAL"},
                                                           {"methane_ppm", "REAL"}, {"co_ppm", "REAL"}, {"h2s_ppm", "REAL"},
                                                           {"oxygen_vol_pct", "REAL"}, {"dose_usv_h", "REAL"},
                                                           {"temperature_c", "REAL"}, {"tip_margin_rad", "REAL"}});
        t_nav_events = log->db().create_table("nav_events", {{"t_s", "REAL"}, {"kind", "TEXT"}, {"detail", "TEXT"}});
        t_hazards = log->db().create_table("hazards", {{"kind", "TEXT"}, {"x_m", "REAL"}, {"y_m", "REAL"}, {"peak", "REAL"},
                                                       {"unit", "TEXT"}, {"uncertainty_m", "REAL"}, {"true_error_m", "REAL"},
                                                       {"t_s", "REAL"}, {"note", "TEXT"}});
        t_probe = log->db().create_table("probe_samples", {{"name", "TEXT"}, {"x_m", "REAL"}, {"y_m", "REAL"}, {"t_s", "REAL"},
                                                           {"moisture_pct", "REAL"}, {"ph", "REAL"},
                                                           {"conductivity_us_cm", "REAL"}, {"temperature_c", "REAL"},
                                                           {"valid", "INTEGER"}, {"status", "TEXT"}});
        t_maps = log->db().create_table("map", {{"t_s", "REAL"}, {"file", "TEXT"}, {"origin_x_m", "REAL"}, {"origin_y_m", "REAL"},
                                                {"resolution_m", "REAL"}, {"width", "INTEGER"}, {"height", "INTEGER"},
                                                {"cells", "TEXT"}});
        readings_csv = std::make_unique<telemetry::CsvWriter>((fs::path(dir) / "mission_readings.csv").string(), reading_cols);
        decisions_csv = std::make_unique<telemetry::CsvWriter>(
            (fs::path(dir) / "decisions.csv").string(),
            std::vector<std::string>{"t_s", "from", "to", "reason", "x_m", "y_m"});
      }
    } catch (const std::exception& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitFailure;
      return;
    }

    // The map as text rows (0 free, 1 unknown, 2 occupied) for the SQLite log.
    auto map_text = [&]() {
      const nav::OccupancyGrid& g = comp->navigation().grid();
      std::string s;
      s.reserve(size_t(g.geometry().width_cells + 1) * size_t(g.geometry().height_cells));
      for (int cy = 0; cy < g.geometry().height_cells; ++cy) {
        for (int cx = 0; cx < g.geometry().width_cells; ++cx) s += char('0' + int(g.state(cx, cy)));
        s += '\n';
      }
      return s;
    };
    auto log_map = [&](double t_s, const std::string& file) {
      const nav::GridGeometry& g = comp->navigation().grid().geometry();
      const std::string cells = map_text();
      log->db().insert_mixed(t_maps, {t_s, 0, g.origin_x_m, g.origin_y_m, g.resolution_m, double(g.width_cells), double(g.height_cells), 0},
                             {nullptr, file.c_str(), nullptr, nullptr, nullptr, nullptr, nullptr, cells.c_str()});
    };

    // The decisions made since the last call, into the SQLite log and decisions.csv.
    auto write_new_decisions = [&]() {
      for (const nav::NavEvent& ev : comp->take_nav_events())
        log->db().insert_mixed(t_nav_events, {ev.t_s, 0, 0}, {nullptr, ev.kind.c_str(), ev.detail.c_str()});
      for (const mission::DecisionRecord& d : comp->take_new_decisions()) {
        const mission::Readings& q = d.readings;
        log->db().insert_mixed(t_decisions,
                               {d.t_s, 0, 0, 0, d.x_m, d.y_m, q.methane_ppm, q.co_ppm, q.h2s_ppm, q.oxygen_vol_pct, q.dose_usv_h,
                                q.temperature_c, q.tip_margin_rad},
                               {nullptr, d.from.c_str(), d.to.c_str(), d.reason.c_str(), nullptr, nullptr, nullptr, nullptr,
                                nullptr, nullptr, nullptr, nullptr, nullptr});
        char b[3][32];
        std::snprintf(b[0], 32, "%.2f", d.t_s);
        std::snprintf(b[1], 32, "%.3f", d.x_m);
        std::snprintf(b[2], 32, "%.3f", d.y_m);
        decisions_csv->row_text({b[0], d.from, d.to, d.reason, b[1], b[2]});
      }
    };

    // The run.
    std::vector<telemetry::ReportSeries> series;
    auto series_of = [&](const std::string& chart, const std::string& name) -> telemetry::ReportSeries& {
      for (auto& s : series)
        if (s.chart == chart && s.name == name) return s;
      series.push_back(telemetry::ReportSeries{chart, name, {}, {}});
      return series.back();
    };
    series.reserve(32);
    telemetry::ReportTrack est{"estimated", "#1f77b4", {}, {}}, truth{"true", "#d62728", {}, {}};
    double t_s = 0, next_row_s = 0, next_map_s = 60, pose_error_max = real ? NAN : 0, pose_error_now = real ? NAN : 0;
    double coverage = NAN;
    double next_coverage_s = 0, next_flush_s = 1.0;
    const bool tty = isatty(STDERR_FILENO) && !a->json;
    const auto wall0 = std::chrono::steady_clock::now();
    auto next_draw = wall0;
    bool drawn = false;
    const double bound_s = a->duration_s.value_or(mp.gas_warmup_s + mp.r0_calibration_s + mp.nav.initial_scan_s +
                                                  mp.spec.executive.time_budget_s + mp.return_goal_timeout_s + 60.0);
    sim::RunOptions opt;
    opt.duration_s = bound_s;
    std::string io_error;
    // The report's series (the same columns `georover replay` reads back from mission_readings).
    std::vector<std::pair<const ReportSeriesSpec*, size_t>> kSeries;
    for (const ReportSeriesSpec& sp : mission_report_series())
      for (size_t c = 0; c < reading_cols.size(); ++c)
        if (reading_cols[c] == sp.column) kSeries.emplace_back(&sp, c);
    // One tick at t_s; (truth_x, truth_y) the simulator's position (NaN on a real robot).
    auto tick = [&](double truth_x, double truth_y) {
      if (feed) feed->tick(t_s);
      const nav::Pose2d e = comp->navigation().pose();
      if (!real) {
        pose_error_now = std::hypot(e.x_m - truth_x, e.y_m - truth_y);
        pose_error_max = std::max(pose_error_max, pose_error_now);
      }
      if (!real && t_s >= next_coverage_s) {
        next_coverage_s = t_s + 5.0;
        coverage = coverage_fraction(mask, *comp);
      }
      if (tty && std::chrono::steady_clock::now() >= next_draw) {
        next_draw = std::chrono::steady_clock::now() + std::chrono::milliseconds(250);
        const size_t taken =
            size_t(std::count_if(comp->samples().begin(), comp->samples().end(), [](const mission::SampleRecord& r) { return r.taken; }));
        if (real)
          std::fprintf(stderr, "\r  %6.0f s on the robot  %-11s  explored %6.1f m2  hazards %zu  samples %zu   ", t_s,
                       mission::to_string(comp->state()), comp->explored_area_m2(), comp->hazards().size(), taken);
        else
          std::fprintf(stderr, "\r  %6.0f s  %-11s  explored %6.1f m2 (coverage %3.0f %%)  hazards %zu  samples %zu   ", t_s,
                       mission::to_string(comp->state()), comp->explored_area_m2(), 100.0 * coverage, comp->hazards().size(), taken);
        drawn = true;
      }
      if (t_s < next_row_s) return;
      next_row_s += 0.1;
      const mission::MissionReadings& r = comp->readings();
      const nav::Twist2d c = comp->navigation().last_command();
      const double row[26] = {t_s, e.x_m, e.y_m, e.yaw_rad, truth_x, truth_y, pose_error_now, double(int(comp->state())),
                              r.methane_raw_ppm, r.at_robot.methane_ppm, r.co_raw_ppm, r.at_robot.co_ppm, r.at_robot.h2s_ppm,
                              r.at_robot.oxygen_vol_pct, r.at_robot.dose_usv_h, r.at_robot.temperature_c,
                              comp->navigation().link().has_state() ? comp->navigation().link().state().tilt_rad : NAN,
                              r.at_robot.tip_margin_rad, r.battery_voltage_v, r.battery_current_a, r.state_of_charge,
                              r.energy_used_wh, r.accel_rms_mps2, c.v_mps, c.omega_radps, coverage};
      est.x_m.push_back(e.x_m), est.y_m.push_back(e.y_m);
      if (!real) truth.x_m.push_back(truth_x), truth.y_m.push_back(truth_y);
      for (const auto& [sp, col] : kSeries) {
        telemetry::ReportSeries& rs = series_of(sp->chart, sp->name);
        rs.t_s.push_back(t_s);
        rs.values.push_back(row[col]);
      }
      if (!log || !io_error.empty()) return;
      try {
        log->db().insert(t_readings, row, 26);
        readings_csv->row(row, 26);
        write_new_decisions();
        if (t_s >= next_flush_s) {  // the CSVs keep up with the log's commits (once per simulated second)
          next_flush_s += 1.0;
          readings_csv->flush();
          decisions_csv->flush();
        }
        if (t_s >= next_map_s) {
          next_map_s += 60;
          log_map(t_s, "");
        }
      } catch (const std::exception& x) {
        io_error = x.what();
      }
    };
    opt.on_step = [&] {
      t_s += sc.step_s;
      if (a->real_time) pace_to_wall_clock(wall0, t_s);  // simulated time never runs ahead of the wall clock
      const sim::VehicleState& v = simulation->vehicle().state();
      tick(v.x_m, v.y_m);
    };
    const StopSignals stop_signals;
    opt.stop_requested = [&] { return comp->finished() || StopSignals::signal() != 0 || !io_error.empty(); };
    sim::RunSummary s;
    companion::PortRunResult link_run;
    if (real) {
      companion::PortRunParams pp;
      pp.max_duration_s = bound_s;
      int t_link = 0;
      if (log) t_link = log->db().create_table("link_events", {{"t_s", "REAL"}, {"kind", "TEXT"}, {"detail", "TEXT"}});
      const auto on_event = link_event_sink(log ? &log->db() : nullptr, t_link, &io_error, a->json, &drawn);
      link_run = companion::run_over_port(*driven, *port, board_port.get(), pp,
                                          [&](double t) {
                                            t_s = t;
                                            tick(NAN, NAN);
                                            return opt.stop_requested();
                                          },
                                          on_event);
      s.sim_time_s = link_run.wall_s;
      s.distance_m = NAN;
      s.board_telemetry = link_run.board.telemetry;
      s.board_probe_results = link_run.board.probe_results;
      s.board_acks = link_run.board.acks;
      const core::proto::DecoderCounters& rx = link_run.board.rx;
      s.board_frame_errors = rx.truncated + rx.crc_errors + rx.oversized + rx.unknown_type + rx.bad_version;
      s.board_seq_gaps = rx.seq_gaps;
      s.board_seismic_triggers = link_run.board.triggers_seen;
    } else {
      s = simulation->run(opt, log.get());
    }
    if (drawn) std::fprintf(stderr, "\n");
    const int stopped_by = StopSignals::signal();
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    comp->refresh_report();
    if (feed) feed->publish(s.sim_time_s);
    double home_error = NAN;
    if (!real) {
      coverage = coverage_fraction(mask, *comp);
      // Truth-side figures.
      const sim::VehicleState& v = simulation->vehicle().state();
      home_error = std::hypot(v.x_m - sc.start_x_m, v.y_m - sc.start_y_m);
    }
    nlohmann::json j;
    const mission::State st = comp->state();
    const bool link_failed = real && link_run.end != companion::PortRunEnd::kDurationLimit && link_run.end != companion::PortRunEnd::kStopped;
    j["status"] = st == mission::State::kDone ? "completed" : st == mission::State::kAbort ? "aborted"
                  : stopped_by                  ? "interrupted"
                  : link_failed                 ? "link_failed"
                                                : "time_limit";
    j["reason"] = !comp->executive().end_reason().empty() ? comp->executive().end_reason()
                  : stopped_by ? std::string(stopped_by == SIGINT ? "SIGINT" : "SIGTERM")
                  : link_failed ? link_run.message
                  : std::string(real ? "time limit reached on the robot in state " : "simulated time limit reached in state ") +
                        mission::to_string(st);
    j["scenario"] = sc.name;
    j["source"] = sc.source;
    j["controller"] = real ? "port" : a->controller;
    j["seed"] = seed;
    j["calibration"] = calibration_note;
    j["sim_time_s"] = s.sim_time_s;
    j["wall_s"] = wall_s;
    j["coverage"] = num_or_null(coverage);
    j["explored_area_m2"] = comp->explored_area_m2();
    if (real) {
      // A real robot: no truth, so nothing of it is reported; the energy is the companion's own measurement.
      for (const char* k : {"collisions", "tipped_over", "max_tilt_deg", "distance_m", "home_error_m", "pose_error_final_m",
                            "pose_error_max_m", "energy_wh", "final_soc"})
        j[k] = nullptr;
      j["port"] = a->port;
      j["board_port"] = a->board_port.empty() ? nlohmann::json(nullptr) : nlohmann::json(a->board_port);
      j["link"] = link_json(link_run, true);
    } else {
      j["collisions"] = s.collisions;
      j["tipped_over"] = s.tipped_over;
      j["max_tilt_deg"] = s.max_tilt_deg;
      j["distance_m"] = s.distance_m;
      j["home_error_m"] = home_error;
      j["pose_error_final_m"] = pose_error_now;
      j["pose_error_max_m"] = pose_error_max;
      j["energy_wh"] = s.energy_wh;
      j["final_soc"] = s.final_soc;
    }
    j["energy_used_measured_wh"] = num_or_null(comp->readings().energy_used_wh);
    nlohmann::json jh = nlohmann::json::array();
    std::vector<double> true_err;
    for (const mission::Hazard& h : comp->hazards()) {
      const std::string kind = mission::to_string(h.kind);
      double best = INFINITY;
      for (const TrueSource& ts : sources)
        if (ts.kind == kind) best = std::min(best, std::hypot(ts.x_m - h.x_m, ts.y_m - h.y_m));
      true_err.push_back(best);
      jh.push_back({{"kind", kind}, {"x_m", h.x_m}, {"y_m", h.y_m}, {"peak", h.peak}, {"unit", h.unit},
                    {"uncertainty_m", num_or_null(h.uncertainty_m)}, {"true_error_m", num_or_null(best)}, {"t_s", h.t_s},
                    {"note", h.note}});
    }
    j["hazards"] = jh;
    // Each true source and the nearest hazard reported of its kind.
    nlohmann::json jt = nlohmann::json::array();
    for (const TrueSource& ts : sources) {
      double best = INFINITY;
      for (const mission::Hazard& h : comp->hazards())
        if (mission::to_string(h.kind) == ts.kind) best = std::min(best, std::hypot(ts.x_m - h.x_m, ts.y_m - h.y_m));
      jt.push_back({{"kind", ts.kind}, {"x_m", ts.x_m}, {"y_m", ts.y_m}, {"nearest_report_m", num_or_null(best)}});
    }
    j["true_sources"] = jt;
    nlohmann::json js = nlohmann::json::array();
    for (const mission::SampleRecord& r : comp->samples()) {
      nlohmann::json o = {{"kind", "probe"}, {"name", r.name}, {"x_m", r.x_m}, {"y_m", r.y_m},
                          {"status", r.taken ? (r.probe.valid ? "taken" : "invalid") : r.given_up ? "given_up" : "pending"}};
      if (r.taken) {
        o["t_s"] = r.t_s;
        o["moisture_pct"] = num_or_null(r.probe.moisture_pct);
        o["ph"] = num_or_null(r.probe.ph);
        o["conductivity_us_cm"] = num_or_null(r.probe.conductivity_us_cm);
        o["temperature_c"] = num_or_null(r.probe.temperature_c);
        o["duration_s"] = r.probe.duration_s;
      }
      if (!r.reason.empty()) o["reason"] = r.reason;
      js.push_back(o);
    }
    j["samples"] = js;
    nlohmann::json jd = nlohmann::json::array();
    for (const mission::DecisionRecord& d : comp->decisions())
      jd.push_back({{"t_s", d.t_s}, {"from", d.from}, {"to", d.to}, {"reason", d.reason}, {"x_m", d.x_m}, {"y_m", d.y_m}});
    j["decisions"] = jd;
    j["keep_out_zones"] = comp->keep_out_zones().size();
    j["goals_given"] = comp->goals_given();
    j["frontier_blacklisted"] = comp->frontier_blacklisted();
    j["gas_r0_ohm"] = {{"methane", num_or_null(comp->readings().methane_r0_ohm)}, {"co", num_or_null(comp->readings().co_r0_ohm)}};
    j["frame_errors"] = comp->navigation().link().health().frame_errors;
    j["board_frame_errors"] = s.board_frame_errors;
    j["link_bytes_corrupted"] = real ? nlohmann::json(nullptr) : nlohmann::json(s.link_bytes_corrupted);
    j["seismic_triggers"] = s.board_seismic_triggers;
    j["board"] = {{"telemetry", s.board_telemetry}, {"probe_results", s.board_probe_results}, {"acks", s.board_acks},
                  {"frame_errors", s.board_frame_errors}, {"seq_gaps", s.board_seq_gaps}};
    j["interrupted"] = stopped_by == SIGINT ? nlohmann::json("SIGINT") : stopped_by == SIGTERM ? nlohmann::json("SIGTERM") : nlohmann::json(nullptr);
    if (served.dash) j["dashboard"] = served.summary();

    if (log) {
      try {
        write_new_decisions();
        telemetry::CsvWriter hz((fs::path(dir) / "hazards.csv").string(),
                                {"kind", "x_m", "y_m", "peak", "unit", "uncertainty_m", "true_error_m", "note"});
        for (size_t i = 0; i < comp->hazards().size(); ++i) {
          const mission::Hazard& h = comp->hazards()[i];
          log->db().insert_mixed(t_hazards, {0, h.x_m, h.y_m, h.peak, 0, h.uncertainty_m, true_err[i], h.t_s, 0},
                                 {mission::to_string(h.kind), nullptr, nullptr, nullptr, h.unit.c_str(), nullptr, nullptr, nullptr,
                                  h.note.c_str()});
          char b[5][32];
          std::snprintf(b[0], 32, "%.3f", h.x_m);
          std::snprintf(b[1], 32, "%.3f", h.y_m);
          std::snprintf(b[2], 32, "%.4g", h.peak);
          std::snprintf(b[3], 32, "%.3f", h.uncertainty_m);
          if (std::isfinite(true_err[i]))
            std::snprintf(b[4], 32, "%.3f", true_err[i]);
          else
            b[4][0] = 0;  // no true source of its kind (none at all on a real robot)
          hz.row_text({mission::to_string(h.kind), b[0], b[1], b[2], h.unit, b[3], b[4], h.note});
        }
        hz.close();
        telemetry::CsvWriter ps((fs::path(dir) / "probe_samples.csv").string(),
                                {"name", "x_m", "y_m", "t_s", "moisture_pct", "ph", "conductivity_us_cm", "temperature_c", "status"});
        for (size_t i = 0; i < comp->samples().size(); ++i) {
          const mission::SampleRecord& r = comp->samples()[i];
          const std::string status = js[i]["status"].get<std::string>();
          log->db().insert_mixed(t_probe, {0, r.x_m, r.y_m, r.t_s, r.probe.moisture_pct, r.probe.ph, r.probe.conductivity_us_cm,
                                           r.probe.temperature_c, r.probe.valid ? 1.0 : 0.0, 0},
                                 {r.name.c_str(), nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, status.c_str()});
          char b[7][32];
          std::snprintf(b[0], 32, "%.3f", r.x_m);
          std::snprintf(b[1], 32, "%.3f", r.y_m);
          std::snprintf(b[2], 32, "%.2f", r.t_s);
          std::snprintf(b[3], 32, "%.2f", r.probe.moisture_pct);
          std::snprintf(b[4], 32, "%.2f", r.probe.ph);
          std::snprintf(b[5], 32, "%.1f", r.probe.conductivity_us_cm);
          std::snprintf(b[6], 32, "%.2f", r.probe.temperature_c);
          ps.row_text({r.name, b[0], b[1], b[2], b[3], b[4], b[5], b[6], status});
        }
        ps.close();
        nav::write_map_server(comp->navigation().grid(), (fs::path(dir) / "map").string());
        log_map(s.sim_time_s, "map.pgm");
        readings_csv->close();
        decisions_csv->close();
        std::vector<std::string> files = {dir + "/report.html", dir + "/log.sqlite", dir + "/map.pgm", dir + "/map.yaml",
                                          dir + "/mission_readings.csv", dir + "/decisions.csv", dir + "/hazards.csv",
                                          dir + "/probe_samples.csv", dir + "/samples.csv", dir + "/scan.csv", dir + "/events.csv"};
        j["files"] = files;

        // report.html.
        telemetry::MissionReport rep;
        rep.title = "georover mission: " + sc.name;
        rep.summary = mission_summary_rows(j);
        const nav::OccupancyGrid& g = comp->navigation().grid();
        rep.map.grid = {g.geometry().origin_x_m, g.geometry().origin_y_m, g.geometry().resolution_m, g.geometry().width_cells,
                        g.geometry().height_cells};
        rep.map.cells.resize(size_t(g.geometry().width_cells) * size_t(g.geometry().height_cells));
        for (int cy = 0; cy < g.geometry().height_cells; ++cy)
          for (int cx = 0; cx < g.geometry().width_cells; ++cx)
            rep.map.cells[size_t(g.geometry().index(cx, cy))] = uint8_t(g.state(cx, cy));
        struct L {
          mission::HazardKind k;
          const char *name, *unit;
        };
        for (const L& l : {L{mission::HazardKind::kMethane, "methane", "ppm"}, L{mission::HazardKind::kCo, "CO", "ppm"},
                           L{mission::HazardKind::kH2s, "H2S", "ppm"}, L{mission::HazardKind::kOxygen, "oxygen", "%vol"},
                           L{mission::HazardKind::kTemperature, "temperature", "C"}}) {
          const survey::KernelMap& km = comp->survey().layer(l.k);
          const nav::GridGeometry& kg = km.grid();
          // Coarsened 2× for the page: the layers are smooth at the kernel's scale.
          telemetry::ReportLayer mean{std::string(l.name) + " mean", l.unit, {}, {}};
          telemetry::ReportLayer sd{std::string(l.name) + " std. dev.", l.unit, {}, {}};
          const int w = kg.width_cells / 2, h = kg.height_cells / 2;
          mean.grid = sd.grid = {kg.origin_x_m, kg.origin_y_m, 2 * kg.resolution_m, w, h};
          mean.values.assign(size_t(w) * size_t(h), NAN);
          sd.values.assign(size_t(w) * size_t(h), NAN);
          for (int cy = 0; cy < h; ++cy)
            for (int cx = 0; cx < w; ++cx)
              if (km.confidence(2 * cx, 2 * cy) >= 0.1) {
                mean.values[size_t(cy) * size_t(w) + size_t(cx)] = float(km.mean(2 * cx, 2 * cy));
                sd.values[size_t(cy) * size_t(w) + size_t(cx)] = float(std::sqrt(std::max(0.0, km.variance(2 * cx, 2 * cy))));
              }
          rep.layers.push_back(std::move(mean));
          rep.layers.push_back(std::move(sd));
        }
        rep.tracks = {est};
        if (!real) rep.tracks.push_back(truth);
        // The simulator's obstacles, as a layer (1 where a cell lies within a cell of an obstacle): what the map
        // should show, drawn faintly; absent on a real robot.
        if (!real && sc.obstacles && !sc.obstacles->empty()) {
          telemetry::ReportLayer ob{"truth: obstacles", "-", {}, {}};
          const nav::GridGeometry& mg = comp->navigation().grid().geometry();
          ob.grid = {mg.origin_x_m, mg.origin_y_m, mg.resolution_m, mg.width_cells, mg.height_cells};
          ob.values.assign(size_t(mg.width_cells) * size_t(mg.height_cells), NAN);
          for (int cy = 0; cy < mg.height_cells; ++cy)
            for (int cx = 0; cx < mg.width_cells; ++cx) {
              const sim::Vec2 q(mg.origin_x_m + (cx + 0.5) * mg.resolution_m, mg.origin_y_m + (cy + 0.5) * mg.resolution_m);
              if (sc.obstacles->inside(q) || sc.obstacles->distance_m(q) < mg.resolution_m) ob.values[size_t(mg.index(cx, cy))] = 1.0f;
            }
          rep.layers.push_back(std::move(ob));
        }
        for (const nav::Polygon& z : comp->keep_out_zones()) {
          telemetry::ReportPolygon p;
          for (const nav::PointXY& q : z.vertices) p.x_m.push_back(q.x_m), p.y_m.push_back(q.y_m);
          rep.keep_out.push_back(p);
        }
        for (size_t i = 0; i < comp->hazards().size(); ++i) {
          const mission::Hazard& h = comp->hazards()[i];
          rep.hazards.push_back({mission::to_string(h.kind), h.x_m, h.y_m, h.peak, h.unit, h.uncertainty_m, true_err[i], h.note});
        }
        for (const mission::SampleRecord& r : comp->samples()) {
          telemetry::ReportSample q{r.name, r.x_m, r.y_m, r.t_s, {}};
          if (r.taken)
            q.values = {{"moisture_pct", r.probe.moisture_pct}, {"ph", r.probe.ph}, {"conductivity_us_cm", r.probe.conductivity_us_cm},
                        {"temperature_c", r.probe.temperature_c}};
          rep.samples.push_back(q);
        }
        for (const mission::DecisionRecord& d : comp->decisions()) rep.decisions.push_back({d.t_s, d.from, d.to, d.reason});
        rep.series = std::move(series);
        log_report_extras(log->db(), rep);  // what `georover replay` needs besides the tables above
        telemetry::write_mission_report(rep, (fs::path(dir) / "report.html").string());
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
      if (real) {
        std::printf("mission %s on the robot at %s%s%s\n", sc.name.c_str(), a->port.c_str(),
                    a->board_port.empty() ? "" : ", sensor board at ", a->board_port.c_str());
        std::printf("  %s: %s\n", j["status"].get<std::string>().c_str(), j["reason"].get<std::string>().c_str());
        std::printf("  %.1f s on the robot; explored %.1f m2; link %s, %llu telemetry frames, %d losses, %d reconnects; "
                    "sensor board %llu telemetry frames\n",
                    s.sim_time_s, comp->explored_area_m2(), companion::to_string(link_run.end),
                    static_cast<unsigned long long>(link_run.telemetry_frames), link_run.link_losses, link_run.reconnects,
                    static_cast<unsigned long long>(link_run.board.telemetry));
        std::printf("  no truth on a real robot: coverage, collisions, home and pose errors are not known\n");
      } else {
        std::printf("mission %s (%s), seed %llu, controller %s\n", sc.name.c_str(), sc.source.c_str(),
                    static_cast<unsigned long long>(seed), a->controller.c_str());
        std::printf("  %s: %s\n", j["status"].get<std::string>().c_str(), j["reason"].get<std::string>().c_str());
        std::printf("  %.1f s simulated in %.2f s wall; %.1f m driven; coverage %.1f %%; %d collisions; %s\n", s.sim_time_s, wall_s,
                    s.distance_m, 100 * coverage, s.collisions, s.tipped_over ? "TIPPED OVER" : "upright");
        std::printf("  home error %.3f m; pose error max %.3f m\n", home_error, pose_error_max);
      }
      for (size_t i = 0; i < comp->hazards().size(); ++i) {
        const mission::Hazard& h = comp->hazards()[i];
        std::printf("  hazard %-11s at (%6.2f, %6.2f)  peak %9.4g %-12s  1 sigma %6.2f m", mission::to_string(h.kind), h.x_m,
                    h.y_m, h.peak, h.unit.c_str(), h.uncertainty_m);
        if (real)
          std::printf("\n");
        else
          std::printf("  true error %6.2f m\n", true_err[i]);
      }
      for (const mission::SampleRecord& r : comp->samples())
        std::printf("  sample %-20s at (%6.2f, %6.2f)  %s\n", r.name.c_str(), r.x_m, r.y_m,
                    r.taken ? (r.probe.valid ? "taken" : "invalid") : r.given_up ? "given up" : "not taken");
      std::printf("  %zu decisions; outputs in %s/\n", comp->decisions().size(), log ? dir.c_str() : "(none: --no-log)");
    }
    std::fflush(stdout);
    *exit_code = stopped_by ? 128 + stopped_by : kExitOk;
  });
}

}  // namespace georover_cli
