// Tests of sim/speed_loop: tracking, per-side coupling, bus-voltage limits and anti-windup, and the
// front/rear "wheel fight" that independent per-wheel loops cause on a skid-steer body.
#include "sim/run/speed_loop.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

// Tests that the per-side loop brings the wheels of the loaded robot to a 10 rad/s step within ±0.2 rad/s
// after 0.4 s of simulated time, holds it with zero steady error (integral action), without overshoot.
TEST(SpeedLoop, TracksStepOnTheRobot) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  sim::SpeedLoop loop;
  double peak = 0;
  for (int k = 0; k < 400; ++k) v.step(loop.update(sim::side_setpoints(10, 10), v.state(), 1e-3));
  for (double w : v.state().wheel_speed_radps) EXPECT_NEAR(w, 10.0, 0.2);
  for (int k = 0; k < 2600; ++k) {
    v.step(loop.update(sim::side_setpoints(10, 10), v.state(), 1e-3));
    peak = std::max(peak, v.state().wheel_speed_radps[0]);
  }
  for (double w : v.state().wheel_speed_radps) EXPECT_NEAR(w, 10.0, 1e-3);
  EXPECT_LT(peak, 10.1);  // overshoot below 1%
}

// Tests that in per-side mode both wheels of a side get the same voltage from the side's mean speed.
TEST(SpeedLoop, PerSideSharesVoltage) {
  sim::SpeedLoop loop;  // per side by default
  const std::array<double, 4> out = loop.update(sim::side_setpoints(5, 8), {{4.0, 4.5, 8.5, 7.0}}, 12.0, 1e-3);
  EXPECT_EQ(out[0], out[1]);
  EXPECT_EQ(out[2], out[3]);
  // First update: Kp e + Ki e dt with e_left = 5 − 4.25 = 0.75, e_right = 8 − 7.75 = 0.25 (gains 2, 10).
  EXPECT_NEAR(out[0], 2.0 * 0.75 + 10.0 * 0.75 * 1e-3, 1e-5);
  EXPECT_NEAR(out[2], 2.0 * 0.25 + 10.0 * 0.25 * 1e-3, 1e-5);
}

// Tests that the outputs are clamped to ±bus voltage and that the integral does not wind up: after 2 s
// saturated on an unreachable setpoint, the output leaves saturation within one step of the setpoint
// becoming reachable.
TEST(SpeedLoop, BusLimitAndAntiWindup) {
  sim::SpeedLoop loop;
  std::array<double, 4> out{};
  for (int k = 0; k < 2000; ++k) out = loop.update(sim::side_setpoints(100, -100), {{0, 0, 0, 0}}, 13.1, 1e-3);
  EXPECT_NEAR(out[0], 13.1, 1e-5);
  EXPECT_NEAR(out[2], -13.1, 1e-5);
  EXPECT_LE(loop.pid(0).integral(), 13.1f + 1e-5f);
  out = loop.update(sim::side_setpoints(0, 0), {{1, 1, -1, -1}}, 13.1, 1e-3);
  // Proportional part −2 plus an integral of at most 13.1: below the limit at once.
  EXPECT_LT(out[0], 13.1 - 1.0);
  EXPECT_GT(out[2], -13.1 + 1.0);
}

// Tests that a non-finite setpoint leaves that loop's output unchanged.
TEST(SpeedLoop, NonFiniteSetpointIgnored) {
  sim::SpeedLoopConfig c;
  c.mode = sim::SpeedLoopMode::kPerWheel;
  sim::SpeedLoop loop(c);
  const auto first = loop.update({{1, 1, 1, 1}}, {{0, 0, 0, 0}}, 12.0, 1e-3);
  const auto second = loop.update({{NAN, 1, 1, 1}}, {{0, 0, 0, 0}}, 12.0, 1e-3);
  EXPECT_EQ(second[0], first[0]);
  EXPECT_GT(second[1], first[1]);
}

// Tests the wheel fight: after a launch, independent per-wheel PI loops leave the front and rear wheels of
// a side pushing against each other through the ground (opposite longitudinal forces), because the
// ground couples their speeds; per-side loops (same voltage to both) do not.
TEST(SpeedLoop, PerWheelLoopsFightPerSideLoopsDoNot) {
  const sim::PlaneGround flat(0.8, 0.02);
  auto internal_force = [&](sim::SpeedLoopMode mode) {
    sim::SpeedLoopConfig c;
    c.mode = mode;
    sim::SpeedLoop loop(c);
    sim::Vehicle v(sim::VehicleParams{}, flat);
    for (int k = 0; k < 1500; ++k) v.step(loop.update(sim::side_setpoints(12, 12), v.state(), 1e-3));
    const sim::VehicleState& s = v.state();
    // Opposite-sign part of the left side's two forces (0 when they push the same way).
    const double f = s.force_x_n[0], r = s.force_x_n[1];
    return f * r < 0 ? std::min(std::fabs(f), std::fabs(r)) : 0.0;
  };
  EXPECT_GT(internal_force(sim::SpeedLoopMode::kPerWheel), 1.0);  // newtons of internal fight
  EXPECT_LT(internal_force(sim::SpeedLoopMode::kPerSide), 1e-6);
}

}  // namespace
