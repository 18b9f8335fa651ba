#pragma once
/// \file uart_link.h
/// hil::UartLink — the serial cable between the host (companion) and the firmware's UART 0 in simavr.
///
/// Host → firmware: bytes are queued and handed to simavr one at a time, no faster than the wire allows:
/// one byte per max(host byte time, simavr's byte time). The host byte time is 10 bits at host_baud
/// (86.8 µs = 1389 cycles at 115200 8N1). simavr 1.6 delivers received bytes to the firmware at its own
/// byte time for the firmware's UBRR setting, which counts a parity bit in every frame (1496 cycles at the
/// Arduino core's 115200 = UBRR 16 with U2X); pacing at the slower of the two keeps simavr's 64-byte
/// receive FIFO at no more than one waiting byte, so nothing is lost in the simulator — only the firmware's
/// own receive ring (HardwareSerial's 64 bytes) can overflow, as on the real board if its loop is too slow.
/// Bytes wait while the firmware's receiver is off (before Serial.begin) and while simavr reports its FIFO
/// full (XOFF).
///
/// Firmware → host: every byte the firmware writes to UDR0 is passed on at once with its cycle.
#include <cstdint>
#include <deque>
#include <functional>

#include "hil/avr.h"

namespace hil {

/// Link timing.
struct UartLinkParams {
  double host_baud = 115200.0;  ///< the host side's bit rate (bit/s), > 0
  int bits_per_byte = 10;       ///< start + 8 data + stop (8N1), ≥ 1
};

/// The link. Holds a reference to the chip, which must outlive it. Not copyable.
class UartLink {
 public:
  /// Throws std::invalid_argument for a non-positive baud or bit count.
  UartLink(Avr& avr, const UartLinkParams& params = UartLinkParams{});
  UartLink(const UartLink&) = delete;
  UartLink& operator=(const UartLink&) = delete;

  /// Queues n bytes for the firmware (sent in order, paced as described above).
  void send(const uint8_t* data, size_t n);
  /// Bytes queued and not yet handed to the firmware.
  size_t queued() const { return queue_.size(); }
  /// Bytes handed to the firmware so far.
  uint64_t sent() const { return sent_; }
  /// Cycle at which the last byte was handed over (0 if none).
  uint64_t last_sent_cycle() const { return last_sent_cycle_; }
  /// The pacing interval in use now (cycles per byte).
  uint64_t interval_cycles() const;
  /// Calls fn(byte, cycle) for every byte the firmware sends.
  void on_receive(std::function<void(uint8_t byte, uint64_t cycle)> fn);
  /// Bytes received from the firmware so far.
  uint64_t received() const { return received_; }

 private:
  void kick();
  void pump();

  Avr& avr_;
  uint64_t host_cycles_per_byte_;
  std::deque<uint8_t> queue_;
  bool scheduled_ = false;
  uint64_t sent_ = 0, received_ = 0;
  uint64_t last_sent_cycle_ = 0;
  bool have_sent_ = false;
  std::function<void(uint8_t, uint64_t)> receive_;
};

}  // namespace hil
