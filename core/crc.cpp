#include "core/crc.h"

namespace core {

uint16_t crc16_ccitt_update(uint16_t crc, uint8_t byte) {
  // Byte-at-a-time form of the MSB-first shift register for x^16 + x^12 + x^5 + 1: x is the 8-bit
  // quotient digit; x ^= x >> 4 folds the x^12 term's carry back in, then the three shifted copies of x
  // are the polynomial's terms.
  uint8_t x = static_cast<uint8_t>((crc >> 8) ^ byte);
  x = static_cast<uint8_t>(x ^ (x >> 4));
  return static_cast<uint16_t>((crc << 8) ^ (static_cast<uint16_t>(x) << 12) ^ (static_cast<uint16_t>(x) << 5) ^ x);
}

uint16_t crc16_ccitt(const uint8_t* data, size_t n, uint16_t crc) {
  for (size_t i = 0; i < n; ++i) crc = crc16_ccitt_update(crc, data[i]);
  return crc;
}

}  // namespace core
