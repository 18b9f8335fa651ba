#pragma once
/// \file controller_io.h
/// What core::Controller reads each loop (ControllerInputs) and what the firmware applies after it
/// (ControllerOutputs) — shared by the Controller's parts (core/sensor_checks.h).
#include "core/hbridge.h"
#include "core/protocol.h"

namespace core {

// The wire contract's fault and status bits (core/protocol.h), also named under core:: for the
// controller's code and its tests.
using proto::FaultBit;
using proto::kFaultCommandTimeout;
using proto::kFaultTilt;
using proto::kFaultStallLeft;
using proto::kFaultStallRight;
using proto::kFaultImuInvalid;
using proto::kFaultImuStuck;
using proto::kFaultRangeTimeout;
using proto::kFaultGasAdcRange;
using proto::kFaultEncoderJump;
using proto::kFaultLoopOverrun;
using proto::kFaultTemperatureInvalid;
using proto::kFaultReset;
using proto::kFaultConfig;
using proto::StatusBit;
using proto::kStatusManualArmed;
using proto::kStatusScanning;
using proto::kStatusConsole;
using proto::kStatusClosedLoop;
using proto::kStatusLoopOk;
using proto::kStatusActiveBraking;
using proto::kStatusLinkSlowdown;
using proto::kStatusCurrentLimit;

/// What the firmware reads each loop. Index 0 = left side, 1 = right side.
struct ControllerInputs {
  uint32_t now_us = 0;                     ///< monotonic time (µs), e.g. micros(); wraps (differences are used)
  int32_t encoder_counts[2] = {0, 0};      ///< cumulative encoder counts, + = forward (wrap-safe)
  real gyro_z_radps = 0;                   ///< IMU yaw rate (rad/s), + = counter-clockwise
  real accel_mps2[3] = {0, 0, kGravity_mps2};  ///< IMU specific force, body x, y, z (m/s²); level: (0, 0, +g)
  bool imu_valid = false;                  ///< the IMU read succeeded this loop
  uint16_t throttle_adc = 512;             ///< joystick throttle (the paper's VRy on A0), 0..1023, 1023 = forward
  uint16_t steer_adc = 512;                ///< joystick steer (VRx), 0..1023, 1023 = right
  uint16_t gas_adc[2] = {512, 512};        ///< gas sensor ADC counts (e.g. MQ-4 methane, MQ-7 CO), 0..1023
  uint16_t geiger_pulses = 0;              ///< Geiger pulses since the previous step
  real temperature_c = 20.0f;              ///< temperature (°C)
  bool temperature_valid = false;          ///< the temperature reading is good
  int16_t current_ma[2] = {proto::kNotAvailableI16, proto::kNotAvailableI16};  ///< motor currents (mA), if measured
  uint16_t range_mm = 0;                   ///< VL53L0X RangeMilliMeter of the new reading
  uint8_t range_status = 0;                ///< its RangeStatus (4 = phase fail / no return)
  bool range_new = false;                  ///< a reading completed since the previous step (taken after the last step)
  bool index_pulse = false;                ///< the scanner's index magnet (D8) fired since the previous step
  uint16_t loop_exec_us = 0;               ///< how long the previous loop body took (µs), 0 if not measured
};

/// What the firmware applies after each step.
struct ControllerOutputs {
  BridgeOutput left = BridgeOutput{0, 0, BridgeMode::kCoast};   ///< left TA6586: IN1/IN2 analogWrite duties
  BridgeOutput right = BridgeOutput{0, 0, BridgeMode::kCoast};  ///< right TA6586
  bool step_pulse = false;  ///< make one stepper step now (then start one range measurement)
  bool step_dir_cw = true;  ///< level of the stepper DIR pin (true = HIGH)
  bool loop_ok = false;     ///< the loop is healthy: kick the hardware watchdog (never kick when false)
};

}  // namespace core
