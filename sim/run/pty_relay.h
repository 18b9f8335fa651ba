#pragma once
/// \file pty_relay.h
/// sim::PtyRelay — the simulated robot's serial cable ending in a pseudo-terminal: in a run it stands where
/// the companion would (a companion::Companion to sim::Simulation), but it only relays bytes: what the robot
/// (core::Controller, or the firmware .elf in simavr) sends is written to the pty, and what a program writes
/// to the pty's other end (its path, e.g. /dev/pts/3, opened as a serial port) goes to the robot at the next
/// step. So `georover navigate --port`, or a user's own companion, drives a simulated rover exactly as it
/// would drive a real Uno on /dev/ttyACM0. The run should be paced at wall-clock speed (the caller's job).
///
/// The relay holds its own descriptor of the pty's slave end, so a client may close the port and open it
/// again (a replug) without the pty disappearing. Bytes the client does not read pile up in the kernel's
/// buffer; when it is full further bytes are dropped and counted (a real UART overruns too). The sensor
/// board's channel is not relayed.
#include <cstdint>
#include <string>
#include <vector>

#include "companion/companion.h"

namespace sim {

class PtyRelay : public companion::Companion {
 public:
  /// Opens a pseudo-terminal pair, raw. Throws std::runtime_error when the system has none to give.
  PtyRelay();
  ~PtyRelay() override;
  PtyRelay(const PtyRelay&) = delete;
  PtyRelay& operator=(const PtyRelay&) = delete;

  /// The path a client opens as its serial port.
  const std::string& port_path() const { return slave_path_; }

  void advance(double t_s) override;
  void take_tx(std::vector<uint8_t>& out) override;
  void receive(uint8_t byte, double t_s) override;

  uint64_t bytes_to_client() const { return to_client_; }
  uint64_t bytes_from_client() const { return from_client_; }
  uint64_t bytes_dropped() const { return dropped_; }

 private:
  void flush_out();

  int master_ = -1;
  int slave_keep_ = -1;
  std::string slave_path_;
  std::vector<uint8_t> out_;  // robot → client, not yet written
  std::vector<uint8_t> in_;   // client → robot, not yet taken
  uint64_t to_client_ = 0, from_client_ = 0, dropped_ = 0;
};

}  // namespace sim
