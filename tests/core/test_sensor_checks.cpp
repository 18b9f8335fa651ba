// Tests of core/sensor_checks: the Controller's sensor failsafes, each alone on its plain state.
#include "core/sensor_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace {

using core::ControllerInputs;
using core::ControllerParams;
using core::SensorCheckState;
using core::SensorVerdict;

SensorCheckState fresh() {
  SensorCheckState st;
  std::memset(&st, 0, sizeof st);
  return st;
}

// A healthy level reading with a little noise (the fingerprint changes with every sample).
ControllerInputs healthy(int sample) {
  ControllerInputs in;
  in.imu_valid = true;
  in.gyro_z_radps = 0.001f * static_cast<float>(sample % 7);
  in.accel_mps2[0] = 0.01f * static_cast<float>(sample % 5);
  in.temperature_valid = true;
  return in;
}

// Tilted by angle_rad about the body's x axis (roll), |a| = g.
void tilt(ControllerInputs& in, double angle_rad) {
  in.accel_mps2[1] = static_cast<float>(9.80665 * std::sin(angle_rad));
  in.accel_mps2[2] = static_cast<float>(9.80665 * std::cos(angle_rad));
}

TEST(SensorChecks, AHealthyRobotRaisesNothingAndUnfittedSensorsAreNotChecked) {
  const ControllerParams p;
  SensorCheckState st = fresh();
  const core::TiltThresholds t = core::tilt_thresholds(p);
  const SensorVerdict v = core::check_sensors(st, p, t, healthy(1), 0, 10);
  EXPECT_EQ(v.present, 0u);
  EXPECT_EQ(v.checked, core::kFaultImuInvalid | core::kFaultImuStuck | core::kFaultGasAdcRange | core::kFaultTemperatureInvalid);
  EXPECT_FALSE(v.tilt_trip);
  ControllerParams none = p;
  none.sensors = 0;
  ControllerInputs bad = healthy(1);
  bad.imu_valid = false;
  bad.temperature_valid = false;
  bad.gas_adc[0] = 0;
  const SensorVerdict n = core::check_sensors(st, none, t, bad, 0, 20);
  EXPECT_EQ(n.checked, 0u);
  EXPECT_EQ(n.present, 0u);
}

TEST(SensorChecks, InvalidOrNonFiniteReadingsAreFaults) {
  const ControllerParams p;
  SensorCheckState st = fresh();
  const core::TiltThresholds t = core::tilt_thresholds(p);
  ControllerInputs in = healthy(1);
  in.imu_valid = false;
  EXPECT_TRUE(core::check_sensors(st, p, t, in, 0, 0).present & core::kFaultImuInvalid);
  in = healthy(2);
  in.accel_mps2[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(core::check_sensors(st, p, t, in, 0, 5).present & core::kFaultImuInvalid);
  in = healthy(3);
  in.temperature_c = std::numeric_limits<float>::infinity();
  EXPECT_EQ(core::check_sensors(st, p, t, in, 0, 10).present, core::kFaultTemperatureInvalid);
  in = healthy(4);
  in.gas_adc[1] = p.gas_adc_max + 1;  // shorted to the supply
  EXPECT_EQ(core::check_sensors(st, p, t, in, 0, 15).present, core::kFaultGasAdcRange);
  in.gas_adc[1] = p.gas_adc_max;
  EXPECT_EQ(core::check_sensors(st, p, t, in, 0, 20).present, 0u);
}

// Bit-identical readings for imu_stuck_ms (1 s) are a stuck IMU; it stays stuck until they change.
TEST(SensorChecks, AnImuReadingTheSameForASecondIsStuck) {
  const ControllerParams p;
  SensorCheckState st = fresh();
  const core::TiltThresholds t = core::tilt_thresholds(p);
  const ControllerInputs same = healthy(3);
  uint16_t active = 0;
  uint16_t first_stuck_ms = 0;
  for (uint16_t ms = 0; ms <= 1500; ms = static_cast<uint16_t>(ms + 5)) {
    const SensorVerdict v = core::check_sensors(st, p, t, same, active, ms);
    active = v.present;
    if ((v.present & core::kFaultImuStuck) && first_stuck_ms == 0) first_stuck_ms = ms;
  }
  EXPECT_EQ(first_stuck_ms, 1000);
  EXPECT_FALSE(core::check_sensors(st, p, t, healthy(4), active, 1505).present & core::kFaultImuStuck);
}

// Tilt: beyond 30° for 100 ms trips once; it clears only below 25°; a reading that does not show gravity
// (free fall, an impact) is not judged; upside down is beyond any limit.
TEST(SensorChecks, TiltTripsAfterItPersistsAndClearsBelowTheHysteresis) {
  const ControllerParams p;
  SensorCheckState st = fresh();
  const core::TiltThresholds t = core::tilt_thresholds(p);
  ControllerInputs in = healthy(1);
  tilt(in, 0.56);  // 32°
  int trips = 0;
  uint16_t trip_ms = 0;
  uint16_t active = 0;
  for (uint16_t ms = 1000; ms <= 1300; ms = static_cast<uint16_t>(ms + 5)) {
    in.gyro_z_radps = 0.001f * static_cast<float>(ms % 11);  // noise: not stuck
    const SensorVerdict v = core::check_sensors(st, p, t, in, active, ms);
    if (v.tilt_trip) {
      ++trips;
      trip_ms = ms;
      active |= core::kFaultTilt;  // the Controller raises the condition
    }
  }
  EXPECT_EQ(trips, 1);
  EXPECT_EQ(trip_ms, 1100);
  tilt(in, 0.47);  // 27°: below the limit, above the clearing angle
  EXPECT_FALSE(core::check_sensors(st, p, t, in, active, 1305).tilt_clear);
  tilt(in, 0.40);  // 23°
  EXPECT_TRUE(core::check_sensors(st, p, t, in, active, 1310).tilt_clear);

  SensorCheckState s2 = fresh();
  ControllerInputs falling = healthy(2);
  falling.accel_mps2[1] = 0.5f;
  falling.accel_mps2[2] = 0.5f;  // |a| ≈ 0.07 g, 45°
  for (uint16_t ms = 0; ms <= 500; ms = static_cast<uint16_t>(ms + 5)) {
    falling.gyro_z_radps = 0.001f * static_cast<float>(ms % 11);
    EXPECT_FALSE(core::check_sensors(s2, p, t, falling, 0, ms).tilt_trip);
  }
  ControllerInputs upside_down = healthy(3);
  upside_down.accel_mps2[2] = -9.8f;
  SensorCheckState s3 = fresh();
  bool tripped = false;
  for (uint16_t ms = 0; ms <= 200; ms = static_cast<uint16_t>(ms + 5)) {
    upside_down.gyro_z_radps = 0.001f * static_cast<float>(ms % 11);
    tripped = tripped || core::check_sensors(s3, p, t, upside_down, 0, ms).tilt_trip;
  }
  EXPECT_TRUE(tripped);
}

}  // namespace
