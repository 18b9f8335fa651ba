#include "firmware/lm75.h"

#include "firmware/board_pins.h"
#include "firmware/i2c_bus.h"

namespace fw {

bool lm75_read(float* celsius) {
  uint8_t b[2];
  if (!i2c::read_regs(kI2cAddrLm75, 0x00, b, 2)) return false;
  *celsius = lm75_celsius(b[0], b[1]);
  return true;
}

}  // namespace fw

// Compile-time checks of the conversion (every firmware build runs them).
static_assert(fw::lm75_celsius(0x19, 0x80) == 25.5f, "LM75: 0x1980 is +25.5 degC");
static_assert(fw::lm75_celsius(0x00, 0x00) == 0.0f, "LM75: 0x0000 is 0 degC");
static_assert(fw::lm75_celsius(0xFF, 0x80) == -0.5f, "LM75: 0xFF80 is -0.5 degC");
static_assert(fw::lm75_celsius(0xE7, 0x00) == -25.0f, "LM75: 0xE700 is -25 degC");
static_assert(fw::lm75_celsius(0x7D, 0x7F) == 125.0f, "LM75: bits below the 0.5 degC bit are ignored");
