#include "firmware/idle_wait.h"

#include <Arduino.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

// The compare match only has to wake the CPU: the wait itself reads micros().
EMPTY_INTERRUPT(TIMER2_COMPA_vect)

namespace fw {

namespace {
constexpr uint8_t kUsPerTickShift = 4;  // clk/256 at 16 MHz: 16 µs per Timer2 count
static_assert(F_CPU == 16000000UL, "Timer2's 16 µs count assumes the Uno's 16 MHz clock");
}  // namespace

void idle_wait_begin() {
  TIMSK2 = 0;
  TCCR2A = _BV(WGM21);             // CTC: count up to OCR2A, then restart (the Arduino core set PWM)
  TCCR2B = _BV(CS22) | _BV(CS21);  // clk/256
  set_sleep_mode(SLEEP_MODE_IDLE);
}

void idle_wait_until(uint32_t target_us) {
  for (;;) {
    const int32_t left = static_cast<int32_t>(target_us - micros());
    if (left <= 0) return;
    if (left < static_cast<int32_t>(kIdleWaitSpinUs + 16)) continue;  // the last µs: spin
    // At most 255 counts (4.08 ms) per compare, in 16-bit arithmetic; a longer wait sleeps again.
    const uint16_t us = left > 4000 + kIdleWaitSpinUs ? 4000 : static_cast<uint16_t>(left - kIdleWaitSpinUs);
    const uint8_t ticks = static_cast<uint8_t>(us >> kUsPerTickShift);  // ≥ 1
    cli();
    TCNT2 = 0;
    OCR2A = static_cast<uint8_t>(ticks - 1);  // CTC: the match comes after OCR2A + 1 counts
    TIFR2 = _BV(OCF2A);                       // forget an old match
    TIMSK2 = _BV(OCIE2A);
    sleep_enable();
    sei();        // the instruction after sei runs before any interrupt: no wake-up is lost before sleep
    sleep_cpu();  // woken by the compare or by any other interrupt
    sleep_disable();
    TIMSK2 = 0;
  }
}

}  // namespace fw
