// Tests of sim/sensor_encoder: counts from angles, quadrature levels, missed counts and faults.
#include "sim/sensors/sensor_encoder.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace {

constexpr double kTwoPi = 6.283185307179586476925;

// Tests counts for known angles, including negative ones and exact count boundaries.
TEST(SensorEncoder, CountsForKnownAngles) {
  const int64_t cpr = 360;
  EXPECT_EQ(sim::encoder_count_from_angle(0.0, cpr), 0);
  EXPECT_EQ(sim::encoder_count_from_angle(kTwoPi, cpr), 360);
  EXPECT_EQ(sim::encoder_count_from_angle(kTwoPi / 4.0, cpr), 90);
  EXPECT_EQ(sim::encoder_count_from_angle(1.5 * kTwoPi / 360.0, cpr), 1);   // 1.5 counts → 1
  EXPECT_EQ(sim::encoder_count_from_angle(-1e-9, cpr), -1);                 // floor, not truncation
  EXPECT_EQ(sim::encoder_count_from_angle(-kTwoPi / 4.0, cpr), -90);
  EXPECT_EQ(sim::encoder_count_from_angle(-1.5 * kTwoPi / 360.0, cpr), -2); // −1.5 counts → −2
  EXPECT_EQ(sim::encoder_count_from_angle(-10.0 * kTwoPi, cpr), -3600);
  EXPECT_EQ(sim::encoder_count_from_angle(1.0, 12), 1);  // 1 rad · 12/2π = 1.91
}

// Tests the wheel-side CPR helper and input checks.
TEST(SensorEncoder, CountsPerRevAndBadInput) {
  EXPECT_EQ(sim::wheel_counts_per_rev(12.0, 30.0), 360);
  EXPECT_EQ(sim::wheel_counts_per_rev(12.0, 9.7), 116);  // 116.4 rounds to 116
  EXPECT_THROW(sim::wheel_counts_per_rev(0.0, 30.0), std::invalid_argument);
  EXPECT_THROW(sim::encoder_count_from_angle(std::nan(""), 360), std::invalid_argument);
  EXPECT_THROW(sim::encoder_count_from_angle(1e30, 360), std::invalid_argument);
  EXPECT_THROW(sim::encoder_count_from_angle(1.0, 0), std::invalid_argument);
  sim::EncoderParams p;
  p.counts_per_rev = 0;
  EXPECT_THROW(sim::WheelEncoder(p, 1, 1), std::invalid_argument);
  sim::WheelEncoder e(sim::EncoderParams{}, 1, 1);
  EXPECT_THROW(e.step(0.0, {std::numeric_limits<double>::infinity()}), std::invalid_argument);
}

// Tests the A/B Gray sequence: known levels, one change per count, and decode back to ±1 both ways.
TEST(SensorEncoder, QuadratureLevelsAndDecode) {
  const sim::QuadratureLevels l0 = sim::quadrature_levels(0), l1 = sim::quadrature_levels(1),
                              l2 = sim::quadrature_levels(2), l3 = sim::quadrature_levels(3),
                              lm1 = sim::quadrature_levels(-1);
  EXPECT_FALSE(l0.a); EXPECT_FALSE(l0.b);
  EXPECT_TRUE(l1.a);  EXPECT_FALSE(l1.b);
  EXPECT_TRUE(l2.a);  EXPECT_TRUE(l2.b);
  EXPECT_FALSE(l3.a); EXPECT_TRUE(l3.b);
  EXPECT_EQ(lm1.a, l3.a); EXPECT_EQ(lm1.b, l3.b);
  // Walk −50..50 and back, decoding every transition: the decoder must reproduce the walk.
  int64_t decoded = -50;
  for (int64_t c = -50; c < 50; ++c) {
    const sim::QuadratureLevels a = sim::quadrature_levels(c), b = sim::quadrature_levels(c + 1);
    EXPECT_EQ((a.a != b.a) + (a.b != b.b), 1) << "c=" << c;  // exactly one level changes
    decoded += sim::quadrature_decode(a, b);
  }
  EXPECT_EQ(decoded, 50);
  for (int64_t c = 50; c > -50; --c) decoded += sim::quadrature_decode(sim::quadrature_levels(c), sim::quadrature_levels(c - 1));
  EXPECT_EQ(decoded, -50);
  EXPECT_EQ(sim::quadrature_decode(l0, l0), 0);
  EXPECT_EQ(sim::quadrature_decode(l0, l2), sim::kQuadratureError);
}

// Tests that a fault-free encoder tracks the true count, with readings at the configured rate.
TEST(SensorEncoder, TracksTrueCountAtRate) {
  sim::EncoderParams p;
  p.rate_hz = 100.0;
  sim::WheelEncoder e(p, 7, 0);
  int samples = 0;
  for (int k = 0; k <= 1000; ++k) {  // 1 s at 1 kHz, wheel at −3 rad/s (reverse)
    const double t = k * 0.001;
    if (e.step(t, {-3.0 * t})) {
      ++samples;
      EXPECT_EQ(e.reading().count, sim::encoder_count_from_angle(-3.0 * t, 360));
      EXPECT_TRUE(e.reading().valid);
    }
  }
  EXPECT_EQ(samples, 101);
  EXPECT_EQ(e.lost_counts(), 0);
}

// Tests that missed edges are lost for good at the configured rate (binomial, 4σ).
TEST(SensorEncoder, MissedCountsFallBehind) {
  sim::EncoderParams p;
  p.missed_count_probability = 0.01;
  sim::WheelEncoder e(p, 3, 1);
  const double omega = 20.0;  // rad/s → 1146 counts/s
  for (int k = 0; k <= 10000; ++k) e.step(k * 0.001, {omega * k * 0.001});
  const double edges = static_cast<double>(e.true_count());
  const double lost = static_cast<double>(e.true_count() - e.reading().count);
  EXPECT_EQ(lost, static_cast<double>(e.lost_counts()));
  EXPECT_NEAR(lost, 0.01 * edges, 4.0 * std::sqrt(edges * 0.01 * 0.99));
  EXPECT_GT(lost, 0.0);
}

// Tests dropout (invalid, edges lost) and stuck (frozen, edges lost) windows on the counter.
TEST(SensorEncoder, DropoutAndStuckLoseEdges) {
  sim::EncoderParams p;
  p.rate_hz = 10.0;
  p.counts_per_rev = 100;
  p.faults.dropout = {{0.95, 1.25}};  // samples at 1.0, 1.1, 1.2
  p.faults.stuck = {{1.95, 2.15}};    // samples at 2.0, 2.1
  sim::WheelEncoder e(p, 5, 2);
  for (int k = 0; k <= 30; ++k) {
    const double t = 0.1 * k;
    // 1 rev/s, a quarter count ahead so that floor() is far from a boundary: the true count is 10 k.
    ASSERT_TRUE(e.step(t, {kTwoPi * (t + 0.0025)}));
    ASSERT_EQ(e.true_count(), 10 * k);
    EXPECT_EQ(e.reading().valid, !(k >= 10 && k <= 12)) << "k=" << k;
    int64_t expected = 10 * k;
    if (k >= 10 && k <= 12) expected = 90;          // frozen at the last count before the dropout
    if (k >= 13 && k <= 19) expected = 10 * k - 30;  // the 30 counts during the dropout are gone
    if (k >= 20 && k <= 21) expected = 160;          // stuck
    if (k >= 22) expected = 10 * k - 50;             // and 20 more lost
    EXPECT_EQ(e.reading().count, expected) << "k=" << k;
  }
  EXPECT_EQ(e.lost_counts(), 50);
}

// Tests that a spike fault adds ±magnitude spurious counts that stay.
TEST(SensorEncoder, SpikesAddSpuriousCounts) {
  sim::EncoderParams p;
  p.rate_hz = 10.0;
  p.faults.spike_probability = 1.0;
  p.faults.spike_magnitude = 3.0;
  sim::WheelEncoder e(p, 9, 3);
  e.step(0.0, {0.0});
  EXPECT_EQ(std::llabs(e.reading().count), 3);
  for (int k = 1; k <= 20; ++k) e.step(0.1 * k, {0.0});
  EXPECT_EQ(std::llabs(e.reading().count) % 3, 0);
  EXPECT_EQ(e.reading().count, -e.lost_counts());
}

// Tests determinism: same seed → same counts; different seed → different missed edges.
TEST(SensorEncoder, SeedDeterminism) {
  auto run = [](uint64_t seed) {
    sim::EncoderParams p;
    p.missed_count_probability = 0.05;
    sim::WheelEncoder e(p, seed, 4);
    std::vector<int64_t> out;
    for (int k = 0; k <= 2000; ++k) {
      if (e.step(k * 0.001, {30.0 * k * 0.001})) out.push_back(e.reading().count);
    }
    return out;
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}

// Tests, for random counts, that one step up or down decodes to +1 or −1 and two steps to an error.
RC_GTEST_PROP(SensorEncoderProp, DecodeInvertsLevels, (int64_t count)) {
  const int64_t c = count / 4;  // keep c ± 2 away from overflow
  RC_ASSERT(sim::quadrature_decode(sim::quadrature_levels(c), sim::quadrature_levels(c + 1)) == 1);
  RC_ASSERT(sim::quadrature_decode(sim::quadrature_levels(c), sim::quadrature_levels(c - 1)) == -1);
  RC_ASSERT(sim::quadrature_decode(sim::quadrature_levels(c), sim::quadrature_levels(c + 2)) == sim::kQuadratureError);
}

// Tests, for random angles, that the count brackets the angle: count ≤ θ·cpr/2π < count + 1.
RC_GTEST_PROP(SensorEncoderProp, CountBracketsAngle, (int32_t milli_rad, uint16_t cpr_raw)) {
  const int64_t cpr = 1 + cpr_raw;
  const double angle = milli_rad * 1e-3;
  const int64_t c = sim::encoder_count_from_angle(angle, cpr);
  const double x = angle * static_cast<double>(cpr) / kTwoPi;
  RC_ASSERT(static_cast<double>(c) <= x);
  RC_ASSERT(x < static_cast<double>(c) + 1.0);
}

}  // namespace
