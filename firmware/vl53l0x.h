#pragma once
/// \file vl53l0x.h
/// Single-shot driver for the ST VL53L0X time-of-flight ranger (I2C 0x29), written for this project after
/// the register sequence of ST's API (STSW-IMG005: DataInit, StaticInit, PerformRefCalibration,
/// StartMeasurement). A measurement takes ~33 ms: start() begins one and returns; poll() is called once
/// per loop and reads the result when the device says it is done. Register 0xFF selects a register page;
/// all addresses below are page 0 unless noted.
///
/// init(), blocking (~150 I2C transactions and two reference calibrations, a few ms on a real part):
///   0xC0 IDENTIFICATION_MODEL_ID must read 0xEE, else the sensor counts as absent
///   0x89 |= 0x01 (2.8 V I/O), 0x88 = 0x00 (I2C standard mode)
///   stop variable: page 1 register 0x91, read once (0x80 = 1, 0xFF = 1, 0x00 = 0 … 0x00 = 1, 0xFF = 0, 0x80 = 0)
///   0x60 MSRC_CONFIG_CONTROL |= 0x12 (MSRC and pre-range signal-rate checks off)
///   0x44..0x45 final-range signal-rate limit 0.25 MCPS (Q9.7 = 0x0020); 0x01 SYSTEM_SEQUENCE_CONFIG = 0xFF
///   reference SPAD count and type from page 7 registers 0x83/0x92 (the NVM read handshake), the good-SPAD
///   map 0xB0..0xB5, then the first `count` good SPADs enabled (from SPAD 12 when they are aperture SPADs)
///   with page 1 0x4F = 0, 0x4E = 0x2C and 0xB6 = 0xB4
///   ST's DefaultTuningSettings (80 register writes over pages 0 and 1)
///   0x0A = 0x04 (interrupt on new sample), 0x84 &= ~0x10 (active low), 0x0B = 0x01 (clear)
///   0x01 = 0xE8 (MSRC and TCC steps off); VHV calibration (0x01 = 0x01, 0x00 = 0x41) and phase calibration
///   (0x01 = 0x02, 0x00 = 0x01), each waiting for 0x13 & 0x07, then 0x0B = 1 and 0x00 = 0; 0x01 = 0xE8
///   (The API also recomputes the timing budget after the sequence change; that only shortens the
///   measurement a little, it is not done here.)
/// start(): the stop variable written back (page 1 0x91) as the API does before every measurement, 0x0B = 1,
///   0x00 SYSRANGE_START = 0x01.
/// poll(): 0x13 RESULT_INTERRUPT_STATUS (v & 0x07) != 0 → 0x14 RESULT_RANGE_STATUS (device status
///   (v >> 3) & 0x0F, 11 = valid), 0x1E..0x1F range (mm, big-endian; 8190/8191 = no target), 0x0B = 0x01.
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

  /// Probes the model id and runs the whole init (blocking, bounded by the I2C timeout per transaction and
  /// config.h kRangeAbandonMs per calibration). Returns present().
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
  /// Runs a register script (vl53l0x.cpp); false at the first failed transaction or timed-out wait.
  bool run(const uint8_t* script_P);

  bool present_ = false;
  uint8_t stop_variable_ = 0;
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
