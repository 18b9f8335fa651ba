#include "apps/georover/mission_log_report.h"

#include "telemetry/base64.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace georover_cli {
namespace {

std::string points_text(const telemetry::ReportPolygon& p) {
  std::string s;
  char b[64];
  for (size_t i = 0; i < p.x_m.size(); ++i) {
    std::snprintf(b, sizeof b, "%s%.17g %.17g", i ? ";" : "", p.x_m[i], p.y_m[i]);
    s += b;
  }
  return s;
}

double num(const nlohmann::json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN;
}
std::string str(const nlohmann::json& j, const char* k) {
  return j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : std::string();
}

}  // namespace

const std::vector<ReportSeriesSpec>& mission_report_series() {
  static const std::vector<ReportSeriesSpec> k = {
      {"gas", "methane raw (ppm)", "methane_raw_ppm"},      {"gas", "methane compensated (ppm)", "methane_ppm"},
      {"co", "CO raw (ppm)", "co_raw_ppm"},                 {"co", "CO compensated (ppm)", "co_ppm"},
      {"h2s", "H2S (ppm)", "h2s_ppm"},                      {"oxygen", "O2 (% vol)", "oxygen_vol_pct"},
      {"dose", "dose rate (uSv/h)", "dose_usv_h"},          {"temperature", "temperature (C)", "temperature_c"},
      {"attitude", "tilt (rad)", "tilt_rad"},               {"attitude", "tip-over margin (rad)", "tip_margin_rad"},
      {"battery", "voltage (V)", "battery_v"},              {"battery_current", "current (A)", "battery_a"},
      {"battery_soc", "state of charge (-)", "soc"},        {"vibration", "accel RMS (m/s2)", "accel_rms_mps2"},
      {"motion", "command v (m/s)", "cmd_v_mps"},           {"motion", "command omega (rad/s)", "cmd_omega_radps"},
      {"localisation", "pose error (m)", "pose_error_m"},   {"coverage", "coverage (-)", "coverage"}};
  return k;
}

std::vector<std::pair<std::string, std::string>> mission_summary_rows(const nlohmann::json& j) {
  std::vector<std::pair<std::string, std::string>> rows;
  char buf[200];
  const std::string status = str(j, "status") + ": " + str(j, "reason");
  if (str(j, "controller") == "port") {
    const std::string board = str(j, "board_port");
    rows.emplace_back("robot", "the real robot on " + str(j, "port") +
                                   (board.empty() ? std::string(", no sensor board port") : ", sensor board on " + board));
    rows.emplace_back("status", status);
    const nlohmann::json link = j.contains("link") ? j["link"] : nlohmann::json::object();
    std::snprintf(buf, sizeof buf, "%.1f s on the robot; %.1f m2 explored; link: %.0f losses, %.0f reconnects", num(j, "sim_time_s"),
                  num(j, "explored_area_m2"), num(link, "link_losses"), num(link, "reconnects"));
    rows.emplace_back("run", buf);
    return rows;
  }
  const std::string seed = j.contains("seed") && j["seed"].is_number_unsigned() ? std::to_string(j["seed"].get<uint64_t>()) : "?";
  rows.emplace_back("scenario", str(j, "scenario") + " (" + str(j, "source") + "), seed " + seed + ", controller " + str(j, "controller"));
  rows.emplace_back("status", status);
  std::snprintf(buf, sizeof buf, "%.1f s simulated in %.2f s wall; %.1f m driven", num(j, "sim_time_s"), num(j, "wall_s"),
                num(j, "distance_m"));
  rows.emplace_back("run", buf);
  std::snprintf(buf, sizeof buf, "%.1f %% of the reachable free area (%.1f m2 explored)", 100 * num(j, "coverage"),
                num(j, "explored_area_m2"));
  rows.emplace_back("coverage", buf);
  const bool tipped = j.contains("tipped_over") && j["tipped_over"].is_boolean() && j["tipped_over"].get<bool>();
  std::snprintf(buf, sizeof buf, "%.0f collisions, %s, max tilt %.1f deg", num(j, "collisions"), tipped ? "TIPPED OVER" : "upright",
                num(j, "max_tilt_deg"));
  rows.emplace_back("safety", buf);
  std::snprintf(buf, sizeof buf, "home error %.3f m; pose error max %.3f m, final %.3f m", num(j, "home_error_m"),
                num(j, "pose_error_max_m"), num(j, "pose_error_final_m"));
  rows.emplace_back("localisation", buf);
  return rows;
}

void log_report_extras(telemetry::SqliteLog& db, const telemetry::MissionReport& rep) {
  const int layers = db.create_table("report_layers", {{"name", "TEXT"}, {"unit", "TEXT"}, {"origin_x_m", "REAL"}, {"origin_y_m", "REAL"},
                                                        {"resolution_m", "REAL"}, {"width", "INTEGER"}, {"height", "INTEGER"},
                                                        {"values_f32_base64", "TEXT"}});
  for (const telemetry::ReportLayer& l : rep.layers) {
    const std::string v = telemetry::f32_base64(l.values);
    db.insert_mixed(layers, {0, 0, l.grid.origin_x_m, l.grid.origin_y_m, l.grid.resolution_m, double(l.grid.width), double(l.grid.height), 0},
                    {l.name.c_str(), l.unit.c_str(), nullptr, nullptr, nullptr, nullptr, nullptr, v.c_str()});
  }
  const int zones = db.create_table("report_keep_out", {{"zone", "INTEGER"}, {"points", "TEXT"}});
  for (size_t i = 0; i < rep.keep_out.size(); ++i) {
    const std::string p = points_text(rep.keep_out[i]);
    db.insert_mixed(zones, {double(i), 0}, {nullptr, p.c_str()});
  }
}

telemetry::MissionReport mission_report_from_log(const telemetry::SqliteReader& db, std::vector<std::string>* notes) {
  if (!db.has_table("mission_readings"))
    throw std::runtime_error("not the log of a georover mission (it has no mission_readings table)");
  const auto note = [&](const std::string& n) {
    if (notes) notes->push_back(n);
  };
  telemetry::MissionReport rep;
  // The summary.
  nlohmann::json summary;
  if (db.has_table("run")) {
    const telemetry::SqliteRows r = db.query("SELECT value FROM run WHERE key = 'summary'");
    if (!r.rows.empty() && r.rows.back()[0].type == telemetry::SqliteCell::Type::kText) {
      try {
        summary = nlohmann::json::parse(r.rows.back()[0].text);
      } catch (const nlohmann::json::exception&) {
        note("the run's summary is not JSON: left out");
      }
    }
  }
  if (summary.is_object()) {
    rep.title = "georover mission: " + str(summary, "scenario");
    rep.summary = mission_summary_rows(summary);
  } else {
    std::string name = "?";
    if (db.has_table("run")) {
      const telemetry::SqliteRows r = db.query("SELECT value FROM run WHERE key = 'scenario'");
      if (!r.rows.empty()) name = r.rows[0][0].text;
    }
    rep.title = "georover mission: " + name;
    rep.summary.emplace_back("status", "the run did not finish (killed, or the log was copied while it ran): no summary in the log");
    note("no summary: the run did not finish; the report is built from what it logged");
  }
  // Series and tracks.
  const telemetry::SqliteRows rd = db.query("SELECT * FROM mission_readings ORDER BY rowid");
  const int ct = rd.column("t_s"), cx = rd.column("x_m"), cy = rd.column("y_m"), tx = rd.column("true_x_m"), ty = rd.column("true_y_m");
  if (ct < 0 || cx < 0 || cy < 0) throw std::runtime_error("mission_readings: has no t_s, x_m or y_m column");
  telemetry::ReportTrack est{"estimated", "#1f77b4", {}, {}}, truth{"true", "#d62728", {}, {}};
  bool any_truth = false;
  for (const auto& row : rd.rows) {
    est.x_m.push_back(row[size_t(cx)].real());
    est.y_m.push_back(row[size_t(cy)].real());
    if (tx >= 0 && ty >= 0) {
      truth.x_m.push_back(row[size_t(tx)].real());
      truth.y_m.push_back(row[size_t(ty)].real());
      any_truth |= std::isfinite(truth.x_m.back());
    }
  }
  rep.tracks = {est};
  if (any_truth) rep.tracks.push_back(truth);
  for (const ReportSeriesSpec& s : mission_report_series()) {
    const int c = rd.column(s.column);
    if (c < 0) continue;
    telemetry::ReportSeries series{s.chart, s.name, {}, {}};
    for (const auto& row : rd.rows) {
      series.t_s.push_back(row[size_t(ct)].real());
      series.values.push_back(row[size_t(c)].real());
    }
    rep.series.push_back(std::move(series));
  }
  // The map: the last one logged.
  if (db.has_table("map")) {
    const telemetry::SqliteRows m =
        db.query("SELECT origin_x_m, origin_y_m, resolution_m, width, height, cells, file FROM map ORDER BY rowid DESC LIMIT 1");
    if (!m.rows.empty()) {
      const auto& r = m.rows[0];
      rep.map.grid = {r[0].real(), r[1].real(), r[2].real(), int(r[3].real()), int(r[4].real())};
      for (char ch : r[5].text)
        if (ch >= '0' && ch <= '2') rep.map.cells.push_back(uint8_t(ch - '0'));
      if (rep.map.cells.size() != size_t(rep.map.grid.width) * size_t(rep.map.grid.height)) {
        note("the logged map has the wrong number of cells: left out");
        rep.map = {};
      } else if (r[6].text.empty()) {
        note("the map is the last one logged during the run (once a minute), not the final one");
      }
    }
  }
  // Hazards, samples, decisions.
  if (db.has_table("hazards")) {
    const telemetry::SqliteRows h =
        db.query("SELECT kind, x_m, y_m, peak, unit, uncertainty_m, true_error_m, note FROM hazards ORDER BY rowid");
    // A hazard the survey cannot place has an infinite 1σ radius, which the log stores as NULL.
    for (const auto& r : h.rows)
      rep.hazards.push_back({r[0].text, r[1].real(), r[2].real(), r[3].real(), r[4].text,
                             r[5].type == telemetry::SqliteCell::Type::kNull ? INFINITY : r[5].real(), r[6].real(), r[7].text});
  }
  if (db.has_table("probe_samples")) {
    const telemetry::SqliteRows p = db.query(
        "SELECT name, x_m, y_m, t_s, moisture_pct, ph, conductivity_us_cm, temperature_c, status FROM probe_samples ORDER BY rowid");
    for (const auto& r : p.rows) {
      telemetry::ReportSample q{r[0].text, r[1].real(), r[2].real(), r[3].real(), {}};
      if (r[8].text == "taken" || r[8].text == "invalid")
        q.values = {{"moisture_pct", r[4].real()}, {"ph", r[5].real()}, {"conductivity_us_cm", r[6].real()}, {"temperature_c", r[7].real()}};
      rep.samples.push_back(q);
    }
  }
  if (db.has_table("decisions")) {
    const telemetry::SqliteRows d = db.query("SELECT t_s, from_state, to_state, reason FROM decisions ORDER BY rowid");
    for (const auto& r : d.rows) rep.decisions.push_back({r[0].real(), r[1].text, r[2].text, r[3].text});
  }
  // What only the companion knew at the end.
  if (db.has_table("report_layers")) {
    const telemetry::SqliteRows l = db.query(
        "SELECT name, unit, origin_x_m, origin_y_m, resolution_m, width, height, values_f32_base64 FROM report_layers ORDER BY rowid");
    for (const auto& r : l.rows) {
      telemetry::ReportLayer layer{r[0].text, r[1].text, {r[2].real(), r[3].real(), r[4].real(), int(r[5].real()), int(r[6].real())}, {}};
      if (!telemetry::f32_unbase64(r[7].text, &layer.values))
        throw std::runtime_error("report_layers: layer '" + layer.name + "' is not base64 of float32 values");
      if (layer.values.size() != size_t(layer.grid.width) * size_t(layer.grid.height))
        throw std::runtime_error("report_layers: layer '" + layer.name + "' has the wrong number of values");
      rep.layers.push_back(std::move(layer));
    }
  } else {
    note("no hazard layers in the log (the run did not finish, or an older version wrote it)");
  }
  if (db.has_table("report_keep_out")) {
    const telemetry::SqliteRows z = db.query("SELECT points FROM report_keep_out ORDER BY rowid");
    for (const auto& r : z.rows) {
      telemetry::ReportPolygon p;
      const char* s = r[0].text.c_str();
      double x, y;
      int used = 0;
      while (std::sscanf(s, "%lf %lf%n", &x, &y, &used) == 2) {
        p.x_m.push_back(x);
        p.y_m.push_back(y);
        s += used;
        if (*s == ';') ++s;
      }
      rep.keep_out.push_back(std::move(p));
    }
  }
  return rep;
}

}  // namespace georover_cli
