// Tests of analysis/avoidance: the §4.13 demonstration in the simulator bypasses and rejoins; without
// the avoider's trigger (trigger range 0) the same run collides, so the test can fail.
#include "analysis/avoidance.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

// Tests that the rover bypasses the boulder without touching it and returns to the line.
TEST(Avoidance, BypassesAndRejoins) {
  const analysis::AvoidanceResult r = analysis::run_avoidance_trial({});
  EXPECT_FALSE(r.collided);
  EXPECT_TRUE(r.passed);
  EXPECT_GT(r.min_clearance_m, 0.05);
  EXPECT_EQ(r.bypasses, 1);
  EXPECT_GE(r.rejoin_after_m, 0.0);
  EXPECT_LT(r.rejoin_after_m, 4.0);
  EXPECT_LT(std::fabs(r.final_cross_track_m), 0.05);
  EXPECT_GT(r.range_readings, 500);
}

// Tests that with the trigger disabled the same set-up hits the boulder.
TEST(Avoidance, WithoutTriggerItCollides) {
  analysis::AvoidanceTrial t;
  t.params.trigger_range_m = 0.0f;
  const analysis::AvoidanceResult r = analysis::run_avoidance_trial(t);
  EXPECT_TRUE(r.collided);
  EXPECT_EQ(r.bypasses, 0);
}

// Tests that an obstacle off the line (not in the corridor) does not trigger a bypass.
TEST(Avoidance, ObstacleBesideThePathIsIgnored) {
  analysis::AvoidanceTrial t;
  t.obstacle_y_m = 1.0;
  const analysis::AvoidanceResult r = analysis::run_avoidance_trial(t);
  EXPECT_EQ(r.bypasses, 0);
  EXPECT_FALSE(r.collided);
  EXPECT_LT(r.max_cross_track_m, 0.05);
}

}  // namespace
