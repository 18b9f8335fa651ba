#pragma once
/// \file idle_wait.h
/// Waiting for the next loop slot asleep instead of spinning on micros(). The CPU enters the AVR's idle
/// sleep mode (clocks to the CPU and flash stopped; timers, UART, TWI, ADC and the pin interrupts keep
/// running, so nothing the loop relies on stops) and Timer2 — unused by the rover's pins — wakes it
/// shortly before the slot; any other interrupt (Timer0's millis tick, a UART byte, an encoder edge) wakes
/// it early and the wait goes back to sleep. The last few tens of µs are spun on micros(), so the loop
/// still starts within micros()' resolution of its schedule.
///
/// Timer2 runs in CTC mode at clk/256 (16 µs per count at 16 MHz): one compare covers up to 4.1 ms.
#include <stdint.h>

namespace fw {

/// Takes Timer2 (CTC, clk/256, compare-A interrupt off until a wait arms it). Call once in setup.
void idle_wait_begin();

/// Returns once micros() has reached target_us (wrap-safe), sleeping in idle mode for all but the last
/// kIdleWaitSpinUs. Returns at once when the target has passed.
void idle_wait_until(uint32_t target_us);

/// The part of a wait that is spun, not slept (µs): the wake-up (ISR entry and exit, ~4 µs) and a
/// micros() call (~4 µs) with margin.
constexpr uint16_t kIdleWaitSpinUs = 48;

}  // namespace fw
