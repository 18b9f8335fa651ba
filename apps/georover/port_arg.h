#pragma once
/// \file port_arg.h
/// What every subcommand that can drive a real robot (calibrate, navigate, mission, teleop) shares: the
/// --port/--baud options, opening the port with the one-line error of a bad option, and the JSON block that
/// reports the link.
#include <memory>
#include <string>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "companion/port_runner.h"
#include "companion/serial_port.h"

namespace georover_cli {

/// Adds `--port PATH` (help as given) and `--baud N` (9600 … 2,000,000 bit/s, default the firmware's 115200).
CLI::Option* add_port_options(CLI::App& cmd, std::string* port, int* baud, const std::string& port_help);

/// Opens path at baud; on failure prints "WHO: OPTION: why" and sets *exit_code to 2, returning null.
std::unique_ptr<companion::SerialPort> open_port_arg(const std::string& path, int baud, const char* who, const char* option,
                                                     int* exit_code);

/// The run's link as JSON: end, message, bytes each way, telemetry frames, losses and reconnects (and the
/// sensor board's port when with_board).
nlohmann::json link_json(const companion::PortRunResult& r, bool with_board = false);

}  // namespace georover_cli
