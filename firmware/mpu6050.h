#pragma once
/// \file mpu6050.h
/// InvenSense MPU-6050 IMU (I2C 0x68) driver written for this project: wake, DLPF 3 (44 Hz), ±250 °/s,
/// ±2 g, then one 14-byte burst per read. Mounting (docs/firmware.md): sensor x = body x (forward),
/// y = left, z = up, so the readings are the REP 103 body frame the controller expects (level: a = (0, 0, +g),
/// + yaw rate = counter-clockwise).
#include <stdint.h>

namespace fw {

/// Scale factors of the configured ranges.
constexpr float kMpuAccelLsbPerG = 16384.0f;    ///< ±2 g
constexpr float kMpuGyroLsbPerDps = 131.0f;     ///< ±250 °/s

/// One IMU sample in SI units, body frame.
struct ImuSample {
  float accel_mps2[3];  ///< specific force x, y, z (m/s²)
  float gyro_radps[3];  ///< angular rate x, y, z (rad/s)
};

/// Converts the 14-byte burst from 0x3B (accel x, y, z, temperature, gyro x, y, z; big-endian int16) to SI.
void mpu6050_convert(const uint8_t raw[14], ImuSample* out);

/// One MPU-6050 on the bus. All calls are bounded by the I2C timeout.
class Mpu6050 {
 public:
  /// Checks WHO_AM_I (0x75 → 0x68) and writes the configuration. Returns present().
  bool init();
  bool present() const { return present_; }

  /// Reads one sample (~0.5 ms on the bus). False when absent or on an I2C error; after config.h
  /// kSensorFailLimit failures in a row the sensor counts as absent and is re-initialised at most every
  /// kSensorRetryMs (now_ms: wrapping ms clock).
  bool read(uint16_t now_ms, ImuSample* out);

 private:
  bool present_ = false;
  uint8_t fails_ = 0;
  uint16_t probed_ms_ = 0;
};

}  // namespace fw
