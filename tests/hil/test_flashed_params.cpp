// Tests of hil/flashed_params: the robot's parameters read from the firmware's flash, and the comparison
// with a scenario's robot.
#include "hil/flashed_params.h"
#include "hil/hil_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/controller.h"
#include "sim/run/runner.h"
#include "tests/hil/testfw.h"

namespace {

hil::FlashedRobotParams defaults() {
  const core::ControllerParams d;
  hil::FlashedRobotParams f;
  f.wheel_radius_m = d.geometry.wheel_radius_m;
  f.track_m = d.geometry.track_m;
  f.scan_angle_step_rad = d.scan.angle_step_rad;
  f.encoder_counts_per_rev = d.encoder_counts_per_rev;
  return f;
}

// Tests that the georover .elf's flashed parameters are read as the ControllerParams defaults it was
// built with (the layout of the leading fields is the same on the AVR).
TEST(FlashedParams, ReadsTheFirmwaresDefaults) {
  HIL_REQUIRE_FIRMWARE(fw);
  hil::Avr avr(fw);
  const hil::FlashedRobotParams f = hil::read_flashed_params(avr);
  const hil::FlashedRobotParams d = defaults();
  EXPECT_EQ(f.wheel_radius_m, d.wheel_radius_m);
  EXPECT_EQ(f.track_m, d.track_m);
  EXPECT_EQ(f.scan_angle_step_rad, d.scan_angle_step_rad);
  EXPECT_EQ(f.encoder_counts_per_rev, d.encoder_counts_per_rev);
}

// Tests the comparison: the default scenario agrees with the default firmware; each differing field is
// one line naming the key and both values; a scenario no controller can take gives no line here (its
// error comes from sim::controller_param_errors).
TEST(FlashedParams, MismatchesNameBothValues) {
  sim::Scenario sc;
  EXPECT_TRUE(hil::flashed_param_mismatches(sc, defaults()).empty());
  sc.vehicle.robot.wheel_radius_m = 0.1f;
  sc.vehicle.robot.track_m = 0.3f;
  sc.sensors.encoder.counts_per_rev = 400;
  sc.sensors.scanner.stepper.microsteps = 2;
  const std::vector<std::string> m = hil::flashed_param_mismatches(sc, defaults(), "fw.elf");
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0], "robot.wheel_radius_m = 0.1 m, but fw.elf has geometry.wheel_radius_m = 0.075 m");
  EXPECT_EQ(m[1], "robot.track_m = 0.3 m, but fw.elf has geometry.track_m = 0.24 m");
  EXPECT_NE(m[2].find("sensors.encoder.counts_per_rev = 400"), std::string::npos) << m[2];
  EXPECT_NE(m[2].find("encoder_counts_per_rev = 180"), std::string::npos) << m[2];
  EXPECT_NE(m[3].find("400 steps per revolution"), std::string::npos) << m[3];
  EXPECT_NE(m[3].find("200 steps"), std::string::npos) << m[3];
  sc.sensors.scanner_enabled = false;  // a scanner that is not fitted is not compared
  EXPECT_EQ(hil::flashed_param_mismatches(sc, defaults()).size(), 3u);
  sc.sensors.encoder.counts_per_rev = 401;
  EXPECT_TRUE(hil::flashed_param_mismatches(sc, defaults()).empty());
  EXPECT_FALSE(sim::controller_param_errors(sc).empty());
}

// Tests that the HIL controller itself refuses a scenario whose robot is not the flashed one, so no
// caller of run_hil can run it by mistake.
TEST(FlashedParams, HilControllerRefusesAnotherRobot) {
  HIL_REQUIRE_FIRMWARE(fw);
  sim::Scenario sc;
  sc.vehicle.robot.track_m = 0.3f;
  hil::HilParams hp;
  hp.firmware = fw;
  try {
    hil::HilController ctl(hp, sc);
    FAIL() << "no error";
  } catch (const hil::FirmwareError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.track_m = 0.3 m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("track_m = 0.24 m"), std::string::npos) << e.what();
  }
}

}  // namespace
