// georover replay — a logged run read back from its log.sqlite: rebuilds its report.html (the same page the
// run wrote, mission_log_report.h) and exports what the field's tools open (the map for Nav2's map_server, the
// readings as a CSV PlotJuggler loads, the hazards in the map frame).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <thread>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "apps/georover/dashboard_feed.h"
#include "apps/georover/mission_log_report.h"
#include "apps/georover/options.h"
#include "apps/georover/stop_signals.h"
#include "mission/executive.h"
#include "station/dashboard.h"
#include "nav/map_server.h"
#include "nav/occupancy_grid.h"
#include "telemetry/csv_writer.h"
#include "telemetry/mission_report.h"
#include "telemetry/sqlite_reader.h"

namespace georover_cli {
namespace {

struct ReplayArgs {
  std::string log;
  std::string report;
  std::string export_dir;
  std::string serve;
  double speed = 1.0;
  std::optional<double> duration_s;
  bool json = false;
};

// The log as a replay reads it: the readings (a row per 0.1 s), the maps logged (once a minute, and the
// final one), the decisions and the hazards, each with its time.
struct ReplayLog {
  telemetry::SqliteRows rows;
  std::vector<double> t;
  struct Map {
    double t_s;
    telemetry::ReportMap map;
  };
  std::vector<Map> maps;
  std::vector<std::pair<double, telemetry::ReportHazard>> hazards;
};

ReplayLog load_replay(const telemetry::SqliteReader& db) {
  ReplayLog L;
  L.rows = db.query("SELECT * FROM mission_readings ORDER BY rowid");
  const int ct = L.rows.column("t_s");
  for (const auto& r : L.rows.rows) L.t.push_back(r[size_t(ct)].real());
  if (db.has_table("map")) {
    const telemetry::SqliteRows m = db.query("SELECT t_s, origin_x_m, origin_y_m, resolution_m, width, height, cells FROM map ORDER BY rowid");
    for (const auto& r : m.rows) {
      ReplayLog::Map x{r[0].real(), {}};
      x.map.grid = {r[1].real(), r[2].real(), r[3].real(), int(r[4].real()), int(r[5].real())};
      for (char ch : r[6].text)
        if (ch >= '0' && ch <= '2') x.map.cells.push_back(uint8_t(ch - '0'));
      if (x.map.cells.size() == size_t(x.map.grid.width) * size_t(x.map.grid.height)) L.maps.push_back(std::move(x));
    }
  }
  if (db.has_table("hazards")) {
    const telemetry::SqliteRows h = db.query("SELECT kind, x_m, y_m, peak, unit, uncertainty_m, t_s FROM hazards ORDER BY rowid");
    for (const auto& r : h.rows)
      L.hazards.push_back({r[6].real(), telemetry::ReportHazard{r[0].text, r[1].real(), r[2].real(), r[3].real(), r[4].text, r[5].real(), NAN, ""}});
  }
  return L;
}

// `replay --serve`: the logged run on the dashboard at `speed` times its pace, with a time slider, until
// Ctrl-C (or duration_s of wall clock).
int serve_replay(const ReplayArgs& a, const telemetry::SqliteReader& db, const telemetry::MissionReport& rep, const char* who) {
  std::string why;
  const std::optional<station::ServeAddress> where = station::parse_serve_address(a.serve, &why);
  if (!where) {
    std::cerr << who << ": --serve: " << why << "\n";
    return kExitBadInput;
  }
  const ReplayLog L = load_replay(db);
  if (L.t.empty()) {
    std::cerr << who << ": " << a.log << ": the log has no readings to replay\n";
    return kExitBadInput;
  }
  std::unique_ptr<station::Dashboard> dash;
  try {
    dash = std::make_unique<station::Dashboard>(*where, "replay of " + rep.title.substr(rep.title.find(':') + 2), true);
  } catch (const std::runtime_error& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  std::fprintf(stderr, "%s: dashboard at %s%s\n", who, dash->url().c_str(),
               dash->token().empty() ? "" : (" (commands need the token " + dash->token() + ")").c_str());
  std::fflush(stderr);
  const telemetry::SqliteRows& R = L.rows;
  const auto col = [&](const char* n) { return R.column(n); };
  const int cx = col("x_m"), cy = col("y_m"), cyaw = col("yaw_rad"), cstate = col("state");
  const double t0 = L.t.front(), t1 = L.t.back();
  const mission::Thresholds th;  // the documented defaults (the log does not hold the scenario's)
  const auto value = [&](size_t i, const char* name) {
    const int c = col(name);
    return c < 0 ? NAN : R.rows[i][size_t(c)].real();
  };
  const auto state_json = [&](double t, bool playing) {
    const size_t i = size_t(std::max<std::ptrdiff_t>(0, std::upper_bound(L.t.begin(), L.t.end(), t) - L.t.begin() - 1));
    nlohmann::json j;
    j["t_s"] = L.t[i];
    j["real"] = false;
    j["replay"] = {{"t0_s", t0}, {"t1_s", t1}, {"playing", playing}, {"speed", a.speed}};
    j["pose"] = {{"x_m", R.rows[i][size_t(cx)].real()}, {"y_m", R.rows[i][size_t(cy)].real()}, {"yaw_rad", R.rows[i][size_t(cyaw)].real()}};
    const double st = cstate >= 0 ? R.rows[i][size_t(cstate)].real() : NAN;
    j["state"] = std::isfinite(st) ? mission::to_string(mission::State(int(st))) : "?";
    j["robot"] = nullptr;
    mission::Readings q;
    q.methane_ppm = value(i, "methane_ppm");
    q.co_ppm = value(i, "co_ppm");
    q.h2s_ppm = value(i, "h2s_ppm");
    q.oxygen_vol_pct = value(i, "oxygen_vol_pct");
    q.dose_usv_h = value(i, "dose_usv_h");
    q.temperature_c = value(i, "temperature_c");
    q.tip_margin_rad = value(i, "tip_margin_rad");
    const double bv = value(i, "battery_v"), ba = value(i, "battery_a"), soc = value(i, "soc");
    j["readings"] = {{"methane_ppm", q.methane_ppm}, {"co_ppm", q.co_ppm}, {"h2s_ppm", q.h2s_ppm}, {"oxygen_vol_pct", q.oxygen_vol_pct},
                     {"dose_usv_h", q.dose_usv_h}, {"temperature_c", q.temperature_c}, {"battery_v", bv}, {"battery_a", ba}, {"soc", soc}};
    for (auto& [k, v] : j["readings"].items())
      if (v.is_number_float() && !std::isfinite(v.get<double>())) v = nullptr;
    j["gauges"] = mission_gauges(q, bv, ba, soc, th);
    nlohmann::json jd = nlohmann::json::array();
    size_t n = 0;
    for (const telemetry::ReportDecision& d : rep.decisions)
      if (d.t_s <= L.t[i]) ++n;
    for (size_t k = n > 25 ? n - 25 : 0; k < n; ++k)
      jd.push_back({{"t_s", rep.decisions[k].t_s}, {"from", rep.decisions[k].from}, {"to", rep.decisions[k].to}, {"reason", rep.decisions[k].reason}});
    j["decisions"] = jd;
    j["decisions_total"] = n;
    return j.dump();
  };
  const auto map_json = [&](double t) {
    nlohmann::json j;
    const ReplayLog::Map* m = nullptr;
    for (const ReplayLog::Map& x : L.maps)
      if (x.t_s <= t + 1e-9) m = &x;
    if (m) {
      std::string cells;
      cells.reserve(m->map.cells.size());
      for (uint8_t c : m->map.cells) cells += char('0' + c);
      j["grid"] = {{"ox", m->map.grid.origin_x_m}, {"oy", m->map.grid.origin_y_m}, {"r", m->map.grid.resolution_m},
                   {"w", m->map.grid.width}, {"h", m->map.grid.height}, {"cells", cells}};
    } else {
      j["grid"] = nullptr;
    }
    nlohmann::json tr = nlohmann::json::array();
    double px = NAN, py = NAN;
    for (size_t i = 0; i < L.t.size() && L.t[i] <= t; ++i) {
      const double x = R.rows[i][size_t(cx)].real(), y = R.rows[i][size_t(cy)].real();
      if (!std::isfinite(px) || std::hypot(x - px, y - py) >= 0.05) {
        tr.push_back({std::round(x * 1000) / 1000, std::round(y * 1000) / 1000});
        px = x, py = y;
      }
    }
    j["track"] = tr;
    nlohmann::json hz = nlohmann::json::array(), zones = nlohmann::json::array();
    for (const auto& [ht, h] : L.hazards)
      if (ht <= t)
        hz.push_back({{"kind", h.kind}, {"x_m", h.x_m}, {"y_m", h.y_m}, {"peak", h.peak}, {"unit", h.unit},
                      {"uncertainty_m", std::isfinite(h.uncertainty_m) ? nlohmann::json(h.uncertainty_m) : nlohmann::json(nullptr)}});
    if (t >= t1)
      for (const telemetry::ReportPolygon& p : rep.keep_out) {
        nlohmann::json poly = nlohmann::json::array();
        for (size_t k = 0; k < p.x_m.size(); ++k) poly.push_back({p.x_m[k], p.y_m[k]});
        zones.push_back(poly);
      }
    j["hazards"] = hz;
    j["keep_out"] = zones;
    return j.dump();
  };
  const StopSignals stop_signals;
  using clock = std::chrono::steady_clock;
  const auto wall0 = clock::now();
  auto prev = wall0, next_state = wall0, next_map = wall0;
  double t = t0;
  bool playing = true;
  uint64_t seeks = 0;
  while (StopSignals::signal() == 0 &&
         (!a.duration_s || std::chrono::duration<double>(clock::now() - wall0).count() < *a.duration_s)) {
    bool remap = false;
    for (const station::OperatorCommand& c : dash->take_commands()) {
      if (c.kind == station::OperatorCommand::Kind::kSeek) {
        t = std::clamp(c.t_s, t0, t1);
        remap = true;
        ++seeks;
      } else if (c.kind == station::OperatorCommand::Kind::kPlay) {
        if (t >= t1) t = t0, remap = true;
        playing = true;
      } else if (c.kind == station::OperatorCommand::Kind::kPause) {
        playing = false;
      }
    }
    const auto now = clock::now();
    if (playing) t = std::min(t1, t + a.speed * std::chrono::duration<double>(now - prev).count());
    if (playing && t >= t1) playing = false;
    prev = now;
    if (remap || now >= next_state) {
      next_state = now + std::chrono::milliseconds(100);
      dash->publish_state(state_json(t, playing));
    }
    if (remap || now >= next_map) {
      next_map = now + std::chrono::seconds(1);
      dash->publish_map(map_json(t));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int sig = StopSignals::signal();
  const station::Dashboard::Counters dc = dash->counters();
  nlohmann::json j = {{"log", a.log}, {"t_s", t}, {"seeks", seeks}, {"requests", dc.requests}, {"commands", dc.commands},
                      {"rejected", dc.rejected}};
  if (a.json)
    std::cout << j.dump(2) << "\n";
  else
    std::printf("replay of %s ended at %.1f s of the run; %llu seeks\n", a.log.c_str(), t, static_cast<unsigned long long>(seeks));
  std::fflush(stdout);
  return sig ? 128 + sig : kExitOk;
}

// The map as an occupancy grid whose states are the logged ones (occupied and free at the clamps).
nav::OccupancyGrid grid_of(const telemetry::ReportMap& m) {
  nav::GridGeometry g;
  g.origin_x_m = m.grid.origin_x_m;
  g.origin_y_m = m.grid.origin_y_m;
  g.resolution_m = m.grid.resolution_m;
  g.width_cells = m.grid.width;
  g.height_cells = m.grid.height;
  nav::OccupancyGrid grid(g);
  for (int cy = 0; cy < g.height_cells; ++cy)
    for (int cx = 0; cx < g.width_cells; ++cx) {
      const uint8_t s = m.cells[g.index(cx, cy)];
      if (s == uint8_t(nav::CellState::kOccupied)) grid.add_log_odds(cx, cy, grid.params().log_odds_max);
      if (s == uint8_t(nav::CellState::kFree)) grid.add_log_odds(cx, cy, grid.params().log_odds_min);
    }
  return grid;
}

std::string cell_text(const telemetry::SqliteCell& c) {
  if (c.type == telemetry::SqliteCell::Type::kText) return c.text;
  if (c.type == telemetry::SqliteCell::Type::kNull) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", c.number);
  return b;
}

// A table as CSV, every column as logged (NULL: an empty cell).
size_t table_csv(const telemetry::SqliteReader& db, const std::string& table, const std::string& path) {
  const telemetry::SqliteRows r = db.query("SELECT * FROM " + table + " ORDER BY rowid");
  telemetry::CsvWriter csv(path, r.columns);
  std::vector<std::string> cells;
  for (const auto& row : r.rows) {
    cells.clear();
    for (const telemetry::SqliteCell& c : row) cells.push_back(cell_text(c));
    csv.row_text(cells);
  }
  csv.close();
  return r.rows.size();
}

}  // namespace

void register_replay(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<ReplayArgs>();
  auto* cmd = app.add_subcommand("replay",
                                 "Read a mission's log.sqlite back: rebuild its report.html and export the map (Nav2 "
                                 "map_server PGM + YAML), the readings (CSV for PlotJuggler) and the hazards (CSV, map frame)");
  cmd->add_option("log", a->log, "The run's log.sqlite")->required();
  cmd->add_option("--report", a->report, "Write the rebuilt report here (default: report.html in the current folder)");
  cmd->add_option("--export", a->export_dir,
                  "Also write into this folder: map.pgm + map.yaml, readings.csv (t_s first: PlotJuggler's CSV loader), "
                  "hazards.csv, decisions.csv");
  cmd->add_option("--serve", a->serve,
                  "Replay the run on the live dashboard at [ADDR:]PORT (default address 127.0.0.1; 0 = any free port), "
                  "with a time slider, play and pause, until Ctrl-C");
  add_number(*cmd, "--speed", &a->speed, NumericSpec{0.1, 1000, false, false, false, "x"},
             "With --serve: how many times the run's own pace (default 1)");
  add_number(*cmd, "--duration", &a->duration_s, NumericSpec{1, 86400, false, false, false, "s"},
             "With --serve: stop after this much wall clock (default: until Ctrl-C)");
  cmd->add_flag("--json", a->json, "Print what was read and written as JSON");
  cmd->callback([a, exit_code] {
    const char* who = "georover replay";
    std::unique_ptr<telemetry::SqliteReader> db;
    telemetry::MissionReport rep;
    std::vector<std::string> notes;
    try {
      db = std::make_unique<telemetry::SqliteReader>(a->log);
      rep = mission_report_from_log(*db, &notes);
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      std::cerr << who << ": " << (m.rfind(a->log, 0) == 0 ? m : a->log + ": " + m) << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    if (!a->serve.empty()) {
      *exit_code = serve_replay(*a, *db, rep, who);
      return;
    }
    const std::string report = a->report.empty() ? "report.html" : a->report;
    nlohmann::json j;
    j["log"] = a->log;
    j["title"] = rep.title;
    j["readings"] = rep.tracks.empty() ? 0 : rep.tracks[0].x_m.size();
    j["decisions"] = rep.decisions.size();
    j["hazards"] = rep.hazards.size();
    j["samples"] = rep.samples.size();
    j["layers"] = rep.layers.size();
    j["notes"] = notes;
    nlohmann::json files = nlohmann::json::array();
    try {
      telemetry::write_mission_report(rep, report);
      files.push_back(report);
      if (!a->export_dir.empty()) {
        namespace fs = std::filesystem;
        std::error_code ec;
        fs::create_directories(a->export_dir, ec);
        if (ec) throw std::runtime_error(a->export_dir + ": cannot create the folder: " + ec.message());
        const std::string d = a->export_dir;
        if (rep.map.grid.width > 0) {
          nav::write_map_server(grid_of(rep.map), (fs::path(d) / "map").string());
          files.push_back(d + "/map.pgm");
          files.push_back(d + "/map.yaml");
        } else {
          notes.push_back("no map in the log: map.pgm not written");
        }
        table_csv(*db, "mission_readings", (fs::path(d) / "readings.csv").string());
        files.push_back(d + "/readings.csv");
        for (const char* t : {"hazards", "decisions"})
          if (db->has_table(t)) {
            table_csv(*db, t, (fs::path(d) / (std::string(t) + ".csv")).string());
            files.push_back(d + "/" + t + ".csv");
          }
      }
    } catch (const std::exception& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitFailure;
      return;
    }
    j["files"] = files;
    j["notes"] = notes;
    if (a->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("%s (%s): %zu readings, %zu decisions, %zu hazards, %zu samples, %zu layers\n", rep.title.c_str(), a->log.c_str(),
                  size_t(j["readings"]), rep.decisions.size(), rep.hazards.size(), rep.samples.size(), rep.layers.size());
      for (const std::string& n : notes) std::printf("  note: %s\n", n.c_str());
      for (const auto& f : files) std::printf("  wrote %s\n", f.get<std::string>().c_str());
    }
    *exit_code = kExitOk;
  });
}

}  // namespace georover_cli
