#pragma once
/// \file encoders.h
/// Quadrature wheel encoders, x2 decoding: INT0 (D2, left A) and INT1 (D3, right A) fire on both edges of
/// A; the ISR reads B (D4 / D7) at once. A != B after the edge means A leads B: +1 (forward); A == B: −1.
/// So each side counts 2 per A cycle (ControllerParams::encoder_counts_per_rev counts these edges). If a
/// side counts backwards, swap its A and B wires (or its motor leads and A/B together).
#include <stdint.h>

namespace fw {

/// Configures D2/D3/D4/D7 as INPUT_PULLUP and enables INT0/INT1 on any change. Call once from setup().
void encoders_begin();

/// Copies the cumulative counts (index 0 = left, 1 = right; + = forward), read atomically (interrupts off
/// for the copy only, ~1 µs).
void encoders_read(int32_t counts[2]);

}  // namespace fw
