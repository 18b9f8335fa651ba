#include "core/sensor_checks.h"

#include "core/crc.h"
#include "core/real_bits.h"

namespace core {

namespace {
// Accelerometer magnitudes outside [0.3 g, 4 g] do not show the gravity direction (free fall, impact).
constexpr real kTiltMinAccel2 = (0.3f * kGravity_mps2) * (0.3f * kGravity_mps2);
constexpr real kTiltMaxAccel2 = (4.0f * kGravity_mps2) * (4.0f * kGravity_mps2);

uint16_t since(uint16_t now_ms, uint16_t t0_ms) { return static_cast<uint16_t>(now_ms - t0_ms); }
}  // namespace

TiltThresholds tilt_thresholds(const ControllerParams& p) {
  const real c_trip = cosf(p.tilt_limit_rad);
  const real c_clear = cosf(p.tilt_limit_rad - p.tilt_hysteresis_rad);
  return TiltThresholds{c_trip * c_trip, c_clear * c_clear};
}

GEOROVER_OUT_OF_LINE SensorVerdict check_sensors(SensorCheckState& st, const ControllerParams& p, const TiltThresholds& tilt,
                            const ControllerInputs& in, uint16_t faults_active, uint16_t now_ms) {
  SensorVerdict v = {0, 0, false, false};
  if (p.sensors & kSensorImu) {
    bool imu_ok = in.imu_valid && finite_bits(in.gyro_z_radps);
    for (int i = 0; i < 3; ++i) imu_ok = imu_ok && finite_bits(in.accel_mps2[i]);
    bool stuck = false;
    if (imu_ok && p.imu_stuck_ms > 0) {
      // A 16-bit fingerprint of the raw readings instead of a copy.
      uint16_t fp = crc16_ccitt(reinterpret_cast<const uint8_t*>(&in.gyro_z_radps), sizeof(real));
      fp = crc16_ccitt(reinterpret_cast<const uint8_t*>(in.accel_mps2), sizeof(in.accel_mps2), fp);
      if (fp != st.imu_fingerprint) {
        st.imu_fingerprint = fp;
        st.imu_same_since_ms = now_ms;
      } else {
        // Once stuck, stuck until the readings change (the 16-bit timer may wrap meanwhile).
        stuck = (faults_active & kFaultImuStuck) || since(now_ms, st.imu_same_since_ms) >= p.imu_stuck_ms;
      }
    }
    v.checked |= kFaultImuInvalid | kFaultImuStuck;
    if (!imu_ok) v.present |= kFaultImuInvalid;
    if (stuck) v.present |= kFaultImuStuck;
    if (imu_ok && !stuck) {
      // Tilt from the gravity direction without acos or a division: angle > limit ⇔ az < |a| cos(limit).
      const real ax = in.accel_mps2[0], ay = in.accel_mps2[1], az = in.accel_mps2[2];
      const real a2 = ax * ax + ay * ay + az * az;
      if (a2 >= kTiltMinAccel2 && a2 <= kTiltMaxAccel2) {
        const bool upright = positive_finite(az);  // az > 0 (a sign test: az is finite here)
        const real az2 = az * az;
        const bool beyond = !upright || az2 < tilt.cos2_trip * a2;
        const bool below_clear = upright && az2 > tilt.cos2_clear * a2;
        if (beyond) {
          if (!st.tilt_timing) {
            st.tilt_timing = true;
            st.tilt_since_ms = now_ms;
          }
          v.tilt_trip = since(now_ms, st.tilt_since_ms) >= p.tilt_persist_ms && !(faults_active & kFaultTilt);
        } else {
          st.tilt_timing = false;
          v.tilt_clear = below_clear;
        }
      }
    }
  }
  if (p.sensors & kSensorGas) {
    v.checked |= kFaultGasAdcRange;
    for (int i = 0; i < 2; ++i)
      if (in.gas_adc[i] < p.gas_adc_min || in.gas_adc[i] > p.gas_adc_max) v.present |= kFaultGasAdcRange;
  }
  if (p.sensors & kSensorTemperature) {
    v.checked |= kFaultTemperatureInvalid;
    if (!in.temperature_valid || !finite_bits(in.temperature_c)) v.present |= kFaultTemperatureInvalid;
  }
  return v;
}

}  // namespace core
