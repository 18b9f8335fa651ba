#include "apps/georover/port_arg.h"

#include <cstdint>
#include <cstdio>
#include <iostream>
#include <thread>

#include "apps/georover/commands.h"
#include "apps/georover/options.h"

namespace georover_cli {

CLI::Option* add_port_options(CLI::App& cmd, std::string* port, int* baud, const std::string& port_help) {
  CLI::Option* o = cmd.add_option("--port", *port, port_help);
  add_integer(cmd, "--baud", baud, NumericSpec{9600, 2000000, false, false, true, "bit/s"},
              "Serial bit rate with --port (default 115200, the firmware's)");
  return o;
}

std::unique_ptr<companion::SerialPort> open_port_arg(const std::string& path, int baud, const char* who, const char* option,
                                                     int* exit_code) {
  try {
    return std::make_unique<companion::SerialPort>(path, uint32_t(baud));
  } catch (const std::exception& e) {
    std::cerr << who << ": " << option << ": " << e.what() << "\n";
    *exit_code = kExitBadInput;
    return nullptr;
  }
}

nlohmann::json link_json(const companion::PortRunResult& r, bool with_board) {
  nlohmann::json j = {{"end", companion::to_string(r.end)}, {"message", r.message},
                      {"bytes_rx", r.bytes_rx},             {"bytes_tx", r.bytes_tx},
                      {"telemetry_frames", r.telemetry_frames}, {"link_losses", r.link_losses},
                      {"reconnects", r.reconnects}};
  if (with_board) {
    j["board_bytes_rx"] = r.board_bytes_rx;
    j["board_bytes_tx"] = r.board_bytes_tx;
    j["board_link_losses"] = r.board_link_losses;
    j["board_reconnects"] = r.board_reconnects;
  }
  return j;
}

std::function<void(double, const char*, const std::string&)> link_event_sink(telemetry::SqliteLog* db, int table,
                                                                             std::string* io_error, bool quiet, bool* drawn) {
  return [=](double t, const char* kind, const std::string& detail) {
    if (db && io_error->empty()) {
      try {
        db->insert_mixed(table, {t, 0, 0}, {nullptr, kind, detail.c_str()});
      } catch (const std::exception& x) {
        *io_error = x.what();
      }
    }
    if (!quiet) std::fprintf(stderr, "%s  %s: %s\n", *drawn ? "\n" : "", kind, detail.c_str());
    *drawn = false;
  };
}

void pace_to_wall_clock(std::chrono::steady_clock::time_point wall0, double t_s) {
  const auto due = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(t_s));
  if (std::chrono::steady_clock::now() < due) std::this_thread::sleep_until(due);
}

}  // namespace georover_cli
