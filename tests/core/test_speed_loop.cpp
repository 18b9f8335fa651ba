// Tests of core/speed_loop: the wheel-speed estimate, the stall watch and the link slowdown, each alone.
#include "core/speed_loop.h"

#include <gtest/gtest.h>

#include <climits>
#include <cmath>

namespace {

using core::ControllerParams;

TEST(WheelSpeedLoop, CountDistanceIsWrapSafe) {
  EXPECT_EQ(core::count_distance(5, 2), 3u);
  EXPECT_EQ(core::count_distance(2, 5), 3u);
  EXPECT_EQ(core::count_distance(INT32_MIN + 1, INT32_MAX), 2u);  // wrapped forward by 2
}

// 180 counts per turn, 5 ms ticks: 3 counts per tick = 2π·3/180 / 0.005 = 20.94 rad/s; the 20 ms low-pass
// takes a quarter of the step per tick.
TEST(WheelSpeedLoop, TheSpeedIsTheFilteredCountRateAndGlitchesAreRefused) {
  const ControllerParams p;
  const core::WheelSpeedConstants k = core::wheel_speed_constants(p);
  float speed[2] = {0, 0};
  int32_t last[2] = {0, 0};
  const double per_tick = 2 * M_PI * 3 / 180 / 0.005;
  int32_t counts[2] = {3, -3};
  EXPECT_EQ(core::wheel_speed_tick(speed, last, counts, k, 5000), 0u);
  EXPECT_NEAR(speed[0], 0.25 * per_tick, 1e-4);
  EXPECT_NEAR(speed[1], -0.25 * per_tick, 1e-4);
  for (int i = 2; i <= 100; ++i) {
    counts[0] = 3 * i;
    counts[1] = -3 * i;
    core::wheel_speed_tick(speed, last, counts, k, 5000);
  }
  EXPECT_NEAR(speed[0], per_tick, 1e-3);
  EXPECT_NEAR(speed[1], -per_tick, 1e-3);
  // A jump beyond encoder_max_radps (200 rad/s = 28.6 counts per 5 ms) on the left: refused, speed kept.
  const float before = speed[0];
  counts[0] += 40;
  counts[1] -= 3;
  EXPECT_EQ(core::wheel_speed_tick(speed, last, counts, k, 5000), 1u);
  EXPECT_EQ(speed[0], before);
  EXPECT_EQ(last[0], counts[0]) << "the next tick measures from the new count";
}

// stall_duty 150, stall_time_ms 500, stall_min_counts 2.
TEST(WheelSpeedLoop, AHighCommandWithoutMotionIsAStallAfterHalfASecond) {
  const ControllerParams p;
  core::StallWatch w{};
  int stalled_at = -1;
  for (int ms = 0; ms <= 1000; ms += 5) {
    if (core::stall_tick(w, p, 200, 1, static_cast<uint16_t>(ms)) && stalled_at < 0) stalled_at = ms;
  }
  EXPECT_EQ(stalled_at, 500);
  core::StallWatch moving{};
  for (int ms = 0; ms <= 1000; ms += 5)
    EXPECT_FALSE(core::stall_tick(moving, p, -200, -ms / 5, static_cast<uint16_t>(ms))) << "turning: one count per tick";
  core::StallWatch low{};
  for (int ms = 0; ms <= 1000; ms += 5)
    EXPECT_FALSE(core::stall_tick(low, p, 149, 0, static_cast<uint16_t>(ms))) << "below stall_duty";
}

// The faster side decelerates at the given rate: 40 rad/s² from 20 rad/s is at rest after 0.5 s, the slower
// side keeping its ratio.
TEST(WheelSpeedLoop, TheLinkSlowdownBringsTheFasterSideToRestAtItsRate) {
  const float sp[2] = {10.0f, -20.0f};
  float scale = 1.0f;
  int ticks = 0;
  while (scale > 0 && ticks < 1000) {
    scale = core::link_slowdown_scale(scale, sp, 40.0f, 0.005f);
    ++ticks;
  }
  EXPECT_NEAR(ticks * 0.005, 0.5, 0.006);
  EXPECT_EQ(scale, 0.0f);
  const float still[2] = {0, 0};
  EXPECT_EQ(core::link_slowdown_scale(1.0f, still, 40.0f, 0.005f), 0.0f);
}

}  // namespace
