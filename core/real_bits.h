#pragma once
/// \file real_bits.h
/// Range tests and roundings of `real` on its IEEE-754 bits, shared by core::Controller's parts: a few
/// integer instructions instead of float library calls on the AVR, and out of line (each use is a call,
/// not a copy).
#include "core/types.h"

// Functions marked GEOROVER_OUT_OF_LINE stay calls instead of being inlined into their callers: with
// avr-gcc 5.4 -Os -flto the inlined copies cost Uno flash (mostly the control tick and the frame builder
// inlined into step/take_tx, and the float range tests at every use). Behaviour is the same.
#if defined(__GNUC__)
#define GEOROVER_OUT_OF_LINE __attribute__((noinline))
#else
#define GEOROVER_OUT_OF_LINE
#endif

namespace core {

/// Finite: the exponent is not all ones.
bool finite_bits(real x);
/// Finite and > 0 (subnormals are > 0 too).
bool positive_finite(real x);
/// Finite and ≥ 0 (−0 included, as −0 ≥ 0).
bool nonnegative_finite(real x);
/// 1 if x is negative (its sign bit), else 0.
uint8_t sign_bit(real x);
/// x·scale rounded to nearest and saturated to ±32767 like Telemetry's fixed-point fields, but 0 for a
/// non-finite product: a NaN command must stop the motor, not drive it.
int16_t round_scaled(real x, real scale);

}  // namespace core
