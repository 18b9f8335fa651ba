#pragma once
/// \file sim_log.h
/// The run log of `georover sim` (CSV files and one SQLite database, schema in docs/telemetry.md), shared
/// with `georover navigate`, which adds its own tables to the same database.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"
#include "telemetry/csv_writer.h"
#include "telemetry/sqlite_log.h"

namespace georover_cli {

/// Writes every record to CSV files and one SQLite database (schema: docs/telemetry.md). Commits (CSV
/// rows flushed, SQLite transaction committed) at least once per simulated second of records and once
/// per wall-clock second, so a killed run keeps everything up to its last second.
class LogObserver final : public sim::SimObserver {
 public:
  LogObserver(const std::string& dir, const sim::Scenario& sc, uint64_t seed) : dir_(dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
    const auto& cols = sim::sample_columns();
    samples_csv_ = std::make_unique<telemetry::CsvWriter>((fs::path(dir) / "samples.csv").string(), cols);
    std::vector<std::string> scan_names;
    std::vector<telemetry::Column> scan_cols;
    for (const sim::LogColumn& c : sim::scan_columns()) {
      scan_names.emplace_back(c.name);
      scan_cols.push_back({c.name, c.sql_type});
    }
    scan_csv_ = std::make_unique<telemetry::CsvWriter>((fs::path(dir) / "scan.csv").string(), scan_names);
    events_csv_ = std::make_unique<telemetry::CsvWriter>((fs::path(dir) / "events.csv").string(),
                                                         std::vector<std::string>{"t_s", "kind", "detail"});
    db_ = std::make_unique<telemetry::SqliteLog>((fs::path(dir) / "log.sqlite").string());
    const int run = db_->create_table("run", {{"key", "TEXT"}, {"value", "TEXT"}});
    run_table_ = run;
    db_->insert_text(run, {"scenario", sc.name});
    db_->insert_text(run, {"source", sc.source});
    db_->insert_text(run, {"seed", std::to_string(seed)});
    db_->insert_text(run, {"step_s", std::to_string(sc.step_s)});
    db_->insert_text(run, {"log_rate_hz", std::to_string(sc.log_rate_hz)});
    std::vector<telemetry::Column> sc_cols;
    for (const auto& c : cols) sc_cols.push_back({c, "REAL"});
    samples_ = db_->create_table("samples", sc_cols);
    scan_ = db_->create_table("scan", scan_cols);
    events_ = db_->create_table("events", {{"t_s", "REAL"}, {"kind", "TEXT"}, {"detail", "TEXT"}});
    commit(0.0);
  }
  void on_sample(const sim::SimSample& s) override {
    samples_csv_->row(s.values, static_cast<size_t>(s.count));
    db_->insert(samples_, s.values, static_cast<size_t>(s.count));
    recorded(s.values[0]);
  }
  void on_scan(const sim::ScanRecord& r) override {
    double v[sim::kScanColumnCount];
    const size_t n = sim::scan_values(r, v);
    scan_csv_->row(v, n);
    db_->insert(scan_, v, n);
    recorded(r.t_s);
  }
  void on_event(const sim::EventRecord& e) override {
    char t[32];
    std::snprintf(t, sizeof t, "%.6f", e.t_s);
    events_csv_->row_text({t, e.kind, e.detail});
    db_->insert_mixed(events_, {e.t_s, 0, 0}, {nullptr, e.kind.c_str(), e.detail.c_str()});
    recorded(e.t_s);
  }
  void finish(const std::string& summary_json) {
    db_->insert_text(run_table_, {"summary", summary_json});
    samples_csv_->close();
    scan_csv_->close();
    events_csv_->close();
    db_->close();
  }
  /// The database, for a subcommand's own tables (georover navigate).
  telemetry::SqliteLog& db() { return *db_; }
  std::vector<std::string> files() const {
    return {dir_ + "/samples.csv", dir_ + "/scan.csv", dir_ + "/events.csv", dir_ + "/log.sqlite"};
  }

 private:
  using Clock = std::chrono::steady_clock;
  // After each record at simulated time t_s: commit once t_s enters a new simulated second, or a wall
  // second has passed since the last commit.
  void recorded(double t_s) {
    if (t_s >= next_commit_t_s_ || Clock::now() >= next_commit_wall_) commit(t_s);
  }
  void commit(double t_s) {
    samples_csv_->flush();
    scan_csv_->flush();
    events_csv_->flush();
    db_->commit();
    next_commit_t_s_ = std::floor(t_s) + 1.0;
    next_commit_wall_ = Clock::now() + std::chrono::seconds(1);
  }

  double next_commit_t_s_ = 0.0;
  Clock::time_point next_commit_wall_;
  std::string dir_;
  std::unique_ptr<telemetry::CsvWriter> samples_csv_, scan_csv_, events_csv_;
  std::unique_ptr<telemetry::SqliteLog> db_;
  int run_table_ = 0, samples_ = 0, scan_ = 0, events_ = 0;
};

}  // namespace georover_cli
