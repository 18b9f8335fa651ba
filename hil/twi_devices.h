#pragma once
/// \file twi_devices.h
/// The rover's I2C devices as the firmware sees them on A4/A5, emulated on simavr's TWI IRQs, and the bus
/// that routes the master's messages to them. The devices are plain C++ (no simavr) and are fed from the
/// simulator's sensor models, so the firmware reads the same statistics the in-process controller gets.
///
/// Only the register subset the georover firmware uses is modelled (docs/hil.md lists it):
///  - VL53L0X (0x29), page-aware (0xFF selects the register page; 8 pages): ID 0xC0 → 0xEE; page 1 0x91 =
///    the stop variable; the reference-SPAD NVM handshake (page 7: 0x94 = 0x6B, then 0x83 = 0x00 makes 0x83
///    read non-zero and 0x92 the SPAD count | aperture bit); 0xB0..0xB5 = the factory SPAD map. Writing
///    SYSRANGE_START (page 0 0x00) with bit 0 set runs, by SYSTEM_SEQUENCE_CONFIG (0x01): 0x01 → the VHV
///    calibration, 0x02 → the phase calibration (both done 1 ms later), otherwise one single-shot
///    measurement (sim::Vl53l0x::measure) that completes after the shot length of Vl53l0xShotTiming: the
///    timing budget its sequence and timeout registers give (0x01, 0x46, 0x50, 0x51..0x52, 0x70,
///    0x71..0x72, ST's arithmetic: fw::vl53l0x_budget_us; at power-up ST's tuned values); RESULT_INTERRUPT_STATUS
///    (0x13) reads 0x04 once done, 0 before; RESULT_RANGE_STATUS (0x14) = device status << 3 (11 = range
///    complete); 0x1E/0x1F = range (mm, big-endian, 8190 without a target); writing 0x01 to
///    SYSTEM_INTERRUPT_CLEAR (0x0B) clears the done flag. A measurement counts as unconfigured unless ST's
///    tuning settings, the reference SPADs and both calibrations were done first, and as lacking the stop
///    variable unless page 1 0x91 was written back with it since the previous measurement (the API's
///    StartMeasurement). Other registers store what is written.
///  - MPU-6050 (0x68): WHO_AM_I (0x75) → 0x68; PWR_MGMT_1 (0x6B) resets to 0x40 (asleep: data reads 0)
///    and bit 7 resets the chip; GYRO_CONFIG (0x1B) and ACCEL_CONFIG (0x1C) full-scale bits 4:3 are
///    honoured; 0x3B..0x48 = accel x, y, z, temperature, gyro x, y, z (big-endian int16) of the latest
///    sample, latched at the first data byte of each read. Axes as the body frame (REP 103).
///  - LM75 (0x48): pointer 0 → temperature, 2 bytes: MSB = whole °C (two's complement), bit 7 of the LSB
///    = 0.5 °C (the 9-bit value, truncated towards −∞, clipped to −55..125 °C).
/// Every device NACKs its address while its sensor model reports no valid reading (dropout).
///
/// Register-pointer protocol (all three): in a write transaction the first byte sets the register pointer
/// and further bytes are written at the pointer, which then increments; a read transaction returns bytes
/// from the pointer, incrementing (LM75: within its 2-byte register). A repeated start begins a new
/// transaction and keeps the pointer.
#include <array>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "sim/sensors/sensor_range.h"

namespace hil {

/// An I2C slave with a register pointer.
class I2cDevice {
 public:
  explicit I2cDevice(uint8_t address_7bit) : address_(address_7bit) {}
  virtual ~I2cDevice() = default;
  uint8_t address() const { return address_; }  ///< 7-bit address

  /// False makes the device NACK its address (no valid sensor reading, or not fitted).
  virtual bool present() const { return present_; }
  void set_present(bool p) { present_ = p; }

  /// A START (or repeated START) with our address; read = the R/W bit.
  virtual void start(bool read);
  /// One byte written by the master (always ACKed).
  virtual void write_byte(uint8_t byte);
  /// One byte read by the master.
  virtual uint8_t read_byte();
  /// STOP.
  virtual void stop() {}
  uint8_t pointer() const { return pointer_; }

 protected:
  virtual uint8_t read_register(uint8_t reg) = 0;
  virtual void write_register(uint8_t reg, uint8_t value) = 0;
  /// Called at the first data byte of a read transaction (latch a sample here).
  virtual void begin_read() {}

  uint8_t pointer_ = 0;
  bool first_write_ = true;
  bool first_read_ = true;

 private:
  uint8_t address_;
  bool present_ = true;
};

/// How long the emulated VL53L0X's single shots take: the timing budget its registers give, times
/// (1 + clock_error) for the part, plus for each shot a uniform random 0..shot_jitter_s (docs/hil.md says
/// why these are the defaults HilController draws).
struct Vl53l0xShotTiming {
  double clock_error = 0;    ///< the part's timing error (-), in [−0.5, 0.5]
  double shot_jitter_s = 0;  ///< the spread of one shot's length (s), in [0, 0.01]
  uint64_t seed = 1;         ///< of the per-shot draws
};

/// The VL53L0X time-of-flight ranger in single-shot mode.
class Vl53l0xDevice : public I2cDevice {
 public:
  static constexpr uint8_t kAddress = 0x29;
  /// now_s: the current simulated time (s). measure(t_start_s): performs one measurement that starts now
  /// (sim::Vl53l0x::measure with the ray-cast distance) and returns its result; result.valid = false
  /// (dropout) means the measurement never completes.
  /// Throws std::invalid_argument for a missing function or timing outside its ranges.
  Vl53l0xDevice(std::function<double()> now_s, std::function<sim::RangeReading(double t_start_s)> measure,
                const Vl53l0xShotTiming& timing = Vl53l0xShotTiming{});
  /// The measurement timing budget the sequence and timeout registers give now (µs).
  uint32_t budget_us() const;
  /// The length of the shot in flight, or of the last one (s); 0 before the first.
  double last_shot_s() const { return last_shot_s_; }
  bool measuring() const { return measuring_; }
  bool done() const;                 ///< the current measurement has completed (and was not cleared)
  uint64_t measurements() const { return starts_; }
  /// Measurements started before the init sequence was complete (tuning, reference SPADs, calibrations).
  uint64_t unconfigured_measurements() const { return unconfigured_starts_; }
  /// Measurements started without the stop variable written back first.
  uint64_t measurements_without_stop_variable() const { return no_stop_starts_; }
  uint64_t calibrations() const { return calibrations_; }
  /// The init sequence has been completed (what a ranging measurement needs).
  bool configured() const;
  static constexpr uint8_t kStopVariable = 0x3C;   ///< page 1 register 0x91 at power-up (a typical part)
  static constexpr uint8_t kSpadInfo = 0x85;       ///< 5 reference SPADs, aperture type
  static constexpr uint8_t kFactorySpadMap[6] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x0F};
  const sim::RangeReading& last_result() const { return result_; }

  /// RESULT_RANGE_STATUS device codes: 11 range complete; 4 no target (MSRC); 10 min-range clip; 7 sigma;
  /// 5 signal (SNR); 1 hardware (VCSEL continuity).
  static uint8_t device_status(sim::RangeStatus s);

 protected:
  uint8_t read_register(uint8_t reg) override;
  void write_register(uint8_t reg, uint8_t value) override;

 private:
  std::function<double()> now_s_;
  std::function<sim::RangeReading(double)> measure_;
  Vl53l0xShotTiming timing_;
  std::mt19937_64 rng_;
  double last_shot_s_ = 0;
  bool measuring_ = false;
  bool calibrating_ = false;
  double done_at_s_ = 0;
  sim::RangeReading result_;
  uint64_t starts_ = 0, unconfigured_starts_ = 0, no_stop_starts_ = 0, calibrations_ = 0;
  bool vhv_done_ = false, phase_done_ = false, stop_restored_ = false, nvm_ready_ = false;
  uint8_t page_ = 0;
  std::array<std::array<uint8_t, 256>, 8> regs_{};  // [page][register]
};

/// The MPU-6050 IMU.
class Mpu6050Device : public I2cDevice {
 public:
  static constexpr uint8_t kAddress = 0x68;
  Mpu6050Device();
  /// The latest sample: specific force (m/s²) and rate (rad/s) in the body frame, die temperature (°C).
  /// valid = false (dropout) makes the device NACK.
  void set_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temperature_c,
                  bool valid);
  double accel_full_scale_mps2() const;  ///< from ACCEL_CONFIG (±2 g at reset)
  double gyro_full_scale_radps() const;  ///< from GYRO_CONFIG (±250 °/s at reset)
  bool sleeping() const { return (regs_[0x6B] & 0x40) != 0; }
  /// The 14 data bytes a burst read from 0x3B would return now.
  std::array<uint8_t, 14> data_bytes() const;

 protected:
  uint8_t read_register(uint8_t reg) override;
  void write_register(uint8_t reg, uint8_t value) override;
  void begin_read() override { latched_ = data_bytes(); }

 private:
  void reset();
  std::array<uint8_t, 256> regs_{};
  std::array<double, 3> accel_{{0, 0, 0}}, gyro_{{0, 0, 0}};
  double temperature_c_ = 25;
  std::array<uint8_t, 14> latched_{};
};

/// The LM75 temperature sensor.
class Lm75Device : public I2cDevice {
 public:
  static constexpr uint8_t kAddress = 0x48;
  Lm75Device() : I2cDevice(kAddress) {}
  /// The temperature the chip converts (°C); valid = false makes it NACK.
  void set_temperature(double temperature_c, bool valid);
  /// The 16-bit temperature register for t (°C): sim::board::lm75_register, (floor(2t) clipped to
  /// [−110, 250]) << 7; NaN gives 0.
  static uint16_t temperature_register(double temperature_c);
  /// What the firmware decodes from that register (°C): (int16)reg / 256.
  static double celsius_from_register(uint16_t reg);
  void start(bool read) override;
  void write_byte(uint8_t byte) override;
  uint8_t read_byte() override;

 protected:
  uint8_t read_register(uint8_t reg) override;
  void write_register(uint8_t reg, uint8_t value) override;

 private:
  uint16_t regs_[4] = {0, 0, 0x4B00, 0x5000};  // temperature, configuration, THYST 75 °C, TOS 80 °C
  int byte_index_ = 0;
};

/// The bus: routes simavr TWI master messages to the devices and produces the replies.
class TwiBus {
 public:
  /// reply(message) must hand a message back to the master (hil::Avr::twi_reply).
  explicit TwiBus(std::function<void(uint32_t)> reply);
  /// Adds a device (not owned; it must outlive the bus). Two devices may not share an address.
  void attach(I2cDevice* device);
  /// One message from the master (hil::Avr::on_twi_output).
  void on_message(uint32_t message);
  uint64_t transactions() const { return transactions_; }  ///< STARTs answered by a device
  uint64_t nacks() const { return nacks_; }                ///< STARTs nobody answered

 private:
  std::function<void(uint32_t)> reply_;
  std::vector<I2cDevice*> devices_;
  I2cDevice* selected_ = nullptr;
  uint8_t selected_addr_byte_ = 0;
  uint64_t transactions_ = 0, nacks_ = 0;
};

}  // namespace hil
