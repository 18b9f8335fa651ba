#pragma once
/// \file lm75.h
/// LM75-type temperature sensor (I2C 0x48): two bytes from register 0x00, MSB = integer °C (two's
/// complement), bit 7 of the LSB = 0.5 °C (9-bit LM75 format; the extra bits of LM75B/TMP75 parts are ignored).
#include <stdint.h>

namespace fw {

/// °C of the LM75 temperature register bytes (msb, lsb), 0.5 °C resolution: e.g. (0x19, 0x80) → 25.5,
/// (0xFF, 0x80) → −0.5, (0xE7, 0x00) → −25.0.
constexpr float lm75_celsius(uint8_t msb, uint8_t lsb) {
  return static_cast<float>(static_cast<int16_t>((static_cast<uint16_t>(msb) << 8) | (lsb & 0x80))) * (1.0f / 256.0f);
}

/// Reads the temperature into *celsius. False on NACK or timeout (*celsius unchanged). No init needed: the
/// device converts continuously after power-up.
bool lm75_read(float* celsius);

}  // namespace fw
