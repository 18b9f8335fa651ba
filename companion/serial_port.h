#pragma once
/// \file serial_port.h
/// companion::SerialPort — a real serial device (a USB CDC or FTDI port such as /dev/ttyACM0, or one end of a
/// pseudo-terminal) opened raw, 8N1, no flow control, at a standard baud rate, through POSIX termios.
/// Reads wait at most a given time (poll); writes go out whole or report the link lost. When the far end
/// goes away (an unplugged Uno: EIO or ENXIO on read, end of file on a pseudo-terminal whose other side
/// closed) the port closes itself and reopen() may be tried until the device is back.
///
/// Opening a USB port asserts DTR, which resets an Uno into its bootloader (about 1.5 s before the sketch
/// runs): the caller waits for the first Telemetry (companion::run_over_port). Not thread-safe.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace companion {

/// Baud rates the port accepts (termios constants exist for them): 9600 … 2000000.
bool is_supported_baud(uint32_t baud);

class SerialPort {
 public:
  /// Opens `path` at `baud`. Throws std::invalid_argument for an unsupported baud rate and
  /// std::runtime_error("<path>: <reason>") when the device cannot be opened or configured.
  SerialPort(std::string path, uint32_t baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  uint32_t baud() const { return baud_; }
  /// Why the port last closed or failed to open ("" while it is open).
  const std::string& last_error() const { return error_; }

  /// Appends the bytes that arrive within timeout_ms (≥ 0; returns as soon as some are there) to out.
  /// Returns false when the link is lost (the port is then closed; last_error says why), true otherwise,
  /// with or without bytes.
  bool read_some(std::vector<uint8_t>& out, int timeout_ms);
  /// Writes n bytes, waiting up to timeout_ms for the device to take them all. Returns false when the link
  /// is lost or the bytes could not all go out in time (the port is then closed).
  bool write_all(const uint8_t* data, size_t n, int timeout_ms);
  /// Closes the port (if open) and tries once to open it again. True when it is open.
  bool reopen();
  void close();

 private:
  bool open_now();
  void lost(const std::string& why);

  std::string path_;
  uint32_t baud_;
  int fd_ = -1;
  std::string error_;
};

}  // namespace companion
