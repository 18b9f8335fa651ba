#include "firmware/i2c_bus.h"

#include <Wire.h>

#include "firmware/board_pins.h"
#include "firmware/config.h"

namespace fw {
namespace i2c {

void begin() {
  Wire.begin();
  Wire.setClock(kI2cClockHz);
  // true: on a timeout the TWI unit is reset, so the next transaction starts from a clean state.
  Wire.setWireTimeout(kI2cTimeoutUs, true);
}

bool write_reg(uint8_t addr, uint8_t reg, uint8_t value) {
  Wire.beginTransmission(addr);
  Wire.write(reg);
  Wire.write(value);
  return Wire.endTransmission(true) == 0;  // 0 = ACKed; 2/3 = NACK, 4 = bus error, 5 = timeout
}

bool read_regs(uint8_t addr, uint8_t reg, uint8_t* dst, uint8_t n) {
  Wire.beginTransmission(addr);
  Wire.write(reg);
  if (Wire.endTransmission(false) != 0) {  // false: repeated start, keep the bus
    Wire.clearWireTimeoutFlag();
    return false;
  }
  if (Wire.requestFrom(addr, n) != n) {
    while (Wire.available()) Wire.read();
    Wire.clearWireTimeoutFlag();
    return false;
  }
  for (uint8_t i = 0; i < n; ++i) dst[i] = static_cast<uint8_t>(Wire.read());
  return true;
}

}  // namespace i2c
}  // namespace fw
