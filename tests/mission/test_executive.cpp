#include "mission/executive.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using mission::Executive;
using mission::ExecutiveParams;
using mission::Inputs;
using mission::State;

Inputs at(double t, double x = 1.0, double y = 0.0) {
  Inputs in;
  in.t_s = t;
  in.x_m = x;
  in.y_m = y;
  return in;
}

Executive started(const ExecutiveParams& p = ExecutiveParams{}) {
  Executive ex(p);
  ex.start(0.0, 0.0, 0.0);
  return ex;
}

TEST(Executive, StartsExploringAndLogsIt) {
  Executive ex(ExecutiveParams{});
  EXPECT_EQ(ex.state(), State::kIdle);
  EXPECT_FALSE(ex.step(at(0)).move);
  ex.start(0.0, 0.0, 0.0);
  EXPECT_EQ(ex.state(), State::kExplore);
  ASSERT_EQ(ex.decisions().size(), 1u);
  EXPECT_EQ(ex.decisions()[0].reason, "mission started");
  EXPECT_TRUE(ex.step(at(1)).move);
}

TEST(Executive, ExplorationCompleteReturnsHomeThenDone) {
  Executive ex = started();
  Inputs in = at(10, 5, 5);
  in.exploration_complete = true;
  auto cmd = ex.step(in);
  EXPECT_EQ(cmd.state, State::kReturn);
  EXPECT_TRUE(cmd.move);
  EXPECT_EQ(ex.step(at(20, 0.5, 0.0)).state, State::kReturn);  // 0.5 m from home: not yet
  cmd = ex.step(at(30, 0.2, 0.1));
  EXPECT_EQ(cmd.state, State::kDone);
  EXPECT_FALSE(cmd.move);
  EXPECT_NE(ex.end_reason().find("home reached"), std::string::npos);
  EXPECT_EQ(ex.step(at(40, 5, 5)).state, State::kDone);  // stays done
}

TEST(Executive, AWarningReadingIsInvestigatedOnceUntilTheSourceIsLocated) {
  Executive ex = started();
  Inputs in = at(10, 3, 3);
  in.readings.methane_ppm = 11000;
  EXPECT_EQ(ex.step(in).state, State::kInvestigate);
  EXPECT_NE(ex.decisions().back().reason.find("methane 11000 ppm >= warn 10000 ppm"), std::string::npos);
  EXPECT_EQ(ex.decisions().back().readings.methane_ppm, 11000);
  in.t_s = 20;
  in.source_uncertainty_m = 0.8;
  EXPECT_EQ(ex.step(in).state, State::kInvestigate);
  in.t_s = 30;
  in.source_uncertainty_m = 0.4;
  EXPECT_EQ(ex.step(in).state, State::kExplore);
  // The same anomaly again, 1 m further: not investigated a second time.
  in.t_s = 40;
  in.x_m = 4;
  EXPECT_EQ(ex.step(in).state, State::kExplore);
}

TEST(Executive, AnInvestigationEndsWhenItsBudgetIsSpent) {
  ExecutiveParams p;
  p.investigate_budget_s = 60;
  Executive ex = started(p);
  Inputs in = at(10, 3, 3);
  in.readings.dose_usv_h = 7;
  EXPECT_EQ(ex.step(in).state, State::kInvestigate);
  in.t_s = 69;
  EXPECT_EQ(ex.step(in).state, State::kInvestigate);
  in.t_s = 70;
  EXPECT_EQ(ex.step(in).state, State::kExplore);
  EXPECT_NE(ex.decisions().back().reason.find("budget"), std::string::npos);
}

// Tests that an investigation whose every ring point is out of the planner's reach (the anomaly lies beyond the
// explored map) ends at once and exploration goes on, rather than standing out the budget (mine_mission
// seed 3 stood 540 s of its 780 s at the chamber's mouth, three anomalies in turn, and ended at coverage 0.59).
TEST(Executive, AnInvestigationWithNothingReachableEndsAtOnce) {
  Executive ex = started();
  Inputs in = at(10, 3, 3);
  in.readings.dose_usv_h = 7;
  EXPECT_EQ(ex.step(in).state, State::kInvestigate);
  in.t_s = 11;
  in.investigation_exhausted = true;
  EXPECT_EQ(ex.step(in).state, State::kExplore);
  EXPECT_NE(ex.decisions().back().reason.find("reachable"), std::string::npos);
}

// Tests that every alarm level makes a keep-out zone, that methane at its alarm level withdraws the rover home
// (an explosive atmosphere) and that the other alarms — a dose rate above the keep-out level, low oxygen, CO,
// H2S — leave it out there (investigating: the reading is above its warning level too) around the zone (a mission ended at 41 % coverage on an unseen pillar working when a
// dose-rate alarm next to a gamma source sent it home); without withdraw_on_methane_alarm methane does the same.
TEST(Executive, AnAlarmMakesAKeepOutZoneAndOnlyMethaneSendsItHome) {
  Executive ex = started();
  Inputs in = at(10, 3, 3);
  in.readings.methane_ppm = 16000;
  auto cmd = ex.step(in);
  EXPECT_TRUE(cmd.keep_out_here);
  EXPECT_EQ(cmd.state, State::kReturn);
  EXPECT_NE(ex.decisions().back().reason.find("alarm"), std::string::npos);
  EXPECT_NE(ex.decisions().back().reason.find("withdraw"), std::string::npos);
  for (int k = 0; k < 5; ++k) {
    ExecutiveParams p;
    if (k == 4) p.thresholds.withdraw_on_methane_alarm = false;
    Executive e2(p);
    e2.start(0, 0, 0);
    Inputs i2 = at(5, 2, 2);
    if (k == 0) i2.readings.dose_usv_h = 150;
    else if (k == 1) i2.readings.oxygen_vol_pct = 17.0;
    else if (k == 2) i2.readings.co_ppm = 250;
    else if (k == 3) i2.readings.h2s_ppm = 20;
    else i2.readings.methane_ppm = 16000;
    EXPECT_TRUE(e2.step(i2).keep_out_here) << k;
    EXPECT_EQ(e2.state(), State::kInvestigate) << k;  // the reading is above its warning level too: not home
  }
}

TEST(Executive, ASeismicTriggerHoldsUntilTheGroundIsQuiet) {
  ExecutiveParams p;
  p.quiet_s = 10;
  Executive ex = started(p);
  Inputs in = at(10);
  in.readings.methane_ppm = 12000;
  ASSERT_EQ(ex.step(in).state, State::kInvestigate);
  in = at(11);
  in.seismic_trigger = true;
  auto cmd = ex.step(in);
  EXPECT_EQ(cmd.state, State::kHold);
  EXPECT_FALSE(cmd.move);
  EXPECT_EQ(ex.step(at(15)).state, State::kHold);
  in = at(16);
  in.seismic_trigger = true;  // an aftershock restarts the quiet time
  EXPECT_EQ(ex.step(in).state, State::kHold);
  EXPECT_EQ(ex.step(at(25.9)).state, State::kHold);
  EXPECT_EQ(ex.step(at(26)).state, State::kInvestigate);  // back to what it was doing
}

TEST(Executive, BudgetsBatteryAndFaultsSendItHome) {
  {
    ExecutiveParams p;
    p.time_budget_s = 100;
    Executive ex = started(p);
    EXPECT_EQ(ex.step(at(99)).state, State::kExplore);
    EXPECT_EQ(ex.step(at(100)).state, State::kReturn);
  }
  {
    Executive ex = started();
    Inputs in = at(10);
    in.battery_fraction = 0.29;
    EXPECT_EQ(ex.step(in).state, State::kReturn);
    EXPECT_NE(ex.decisions().back().reason.find("battery"), std::string::npos);
  }
  {
    ExecutiveParams p;
    p.fault_limit = 3;
    p.fault_window_s = 60;
    Executive ex = started(p);
    Inputs in = at(10);
    in.new_faults = 1;
    EXPECT_EQ(ex.step(in).state, State::kExplore);
    in.t_s = 50;
    EXPECT_EQ(ex.step(in).state, State::kExplore);
    in.t_s = 75;  // the first fault is older than the window now
    EXPECT_EQ(ex.step(in).state, State::kExplore);
    in.t_s = 80;
    EXPECT_EQ(ex.step(in).state, State::kReturn);
  }
}

TEST(Executive, SamplesAtASamplePointAndGoesOn) {
  ExecutiveParams p;
  p.sample_duration_s = 30;
  Executive ex = started(p);
  Inputs in = at(10);
  in.sample_point_here = true;
  auto cmd = ex.step(in);
  EXPECT_EQ(cmd.state, State::kSample);
  EXPECT_TRUE(cmd.lower_probe);
  EXPECT_FALSE(cmd.move);
  EXPECT_EQ(ex.step(at(20)).state, State::kSample);
  in = at(41);
  in.probe_done = true;
  EXPECT_EQ(ex.step(in).state, State::kExplore);
  // A probe that never answers does not keep it there forever.
  in = at(50);
  in.sample_point_here = true;
  ex.step(in);
  EXPECT_EQ(ex.step(at(50 + 64)).state, State::kSample);
  EXPECT_EQ(ex.step(at(50 + 65)).state, State::kExplore);
}

TEST(Executive, AbortsWhenTippedLinkLostOrEveryGoalFails) {
  {
    Executive ex = started();
    Inputs in = at(5);
    in.tipped_over = true;
    EXPECT_EQ(ex.step(in).state, State::kAbort);
    EXPECT_EQ(ex.end_reason(), "tipped over");
  }
  {
    Executive ex = started();
    Inputs in = at(5);
    in.telemetry_age_s = 31;
    EXPECT_EQ(ex.step(in).state, State::kAbort);
    EXPECT_NE(ex.end_reason().find("no telemetry"), std::string::npos);
  }
  {
    ExecutiveParams p;
    p.failed_goal_limit = 3;
    Executive ex = started(p);
    Inputs in = at(5);
    in.goal_failed = true;
    ex.step(in);
    ex.step(in);
    Inputs ok = at(6);
    ok.goal_reached = true;  // a success resets the count
    ex.step(ok);
    ex.step(in);
    ex.step(in);
    EXPECT_EQ(ex.state(), State::kExplore);
    EXPECT_EQ(ex.step(in).state, State::kAbort);
  }
}

TEST(Executive, LowTipMarginAsksToBackOff) {
  Executive ex = started();
  Inputs in = at(5);
  in.readings.tip_margin_rad = 0.2;
  EXPECT_TRUE(ex.step(in).back_off);
  in.readings.tip_margin_rad = 0.5;
  EXPECT_FALSE(ex.step(in).back_off);
}

TEST(Executive, NaNReadingsRaiseNothingAndBadParamsAreRejected) {
  Executive ex = started();
  Inputs in = at(5);
  in.readings.methane_ppm = NAN;
  in.readings.oxygen_vol_pct = NAN;
  in.readings.dose_usv_h = NAN;
  const auto cmd = ex.step(in);
  EXPECT_EQ(cmd.state, State::kExplore);
  EXPECT_FALSE(cmd.keep_out_here);
  ExecutiveParams p;
  p.thresholds.methane_alarm_ppm = 5000;  // below the warning level
  EXPECT_NE(mission::check(p).find("methane_alarm_ppm"), std::string::npos);
  EXPECT_THROW(Executive{p}, std::invalid_argument);
  p = ExecutiveParams{};
  p.quiet_s = NAN;
  EXPECT_NE(mission::check(p).find("quiet_s"), std::string::npos);
}

}  // namespace

namespace {

// Tests that an anomaly the survey has not located (below every warning level) is investigated from EXPLORE,
// once per place, with the anomaly's description as the reason.
TEST(Executive, AnAnomalyBelowTheWarningLevelIsInvestigatedOnce) {
  Executive ex = started();
  Inputs in = at(5.0);
  in.anomaly = "temperature anomaly near (3, -1): peak 21 C, located only within 1.2 m";
  in.anomaly_x_m = 3.0;
  in.anomaly_y_m = -1.0;
  ex.step(in);
  ASSERT_EQ(ex.state(), State::kInvestigate);
  EXPECT_EQ(ex.decisions().back().reason, in.anomaly + ": investigate");
  Inputs done = at(10.0);
  done.source_uncertainty_m = 0.3;
  ex.step(done);
  ASSERT_EQ(ex.state(), State::kExplore);
  in.t_s = 12.0;
  in.anomaly_x_m = 3.5;  // the same place, a little moved: not again
  ex.step(in);
  EXPECT_EQ(ex.state(), State::kExplore);
}

// Tests that one decision's reason is its own: in one step the rover resumes after a seismic hold ("ground
// quiet"), repeated faults send it home and, standing at home, it is done — and the last reason does not carry
// the first's text (they used to run together: "ground quiet for 2 shome reached").
TEST(Executive, EachDecisionHasItsOwnReason) {
  ExecutiveParams p;
  p.quiet_s = 2.0;
  Executive ex = started(p);
  Inputs t = at(1.0, 0.1, 0.0);
  t.seismic_trigger = true;
  ex.step(t);
  ASSERT_EQ(ex.state(), State::kHold);
  Inputs q = at(3.5, 0.1, 0.0);
  q.new_faults = p.fault_limit;
  ex.step(q);
  ASSERT_EQ(ex.state(), State::kDone);
  const auto& d = ex.decisions();
  ASSERT_GE(d.size(), 4u);
  EXPECT_EQ(d[d.size() - 3].reason, "ground quiet for 2 s");
  EXPECT_EQ(d.back().reason.rfind("home reached (", 0), 0u) << d.back().reason;
}

// Tests that RETURN ends when the navigation reached the nearest acceptable place to a home the map now
// blocks, and says so; a plain goal reached far from home does not end it.
TEST(Executive, ReturnEndsAtTheNearestPlaceToABlockedHome) {
  Executive ex = started();
  Inputs c = at(1.0, 5.0, 0.0);
  c.exploration_complete = true;
  ex.step(c);
  ASSERT_EQ(ex.state(), State::kReturn);
  Inputs far = at(2.0, 0.6, 0.0);
  far.home_goal_reached = true;
  far.home_goal_offset_m = 0.0;  // home itself, yet 0.6 m off by the estimate: not done
  ex.step(far);
  EXPECT_EQ(ex.state(), State::kReturn);
  Inputs near = at(3.0, 0.6, 0.0);
  near.home_goal_reached = true;
  near.home_goal_offset_m = 0.55;
  ex.step(near);
  ASSERT_EQ(ex.state(), State::kDone);
  EXPECT_NE(ex.decisions().back().reason.find("home is blocked in the map"), std::string::npos);
}

}  // namespace
