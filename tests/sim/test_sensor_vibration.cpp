// Tests of sim/sensor_vibration: ring buffer, window sums, RMS/peak of |f| − g, and STA/LTA.
#include "sim/sensor_vibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "sim/sensor_common.h"

namespace {

using Eigen::Vector3d;
constexpr double kG = 9.80665;
constexpr double kTwoPi = 6.283185307179586476925;

// Tests FIFO order, eviction once full, and bounds checking.
TEST(SensorVibration, RingBufferFifo) {
  sim::RingBuffer b(3);
  bool ev = true;
  b.push(1.0, &ev);
  EXPECT_FALSE(ev);
  b.push(2.0);
  b.push(3.0);
  EXPECT_TRUE(b.full());
  EXPECT_EQ(b.push(4.0, &ev), 1.0);
  EXPECT_TRUE(ev);
  EXPECT_EQ(b.at(0), 2.0);
  EXPECT_EQ(b.at(2), 4.0);
  EXPECT_THROW(b.at(3), std::out_of_range);
  EXPECT_THROW(sim::RingBuffer(0), std::invalid_argument);
  b.clear();
  EXPECT_EQ(b.size(), 0u);
}

// Tests that the running window sum equals a direct sum of the last N values after many pushes.
TEST(SensorVibration, WindowSumMatchesDirectSum) {
  sim::WindowSum w(7);
  sim::SensorRandom r(1);
  std::vector<double> all;
  for (int i = 0; i < 10005; ++i) {
    const double x = 1e6 * r.uniform() - 5e5;
    all.push_back(x);
    w.push(x);
  }
  double direct = 0.0;
  for (std::size_t i = all.size() - 7; i < all.size(); ++i) direct += all[i];
  EXPECT_NEAR(w.sum(), direct, 1e-6);
}

// Tests RMS and peak for vertical sinusoidal vibration: RMS = A/√2 over whole periods, peak = A.
TEST(SensorVibration, RmsAndPeakOfVerticalSine) {
  sim::VibrationParams p;
  p.window_samples = 100;  // 1 s at 100 Hz = 5 periods of 5 Hz
  sim::VibrationMonitor m(p);
  const double a = 0.8;
  for (int k = 0; k < 300; ++k) {
    const double t = 0.01 * k;
    EXPECT_TRUE(m.push(Vector3d(0.0, 0.0, kG + a * std::sin(kTwoPi * 5.0 * t))));
  }
  EXPECT_TRUE(m.window_full());
  EXPECT_NEAR(m.rms_mps2(), a / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(m.peak_mps2(), a, 1e-9);  // sample at t = 0.05 + 0.2 j hits the crest
  // After the vibration stops, the window empties of it.
  for (int k = 0; k < 100; ++k) m.push(Vector3d(0.0, 0.0, kG));
  EXPECT_NEAR(m.rms_mps2(), 0.0, 1e-9);
  EXPECT_EQ(m.peak_mps2(), 0.0);
}

// Tests that magnitude-minus-gravity sees a lateral shake only at second order: √(g² + A²) − g.
TEST(SensorVibration, LateralShakeIsSecondOrder) {
  sim::VibrationMonitor m(sim::VibrationParams{});
  m.push(Vector3d(1.0, 0.0, kG));
  EXPECT_NEAR(m.peak_mps2(), std::sqrt(kG * kG + 1.0) - kG, 1e-12);  // 0.0508 m/s² for 1 m/s²
  EXPECT_FALSE(m.push(Vector3d(std::nan(""), 0.0, kG)));             // skipped
  EXPECT_EQ(m.samples(), 1u);
  EXPECT_THROW(sim::VibrationMonitor(sim::VibrationParams{0, kG}), std::invalid_argument);
}

// Feeds 100 Hz noise (σ) with an optional burst and returns the first trigger time (−1 if none).
double first_trigger(sim::StaLtaTrigger& tr, double seconds, double sigma, double burst_start, double burst_len,
                     double burst_amp, uint64_t seed, double* release_s = nullptr) {
  sim::SensorRandom r(seed);
  double first = -1.0;
  bool was_on = false;
  for (int k = 0; k < static_cast<int>(seconds * 100.0); ++k) {
    const double t = 0.01 * k;
    double x = r.gaussian(sigma);
    if (t >= burst_start && t < burst_start + burst_len) x += burst_amp * std::sin(kTwoPi * 8.0 * t);
    const bool on = tr.push(x);
    if (on && first < 0) first = t;
    if (was_on && !on && release_s != nullptr && *release_s < 0) *release_s = t;
    was_on = on;
  }
  return first;
}

// Tests that STA/LTA triggers on a synthetic quake inside the event window, and releases after it.
TEST(SensorStaLta, TriggersOnSyntheticEvent) {
  sim::StaLtaTrigger tr(sim::StaLtaParams{});  // 0.5 s / 10 s, on 4, off 1.5
  double release = -1.0;
  const double t_on = first_trigger(tr, 120.0, 0.02, 60.0, 3.0, 0.5, 3, &release);
  EXPECT_GE(t_on, 60.0);
  EXPECT_LT(t_on, 60.5);  // within the short window of the onset
  EXPECT_EQ(tr.events(), 1u);
  EXPECT_GT(release, 63.0);
  EXPECT_LT(release, 80.0);
  EXPECT_FALSE(tr.triggered());
}

// Tests that STA/LTA stays quiet on 30 minutes of stationary Gaussian noise.
TEST(SensorStaLta, QuietOnNoise) {
  sim::StaLtaTrigger tr(sim::StaLtaParams{});
  EXPECT_LT(first_trigger(tr, 1800.0, 0.02, 0.0, 0.0, 0.0, 4), 0.0);
  EXPECT_EQ(tr.events(), 0u);
  EXPECT_GT(tr.ratio(), 0.3);  // the ratio is alive (≈ 1), not stuck at 0
  EXPECT_LT(tr.ratio(), 3.0);
}

// Tests that the trigger is silent until the long window is full, then uses sample counts from seconds.
TEST(SensorStaLta, WaitsForLongWindow) {
  sim::StaLtaParams p;
  p.sample_rate_hz = 10.0;
  p.sta_window_s = 1.0;
  p.lta_window_s = 5.0;
  sim::StaLtaTrigger tr(p);
  EXPECT_EQ(tr.sta_samples(), 10u);
  EXPECT_EQ(tr.lta_samples(), 50u);
  // 40 samples of 1 then 10 samples of 10: nothing happens until the 50th sample fills the LTA.
  for (int k = 0; k < 49; ++k) {
    EXPECT_FALSE(tr.push(k < 40 ? 1.0 : 10.0));
    EXPECT_EQ(tr.ratio(), 0.0);
  }
  // On energy x²: STA = 10·100/10 = 100, LTA = (40·1 + 10·100)/50 = 20.8, ratio 4.81 ≥ 4. (On |x| it
  // would be 10 / 2.8 = 3.57: no trigger.)
  EXPECT_TRUE(tr.push(10.0));
  EXPECT_NEAR(tr.ratio(), 100.0 / 20.8, 1e-9);
  EXPECT_TRUE(tr.rising_edge());
}

// Tests that inconsistent parameters are rejected.
TEST(SensorStaLta, BadParamsRejected) {
  sim::StaLtaParams p;
  p.lta_window_s = 0.2;  // shorter than STA
  EXPECT_THROW(sim::StaLtaTrigger{p}, std::invalid_argument);
  p = sim::StaLtaParams{};
  p.on_ratio = 1.0;  // below off
  EXPECT_THROW(sim::StaLtaTrigger{p}, std::invalid_argument);
  p = sim::StaLtaParams{};
  p.sta_window_s = 0.001;  // rounds to 0 samples at 100 Hz
  EXPECT_THROW(sim::StaLtaTrigger{p}, std::invalid_argument);
}

}  // namespace
