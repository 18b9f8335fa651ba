#include "core/real_bits.h"

#include <string.h>

#include "core/protocol.h"

namespace core {

namespace {
uint32_t bits_of(real x) {
  uint32_t u;
  memcpy(&u, &x, sizeof(u));
  return u;
}
}  // namespace

GEOROVER_OUT_OF_LINE bool finite_bits(real x) { return (bits_of(x) & 0x7F800000u) != 0x7F800000u; }

GEOROVER_OUT_OF_LINE bool positive_finite(real x) { return bits_of(x) - 1u < 0x7F7FFFFFu; }

GEOROVER_OUT_OF_LINE bool nonnegative_finite(real x) {
  const uint32_t u = bits_of(x);
  return u < 0x7F800000u || u == 0x80000000u;
}

uint8_t sign_bit(real x) { return static_cast<uint8_t>(bits_of(x) >> 31); }

int16_t round_scaled(real x, real scale) {
  const int16_t r = proto::to_fixed_i16(x, scale);
  return r == proto::kNotAvailableI16 ? 0 : r;
}

}  // namespace core
