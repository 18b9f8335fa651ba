#pragma once
/// \file pty_relay.h
/// sim::PtyRelay — the simulated robot's serial cables ending in pseudo-terminals: in a run it stands where
/// the companion would (a companion::Companion to sim::Simulation), but it only relays bytes: what the robot
/// (core::Controller, or the firmware .elf in simavr) sends is written to the robot's pty, and what a program
/// writes to that pty's other end (its path, e.g. /dev/pts/3, opened as a serial port) goes to the robot at the
/// next step. So `georover navigate --port`, or a user's own companion, drives a simulated rover exactly as it
/// would drive a real Uno on /dev/ttyACM0. The sensor board's channel (core/board_protocol.h) has a pty of its
/// own when asked for (the board is a second USB serial device at a real companion, e.g. /dev/ttyUSB0). The
/// run should be paced at wall-clock speed (the caller's job).
///
/// The relay holds its own descriptor of each pty's slave end, so a client may close the port and open it
/// again (a replug) without the pty disappearing. Bytes the client does not read pile up in the kernel's
/// buffer; when it is full further bytes are dropped and counted (a real UART overruns too).
#include <cstdint>
#include <string>
#include <vector>

#include "companion/companion.h"

namespace sim {

class PtyRelay : public companion::Companion {
 public:
  /// Opens a pseudo-terminal pair for the robot and, when with_board, one for the sensor board, raw.
  /// Throws std::runtime_error when the system has none to give.
  explicit PtyRelay(bool with_board = false);
  ~PtyRelay() override;
  PtyRelay(const PtyRelay&) = delete;
  PtyRelay& operator=(const PtyRelay&) = delete;

  /// The path a client opens as the robot's serial port.
  const std::string& port_path() const { return robot_.path; }
  /// The path of the sensor board's port (empty without one).
  const std::string& board_port_path() const { return board_.path; }

  void advance(double t_s) override;
  void take_tx(std::vector<uint8_t>& out) override;
  void receive(uint8_t byte, double t_s) override;
  void receive_board(uint8_t byte, double t_s) override;
  void take_board_tx(std::vector<uint8_t>& out) override;

  /// Keeps a symbolic link at path to the robot's pty (as udev keeps /dev/ttyACM0 or a /dev/serial/by-id/
  /// name), so a client reopens the same name after a replug. Throws std::runtime_error when path exists
  /// and is not a symbolic link, or cannot be made. The link is removed by the destructor.
  void set_link(const std::string& path);
  const std::string& link_path() const { return link_; }
  /// The robot's cable pulled out: its pty is closed (a client's reads fail, EIO), the link removed; the
  /// robot's bytes are dropped and counted until replug().
  void unplug();
  /// Plugged in again: a new pty (a new /dev/pts path), the link pointed at it.
  void replug();
  bool plugged() const { return robot_.master >= 0; }

  /// Robot channel counters.
  uint64_t bytes_to_client() const { return robot_.to_client; }
  uint64_t bytes_from_client() const { return robot_.from_client; }
  uint64_t bytes_dropped() const { return robot_.dropped; }
  /// Sensor board channel counters (0 without one).
  uint64_t board_bytes_to_client() const { return board_.to_client; }
  uint64_t board_bytes_from_client() const { return board_.from_client; }
  uint64_t board_bytes_dropped() const { return board_.dropped; }

 private:
  struct Channel {
    int master = -1;
    int slave_keep = -1;
    std::string path;
    std::vector<uint8_t> out;  // device → client, not yet written
    std::vector<uint8_t> in;   // client → device, not yet taken
    uint64_t to_client = 0, from_client = 0, dropped = 0;
  };
  static void open(Channel& c);
  static void close(Channel& c);
  static void pump(Channel& c);

  void point_link();

  Channel robot_, board_;
  std::string link_;
};

}  // namespace sim
