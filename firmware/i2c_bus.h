#pragma once
/// \file i2c_bus.h
/// Register access over the Wire library (A4 SDA, A5 SCL), every transaction bounded in time: a dead or
/// stuck bus makes the call return false within config.h kI2cTimeoutUs (the TWI unit is then reset), it
/// never hangs the loop. Blocking for the duration of the transfer itself (~25 µs per byte at 400 kHz).
#include <stdint.h>

namespace fw {
namespace i2c {

/// Starts Wire as master at kI2cClockHz with the transaction timeout. Call once from setup().
void begin();

/// Writes one 8-bit register: START, addr+W, reg, value, STOP. False on NACK or timeout.
bool write_reg(uint8_t addr, uint8_t reg, uint8_t value);

/// Reads n (1..32) consecutive registers from reg on (the device auto-increments): START, addr+W, reg,
/// repeated START, addr+R, n bytes, STOP. False on NACK, timeout or a short read; dst is then undefined.
bool read_regs(uint8_t addr, uint8_t reg, uint8_t* dst, uint8_t n);

/// Reads one register into *value. False as read_regs.
inline bool read_reg(uint8_t addr, uint8_t reg, uint8_t* value) { return read_regs(addr, reg, value, 1); }

/// Big-endian int16 at dst[0..1] (the MPU-6050, VL53L0X and LM75 byte order).
inline int16_t be16(const uint8_t* p) { return static_cast<int16_t>((static_cast<uint16_t>(p[0]) << 8) | p[1]); }

}  // namespace i2c
}  // namespace fw
