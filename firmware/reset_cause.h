#pragma once
/// \file reset_cause.h
/// The earliest code after reset (section .init3, before the C runtime clears RAM and runs constructors):
///  - drives the four TA6586 inputs (D5, D6, D9, D10) LOW as outputs, so the bridges coast from the first
///    microseconds instead of floating until setup();
///  - copies MCUSR (the reset cause), clears it and disables the watchdog (after a watchdog reset it would
///    otherwise stay armed at its 16 ms minimum and reset the board again during start-up).
/// On a stock Uno the Optiboot bootloader runs first and clears MCUSR itself, so the cause reads 0
/// ("unknown") there; without the bootloader (ISP-flashed, or simavr) the flags are genuine.
#include <stdint.h>

namespace fw {

/// Why the MCU started.
enum class ResetCause : uint8_t {
  kUnknown = 0,  ///< no flag (cleared by a bootloader)
  kPowerOn,      ///< PORF
  kExternal,     ///< EXTRF: reset pin (button, or the USB-serial DTR auto-reset)
  kBrownOut,     ///< BORF: supply dipped below the brown-out level (motor current surge?)
  kWatchdog,     ///< WDRF: the loop stopped kicking the watchdog
};

/// MCUSR as found at reset (bits PORF 0, EXTRF 1, BORF 2, WDRF 3).
uint8_t reset_flags();

/// The most telling cause among the flags: watchdog > brown-out > external > power-on.
constexpr ResetCause reset_cause_of(uint8_t mcusr) {
  return (mcusr & 0x08)   ? ResetCause::kWatchdog
         : (mcusr & 0x04) ? ResetCause::kBrownOut
         : (mcusr & 0x02) ? ResetCause::kExternal
         : (mcusr & 0x01) ? ResetCause::kPowerOn
                          : ResetCause::kUnknown;
}

/// A short lower-case name of the cause ("power-on", "external", "brown-out", "watchdog", "unknown"),
/// stored in flash (print it with Print::print(const __FlashStringHelper*)).
const char* reset_cause_name_P(ResetCause c);

}  // namespace fw
