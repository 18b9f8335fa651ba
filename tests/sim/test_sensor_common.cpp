// Tests of sim/sensor_common: seeds, random numbers, the sample clock, the fault injector and the lag.
#include "sim/sensors/sensor_common.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

namespace {

using sim::FaultConfig;
using sim::FaultInjector;
using sim::SampleClock;
using sim::SensorRandom;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double std_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

// Tests that seeds are a pure function of (scenario, id, stream) and that each part changes them.
TEST(SensorSeed, DependsOnEveryPart) {
  EXPECT_EQ(sim::sensor_seed(42, 7), sim::sensor_seed(42, 7));
  std::set<uint64_t> seen;
  for (uint64_t scen = 0; scen < 10; ++scen) {
    for (uint64_t id = 0; id < 10; ++id) {
      seen.insert(sim::sensor_seed(scen, id, sim::RngStream::kNoise));
      seen.insert(sim::sensor_seed(scen, id, sim::RngStream::kFaults));
    }
  }
  EXPECT_EQ(seen.size(), 200u);  // no collisions among neighbouring inputs
  EXPECT_NE(sim::sensor_seed(1, 2), sim::sensor_seed(2, 1));  // not symmetric
}

// Tests that the generator gives the mt19937_64 sequence: the standard's 10000th output for seed 5489.
TEST(SensorSeed, EngineIsTheStandardMersenneTwister) {
  SensorRandom r(5489u);
  for (int i = 0; i < 9999; ++i) r.engine()();
  EXPECT_EQ(r.engine()(), 9981545732273789042ull);  // [rand.predef] in the C++ standard
}

// Tests uniform, normal and exponential moments against their analytic values (10^5 samples).
TEST(SensorRandomNumbers, MomentsMatchTheDistributions) {
  SensorRandom r(1234);
  const int n = 100000;
  std::vector<double> u(n), z(n), e(n);
  for (int i = 0; i < n; ++i) u[i] = r.uniform();
  for (int i = 0; i < n; ++i) z[i] = r.normal();
  for (int i = 0; i < n; ++i) e[i] = r.exponential(4.0);
  for (double x : u) ASSERT_TRUE(x >= 0.0 && x < 1.0);
  // 4σ bounds on the sample means; σ of the mean: uniform 1/√(12n), normal 1/√n, exponential 0.25/√n.
  EXPECT_NEAR(mean_of(u), 0.5, 4.0 / std::sqrt(12.0 * n));
  EXPECT_NEAR(mean_of(z), 0.0, 4.0 / std::sqrt(n));
  EXPECT_NEAR(std_of(z), 1.0, 0.01);
  EXPECT_NEAR(mean_of(e), 0.25, 4.0 * 0.25 / std::sqrt(n));
  for (double x : e) ASSERT_GE(x, 0.0);
  EXPECT_EQ(r.exponential(0.0), kInf);
  int hits = 0;
  for (int i = 0; i < n; ++i) hits += r.bernoulli(0.3) ? 1 : 0;
  EXPECT_NEAR(hits / static_cast<double>(n), 0.3, 4.0 * std::sqrt(0.3 * 0.7 / n));
}

// Tests that a 10 Hz clock stepped at 1 kHz fires exactly on the 0.1 s grid, ten times per second.
TEST(SensorClock, FiresOnTheGrid) {
  SampleClock c(10.0);
  std::vector<double> fired;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 0.001;  // accumulates no error: exact grid multiple
    if (c.step(t)) fired.push_back(t);
  }
  ASSERT_EQ(fired.size(), 11u);  // 0.0, 0.1, ..., 1.0
  for (std::size_t i = 0; i < fired.size(); ++i) EXPECT_NEAR(fired[i], 0.1 * i, 1e-12);
  EXPECT_EQ(c.samples(), 11u);
  EXPECT_NEAR(c.last_interval_s(), 0.1, 1e-12);
}

// Tests that time accumulated by repeated addition still hits grid points (tolerance), and that a long
// step yields one sample and keeps the grid.
TEST(SensorClock, ToleratesRoundingAndSkipsWithoutShifting) {
  SampleClock c(100.0);
  double t = 0.0;
  int n = 0;
  for (int k = 0; k < 1000; ++k) {  // 10 s in steps of 0.01 s added up (t drifts by ~1e-13)
    if (c.step(t)) ++n;
    t += 0.01;
  }
  EXPECT_EQ(n, 1000);
  SampleClock d(10.0);
  EXPECT_TRUE(d.step(0.0));
  EXPECT_TRUE(d.step(0.55));   // skipped 0.1..0.5: one sample
  EXPECT_FALSE(d.step(0.59));
  EXPECT_TRUE(d.step(0.6));    // grid unchanged: next at 0.6, not 0.65
  EXPECT_EQ(d.samples(), 3u);
}

// Tests the phase offset and that bad rates and backwards time are rejected.
TEST(SensorClock, PhaseAndBadInput) {
  SampleClock c(2.0, 0.25);
  EXPECT_FALSE(c.step(0.0));
  EXPECT_TRUE(c.step(0.25));
  EXPECT_FALSE(c.step(0.5));
  EXPECT_TRUE(c.step(0.75));
  EXPECT_THROW(c.step(0.7), std::invalid_argument);
  EXPECT_THROW(c.step(kNan), std::invalid_argument);
  EXPECT_THROW(SampleClock{0.0}, std::invalid_argument);
  EXPECT_THROW(SampleClock{-1.0}, std::invalid_argument);
  EXPECT_THROW(SampleClock{kInf}, std::invalid_argument);
  EXPECT_THROW(SampleClock(1.0, -0.1), std::invalid_argument);
}

// Feeds values 0, 1, 2, ... at t = 0, 0.1, 0.2, ... and records outputs and validity.
struct FaultRun {
  std::vector<double> t, out;
  std::vector<bool> valid;
  std::vector<sim::FaultFlags> flags;
};
FaultRun run_ramp(const FaultConfig& f, int n, uint64_t seed = 1) {
  FaultInjector inj(f, seed, 1);
  FaultRun r;
  for (int k = 0; k < n; ++k) {
    const double t = 0.1 * k;
    double v = k;
    bool ok = false;
    r.flags.push_back(inj.process(t, &v, &ok));
    r.t.push_back(t);
    r.out.push_back(v);
    r.valid.push_back(ok);
  }
  return r;
}

// Tests that with no faults configured, values pass through unchanged.
TEST(SensorFaults, NoneConfiguredPassesThrough) {
  const FaultRun r = run_ramp(FaultConfig{}, 50);
  for (int k = 0; k < 50; ++k) {
    EXPECT_EQ(r.out[k], k);
    EXPECT_TRUE(r.valid[k]);
    EXPECT_EQ(r.flags[k], sim::kFaultNone);
  }
}

// Tests that a dropout window invalidates exactly the samples with start ≤ t ≤ end and holds the
// previous output.
TEST(SensorFaults, DropoutWindowIsExact) {
  FaultConfig f;
  f.dropout = {{0.5, 0.8}};  // closed window: samples at 0.5, 0.6, 0.7, 0.8
  const FaultRun r = run_ramp(f, 20);
  for (int k = 0; k < 20; ++k) {
    const bool in = k >= 5 && k <= 8;
    EXPECT_EQ(r.valid[k], !in) << "k=" << k;
    EXPECT_EQ((r.flags[k] & sim::kFaultDropout) != 0, in) << "k=" << k;
    EXPECT_EQ(r.out[k], in ? 4.0 : k) << "k=" << k;  // held at the last valid output
  }
}

// Tests that the per-sample dropout probability is respected (binomial, 4σ).
TEST(SensorFaults, DropoutProbability) {
  FaultConfig f;
  f.dropout_probability = 0.2;
  const int n = 20000;
  const FaultRun r = run_ramp(f, n);
  int dropped = 0;
  for (bool v : r.valid) dropped += v ? 0 : 1;
  EXPECT_NEAR(dropped / static_cast<double>(n), 0.2, 4.0 * std::sqrt(0.2 * 0.8 / n));
}

// Tests that a stuck window freezes the output at the last value before it, then releases it.
TEST(SensorFaults, StuckFreezesAtLastValue) {
  FaultConfig f;
  f.stuck = {{1.0, 2.0}};
  const FaultRun r = run_ramp(f, 40);
  for (int k = 0; k < 40; ++k) {
    const bool in = k >= 10 && k <= 20;
    EXPECT_EQ(r.out[k], in ? 9.0 : k) << "k=" << k;
    EXPECT_TRUE(r.valid[k]);
    EXPECT_EQ((r.flags[k] & sim::kFaultStuck) != 0, in);
  }
  // Stuck from the very first sample: frozen at that sample's value.
  FaultConfig g;
  g.stuck = {{0.0, kInf}};
  const FaultRun s = run_ramp(g, 10);
  for (double v : s.out) EXPECT_EQ(v, 0.0);
}

// Tests that the NaN window gives NaN, still flagged valid (the consumer must notice NaN itself).
TEST(SensorFaults, NanWindowYieldsNan) {
  FaultConfig f;
  f.nan = {{0.3, 0.4}};
  const FaultRun r = run_ramp(f, 10);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(std::isnan(r.out[k]), k == 3 || k == 4) << "k=" << k;
    EXPECT_TRUE(r.valid[k]);
  }
}

// Tests the spike rate (binomial, 4σ) and that each spike is exactly ±magnitude with both signs seen.
TEST(SensorFaults, SpikesHaveRateAndMagnitude) {
  FaultConfig f;
  f.spike_probability = 0.05;
  f.spike_magnitude = 1000.0;
  const int n = 20000;
  const FaultRun r = run_ramp(f, n);
  int spikes = 0, up = 0, down = 0;
  for (int k = 0; k < n; ++k) {
    const double d = r.out[k] - k;
    if (r.flags[k] & sim::kFaultSpike) {
      ++spikes;
      EXPECT_EQ(std::fabs(d), 1000.0);
      (d > 0 ? up : down)++;
    } else {
      EXPECT_EQ(d, 0.0);
    }
  }
  EXPECT_NEAR(spikes / static_cast<double>(n), 0.05, 4.0 * std::sqrt(0.05 * 0.95 / n));
  EXPECT_GT(up, spikes / 3);
  EXPECT_GT(down, spikes / 3);
}

// Tests that bias drift adds rate·(t − start) after the start and nothing before.
TEST(SensorFaults, BiasDriftRamps) {
  FaultConfig f;
  f.bias_drift_per_s = 0.5;
  f.bias_drift_start_s = 1.0;
  const FaultRun r = run_ramp(f, 31);
  for (int k = 0; k <= 30; ++k) {
    const double t = 0.1 * k;
    const double expected = k + (t >= 1.0 ? 0.5 * (t - 1.0) : 0.0);
    EXPECT_NEAR(r.out[k], expected, 1e-12) << "k=" << k;
  }
}

// Tests that dropout wins over NaN and stuck, and that several channels are treated together.
TEST(SensorFaults, PrecedenceAndChannels) {
  FaultConfig f;
  f.nan = {{0.2, 0.2}};
  f.dropout = {{0.2, 0.2}};
  FaultInjector inj(f, 3, 2);
  double v[2] = {1.0, 2.0};
  bool ok = false;
  inj.process(0.1, v, &ok);
  EXPECT_TRUE(ok);
  double w[2] = {5.0, 6.0};
  const sim::FaultFlags fl = inj.process(0.2, w, &ok);
  EXPECT_FALSE(ok);
  EXPECT_EQ(fl, sim::kFaultNan | sim::kFaultDropout);
  EXPECT_EQ(w[0], 1.0);
  EXPECT_EQ(w[1], 2.0);
  EXPECT_EQ(sim::fault_flags_string(fl), "dropout|nan");
  EXPECT_EQ(sim::fault_flags_string(sim::kFaultNone), "none");
}

// Tests that the fault stream is deterministic per seed and differs between seeds.
TEST(SensorFaults, SameSeedSameSequence) {
  FaultConfig f;
  f.spike_probability = 0.3;
  f.spike_magnitude = 1.0;
  f.dropout_probability = 0.1;
  const FaultRun a = run_ramp(f, 500, 11), b = run_ramp(f, 500, 11), c = run_ramp(f, 500, 12);
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(a.valid, b.valid);
  EXPECT_NE(a.out, c.out);
}

// Tests that malformed configs are rejected with the field named.
TEST(SensorFaults, BadConfigRejected) {
  FaultConfig f;
  f.dropout = {{2.0, 1.0}};
  try {
    sim::validate(f, "Test");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("faults.dropout"), std::string::npos) << e.what();
  }
  FaultConfig g;
  g.spike_probability = 1.5;
  EXPECT_THROW(sim::validate(g, "Test"), std::invalid_argument);
  FaultConfig h;
  h.spike_magnitude = kNan;
  EXPECT_THROW(sim::validate(h, "Test"), std::invalid_argument);
  FaultConfig k;
  k.stuck = {{kNan, 1.0}};
  EXPECT_THROW(sim::validate(k, "Test"), std::invalid_argument);
  EXPECT_THROW(FaultInjector(FaultConfig{}, 1, 0), std::invalid_argument);
}

// Tests the exact lag step against the analytic solution 1 − e^(−t/τ) and its limits.
TEST(SensorLag, ExactFirstOrderStep) {
  double y = 0.0;
  for (int k = 0; k < 100; ++k) y = sim::first_order_lag_step(y, 1.0, 0.1, 10.0);
  EXPECT_NEAR(y, 1.0 - std::exp(-1.0), 1e-12);
  EXPECT_EQ(sim::first_order_lag_step(0.3, 1.0, 0.0, 5.0), 0.3);
  EXPECT_EQ(sim::first_order_lag_step(0.3, 1.0, 0.1, 0.0), 1.0);
}

}  // namespace
