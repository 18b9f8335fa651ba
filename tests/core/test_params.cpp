// Tests of core/params: defaults are the paper's values and validation names the failing field.
#include "core/params.h"

#include <gtest/gtest.h>

#include <cstring>

namespace {

// Tests that the defaults are Table 1 and §5.1.
TEST(Params, DefaultsAreThePapersValues) {
  const core::RobotParams p;
  EXPECT_FLOAT_EQ(p.mass_kg, 15.0f);
  EXPECT_FLOAT_EQ(p.width_m, 0.25f);
  EXPECT_FLOAT_EQ(p.length_m, 0.35f);
  EXPECT_FLOAT_EQ(p.track_m, 0.24f);
  EXPECT_FLOAT_EQ(p.wheel_radius_m, 0.075f);
  EXPECT_FLOAT_EQ(p.wheel_width_m, 0.05f);
  EXPECT_FLOAT_EQ(p.motor.resistance_ohm, 2.0f);
  EXPECT_FLOAT_EQ(p.motor.inductance_h, 0.5f);
  EXPECT_FLOAT_EQ(p.motor.back_emf_vs_per_rad, 0.02f);
  EXPECT_FLOAT_EQ(p.motor.torque_nm_per_a, 0.02f);
  EXPECT_FLOAT_EQ(p.motor.inertia_kgm2, 0.01f);
  EXPECT_FLOAT_EQ(p.motor.viscous_nms_per_rad, 0.001f);
  EXPECT_EQ(core::validate(p), core::ParamError::kOk);
}

// Tests that each invalid field is reported by name.
TEST(Params, ValidationNamesTheFailingField) {
  core::RobotParams p;
  p.track_m = -1;
  EXPECT_EQ(core::validate(p), core::ParamError::kTrack);
  EXPECT_STREQ(core::param_error_name(core::validate(p)), "track_m");
  p = core::RobotParams{};
  p.track_m = 0.5f;  // wider than the chassis plus a wheel
  EXPECT_EQ(core::validate(p), core::ParamError::kTrack);
  p = core::RobotParams{};
  p.motor.inductance_h = NAN;
  EXPECT_EQ(core::validate(p), core::ParamError::kMotorInductance);
  EXPECT_STREQ(core::param_error_name(core::validate(p)), "motor.inductance_h");
  p = core::RobotParams{};
  p.motor.gear_ratio = 0.5f;
  EXPECT_EQ(core::validate(p), core::ParamError::kMotorGearRatio);
  p = core::RobotParams{};
  p.motor.viscous_nms_per_rad = 0.0f;  // frictionless is allowed
  EXPECT_EQ(core::validate(p), core::ParamError::kOk);
}

}  // namespace
