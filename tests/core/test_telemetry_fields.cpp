// Tests of core/telemetry_fields: the odometry arc and the sensor fields of a Telemetry, alone.
#include "core/telemetry_fields.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>

#include "core/kinematics.h"

namespace {

constexpr float kR = 0.075f, kC = 0.24f;

// The arc equals the exact integration of the constant twist that turns the wheels by those angles.
RC_GTEST_PROP(TelemetryFields, TheOdometryArcIsTheExactConstantTwistPose, ()) {
  const float dl = static_cast<float>(*rc::gen::inRange(-3000, 3000)) * 1e-3f;  // ±3 rad per Telemetry
  const float dr = static_cast<float>(*rc::gen::inRange(-3000, 3000)) * 1e-3f;
  const core::Pose2 arc = core::diff_drive_arc(dl, dr, kR, kR / kC);
  const core::BodyTwist tw{0.5f * kR * (dl + dr), 0.0f, kR / kC * (dr - dl)};
  const core::Pose2 exact = core::integrate_exact(core::Pose2{0, 0, 0}, tw, 1.0f);
  RC_ASSERT(std::fabs(arc.x_m - exact.x_m) < 2e-5f);
  RC_ASSERT(std::fabs(arc.y_m - exact.y_m) < 2e-5f);
  RC_ASSERT(std::fabs(arc.yaw_rad - exact.yaw_rad) < 1e-5f);
}

TEST(TelemetryFields, AStraightAndASpinOnTheSpot) {
  const core::Pose2 straight = core::diff_drive_arc(2.0f, 2.0f, kR, kR / kC);
  EXPECT_FLOAT_EQ(straight.x_m, 0.15f);
  EXPECT_EQ(straight.y_m, 0.0f);
  EXPECT_EQ(straight.yaw_rad, 0.0f);
  const core::Pose2 spin = core::diff_drive_arc(-1.0f, 1.0f, kR, kR / kC);
  EXPECT_NEAR(spin.yaw_rad, 2 * 0.075 / 0.24, 1e-6);
  EXPECT_NEAR(spin.x_m, 0.0f, 1e-7);
}

// 10° nose-up: tilt 174.5 mrad; the fields in milli-units; an invalid IMU sends "not available" throughout.
TEST(TelemetryFields, ImuFieldsAndTheirUnavailableMarkers) {
  core::proto::Telemetry t{};
  const double a = 10.0 * M_PI / 180.0;
  const float acc[3] = {static_cast<float>(-9.80665 * std::sin(a)), 0.0f, static_cast<float>(9.80665 * std::cos(a))};
  core::encode_imu_fields(t, true, 0.5f, acc);
  EXPECT_EQ(t.gyro_z_mrad_s, 500);
  EXPECT_EQ(t.accel_mm_s2[0], -1703);
  EXPECT_EQ(t.accel_mm_s2[2], 9658);
  EXPECT_EQ(t.tilt_mrad, 175);
  core::encode_imu_fields(t, false, 0.5f, acc);
  EXPECT_EQ(t.gyro_z_mrad_s, core::proto::kNotAvailableI16);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(t.accel_mm_s2[i], core::proto::kNotAvailableI16);
  EXPECT_EQ(t.tilt_mrad, 0xFFFF);
  const float upside_down[3] = {0.0f, 0.0f, -9.8f};
  core::encode_imu_fields(t, true, 0.0f, upside_down);
  EXPECT_EQ(t.tilt_mrad, 3142);
}

TEST(TelemetryFields, TemperatureInHundredthsOrNotAvailable) {
  EXPECT_EQ(core::encode_temperature(true, 21.37f), 2137);
  EXPECT_EQ(core::encode_temperature(true, -40.0f), -4000);
  EXPECT_EQ(core::encode_temperature(false, 21.0f), core::proto::kNotAvailableI16);
  EXPECT_EQ(core::encode_temperature(true, std::numeric_limits<float>::quiet_NaN()), core::proto::kNotAvailableI16);
}

}  // namespace
