#pragma once
/// \file sensor_checks.h
/// The sensor failsafes of core::Controller as plain state and one function (tests/core/test_sensor_checks.cpp):
/// which of the fitted sensors (ControllerParams::sensors) read bad values this loop, and whether the
/// rover has been tilted past its limit for long enough to stop. The Controller turns the result into
/// fault conditions (raised, latched and reported as FaultEvents) and, on a tilt, into HOLD with the
/// motors off.
///
/// - IMU invalid: the read failed or a value is not finite.
/// - IMU stuck: the raw readings (a 16-bit CRC fingerprint of them) unchanged for imu_stuck_ms; real
///   sensor noise changes them every sample. Stays until they change.
/// - Tilt: the angle between the specific force and the body's z axis beyond tilt_limit_rad for
///   tilt_persist_ms (bumps pass), judged only while the accelerometer shows gravity (|a| within 0.3–4 g)
///   and the IMU is neither invalid nor stuck; it clears below the limit less tilt_hysteresis_rad.
/// - Gas ADC out of [gas_adc_min, gas_adc_max] on either channel (an open or shorted sensor).
/// - Temperature invalid or not finite.
#include "core/controller_io.h"
#include "core/controller_params.h"

namespace core {

/// What the checks remember between loops. Plain data: all zero = nothing seen yet.
struct SensorCheckState {
  bool tilt_timing;            ///< the tilt is beyond the limit since tilt_since_ms
  uint16_t tilt_since_ms;
  uint16_t imu_fingerprint;    ///< CRC of the last raw readings
  uint16_t imu_same_since_ms;  ///< when they last changed
};

/// The tilt limits as cos² (no acos or division per loop): beyond the limit ⇔ a_z² < cos²(limit)·|a|².
struct TiltThresholds {
  real cos2_trip;   ///< cos²(tilt_limit_rad)
  real cos2_clear;  ///< cos²(tilt_limit_rad − tilt_hysteresis_rad)
};

TiltThresholds tilt_thresholds(const ControllerParams& p);

/// One loop's verdict. `present` holds the fault bits (kFaultImuInvalid, kFaultImuStuck, kFaultGasAdcRange,
/// kFaultTemperatureInvalid) of the checks that ran — `checked` says which ran (sensors not fitted are not
/// checked). The tilt is an event, not a level: tilt_trip when it has just persisted long enough (and
/// kFaultTilt is not already active), tilt_clear when it is back below the clearing angle.
struct SensorVerdict {
  uint16_t checked;
  uint16_t present;
  bool tilt_trip;
  bool tilt_clear;
};

/// Runs the checks on this loop's inputs. faults_active: the conditions active now (kFaultImuStuck stays
/// until the readings change; kFaultTilt is not tripped twice).
SensorVerdict check_sensors(SensorCheckState& st, const ControllerParams& p, const TiltThresholds& tilt,
                            const ControllerInputs& in, uint16_t faults_active, uint16_t now_ms);

}  // namespace core
