#pragma once
/// \file pin_events.h
/// The PCINT0 vector (port B pin changes) serves two inputs, as in the paper's sketch
/// (PCICR |= 1 << PCIE0; PCMSK0 |= 1 << PCINT0):
///  - D8 (PCINT0): scanner index magnet, INPUT_PULLUP, active low. The falling edge (magnet arrives) sets
///    the index flag; the rising edge is ignored (the sketch reacted to both; core::ScanAssembler would
///    drop the second edge anyway).
///  - D13 (PCINT5): Geiger counter, INPUT_PULLUP; each falling edge counts one pulse.
#include <stdint.h>

namespace fw {

/// Configures D8 and D13 as INPUT_PULLUP and enables their pin-change interrupts. Call once from setup().
void pin_events_begin();

/// Geiger pulses counted since the previous call, and whether the index fired since then; both read and
/// cleared atomically.
void pin_events_take(uint16_t* geiger_pulses, bool* index_fired);

}  // namespace fw
