// georover replay — a logged run read back from its log.sqlite: rebuilds its report.html (the same page the
// run wrote, mission_log_report.h) and exports what the field's tools open (the map for Nav2's map_server, the
// readings as a CSV PlotJuggler loads, the hazards in the map frame).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "apps/georover/mission_log_report.h"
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
  bool json = false;
};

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
