// Tests of sim/sensor_geiger: Poisson intervals, dead time, count statistics, faults, determinism.
#include "sim/sensors/sensor_geiger.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

// Runs the counter at a constant dose with step dt until `pulses` pulses are recorded (or t_max).
std::vector<double> pulse_train(sim::GeigerCounter& g, double dose, double dt, std::size_t pulses, double t_max = 1e6) {
  std::vector<double> times;
  double t = 0.0;
  g.step(t, {dose});
  while (times.size() < pulses && t < t_max) {
    t += dt;
    g.step(t, {dose});
    for (double p : g.pulse_times_s()) times.push_back(p);
  }
  return times;
}

double mean_interval(const std::vector<double>& times, std::size_t n) {
  return (times[n] - times[0]) / static_cast<double>(n);
}

// Tests that the mean of 10,000 intervals is within 3σ of 1/λ with λ = sensitivity · dose + background.
TEST(SensorGeiger, MeanIntervalIsOneOverLambda) {
  sim::GeigerParams p;
  p.sensitivity_cps_per_usv_h = 2.0;
  p.background_cps = 10.0;
  p.dead_time_s = 0.0;
  sim::GeigerCounter g(p, 42, 1);
  const double lambda = 2.0 * 20.0 + 10.0;  // 50 cps
  EXPECT_DOUBLE_EQ(sim::geiger_event_rate_cps(p, 20.0), lambda);
  const std::vector<double> t = pulse_train(g, 20.0, 0.01, 10001);
  ASSERT_GE(t.size(), 10001u);
  const double m = mean_interval(t, 10000);
  // Intervals are Exp(λ): σ of the mean of N is (1/λ)/√N.
  EXPECT_NEAR(m, 1.0 / lambda, 3.0 * (1.0 / lambda) / 100.0);
  for (std::size_t i = 1; i < t.size(); ++i) ASSERT_GT(t[i], t[i - 1]);
}

// Tests non-paralysable dead time: no interval shorter than τ, mean interval τ + 1/λ (3σ), and the
// recorded rate n/(1 + nτ) with its inverse correction.
TEST(SensorGeiger, DeadTimeNonParalysable) {
  sim::GeigerParams p;
  p.sensitivity_cps_per_usv_h = 1.0;
  p.background_cps = 0.0;
  p.dead_time_s = 1e-3;  // exaggerated so that the effect is large: λτ = 0.5
  sim::GeigerCounter g(p, 7, 2);
  const double lambda = 500.0;
  const std::vector<double> t = pulse_train(g, lambda, 0.005, 10001);
  ASSERT_GE(t.size(), 10001u);
  double min_dt = 1.0;
  for (std::size_t i = 1; i < t.size(); ++i) min_dt = std::fmin(min_dt, t[i] - t[i - 1]);
  EXPECT_GE(min_dt, 1e-3 - 1e-12);
  EXPECT_NEAR(mean_interval(t, 10000), 1e-3 + 1.0 / lambda, 3.0 * (1.0 / lambda) / 100.0);
  EXPECT_NEAR(sim::geiger_recorded_rate_cps(500.0, 1e-3), 500.0 / 1.5, 1e-9);
  EXPECT_NEAR(sim::geiger_dead_time_correct_cps(500.0 / 1.5, 1e-3), 500.0, 1e-9);
  EXPECT_TRUE(std::isinf(sim::geiger_dead_time_correct_cps(1000.0, 1e-3)));
}

// Tests that counts per step are Poisson: mean λ·dt and variance equal to the mean (within 10 %), and
// that pulse times lie inside their step.
TEST(SensorGeiger, CountsPerStepArePoisson) {
  sim::GeigerParams p;
  p.sensitivity_cps_per_usv_h = 1.0;
  p.background_cps = 0.0;
  p.dead_time_s = 0.0;
  sim::GeigerCounter g(p, 9, 3);
  g.step(0.0, {30.0});
  std::vector<int> n;
  for (int k = 1; k <= 20000; ++k) {
    const double t0 = 0.1 * (k - 1), t1 = 0.1 * k;
    n.push_back(g.step(t1, {30.0}));
    for (double tp : g.pulse_times_s()) {
      ASSERT_GT(tp, t0);
      ASSERT_LE(tp, t1);
    }
    ASSERT_EQ(static_cast<int>(g.pulse_times_s().size()), n.back());
  }
  double m = 0, v = 0;
  for (int x : n) m += x;
  m /= n.size();
  for (int x : n) v += (x - m) * (x - m);
  v /= n.size() - 1;
  EXPECT_NEAR(m, 3.0, 4.0 * std::sqrt(3.0 / 20000.0));
  EXPECT_NEAR(v / m, 1.0, 0.1);
  EXPECT_EQ(g.total_pulses(), static_cast<uint64_t>(m * n.size() + 0.5));
}

// Tests that the rate follows a changing dose: zero dose with zero background gives no pulses.
TEST(SensorGeiger, FollowsTheDose) {
  sim::GeigerParams p;
  p.background_cps = 0.0;
  sim::GeigerCounter g(p, 10, 4);
  g.step(0.0, {0.0});
  int quiet = 0;
  for (int k = 1; k <= 1000; ++k) quiet += g.step(0.01 * k, {0.0});
  EXPECT_EQ(quiet, 0);
  int loud = 0;
  for (int k = 1001; k <= 2000; ++k) loud += g.step(0.01 * k, {100.0});  // 205 cps for 10 s
  const double expected = 10.0 * 205.0 / (1.0 + 205.0 * 100e-6);             // minus dead-time losses
  EXPECT_NEAR(loud, expected, 5.0 * std::sqrt(expected));
  EXPECT_EQ(g.step(20.01, {-5.0}), 0);  // negative dose counts as 0
}

// Tests faults: pulses vanish in a dropout window; a spike adds exactly round(magnitude) pulses.
TEST(SensorGeiger, Faults) {
  sim::GeigerParams p;
  p.sensitivity_cps_per_usv_h = 1.0;
  p.background_cps = 0.0;
  p.dead_time_s = 0.0;
  p.faults.dropout = {{1.0, 2.0}};
  sim::GeigerCounter g(p, 11, 5);
  g.step(0.0, {1000.0});
  for (int k = 1; k <= 300; ++k) {
    const double t = 0.01 * k;
    const int n = g.step(t, {1000.0});
    if (t >= 1.0 && t <= 2.0) {
      EXPECT_EQ(n, 0) << t;
      EXPECT_TRUE(g.active_faults() & sim::kFaultDropout);
    } else {
      EXPECT_GT(n, 0) << t;  // 10 expected per step; P(0) = e^−10
    }
  }
  sim::GeigerParams q;
  q.background_cps = 0.0;
  q.faults.spike_probability = 1.0;
  q.faults.spike_magnitude = 7.0;
  sim::GeigerCounter s(q, 12, 6);
  s.step(0.0, {0.0});
  EXPECT_EQ(s.step(0.5, {0.0}), 7);
  for (double tp : s.pulse_times_s()) EXPECT_TRUE(tp > 0.0 && tp <= 0.5);
}

// Tests determinism: same seed → same pulse times; different seed → different.
TEST(SensorGeiger, SeedDeterminism) {
  auto run = [](uint64_t seed) {
    sim::GeigerCounter g(sim::GeigerParams{}, seed, 7);
    return pulse_train(g, 10.0, 0.01, 200);
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}

// Tests that bad input is rejected: negative dead time, time going backwards, NaN time.
TEST(SensorGeiger, BadInputRejected) {
  sim::GeigerParams p;
  p.dead_time_s = -1.0;
  EXPECT_THROW(sim::GeigerCounter(p, 1, 1), std::invalid_argument);
  sim::GeigerCounter g(sim::GeigerParams{}, 1, 1);
  g.step(1.0, {0.1});
  EXPECT_THROW(g.step(0.5, {0.1}), std::invalid_argument);
  EXPECT_THROW(g.step(std::nan(""), {0.1}), std::invalid_argument);
}

}  // namespace
