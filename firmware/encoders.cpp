#include "firmware/encoders.h"

#include <Arduino.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

#include "firmware/board_pins.h"

namespace fw {
namespace {

volatile int32_t g_counts[2];

// The ISRs read PIND directly (a digitalRead costs ~4 µs); these pins must stay on port D.
static_assert(uno_port(kPinLeftEncoderA) == 'D' && uno_port(kPinLeftEncoderB) == 'D' &&
                  uno_port(kPinRightEncoderA) == 'D' && uno_port(kPinRightEncoderB) == 'D',
              "the encoder ISRs read PIND");
constexpr uint8_t kLeftA = uno_bit(kPinLeftEncoderA);
constexpr uint8_t kLeftB = uno_bit(kPinLeftEncoderB);
constexpr uint8_t kRightA = uno_bit(kPinRightEncoderA);
constexpr uint8_t kRightB = uno_bit(kPinRightEncoderB);

}  // namespace

void encoders_begin() {
  pinMode(kPinLeftEncoderA, INPUT_PULLUP);
  pinMode(kPinLeftEncoderB, INPUT_PULLUP);
  pinMode(kPinRightEncoderA, INPUT_PULLUP);
  pinMode(kPinRightEncoderB, INPUT_PULLUP);
  EICRA = static_cast<uint8_t>((EICRA & ~0x0F) | (1 << ISC10) | (1 << ISC00));  // any logical change
  EIFR = (1 << INTF1) | (1 << INTF0);                                          // drop stale flags
  EIMSK |= (1 << INT1) | (1 << INT0);
}

void encoders_read(int32_t counts[2]) {
  ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
    counts[0] = g_counts[0];
    counts[1] = g_counts[1];
  }
}

}  // namespace fw

ISR(INT0_vect) {
  const uint8_t p = PIND;
  if (((p >> fw::kLeftA) ^ (p >> fw::kLeftB)) & 1) {
    fw::g_counts[0] = fw::g_counts[0] + 1;
  } else {
    fw::g_counts[0] = fw::g_counts[0] - 1;
  }
}

ISR(INT1_vect) {
  const uint8_t p = PIND;
  if (((p >> fw::kRightA) ^ (p >> fw::kRightB)) & 1) {
    fw::g_counts[1] = fw::g_counts[1] + 1;
  } else {
    fw::g_counts[1] = fw::g_counts[1] - 1;
  }
}
