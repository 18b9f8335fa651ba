// Tests of sim/sensor_range: the VL53L0X model (noise, statuses, timing), the stepper with its index
// magnet, and the §4.13 scanning loop.
#include "sim/sensors/sensor_range.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kPi = 3.141592653589793238463;

// Tests the documented noise curve: 3 mm at 0, 5 % of 2 m = 100 mm at max, quadratic in between.
TEST(SensorVl53l0x, SigmaCurve) {
  const sim::Vl53l0xParams p;
  EXPECT_DOUBLE_EQ(sim::vl53l0x_sigma_m(p, 0.0), 0.003);
  EXPECT_DOUBLE_EQ(sim::vl53l0x_sigma_m(p, 2.0), 0.1);
  EXPECT_DOUBLE_EQ(sim::vl53l0x_sigma_m(p, 1.0), 0.003 + 0.097 * 0.25);
  EXPECT_DOUBLE_EQ(sim::vl53l0x_sigma_m(p, 5.0), 0.1);  // clamped
  EXPECT_LT(sim::vl53l0x_sigma_m(p, 0.2), sim::vl53l0x_sigma_m(p, 0.4));
}

// Tests the status rules: valid within range, 3 below the minimum, 4 beyond range or with no target,
// 5 for NaN; and the millimetre rounding.
TEST(SensorVl53l0x, StatusRules) {
  const sim::Vl53l0xParams p;
  const sim::RangeReading ok = sim::vl53l0x_result(p, 1.2344);
  EXPECT_EQ(ok.status, sim::RangeStatus::kValid);
  EXPECT_EQ(ok.range_mm, 1234);
  EXPECT_EQ(sim::vl53l0x_result(p, 2.0).status, sim::RangeStatus::kValid);
  const sim::RangeReading far = sim::vl53l0x_result(p, 2.001);
  EXPECT_EQ(far.status, sim::RangeStatus::kPhaseFail);
  EXPECT_EQ(far.range_mm, sim::kVl53l0xOutOfRangeMm);
  EXPECT_EQ(sim::vl53l0x_result(p, kInf).status, sim::RangeStatus::kPhaseFail);
  const sim::RangeReading near = sim::vl53l0x_result(p, 0.01);
  EXPECT_EQ(near.status, sim::RangeStatus::kMinRangeFail);
  EXPECT_EQ(near.range_mm, 30);
  EXPECT_EQ(sim::vl53l0x_result(p, std::nan("")).status, sim::RangeStatus::kHardwareFail);
}

// Tests the sensor end to end: status 4 beyond 2 m and with nothing hit, valid readings within range.
TEST(SensorVl53l0x, OutOfRangeAndValid) {
  sim::Vl53l0x s(sim::Vl53l0xParams{}, 1, 1);
  double t = 0.0;
  auto next = [&](double d) {
    while (!s.step(t, d)) t += 0.001;
    t += 0.001;
    return s.reading();
  };
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(next(2.5).status, sim::RangeStatus::kPhaseFail);
    EXPECT_EQ(next(kInf).status, sim::RangeStatus::kPhaseFail);
    EXPECT_EQ(next(std::nan("")).status, sim::RangeStatus::kPhaseFail);
    const sim::RangeReading r = next(0.5);
    EXPECT_EQ(r.status, sim::RangeStatus::kValid);
    EXPECT_NEAR(r.range_mm, 500, 5.0 * 1000.0 * sim::vl53l0x_sigma_m(sim::Vl53l0xParams{}, 0.5));
    EXPECT_TRUE(r.valid);
  }
}

// Tests that the range noise std at 1 m is the configured σ(1 m) within 10 % and unbiased.
TEST(SensorVl53l0x, NoiseStdAtOneMetre) {
  sim::Vl53l0x s(sim::Vl53l0xParams{}, 2, 1);
  std::vector<double> d;
  for (int k = 0; d.size() < 5000; ++k) {
    if (s.step(k * 0.001, 1.0)) d.push_back(s.reading().distance_m);
  }
  double m = 0, v = 0;
  for (double x : d) m += x;
  m /= d.size();
  for (double x : d) v += (x - m) * (x - m);
  const double sd = std::sqrt(v / (d.size() - 1));
  const double sigma = 0.003 + 0.097 * 0.25;
  EXPECT_NEAR(sd, sigma, 0.1 * sigma);
  EXPECT_NEAR(m, 1.0, 4.0 * sigma / std::sqrt(5000.0));
}

// Tests that the 33 ms timing budget caps the rate at 1/33 ms even when 100 Hz is requested, and
// that a slower requested rate is kept.
TEST(SensorVl53l0x, TimingBudgetLimitsRate) {
  sim::Vl53l0xParams p;
  p.rate_hz = 100.0;
  sim::Vl53l0x s(p, 3, 1);
  int n = 0;
  for (int k = 0; k <= 10000; ++k) n += s.step(k * 0.001, 1.0) ? 1 : 0;  // 10 s
  EXPECT_EQ(n, 304);  // t = 0, 0.033, ..., 9.999: floor(10 / 0.033) + 1
  EXPECT_DOUBLE_EQ(s.period_s(), 0.033);
  p.rate_hz = 10.0;
  sim::Vl53l0x slow(p, 3, 1);
  n = 0;
  for (int k = 0; k <= 10000; ++k) n += slow.step(k * 0.001, 1.0) ? 1 : 0;
  EXPECT_EQ(n, 101);
}

// Tests faults: NaN → status 5 and NaN distance; dropout → no new result, flagged invalid.
TEST(SensorVl53l0x, Faults) {
  sim::Vl53l0xParams p;
  p.rate_hz = 10.0;
  p.faults.nan = {{0.1, 0.1}};
  p.faults.dropout = {{0.3, 0.3}};
  sim::Vl53l0x s(p, 4, 1);
  ASSERT_TRUE(s.step(0.0, 1.0));
  ASSERT_TRUE(s.step(0.1, 1.0));
  EXPECT_TRUE(std::isnan(s.reading().distance_m));
  EXPECT_EQ(s.reading().status, sim::RangeStatus::kHardwareFail);
  ASSERT_TRUE(s.step(0.2, 1.0));
  const sim::RangeReading before = s.reading();
  ASSERT_TRUE(s.step(0.3, 1.5));
  EXPECT_FALSE(s.reading().valid);
  EXPECT_EQ(s.reading().range_mm, before.range_mm);
  EXPECT_TRUE(s.active_faults() & sim::kFaultDropout);
}

// Tests determinism of the ranger: same seed → same ranges; different seed → different.
TEST(SensorVl53l0x, SeedDeterminism) {
  auto run = [](uint64_t seed) {
    sim::Vl53l0x s(sim::Vl53l0xParams{}, seed, 1);
    std::vector<double> out;
    for (int k = 0; k < 3000; ++k) {
      if (s.step(k * 0.001, 1.5)) out.push_back(s.reading().distance_m);
    }
    return out;
  };
  EXPECT_EQ(run(10), run(10));
  EXPECT_NE(run(10), run(11));
}

// Tests the stepper: 1.8° steps, the index fires exactly once per revolution at the magnet, and
// microstepping divides the step.
TEST(SensorStepper, IndexOncePerRevolution) {
  sim::Stepper st(sim::StepperParams{}, 1);
  EXPECT_NEAR(st.step_angle_rad(), kTwoPi / 200.0, 1e-15);
  std::vector<int64_t> fired_at;
  for (int i = 0; i < 1000; ++i) {
    if (st.step_pulse()) fired_at.push_back(st.position_usteps());
  }
  ASSERT_EQ(fired_at.size(), 5u);
  for (std::size_t j = 0; j < fired_at.size(); ++j) EXPECT_EQ(fired_at[j], 200 * static_cast<int64_t>(j + 1));
  sim::StepperParams p;
  p.microsteps = 16;
  sim::Stepper fine(p, 1);
  int fires = 0;
  for (int i = 0; i < 3200; ++i) fires += fine.step_pulse() ? 1 : 0;
  EXPECT_EQ(fires, 1);
  EXPECT_EQ(fine.position_usteps(), 3200);
  EXPECT_NEAR(fine.rotor_angle_rad(), 0.0, 1e-12);
}

// Tests a misplaced magnet: with the magnet at +10°, the index fires on the step that reaches 10.8°
// (the first whole step at or past it), and the beam yaw follows direction and mount.
TEST(SensorStepper, IndexOffsetAndBeamYaw) {
  sim::StepperParams p;
  p.index_offset_rad = 10.0 * kPi / 180.0;
  p.direction = +1;
  p.mount_yaw_rad = 0.5;
  sim::Stepper st(p, 2);
  int first = -1;
  for (int i = 1; i <= 400 && first < 0; ++i) {
    if (st.step_pulse()) first = i;
  }
  EXPECT_EQ(first, 6);  // 6 × 1.8° = 10.8° ≥ 10°, 5 × 1.8° = 9° < 10°
  EXPECT_NEAR(st.rotor_angle_rad(), 6 * kTwoPi / 200.0, 1e-12);
  EXPECT_NEAR(st.beam_yaw_B_rad(), 0.5 + 6 * kTwoPi / 200.0, 1e-12);
  p.direction = -1;
  sim::Stepper cw(p, 2);
  for (int i = 0; i < 50; ++i) cw.step_pulse();  // a quarter turn clockwise
  EXPECT_NEAR(cw.beam_yaw_B_rad(), 0.5 - kPi / 2.0, 1e-12);
}

// Tests the missed-index fault rate (binomial, 4σ) and missed steps (the rotor falls behind).
TEST(SensorStepper, MissedIndexAndMissedSteps) {
  sim::StepperParams p;
  p.full_steps_per_rev = 4;  // many revolutions quickly
  p.missed_index_probability = 0.25;
  sim::Stepper st(p, 3);
  int fired = 0, missed = 0;
  for (int i = 0; i < 40000; ++i) {
    fired += st.step_pulse() ? 1 : 0;
    missed += st.last_index_missed() ? 1 : 0;
  }
  EXPECT_EQ(fired + missed, 10000);  // one magnet pass per revolution
  EXPECT_NEAR(missed / 10000.0, 0.25, 4.0 * std::sqrt(0.25 * 0.75 / 10000.0));
  sim::StepperParams q;
  q.missed_step_probability = 0.1;
  sim::Stepper slip(q, 4);
  for (int i = 0; i < 10000; ++i) slip.step_pulse();
  EXPECT_NEAR(slip.position_usteps(), 9000.0, 4.0 * std::sqrt(10000 * 0.1 * 0.9));
}

// Tests the scanning loop: loop period = 2·half-period + budget, one index per 200 loops, the sketch's
// angle one step behind the rotor, status 4 not printed, and the range clipped to maxdist.
TEST(SensorScanner, LoopMatchesTheSketch) {
  sim::ScannerParams p;
  sim::RangeScanner sc(p, 5, 20);
  EXPECT_DOUBLE_EQ(sc.loop_period_s(), 0.035);
  std::vector<sim::ScanSample> samples;
  const double dt = 0.001;
  for (int k = 0; k <= 16000; ++k) {  // 16 s: 457 loops, a bit over two revolutions
    const double t = k * dt;
    // A wall 1.5 m away on the right half-plane (beam yaw < 0), nothing on the left.
    const double d = sc.beam_yaw_B_rad() < 0.0 ? 1.5 : kInf;
    if (sc.step(t, d)) samples.push_back(sc.sample());
  }
  ASSERT_EQ(samples.size(), 457u);  // loops end at 0.035 n ≤ 16 s
  int index = 0;
  for (std::size_t n = 0; n < samples.size(); ++n) {
    const sim::ScanSample& s = samples[n];
    EXPECT_NEAR(s.t_s, 0.035 * (n + 1) - 0.0, 1e-9);
    EXPECT_EQ(s.loop, n);
    if (s.index_fired) {
      ++index;
      EXPECT_EQ((n + 1) % 200, 0u);  // the 200th step of each revolution reaches the magnet
    }
    // Rotor is n + 1 steps from zero; the sketch prints n steps (from start) or steps since reset.
    EXPECT_NEAR(s.rotor_angle_rad, std::fmod((n + 1) * kTwoPi / 200.0, kTwoPi), 1e-9);
    EXPECT_NEAR(s.sketch_angle_rad, (n % 200) * kTwoPi / 200.0, 1e-9) << "n=" << n;
    if (s.beam_yaw_B_rad < 0.0) {
      EXPECT_EQ(s.range.status, sim::RangeStatus::kValid);
      EXPECT_TRUE(s.sketch_prints);
      EXPECT_LE(s.sketch_range_mm, p.maxdist_mm);
    } else {
      EXPECT_EQ(s.range.status, sim::RangeStatus::kPhaseFail);
      EXPECT_FALSE(s.sketch_prints);
    }
  }
  EXPECT_EQ(index, 2);
}

// Tests that the scanner's range is clipped to the sketch's maxdist and that a slow step overhead
// lengthens the loop.
TEST(SensorScanner, MaxdistAndOverhead) {
  sim::ScannerParams p;
  p.maxdist_mm = 1000;
  p.loop_overhead_s = 0.005;
  p.ranger.sigma_at_zero_m = 0.0;
  p.ranger.sigma_fraction_at_max = 0.0;
  sim::RangeScanner sc(p, 6, 21);
  EXPECT_DOUBLE_EQ(sc.loop_period_s(), 0.040);
  int n = 0;
  for (int k = 0; k <= 4000; ++k) {
    if (sc.step(k * 0.001, 1.8)) {
      ++n;
      EXPECT_EQ(sc.sample().range.range_mm, 1800);
      EXPECT_EQ(sc.sample().sketch_range_mm, 1000);
    }
  }
  EXPECT_EQ(n, 100);  // measurements complete at 0.035 + 0.040 j ≤ 4 s → j = 0..99
  EXPECT_THROW(sc.step(1.0, 1.0), std::invalid_argument);
}

}  // namespace
