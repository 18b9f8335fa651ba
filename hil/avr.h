#pragma once
/// \file avr.h
/// hil::Avr — one ATmega328P running a firmware .elf inside simavr 1.6, with the host-side hooks the HIL
/// bridge needs: exact-cycle events, driven input pins, watched output pins, ADC inputs, the UART in both
/// directions, the TWI bus, register reads and a count of watchdog kicks (WDR instructions).
///
/// The simulated time is the cycle counter: t = cycle / frequency, starting at 0 at power-up. Nothing here
/// sleeps or looks at the wall clock: simavr's "raw" sleep callback (which would pace the simulation to
/// real time while the core sleeps) and the UART's poll-sleep are switched off.
///
/// simavr headers are included only by avr.cpp; users of this header need none of them.
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hil {

/// The firmware cannot be used: missing file, not an AVR ELF, or simavr refused it. what() is one line.
class FirmwareError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Constant configuration of the simulated chip.
struct AvrParams {
  std::string mcu = "atmega328p";      ///< simavr core name
  uint32_t frequency_hz = 16000000;    ///< CPU clock (Hz), > 0: the Uno's crystal
  uint32_t vcc_mv = 5000;              ///< VCC = AVCC = AREF (mV), > 0: the ADC reference
  bool log_to_stderr = false;          ///< also print simavr's error/warning lines to stderr
  /// Time the TWI (I2C) master at the bit rate the firmware set in TWBR and TWSR's prescaler, as the
  /// hardware does: START and repeated START one SCL period after the write that requests them (after a
  /// STOP still on the bus), every byte (address or data, either direction) nine SCL periods, and TWSTO
  /// held set for one SCL period after a STOP is requested. false = simavr 1.6's own timing: 1 µs per bit
  /// whatever TWBR says, nothing for START, STOP and the write-address byte.
  bool twi_bit_rate_timing = true;
};

/// Data-space addresses of the ATmega328P registers the bridge reads (datasheet §36, "Register Summary").
namespace reg {
constexpr uint16_t kPinB = 0x23, kDdrB = 0x24, kPortB = 0x25;
constexpr uint16_t kPinD = 0x29, kDdrD = 0x2A, kPortD = 0x2B;
constexpr uint16_t kTccr0A = 0x44, kOcr0A = 0x47, kOcr0B = 0x48;
constexpr uint16_t kTccr1A = 0x80, kOcr1AL = 0x88, kOcr1BL = 0x8A;
constexpr uint16_t kUcsr0A = 0xC0, kUcsr0B = 0xC1, kUcsr0C = 0xC2, kUbrr0L = 0xC4, kUbrr0H = 0xC5;
}  // namespace reg

/// One simavr log line the firmware or the simulator produced (errors and warnings only).
struct AvrLogLine {
  uint64_t cycle;
  int level;  ///< simavr's LOG_ERROR (2) or LOG_WARNING (3)
  std::string text;
};

/// The simulated chip. Not copyable, not thread-safe (one thread drives it). Several instances may exist
/// in one process (one after another or side by side).
class Avr {
 public:
  /// Loads `elf_path` into a fresh atmega328p at frequency_hz with VCC/AVCC/AREF = vcc_mv, UART console
  /// printing and poll-sleep off. Throws FirmwareError (one line naming the file) when the file is missing,
  /// is not an ELF for the AVR, or has no code.
  explicit Avr(const std::string& elf_path, const AvrParams& params = AvrParams{});
  ~Avr();
  Avr(const Avr&) = delete;
  Avr& operator=(const Avr&) = delete;

  // --- time
  uint64_t cycle() const;                                   ///< CPU cycles since power-up
  uint32_t frequency_hz() const { return params_.frequency_hz; }
  double time_s() const { return static_cast<double>(cycle()) / params_.frequency_hz; }  ///< cycle / f (s)
  /// The cycle of simulated time t_s: round(t_s · f); t_s ≤ 0 gives 0.
  uint64_t cycle_at(double t_s) const;
  /// Executes instructions (and the peripherals' timers and the events below) until cycle() ≥ target.
  /// Returns false, leaving the core stopped, if the firmware crashed (e.g. jumped outside the flash) or
  /// finished (sleep with interrupts off); true otherwise. The overshoot is at most one instruction.
  bool run_until(uint64_t target_cycle);
  bool halted() const;  ///< the core is crashed or done; run_until() does nothing any more
  /// The program counter (byte address in flash), e.g. for profiling by sampling.
  uint32_t pc() const;
  /// "running", "sleeping", "crashed", "done", ...
  std::string state_name() const;
  /// True while the core executes a SLEEP (idle until an interrupt).
  bool sleeping() const;
  /// How many times the chip was reset since it was created (watchdog resets; 0 normally).
  uint32_t resets() const;

  // --- events
  /// Calls fn once when the simulated clock reaches `at_cycle` (exactly, between two instructions; an
  /// event in the past runs before the next instruction). Events of equal cycle run in the order added.
  /// fn may schedule further events.
  void schedule(uint64_t at_cycle, std::function<void()> fn);
  size_t pending_events() const;

  // --- registers and pins
  /// A data-space byte (I/O register or SRAM, address < 0x900) as the firmware last wrote it; 0 beyond.
  uint8_t data(uint16_t address) const;
  /// Drives input pin `bit` (0..7) of port 'B', 'C' or 'D' to `level` from outside. The pin is marked
  /// external first (AVR_IOCTL_IOPORT_SET_EXTERNAL), so a firmware write to the PORT register (e.g. the
  /// pull-up of INPUT_PULLUP) does not snap it back; each real change raises exactly one pin-change edge.
  /// Throws std::invalid_argument for a bad port or bit.
  void set_input(char port, int bit, bool level);
  /// Calls fn(level) whenever the firmware changes output pin `bit` of `port` (changes only; a pin never
  /// driven before reports its first level too, e.g. when set-up makes it an output).
  void watch_output(char port, int bit, std::function<void(bool level)> fn);
  /// Sets ADC input `channel` (0..7) to `millivolts` (used at the next conversion). Throws for a bad channel.
  void set_adc_mv(int channel, uint32_t millivolts);

  // --- UART 0
  /// Hands one byte to the UART receiver now (as if its stop bit just arrived). The caller paces bytes;
  /// see uart_cycles_per_byte() and uart_rx_full().
  void uart_send(uint8_t byte);
  /// Calls fn(byte) for every byte the firmware writes to UDR0 (at the write).
  void on_uart_output(std::function<void(uint8_t byte)> fn);
  /// True while simavr's 64-byte receive FIFO is full (its XOFF): a byte sent now would be lost.
  bool uart_rx_full() const;
  /// Cycles per received byte in simavr's UART model for the firmware's current UBRR0/U2X0/UCSR0C
  /// setting: (UBRR + 1)·8·(U2X ? 1 : 2) per bit, 1 start + data + 1 parity (simavr counts it always) +
  /// stop bits. 1496 for the Arduino core's 115200 baud (UBRR 16, U2X); 0 before the UART is set up.
  uint64_t uart_cycles_per_byte() const;

  // --- TWI (I2C) 0
  /// Calls fn(message) for every message the TWI master sends (simavr's avr_twi_msg_irq_t value: msg bits
  /// TWI_COND_START/STOP/ADDR/ACK/WRITE/READ, 8-bit address byte, data).
  void on_twi_output(std::function<void(uint32_t message)> fn);
  /// Answers the master (an ACK, or a data byte for a read): a message built with twi_message().
  void twi_reply(uint32_t message);
  /// avr_twi_irq_msg(msg, addr, data) without the simavr headers.
  static uint32_t twi_message(uint8_t msg, uint8_t addr, uint8_t data);
  /// CPU cycles of one SCL period at the firmware's current TWBR and TWPS setting: 16 + 2·TWBR·4^TWPS
  /// (datasheet §22.5.2; 40 at 400 kHz on 16 MHz). The TWI is timed by it when twi_bit_rate_timing is on.
  uint64_t twi_scl_cycles() const;
  /// The TWI_COND_* bits of simavr 1.6.
  static constexpr uint8_t kTwiStart = 1u << 0, kTwiStop = 1u << 1, kTwiAddr = 1u << 2, kTwiAck = 1u << 3,
                           kTwiWrite = 1u << 4, kTwiRead = 1u << 5;

  // --- watchdog kicks
  uint64_t wdr_count() const;      ///< WDR instructions executed
  uint64_t last_wdr_cycle() const; ///< cycle of the last WDR (0 if none)
  /// Calls fn(cycle) at every WDR instruction.
  void on_wdr(std::function<void(uint64_t cycle)> fn);

  // --- code symbols
  /// The firmware's code symbols (functions, and global labels in flash) from the ELF's symbol table:
  /// (byte address, demangled name), sorted by address. Empty if the ELF has no symbol table.
  const std::vector<std::pair<uint32_t, std::string>>& code_symbols() const;
  /// The code symbol at or below a byte address ("" if none).
  std::string symbol_at(uint32_t address) const;
  /// Copies n bytes of the flash image from byte address `address` into dst; false (nothing copied) when
  /// the range is not inside the flash.
  bool read_flash(uint32_t address, uint8_t* dst, size_t n) const;
  /// The return address (byte address) on top of the stack: valid while the PC is in a function that has
  /// not pushed anything yet (or pushes nothing). For profiling.
  uint32_t top_return_address() const;

  // --- simavr's log
  /// Errors and warnings simavr logged for this chip (the last 64), e.g. an unsupported timer mode.
  const std::vector<AvrLogLine>& log() const;
  uint64_t log_count() const;  ///< all errors and warnings, including those no longer kept

 private:
  struct Impl;
  AvrParams params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hil
