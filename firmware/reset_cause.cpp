#include "firmware/reset_cause.h"

#include <avr/io.h>
#include <avr/pgmspace.h>
#include <avr/wdt.h>

#include "firmware/board_pins.h"

namespace fw {
namespace {

static_assert(uno_port(kPinLeftIn1) == 'B' && uno_port(kPinLeftIn2) == 'B' && uno_port(kPinRightIn1) == 'D' &&
                  uno_port(kPinRightIn2) == 'D',
              "early_init() writes the bridge pins through PORTB/PORTD");
constexpr uint8_t kBridgeMaskB = (1u << uno_bit(kPinLeftIn1)) | (1u << uno_bit(kPinLeftIn2));
constexpr uint8_t kBridgeMaskD = (1u << uno_bit(kPinRightIn1)) | (1u << uno_bit(kPinRightIn2));

const char kUnknown[] PROGMEM = "unknown";
const char kPowerOn[] PROGMEM = "power-on";
const char kExternal[] PROGMEM = "external";
const char kBrownOut[] PROGMEM = "brown-out";
const char kWatchdog[] PROGMEM = "watchdog";

}  // namespace

// Not zeroed by the C runtime: written in .init3, before .bss is cleared.
uint8_t g_reset_flags __attribute__((section(".noinit")));

}  // namespace fw

// Naked and in .init3: no prologue, no return, the code falls through into .init4 (RAM initialisation).
// Only registers are used; r1 is already zero (.init2).
extern "C" void georover_early_init() __attribute__((naked, used, section(".init3")));
extern "C" void georover_early_init() {
  PORTB &= static_cast<uint8_t>(~fw::kBridgeMaskB);
  DDRB |= fw::kBridgeMaskB;
  PORTD &= static_cast<uint8_t>(~fw::kBridgeMaskD);
  DDRD |= fw::kBridgeMaskD;
  fw::g_reset_flags = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

namespace fw {

uint8_t reset_flags() { return g_reset_flags; }

const char* reset_cause_name_P(ResetCause c) {
  switch (c) {
    case ResetCause::kPowerOn: return kPowerOn;
    case ResetCause::kExternal: return kExternal;
    case ResetCause::kBrownOut: return kBrownOut;
    case ResetCause::kWatchdog: return kWatchdog;
    default: return kUnknown;
  }
}

}  // namespace fw

// Compile-time checks of the cause priority (every firmware build runs them).
static_assert(fw::reset_cause_of(0x00) == fw::ResetCause::kUnknown, "no flag: unknown");
static_assert(fw::reset_cause_of(0x01) == fw::ResetCause::kPowerOn, "PORF");
static_assert(fw::reset_cause_of(0x02) == fw::ResetCause::kExternal, "EXTRF");
static_assert(fw::reset_cause_of(0x05) == fw::ResetCause::kBrownOut, "BORF wins over PORF");
static_assert(fw::reset_cause_of(0x0F) == fw::ResetCause::kWatchdog, "WDRF wins over all");
