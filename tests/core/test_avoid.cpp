// Tests of core/avoid: line following, triggering, side choice, release, and ignoring what is not in the way.
#include "core/avoid.h"

#include <gtest/gtest.h>

namespace {

// Tests that on the line the command is the cruise speed with no turn, and a lateral error steers back.
TEST(Avoid, FollowsTheLine) {
  core::ReactiveAvoider a;
  a.set_line(0, 0, 0);
  core::BodyTwist t = a.update({1.0f, 0.0f, 0.0f});
  EXPECT_FLOAT_EQ(t.vx_mps, core::AvoidParams{}.cruise_speed_mps);
  EXPECT_FLOAT_EQ(t.omega_radps, 0.0f);
  t = a.update({1.0f, 0.2f, 0.0f});  // left of the line → turn right (negative yaw rate)
  EXPECT_LT(t.omega_radps, 0.0f);
  t = a.update({1.0f, -0.2f, 0.0f});
  EXPECT_GT(t.omega_radps, 0.0f);
  // Exactly: ω = k_h · (−k_y · e) for small errors, here e = −0.2 m.
  const core::AvoidParams p;
  EXPECT_NEAR(t.omega_radps, p.heading_gain_per_s * p.lateral_gain_per_m * 0.2f, 1e-6);
  EXPECT_NEAR(a.cross_track_m({3.0f, -0.2f, 0.0f}), -0.2f, 1e-6);
  EXPECT_NEAR(a.along_track_m({3.0f, -0.2f, 0.0f}), 3.0f, 1e-6);
}

// Tests that a return dead ahead triggers a bypass to the left, one slightly left of the line to the right.
TEST(Avoid, TriggersAndChoosesTheFreeSide) {
  core::ReactiveAvoider a;
  a.set_line(0, 0, 0);
  EXPECT_TRUE(a.add_range({0, 0, 0}, 0.0f, 0.8f, true));
  EXPECT_EQ(a.state(), core::AvoidState::kBypass);
  EXPECT_FLOAT_EQ(a.target_offset_m(), core::AvoidParams{}.offset_m);
  EXPECT_FLOAT_EQ(a.update({0, 0, 0}).vx_mps, core::AvoidParams{}.avoid_speed_mps);
  EXPECT_GT(a.update({0, 0, 0}).omega_radps, 0.0f);  // turning left towards the shifted line
  core::ReactiveAvoider b;
  b.set_line(0, 0, 0);
  EXPECT_TRUE(b.add_range({0, 0, 0}, 0.1f, 0.8f, true));  // return 8 cm left of the line
  EXPECT_LT(b.target_offset_m(), 0.0f);
}

// Tests that returns outside the corridor, beyond the trigger range, behind, or invalid are ignored.
TEST(Avoid, IgnoresWhatIsNotInTheWay) {
  core::ReactiveAvoider a;
  a.set_line(0, 0, 0);
  EXPECT_FALSE(a.add_range({0, 0, 0}, 0.0f, 1.5f, true));   // too far
  EXPECT_FALSE(a.add_range({0, 0, 0}, 1.2f, 0.5f, true));   // 0.47 m to the side
  EXPECT_FALSE(a.add_range({0, 0, 0}, 3.1f, 0.5f, true));   // behind
  EXPECT_FALSE(a.add_range({0, 0, 0}, 0.0f, 0.5f, false));  // no return
  EXPECT_FALSE(a.add_range({0, 0, 0}, 0.0f, NAN, true));
  EXPECT_EQ(a.state(), core::AvoidState::kFollow);
  EXPECT_EQ(a.bypasses(), 0);
}

// Tests that the offset is released only once the robot is pass_margin past the last return.
TEST(Avoid, ReleasesAfterPassing) {
  const core::AvoidParams p;
  core::ReactiveAvoider a(p);
  a.set_line(0, 0, 0);
  a.add_range({0, 0, 0}, 0.0f, 0.8f, true);  // obstacle return at along = 0.8 m
  a.update({1.0f, 0.7f, 0.0f});
  EXPECT_EQ(a.state(), core::AvoidState::kBypass);
  a.update({0.8f + p.pass_margin_m - 0.01f, 0.7f, 0.0f});
  EXPECT_EQ(a.state(), core::AvoidState::kBypass);
  a.update({0.8f + p.pass_margin_m + 0.01f, 0.7f, 0.0f});
  EXPECT_EQ(a.state(), core::AvoidState::kFollow);
  EXPECT_FLOAT_EQ(a.target_offset_m(), 0.0f);
}

// Tests that a blocked shifted corridor shifts further, bounded at three offsets.
TEST(Avoid, ShiftsFurtherWhenStillBlocked) {
  const core::AvoidParams p;
  core::ReactiveAvoider a(p);
  a.set_line(0, 0, 0);
  a.add_range({0, 0, 0}, 0.0f, 0.8f, true);
  for (int k = 0; k < 20; ++k) a.add_range({0, 0.7f, 0}, 0.0f, 0.5f, true);
  EXPECT_GT(a.target_offset_m(), p.offset_m);
  EXPECT_LE(a.target_offset_m(), 3.0f * p.offset_m + p.corridor_half_width_m);
  EXPECT_EQ(a.bypasses(), 1);
}

// Tests that the commanded yaw rate is limited.
TEST(Avoid, YawRateIsLimited) {
  core::ReactiveAvoider a;
  a.set_line(0, 0, 0);
  const core::BodyTwist t = a.update({0, 0, 3.0f});  // facing backwards
  EXPECT_LE(core::abs_of(t.omega_radps), core::AvoidParams{}.max_yaw_rate_radps + 1e-6f);
}

}  // namespace
