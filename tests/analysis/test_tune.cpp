// Tests of analysis/tune: the found gains beat the paper's, respect the limits and approach the bound.
#include "analysis/tune.h"

#include <gtest/gtest.h>

namespace {

// Tests that tuning the §5.1 motor gives a feasible result close to the full-voltage bound.
TEST(Tune, ApproachesTheFullVoltageBound) {
  analysis::TuneConfig c;
  c.max_overshoot_pct = 2.0;
  const analysis::TuneResult r = analysis::tune_motor_pid(c);
  ASSERT_TRUE(r.feasible);
  EXPECT_LE(r.metrics.overshoot_pct, 2.0);
  EXPECT_LE(std::fabs(r.metrics.final_error_pct), 1.0);
  EXPECT_GT(r.metrics.t95_s, 0.99 * r.lower_bound_t95_s);  // nothing beats physics
  EXPECT_LT(r.metrics.t95_s, 1.10 * r.lower_bound_t95_s);
  EXPECT_LT(r.metrics.t95_s, r.start_metrics.t95_s);
  // Re-simulating the returned gains gives the returned metrics.
  analysis::ClosedLoopConfig loop = c.loop;
  loop.gains = r.gains;
  const analysis::StepMetrics again = analysis::step_metrics(analysis::simulate_closed_loop(loop), loop.target_radps);
  EXPECT_DOUBLE_EQ(again.t95_s, r.metrics.t95_s);
}

// Tests that a zero-overshoot limit is honoured.
TEST(Tune, HonoursZeroOvershoot) {
  analysis::TuneConfig c;
  c.max_overshoot_pct = 0.0;
  c.loop.supply_v = 6.0;
  const analysis::TuneResult r = analysis::tune_motor_pid(c);
  ASSERT_TRUE(r.feasible);
  EXPECT_EQ(r.metrics.overshoot_pct, 0.0);
  EXPECT_GT(r.metrics.t95_s, r.lower_bound_t95_s);
}

// Tests that an impossible target (beyond the no-load speed at the supply) is reported infeasible.
TEST(Tune, ImpossibleTargetIsInfeasible) {
  analysis::TuneConfig c;
  c.loop.target_radps = 200.0;  // no-load speed at 12 V is 100 rad/s
  c.max_evaluations = 60;
  const analysis::TuneResult r = analysis::tune_motor_pid(c);
  EXPECT_FALSE(r.feasible);
  EXPECT_EQ(r.lower_bound_t95_s, -1);
}

}  // namespace
