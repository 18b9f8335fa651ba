#include "firmware/pin_events.h"

#include <Arduino.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "firmware/board_pins.h"

namespace fw {
namespace {

static_assert(uno_port(kPinScanIndex) == 'B' && uno_port(kPinGeiger) == 'B', "both inputs are on PCINT0..7");
constexpr uint8_t kIndexMask = 1u << uno_bit(kPinScanIndex);
constexpr uint8_t kGeigerMask = 1u << uno_bit(kPinGeiger);

volatile uint8_t g_last_pinb;
volatile uint16_t g_geiger;
volatile bool g_index;

}  // namespace

void pin_events_begin() {
  pinMode(kPinScanIndex, INPUT_PULLUP);
  pinMode(kPinGeiger, INPUT_PULLUP);
  delayMicroseconds(10);  // let the pull-ups charge the lines before the first level is taken
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    g_last_pinb = PINB;
    PCMSK0 |= kIndexMask | kGeigerMask;  // PCINT0 (D8), PCINT5 (D13)
    PCIFR = 1 << PCIF0;
    PCICR |= 1 << PCIE0;
  }
}

void pin_events_take(uint16_t* geiger_pulses, bool* index_fired) {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    *geiger_pulses = g_geiger;
    *index_fired = g_index;
    g_geiger = 0;
    g_index = false;
  }
}

}  // namespace fw

ISR(PCINT0_vect) {
  const uint8_t now = PINB;
  const uint8_t fell = static_cast<uint8_t>(fw::g_last_pinb & ~now);
  fw::g_last_pinb = now;
  if (fell & fw::kIndexMask) fw::g_index = true;
  if (fell & fw::kGeigerMask) fw::g_geiger = static_cast<uint16_t>(fw::g_geiger + 1);
}
