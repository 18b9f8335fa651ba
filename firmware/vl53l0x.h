#pragma once
/// \file vl53l0x.h
/// Non-blocking single-shot driver for the ST VL53L0X time-of-flight ranger (I2C 0x29), written for this
/// project. A measurement takes ~33 ms: start() begins one and returns; poll() is called once per loop and
/// reads the result when the device says it is done. Registers used (what hil/ emulates):
///
///   0xC0 IDENTIFICATION_MODEL_ID       read: 0xEE, otherwise the sensor counts as absent
///   0x89 VHV_CONFIG_PAD_SCL_SDA_EXTSUP_HV  bit 0 set: 2.8 V I/O (init)
///   0x88 I2C standard mode             0x00 (init)
///   0x0A SYSTEM_INTERRUPT_CONFIG_GPIO  0x04: "new sample ready" (init)
///   0x00 SYSRANGE_START                0x01: start a single-shot measurement
///   0x13 RESULT_INTERRUPT_STATUS       (v & 0x07) != 0: measurement done
///   0x14 RESULT_RANGE_STATUS           device status (v >> 3) & 0x0F; 11 = valid
///   0x1E..0x1F                         range (mm), big-endian; 8190/8191 = no target
///   0x0B SYSTEM_INTERRUPT_CLEAR        0x01 after reading a result
///
/// The init is deliberately minimal (a real part is usable with it, but reaches its specified accuracy
/// and range only after ST's full tuning, SPAD and reference calibration sequence; see docs/firmware.md).
#include <stdint.h>

namespace fw {

/// One VL53L0X on the bus. All calls are bounded by the I2C timeout.
class Vl53l0x {
 public:
  /// Outcome of poll().
  enum class Poll : uint8_t {
    kIdle,     ///< no measurement in flight
    kBusy,     ///< still measuring
    kDone,     ///< a result was read: range_mm() / range_status() are new
    kFailed,   ///< I2C error or no result within config.h kRangeAbandonMs: the measurement is abandoned
               ///< (no range for this step: the controller records its own timeout)
  };

  /// Probes the model id and writes the minimal init. Returns present().
  bool init();
  /// The last init() found the sensor (model id 0xEE) and configured it.
  bool present() const { return present_; }

  /// Starts a single-shot measurement at time now_ms (ms, wrapping). False when the sensor is absent or the
  /// start write failed. kSensorFailLimit failures in a row (start, poll or an abandoned measurement) make
  /// the sensor absent; an absent sensor is re-probed (init) at most every config.h kSensorRetryMs.
  bool start(uint16_t now_ms);

  /// Checks a measurement in flight (one 1-byte read while busy, three transactions when done).
  Poll poll(uint16_t now_ms);

  /// Range of the last kDone (mm); 8190/8191 when no target.
  uint16_t range_mm() const { return range_mm_; }
  /// core RangeStatus of the last kDone: 0 = valid (device status 11), 4 = anything else ("phase fail").
  uint8_t range_status() const { return range_status_; }

 private:
  void failed(uint16_t now_ms);

  bool present_ = false;
  bool busy_ = false;
  uint8_t fails_ = 0;
  uint16_t started_ms_ = 0;
  uint16_t probed_ms_ = 0;
  uint16_t range_mm_ = 0;
  uint8_t range_status_ = 4;
};

/// Maps RESULT_RANGE_STATUS (register 0x14) and the range to the core RangeStatus: 0 when the device status
/// ((reg >> 3) & 0x0F) is 11 and the range is not the no-target code (≥ 8190 mm), else 4.
constexpr uint8_t vl53l0x_range_status(uint8_t reg_0x14, uint16_t range_mm) {
  return (((reg_0x14 >> 3) & 0x0F) == 11 && range_mm < 8190) ? 0 : 4;
}

}  // namespace fw
