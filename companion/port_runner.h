#pragma once
/// \file port_runner.h
/// companion::run_over_port — drives a Companion against a real robot over a SerialPort at wall-clock pace,
/// as sim::Simulation drives it against a simulated one: bytes read are handed to receive() with the time
/// they were read, advance() is called every tick, and what take_tx() gives is written out.
///
/// The link's life, each step logged through on_event:
///  - start: the port is open; an Uno resets when its port opens, so nothing is sent until the first
///    Telemetry arrives (any valid frame of that type), or the run ends with a clear message after
///    first_telemetry_timeout_s;
///  - lost: a read or write fails (unplugged, the far end closed): the port is closed and reopened every
///    reconnect_period_s; the companion goes on being advanced (its own link timeout decides what to do;
///    the firmware holds on its own when commands stop); after reconnect_timeout_s without the port the run
///    ends as "link lost";
///  - back: the port opened again — again nothing is sent until a Telemetry has arrived.
/// A second port, the sensor board's (core/board_protocol.h), may be given: its bytes go to receive_board()
/// and take_board_tx()'s to it, with the same rules (nothing sent before its first Telemetry; lost → reopened
/// every reconnect_period_s) except that the board never ends the run: a silent or missing board is the
/// companion's to judge (the mission flags its sensors as failed by its own timeout), and is logged here
/// ("board_open", "board_telemetry", "board_silent", "board_lost", "board_back").
/// Time is the steady clock since the start (s).
#include <cstdint>
#include <functional>
#include <string>

#include "companion/board_link.h"
#include "companion/companion.h"
#include "companion/serial_port.h"

namespace companion {

struct PortRunParams {
  double first_telemetry_timeout_s = 5.0;  ///< after opening (the Uno's bootloader takes ~1.5 s) (s), > 0
  double reconnect_period_s = 0.5;         ///< between reopen attempts while the port is gone (s), > 0
  double reconnect_timeout_s = 30.0;       ///< give up after this long without the port (s), ≥ 0
  double tick_s = 0.002;                   ///< longest wait for bytes per tick (s), > 0
  double write_timeout_s = 0.2;            ///< the device must take a tick's bytes within this (s), > 0
  double max_duration_s = 86400.0;         ///< wall-clock limit of the run (s), > 0
};

/// Throws std::invalid_argument naming the field when a parameter is out of range.
void validate(const PortRunParams& p);

enum class PortRunEnd : uint8_t {
  kStopped,           ///< stop_requested() said so (the companion is done, or SIGINT)
  kNoTelemetry,       ///< no Telemetry within first_telemetry_timeout_s of an open
  kLinkLost,          ///< the port stayed gone for reconnect_timeout_s
  kDurationLimit,     ///< max_duration_s of wall clock
};

const char* to_string(PortRunEnd e);

struct PortRunResult {
  PortRunEnd end = PortRunEnd::kStopped;
  std::string message;         ///< one line for the user when the run did not end by stop_requested
  double wall_s = 0;           ///< run length (s)
  uint64_t bytes_rx = 0, bytes_tx = 0;
  uint64_t telemetry_frames = 0;  ///< valid Telemetry frames seen (the runner's own decoder)
  int link_losses = 0;            ///< times the port was lost
  int reconnects = 0;             ///< times it came back
  /// The sensor board's port (all 0 without one); its frames as the runner's own BoardLink decoded them.
  uint64_t board_bytes_rx = 0, board_bytes_tx = 0;
  int board_link_losses = 0, board_reconnects = 0;
  BoardLinkHealth board;
};

/// Runs until stop_requested() (checked every tick, after advance) or an end above. on_event gets
/// (time_s, kind, detail) for "link" events: kind is "link_open", "telemetry", "link_lost", "link_back".
PortRunResult run_over_port(Companion& companion, SerialPort& port, const PortRunParams& params,
                            const std::function<bool(double t_s)>& stop_requested,
                            const std::function<void(double t_s, const char* kind, const std::string& detail)>& on_event);

/// The same, with the sensor board on its own port (null: none).
PortRunResult run_over_port(Companion& companion, SerialPort& port, SerialPort* board_port, const PortRunParams& params,
                            const std::function<bool(double t_s)>& stop_requested,
                            const std::function<void(double t_s, const char* kind, const std::string& detail)>& on_event);

}  // namespace companion
