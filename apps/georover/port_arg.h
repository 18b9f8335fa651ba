#pragma once
/// \file port_arg.h
/// What every subcommand that can drive a real robot (calibrate, navigate, mission, teleop) shares: the
/// --port/--baud options, opening the port with the one-line error of a bad option, and the JSON block that
/// reports the link.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "companion/port_runner.h"
#include "companion/serial_port.h"
#include "telemetry/sqlite_log.h"

namespace georover_cli {

/// Adds `--port PATH` (help as given) and `--baud N` (9600 … 2,000,000 bit/s, default the firmware's 115200).
CLI::Option* add_port_options(CLI::App& cmd, std::string* port, int* baud, const std::string& port_help);

/// Opens path at baud; on failure prints "WHO: OPTION: why" and sets *exit_code to 2, returning null.
std::unique_ptr<companion::SerialPort> open_port_arg(const std::string& path, int baud, const char* who, const char* option,
                                                     int* exit_code);

/// The run's link as JSON: end, message, bytes each way, telemetry frames, losses and reconnects (and the
/// sensor board's port when with_board).
nlohmann::json link_json(const companion::PortRunResult& r, bool with_board = false);

/// run_over_port's on_event for a run with a log: each link event into the log's table (t_s, kind, detail; db may
/// be null; an I/O error goes to *io_error and stops further inserts) and, unless quiet, on stderr as
/// "  kind: detail" (after a newline when *drawn says a progress line is on screen).
std::function<void(double, const char*, const std::string&)> link_event_sink(telemetry::SqliteLog* db, int table,
                                                                             std::string* io_error, bool quiet, bool* drawn);

/// Sleeps until the wall clock has caught up with t_s of simulated time since wall0 (`--real-time`).
void pace_to_wall_clock(std::chrono::steady_clock::time_point wall0, double t_s);

}  // namespace georover_cli
