#pragma once
/// \file board.h
/// The Uno as a controller in the loop sees it: the board-level conversions, the pins and buses of one
/// physics step (BoardFrame), the scanner and serial line (RoverBoard), and the controller interface.
#include <array>
#include <cstdint>
#include <vector>

#include "core/hbridge.h"
#include "core/types.h"
#include "sim/sensors/sensor_range.h"

namespace sim {

// ---------------------------------------------------------------------------------------------------
// Controller in the loop: the wiring of the Uno, the companion, and the in-process core::Controller.
//
// In a controller-in-the-loop run each physics step [t0, t0 + dt) goes: the companion (a
// companion::Companion) is advanced to t0 and its bytes go on the line at t0; the controller runs over the
// step against the board (its loops read the sensors' pins and buses and the received bytes; what it sends
// reaches the companion with the times the bytes were received); the bridge outputs at t0 + dt become
// motor voltages, the vehicle steps, the sensors sample at t0 + dt. Event streams sampled at t0 (encoder
// edges, Geiger pulses) are the ones of
// the previous step replayed over this one: a fixed one-step (1 ms) delay, the same for every controller.
// ---------------------------------------------------------------------------------------------------

/// Board-level conversions shared by the in-process controller and the simavr bridge, so both see the
/// same numbers.
namespace board {
constexpr uint32_t kAdcRefMv = 5000;  ///< AVCC = AREF of the Uno (mV)
/// The ADC count of an input at the reference in simavr 1.6's transfer function (the datasheet's is 1024).
constexpr uint32_t kAdcCountsAtRef = 1023;
/// ADC count for an input of mv millivolts: mv·1023/5000, truncated, at most 1023 — the transfer function of
/// simavr 1.6's ADC, which the HIL firmware sees (the real ATmega328P's is mv·1024/5000, 0.1 % apart).
uint16_t adc_counts(uint32_t mv);
/// The smallest millivolt value whose adc_counts() is `counts` (counts ≤ 1023).
uint32_t adc_mv_for_counts(uint16_t counts);
/// Stick position −1..1 → the ADC count the paper's joystick gives: round(511.5 + 511.5·x) clipped to
/// 0..1023 (0 → 512 = centred, 1 → 1023, −1 → 0). NaN gives 512.
uint16_t joystick_counts(double position);
/// Analog voltage (V) → millivolts on a pin: rounded, clipped to 0..5000; NaN gives 0.
uint32_t volts_to_mv(double v);
/// Time (s) of edge k (1..n) of n encoder edges replayed evenly over the step [t0, t0 + dt):
/// t0 + dt·(k − ½)/n.
double edge_time(double t0_s, double dt_s, int64_t n, int64_t k);
/// The LM75 temperature register for t (°C): floor(2t) (clipped to −110..250, i.e. −55..125 °C) << 7,
/// MSB = whole degrees; NaN gives 0.
uint16_t lm75_register(double temperature_c);
/// What firmware/lm75.h decodes from it (°C, float as on the Uno): (int16)reg / 256.
float lm75_celsius(uint16_t reg);
/// The MPU-6050 register for a specific force (m/s²) at ±2 g, and back as firmware/mpu6050.cpp converts it
/// (float, g / 16384 m/s² per LSB).
int16_t mpu_accel_raw(double accel_mps2);
float mpu_accel_mps2(int16_t raw);
/// The register for a rate (rad/s) at ±250 °/s, and back as the firmware converts it (π/180/131 per LSB).
int16_t mpu_gyro_raw(double rate_radps);
float mpu_gyro_radps(int16_t raw);
/// The count the firmware's encoder ISR holds for a quadrature position q (sim::WheelEncoder counts, all
/// edges of both channels; levels sim::quadrature_levels(q)). firmware/encoders.h decodes x2: it counts
/// both edges of A only, i.e. floor((q + 1) / 2). x4 = true: every edge, q.
int64_t decoded_count(int64_t quadrature_count, bool x4 = false);
/// The core RangeStatus the firmware derives (firmware/vl53l0x.h vl53l0x_range_status): 0 when the sensor
/// model's status is valid and the range is below the no-target code 8190 mm, else 4.
uint8_t firmware_range_status(RangeStatus status, uint16_t range_mm);
}  // namespace board

/// What the Uno's pins and buses present during one physics step [t0_s, t0_s + dt_s).
struct BoardFrame {
  double t0_s = 0.0;
  double dt_s = 0.0;
  /// Quadrature position of the left (0) and right (1) encoder at t0 − dt and at t0: during the step the
  /// position moves from `from` to `to` with its edges at board::edge_time(). A side's encoder is the
  /// mean of its two wheels' sim::WheelEncoder counts (floor), as the host speed loop measures a side.
  int64_t encoder_from[2] = {0, 0};
  int64_t encoder_to[2] = {0, 0};
  /// The IMU's latest sample (body frame): specific force (m/s²), rate (rad/s), die temperature (°C).
  std::array<double, 3> accel_mps2{{0.0, 0.0, core::kStandardGravity_mps2}};
  std::array<double, 3> gyro_radps{{0.0, 0.0, 0.0}};
  double imu_temperature_c = 25.0;
  bool imu_valid = false;  ///< false: the IMU does not answer (dropout)
  double temperature_c = 20.0;  ///< the temperature probe's reading (°C), which the LM75 converts
  bool temperature_valid = false;
  /// Pin voltages (mV) of A0 throttle, A1 steer, A2 MQ-4 methane, A3 MQ-7 CO.
  uint32_t adc_mv[4] = {0, 0, 0, 0};
  /// Geiger pulse times (s) in [t0, t0 + dt): the previous step's pulses, one step later.
  std::vector<double> geiger_pulses_s;
  double bus_voltage_v = 12.0;  ///< the motor supply (V)

  /// The quadrature position of side (0/1) at time t (s): `from` plus the edges with edge_time ≤ t.
  int64_t encoder_at(int side, double t_s) const;
};

/// The rover hardware a controller drives during a step, besides the pins of the frame: the scanner
/// (stepper + VL53L0X) and the serial line to the companion. Implemented by the Simulation.
class RoverBoard {
 public:
  virtual ~RoverBoard() = default;
  /// The pins and buses of the current step.
  virtual const BoardFrame& frame() const = 0;
  /// One STEP pulse at t_s (DIR level dir_cw: HIGH = clockwise). True when the index magnet passes (the
  /// Hall switch pulls D8 low).
  virtual bool step_pulse(double t_s, bool dir_cw) = 0;
  /// One VL53L0X single-shot measurement started at t_s along the beam; completes at t_s + budget.
  /// result.valid = false: no result ever comes (sensor dropout).
  virtual RangeReading measure_range(double t_s) = 0;
  virtual double range_budget_s() const = 0;
  /// The next byte the companion has put on the line with send time ≤ until_s; false if none.
  virtual bool take_downlink(double until_s, uint8_t* byte, double* sent_s) = 0;
  /// A byte from the robot, fully received by the companion at t_s.
  virtual void uplink(uint8_t byte, double t_s) = 0;
};

/// The low-level controller in the loop: the in-process core::Controller (CoreLoopController), or the
/// firmware .elf in simavr (hil::HilController).
class RobotController {
 public:
  virtual ~RobotController() = default;
  /// Runs the controller over the board's current step [t0, t0 + dt).
  virtual void advance(RoverBoard& board) = 0;
  /// The bridge inputs (pin duties) at the end of the step: side 0 = left, 1 = right.
  virtual core::BridgeOutput bridge(int side) const = 0;
};

}  // namespace sim
