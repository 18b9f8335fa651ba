#include "core/crc.h"

namespace core {

namespace {

// One byte of the MSB-first shift register for x^16 + x^12 + x^5 + 1, on the two CRC bytes separately.
// With x the 8-bit quotient digit (x = hi ^ byte, then x ^= x >> 4 folds the x^12 term's carry back in),
// the 16-bit step is crc' = (crc << 8) ^ (x << 12) ^ (x << 5) ^ x. Split into bytes:
//   hi' = lo ^ (x << 4) ^ (x >> 3)   (the high bytes of x << 12 and x << 5)
//   lo' = (x << 5) ^ x               (their low bytes; x << 12 has none)
// Only 8-bit shifts by constants remain: on the AVR they are swap/andi/lsr instructions, where the 16-bit
// form needs shift loops at -Os (twice as slow; a 16-entry nibble table is slower still).
inline void update_bytes(uint8_t& hi, uint8_t& lo, uint8_t byte) {
  uint8_t x = static_cast<uint8_t>(hi ^ byte);
  x = static_cast<uint8_t>(x ^ (x >> 4));
  hi = static_cast<uint8_t>(lo ^ static_cast<uint8_t>(x << 4) ^ (x >> 3));
  lo = static_cast<uint8_t>(static_cast<uint8_t>(x << 5) ^ x);
}

}  // namespace

uint16_t crc16_ccitt_update(uint16_t crc, uint8_t byte) {
  uint8_t hi = static_cast<uint8_t>(crc >> 8);
  uint8_t lo = static_cast<uint8_t>(crc);
  update_bytes(hi, lo, byte);
  return static_cast<uint16_t>((static_cast<uint16_t>(hi) << 8) | lo);
}

uint16_t crc16_ccitt(const uint8_t* data, size_t n, uint16_t crc) {
  uint8_t hi = static_cast<uint8_t>(crc >> 8);
  uint8_t lo = static_cast<uint8_t>(crc);
  for (size_t i = 0; i < n; ++i) update_bytes(hi, lo, data[i]);
  return static_cast<uint16_t>((static_cast<uint16_t>(hi) << 8) | lo);
}

}  // namespace core
