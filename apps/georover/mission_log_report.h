#pragma once
/// \file mission_log_report.h
/// report.html from what a mission logs, so that `georover replay LOG.sqlite` rebuilds the very report the run
/// wrote: the summary rows come from the run's JSON summary (table run, key "summary"), the time series and
/// tracks from mission_readings, the map from the last row of map, hazards, samples and decisions from their
/// tables, and what only the companion knew at the end — the hazard layers (kernel mean and std. dev.) and the
/// keep-out zones — from report_layers and report_keep_out, which the mission writes for that.
#include <string>
#include <utility>
#include <vector>
#include <nlohmann/json.hpp>

#include "telemetry/mission_report.h"
#include "telemetry/sqlite_log.h"
#include "telemetry/sqlite_reader.h"

namespace georover_cli {

/// One chart series of the report: a column of mission_readings.
struct ReportSeriesSpec {
  const char *chart, *name, *column;
};
const std::vector<ReportSeriesSpec>& mission_report_series();

/// The report's summary table from the run's JSON summary (what `mission --json` prints).
std::vector<std::pair<std::string, std::string>> mission_summary_rows(const nlohmann::json& summary);

/// Writes the report's layers and keep-out zones into the log (tables report_layers, report_keep_out).
void log_report_extras(telemetry::SqliteLog& db, const telemetry::MissionReport& report);

/// The report of the mission logged in db. Throws std::runtime_error when db is not a mission's log (no
/// mission_readings table). What the log lacks (a run killed before its end: no summary, no layers; a map only
/// as of its last minute) is said in *notes, and the report is built from the rest.
telemetry::MissionReport mission_report_from_log(const telemetry::SqliteReader& db, std::vector<std::string>* notes);

}  // namespace georover_cli
