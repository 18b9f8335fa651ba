#include "survey/gas.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using survey::LagCompensator;
using survey::MqCurve;

// The board's output voltage for a concentration, written from the datasheet curve independently of gas.cpp.
double voltage_for(const MqCurve& c, double r0_ohm, double ppm) {
  const double ratio = std::min(c.curve_a * std::pow(ppm, -c.curve_b), c.clean_air_ratio);
  return c.supply_v * c.load_ohm / (c.load_ohm + r0_ohm * ratio);
}

TEST(MqCurve, ConcentrationFromVoltageInvertsTheDatasheetCurve) {
  for (const MqCurve& c : {survey::mq4_methane_curve(), survey::mq7_co_curve()}) {
    for (double ppm : {50.0, 200.0, 1000.0, 5000.0}) {
      const double v = voltage_for(c, 20000.0, ppm);
      const double rs = survey::mq_rs_ohm(c, v);
      EXPECT_NEAR(survey::mq_ppm_from_ratio(c, rs / 20000.0), ppm, 1e-6 * ppm) << c.gas << " " << ppm;
    }
  }
}

TEST(MqCurve, CleanAirAndRailsAreNotConcentrations) {
  const MqCurve c = survey::mq4_methane_curve();
  EXPECT_EQ(survey::mq_ppm_from_ratio(c, c.clean_air_ratio), 0.0);
  EXPECT_EQ(survey::mq_ppm_from_ratio(c, 10.0), 0.0);
  EXPECT_TRUE(std::isinf(survey::mq_ppm_from_ratio(c, 0.0)));
  EXPECT_TRUE(std::isinf(survey::mq_rs_ohm(c, 0.0)));
  EXPECT_EQ(survey::mq_rs_ohm(c, c.supply_v), 0.0);
  EXPECT_TRUE(std::isnan(survey::mq_rs_ohm(c, NAN)));
  // MQ-4: 1000 ppm · 4.4^(−1/0.36) ≈ 16.3 ppm is the smallest concentration above clean air.
  EXPECT_NEAR(survey::mq_detection_floor_ppm(c), 1000.0 * std::pow(4.4, -1.0 / 0.36), 1e-9);
}

TEST(MqCurve, CheckNamesTheBadField) {
  MqCurve c = survey::mq4_methane_curve();
  EXPECT_EQ(survey::check(c), "");
  c.load_ohm = NAN;
  EXPECT_NE(survey::check(c).find("load_ohm"), std::string::npos);
  c = survey::mq4_methane_curve();
  c.tau_rise_s = -1;
  EXPECT_NE(survey::check(c).find("tau_rise_s"), std::string::npos);
}

TEST(MqR0Calibration, CleanAirReadingsGiveR0) {
  const MqCurve c = survey::mq4_methane_curve();
  const double r0_true = 23500.0;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.005);
  survey::MqR0Calibration cal(c);
  EXPECT_TRUE(std::isnan(cal.r0_ohm()));
  for (int i = 0; i < 600; ++i) cal.add(voltage_for(c, r0_true, 0.0) + noise(rng));
  cal.add(NAN);
  cal.add(0.0);
  EXPECT_EQ(cal.samples(), 600);
  EXPECT_EQ(cal.rejected(), 2);
  EXPECT_NEAR(cal.r0_ohm(), r0_true, 0.005 * r0_true);
  EXPECT_GT(cal.r0_relative_error(), 0.0);
  EXPECT_LT(cal.r0_relative_error(), 0.002);
}

// The sensor's response: first order, exact for inputs held over a step, τ by direction.
struct LaggedSensor {
  double tau_rise_s, tau_fall_s, y = 0.0;
  double step(double c, double dt) {
    const double tau = c >= y ? tau_rise_s : tau_fall_s;
    y += (1.0 - std::exp(-dt / tau)) * (c - y);
    return y;
  }
};

double time_to_fraction(const std::vector<double>& t, const std::vector<double>& v, double level) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] >= level) return t[i];
  return INFINITY;
}

TEST(LagCompensator, StepReachesNinetyPercentWithinFourSmoothingTimes) {
  const double dt = 0.1, smoothing = 2.0;
  LaggedSensor s{20.0, 30.0};
  LagCompensator comp(20.0, 30.0, smoothing);
  std::vector<double> t, raw, est;
  double peak = 0.0;
  for (int i = 0; i <= 1200; ++i) {
    const double ti = i * dt;
    const double c = ti >= 10.0 ? 1000.0 : 0.0;
    t.push_back(ti);
    raw.push_back(s.step(c, dt));
    est.push_back(comp.add(ti, raw.back()));
    peak = std::max(peak, est.back());
  }
  const double raw_t90 = time_to_fraction(t, raw, 900.0) - 10.0;
  const double est_t90 = time_to_fraction(t, est, 900.0) - 10.0;
  // One lag of 20 s: 20·ln 10 = 46 s. Two lags of 2 s: 3.89·2 = 7.8 s, plus the sampling.
  EXPECT_NEAR(raw_t90, 46.05, 0.2);
  EXPECT_LT(est_t90, 4.2 * smoothing);
  EXPECT_LT(peak, 1050.0);  // no ringing on a step
  EXPECT_NEAR(est.back(), 1000.0, 1.0);
}

TEST(LagCompensator, PlacesAPassingPeakAtItsDelayNotTheSensorsLag) {
  const double dt = 0.1;
  LaggedSensor s{20.0, 30.0};
  LagCompensator comp(20.0, 30.0, 1.5);
  double t_raw = 0, v_raw = 0, t_est = 0, v_est = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double ti = i * dt;
    // The rover drives past a source: the concentration rises and falls over ~10 s around t = 60 s.
    const double c = 800.0 * std::exp(-0.5 * std::pow((ti - 60.0) / 4.0, 2));
    const double y = s.step(c, dt);
    const double e = comp.add(ti, y);
    if (y > v_raw) v_raw = y, t_raw = ti;
    if (e > v_est) v_est = e, t_est = ti;
  }
  EXPECT_GT(t_raw - 60.0, 5.0);                      // uncompensated: the peak comes too late
  EXPECT_NEAR(t_est - 60.0, comp.delay_s(), 1.0);    // compensated: 2·T late, which the caller subtracts
  EXPECT_LT(v_raw, 0.5 * 800.0);                     // and the raw peak is far too low
  EXPECT_NEAR(v_est, 800.0, 0.2 * 800.0);
}

TEST(LagCompensator, NoiseGainIsBounded) {
  const double dt = 0.1, T = 2.0, tau = 20.0, sigma = 10.0;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  LagCompensator comp(tau, tau, T);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int i = 0; i < 20000; ++i) {
    const double e = comp.add(i * dt, 500.0 + noise(rng));
    if (i < 200) continue;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  const double sd = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  const double predicted = (tau / T) * std::sqrt(dt / (2 * T)) * sigma;  // 1.58 σ
  EXPECT_LT(sd, 1.3 * predicted);
  EXPECT_GT(sd, 0.5 * predicted);
}

TEST(LagCompensator, RejectsBadConstantsAndIgnoresBadSamples) {
  EXPECT_THROW(LagCompensator(20, 30, 0), std::invalid_argument);
  EXPECT_THROW(LagCompensator(NAN, 30, 1), std::invalid_argument);
  EXPECT_THROW(LagCompensator(20, -1, 1), std::invalid_argument);
  LagCompensator c(20, 30, 1);
  c.add(1.0, 100.0);
  EXPECT_EQ(c.add(2.0, NAN), 100.0);
  EXPECT_EQ(c.add(0.5, 5000.0), 100.0);  // time going backwards
  EXPECT_EQ(c.add(1.0, 5000.0), 100.0);  // the same time again
  EXPECT_EQ(c.value(), 100.0);
}

TEST(MqChannel, CountsRailVoltagesAsInvalid) {
  const MqCurve curve = survey::mq4_methane_curve();
  survey::MqChannel ch(curve, 20000.0, 1.0);
  ch.add(0.0, voltage_for(curve, 20000.0, 500.0));
  EXPECT_NEAR(ch.raw_ppm(), 500.0, 1e-6);
  ch.add(0.1, curve.supply_v);
  ch.add(0.2, NAN);
  EXPECT_EQ(ch.invalid_samples(), 2);
  EXPECT_THROW(survey::MqChannel(curve, 0.0, 1.0), std::invalid_argument);
}

}  // namespace

namespace {

// Tests that correcting R0 rescales what the channel gives as a channel built with the new R0 would
// (the raw value at once, the compensated one too once the filter has settled), by (R0'/R0)^(1/b).
TEST(MqChannel, CorrectingR0RescalesTheReadings) {
  const survey::MqCurve c = survey::mq4_methane_curve();
  survey::MqChannel a(c, 9000.0, 1.5), b(c, 20000.0, 1.5);
  const double v = 1.2;  // some methane
  for (int i = 0; i < 200; ++i) a.add(0.1 * i, v), b.add(0.1 * i, v);
  const double f = a.set_r0_ohm(20000.0);
  EXPECT_NEAR(f, std::pow(20000.0 / 9000.0, 1.0 / c.curve_b), 1e-9);
  EXPECT_NEAR(a.raw_ppm(), b.raw_ppm(), 1e-6 * b.raw_ppm());
  EXPECT_NEAR(a.compensated_ppm(), b.compensated_ppm(), 1e-3 * b.compensated_ppm());
  a.add(20.0, v), b.add(20.0, v);
  EXPECT_NEAR(a.compensated_ppm(), b.compensated_ppm(), 1e-3 * b.compensated_ppm());
  EXPECT_THROW(a.set_r0_ohm(0.0), std::invalid_argument);
  EXPECT_THROW(a.set_r0_ohm(NAN), std::invalid_argument);
}

}  // namespace
