// Tests of core/mode_policy: the Controller's mode machine, alone.
#include "core/mode_policy.h"

#include <gtest/gtest.h>

namespace {

using core::ControllerParams;
using core::proto::AckResult;
using core::proto::Mode;

uint8_t u(Mode m) { return static_cast<uint8_t>(m); }

TEST(ModePolicy, SetModeTakesHoldAlwaysAndRefusesDrivingWhenTiltedOrMisconfigured) {
  EXPECT_EQ(core::set_mode_verdict(u(Mode::kAuto), true, 0), AckResult::kOk);
  EXPECT_EQ(core::set_mode_verdict(u(Mode::kManual), true, 0), AckResult::kOk);
  EXPECT_EQ(core::set_mode_verdict(u(Mode::kBoot), true, 0), AckResult::kBadValue) << "BOOT is not requested";
  EXPECT_EQ(core::set_mode_verdict(7, true, 0), AckResult::kBadValue);
  EXPECT_EQ(core::set_mode_verdict(u(Mode::kAuto), true, core::proto::kFaultTilt), AckResult::kRefused);
  EXPECT_EQ(core::set_mode_verdict(u(Mode::kManual), false, 0), AckResult::kRefused);
  EXPECT_EQ(core::set_mode_verdict(u(Mode::kHold), false, core::proto::kFaultTilt), AckResult::kOk);
  EXPECT_EQ(core::set_mode_verdict(u(Mode::kAuto), true, core::proto::kFaultStallLeft), AckResult::kOk) << "a stall does not bar AUTO";
}

TEST(ModePolicy, AutoTimesOutIntoHoldAtTheCommandTimeout) {
  const ControllerParams p;  // 500 ms
  const core::ModeStep before = core::mode_step(Mode::kAuto, p, 499, true);
  EXPECT_EQ(before.next, Mode::kAuto);
  EXPECT_FALSE(before.command_timeout);
  const core::ModeStep at = core::mode_step(Mode::kAuto, p, 500, true);
  EXPECT_EQ(at.next, Mode::kHold);
  EXPECT_TRUE(at.command_timeout);
  EXPECT_FALSE(core::mode_step(Mode::kHold, p, 60000, true).command_timeout) << "only AUTO times out";
}

TEST(ModePolicy, BootLeavesForManualOnlyWhenAskedAndTheStickIsCentred) {
  ControllerParams p;
  EXPECT_EQ(core::mode_step(Mode::kBoot, p, 0, true).next, Mode::kBoot) << "boot_to_manual off: waits for SetMode";
  p.boot_to_manual = true;
  EXPECT_EQ(core::mode_step(Mode::kBoot, p, 0, false).next, Mode::kBoot) << "stick pushed at power-up";
  const core::ModeStep s = core::mode_step(Mode::kBoot, p, 0, true);
  EXPECT_EQ(s.next, Mode::kManual);
  EXPECT_TRUE(s.arm_manual);
  EXPECT_FALSE(core::mode_step(Mode::kManual, p, 0, false).arm_manual);
  EXPECT_TRUE(core::mode_step(Mode::kManual, p, 0, true).arm_manual);
}

TEST(ModePolicy, HoldBrakesWhenEnteredFromAnotherModeButNeverOnATilt) {
  ControllerParams p;
  for (Mode from : {Mode::kBoot, Mode::kManual, Mode::kAuto}) EXPECT_TRUE(core::hold_brakes_on_entry(p, from, Mode::kHold, false));
  EXPECT_FALSE(core::hold_brakes_on_entry(p, Mode::kHold, Mode::kHold, false));
  EXPECT_FALSE(core::hold_brakes_on_entry(p, Mode::kAuto, Mode::kHold, true));
  EXPECT_FALSE(core::hold_brakes_on_entry(p, Mode::kHold, Mode::kAuto, false));
  p.hold_reverse_duty = 0;
  EXPECT_TRUE(core::hold_brakes_on_entry(p, Mode::kAuto, Mode::kHold, false)) << "the hill hold alone";
  p.hold_position_duty_max = 0;
  EXPECT_FALSE(core::hold_brakes_on_entry(p, Mode::kAuto, Mode::kHold, false)) << "both off: shorted only";
}

}  // namespace
