#pragma once
/// \file adc_scan.h
/// Round-robin, non-blocking sampling of ADC0..ADC3 (A0 throttle, A1 steer, A2 MQ-4, A3 MQ-7), AVcc
/// reference, the Arduino core's 125 kHz ADC clock. analogRead() would block ~112 µs per channel; here one
/// conversion runs while the loop does other work, and each call collects it and starts the next channel,
/// so every channel is refreshed every kAdcChannelCount loops.
#include <stdint.h>

#include "firmware/board_pins.h"

namespace fw {

/// Takes one blocking reading of every channel into values (so the first loop sees real values), then
/// starts the first background conversion. Call once from setup(), after init() (the core enables the ADC).
void adc_begin(uint16_t values[kAdcChannelCount]);

/// If the running conversion is done, stores it in values[channel] (0..1023) and starts the next channel.
void adc_poll(uint16_t values[kAdcChannelCount]);

}  // namespace fw
