// Tests of sim/sensor_gas: the MQ power-law curve, divider, ADC, lag, warm-up, noise, faults, and the
// electrochemical O2 cell.
#include "sim/sensors/sensor_gas.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

double std_of(const std::vector<double>& v) {
  double m = 0, s = 0;
  for (double x : v) m += x;
  m /= v.size();
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

// Tests the datasheet power law at hand-computed points and the clean-air cap.
TEST(SensorGas, PowerLawCurve) {
  const sim::MqParams p = sim::mq4_methane_params();
  EXPECT_NEAR(sim::mq_resistance_ratio(p, 1000.0), 1.0, 1e-12);                  // R0 is defined at 1000 ppm
  EXPECT_NEAR(sim::mq_resistance_ratio(p, 10000.0), std::pow(10.0, -0.36), 1e-12);  // a decade up: ×10^−b
  EXPECT_NEAR(sim::mq_resistance_ratio(p, 200.0), std::pow(5.0, 0.36), 1e-12);
  EXPECT_EQ(sim::mq_resistance_ratio(p, 0.0), 4.4);
  EXPECT_EQ(sim::mq_resistance_ratio(p, 1e-3), 4.4);  // the law would exceed clean air: capped
  const sim::MqParams co = sim::mq7_co_params();
  EXPECT_NEAR(sim::mq_resistance_ratio(co, 100.0), 1.0, 1e-12);
  const sim::MqParams h2s = sim::mq136_h2s_params();
  EXPECT_NEAR(sim::mq_resistance_ratio(h2s, 10.0), 1.0, 1e-12);
}

// Tests the load-resistor divider against a hand calculation and the inverse the firmware uses.
TEST(SensorGas, DividerAndInverse) {
  const sim::MqParams p = sim::mq4_methane_params();  // R0 20 kΩ, RL 10 kΩ, 5 V
  EXPECT_NEAR(sim::mq_voltage(p, 1000.0), 5.0 * 10.0 / 30.0, 1e-12);
  EXPECT_NEAR(sim::mq_voltage(p, 0.0), 5.0 * 10.0 / (10.0 + 88.0), 1e-12);  // clean air: Rs = 4.4 · 20 kΩ
  for (double c : {50.0, 300.0, 1000.0, 5000.0, 20000.0}) {
    EXPECT_NEAR(sim::mq_concentration_from_voltage(p, sim::mq_voltage(p, c)), c, 1e-9 * c) << c;
  }
  EXPECT_EQ(sim::mq_concentration_from_voltage(p, sim::mq_voltage(p, 0.0)), 0.0);
  // Below the clean-air floor, (4.4/A)^(−1/b) = 16.3 ppm, the curve is capped: 5 ppm reads as 0.
  EXPECT_NEAR(std::pow(4.4 / p.curve_a, -1.0 / p.curve_b), 16.3, 0.1);
  EXPECT_EQ(sim::mq_concentration_from_voltage(p, sim::mq_voltage(p, 5.0)), 0.0);
  EXPECT_EQ(sim::mq_concentration_from_voltage(p, -1.0), 0.0);
  EXPECT_TRUE(std::isinf(sim::mq_concentration_from_voltage(p, 5.0)));
}

// Tests the ATmega328P ADC transfer function floor(V·1024/Vref) with its limits.
TEST(SensorGas, AdcCount) {
  EXPECT_EQ(sim::adc_count(2.5, 5.0, 10), 512);
  EXPECT_EQ(sim::adc_count(5.0, 5.0, 10), 1023);
  EXPECT_EQ(sim::adc_count(7.0, 5.0, 10), 1023);
  EXPECT_EQ(sim::adc_count(0.0, 5.0, 10), 0);
  EXPECT_EQ(sim::adc_count(-0.3, 5.0, 10), 0);
  EXPECT_EQ(sim::adc_count(std::nan(""), 5.0, 10), 0);
  EXPECT_EQ(sim::adc_count(1.0, 5.0, 10), 204);  // 204.8
  EXPECT_EQ(sim::adc_count(1.0, 5.0, 12), 819);  // 819.2
  EXPECT_THROW(sim::adc_count(1.0, 5.0, 0), std::invalid_argument);
}

// Tests the step response: after a concentration step the ppm recovered from the output voltage is
// 63.2 % of the step after one rise time constant, and the fall uses the fall time constant.
TEST(SensorGas, StepResponseReaches63PercentAtTau) {
  sim::MqParams p = sim::mq4_methane_params();
  p.noise_std_v = 0.0;
  p.tau_rise_s = 20.0;
  p.tau_fall_s = 40.0;
  p.warmup_s = 0.0;
  sim::MqGasSensor s(p, 1, 1);
  const double dt = 0.01;
  double at_tau = -1.0, at_fall = -1.0;
  for (int k = 0; k <= 20000; ++k) {  // gas 1000 ppm on at t = 10 s, off at t = 110 s
    const double t = k * dt;
    const double c = (t >= 10.0 - 1e-9 && t < 110.0 - 1e-9) ? 1000.0 : 0.0;
    s.step(t, {c});
    if (k == 3000) at_tau = sim::mq_concentration_from_voltage(p, s.reading().voltage_v);  // t = 30 s
    if (k == 15000) at_fall = s.lagged_ppm();                                              // t = 150 s
  }
  // The step is seen from t = 10 s on (the input over (t_prev, t] is the value given at t).
  const double expected = 1000.0 * (1.0 - std::exp(-(30.0 - 9.99) / 20.0));
  EXPECT_NEAR(at_tau, expected, 1e-6 * 1000.0);
  EXPECT_NEAR(at_tau / 1000.0, 0.632, 0.01);
  // On over (9.99, 109.99] (100 s), then off: decays from the peak with the fall time constant.
  const double peak = 1000.0 * (1.0 - std::exp(-100.0 / 20.0));
  EXPECT_NEAR(at_fall, peak * std::exp(-(150.0 - 109.99) / 40.0), 1e-6 * 1000.0);
}

// Tests warm-up: readings are invalid until warmup_s after power-on, then valid.
TEST(SensorGas, WarmUpInvalidatesReadings) {
  sim::MqParams p = sim::mq7_co_params();
  p.warmup_s = 30.0;
  p.power_on_s = 5.0;
  sim::MqGasSensor s(p, 2, 1);
  for (int k = 0; k <= 600; ++k) {
    const double t = 0.1 * k;
    if (s.step(t, {50.0})) {
      EXPECT_EQ(s.reading().valid, t >= 35.0 - 1e-9) << "t=" << t;
    }
  }
}

// Tests that the output noise std is the configured one (within 10 %) in clean air, and that the ADC
// count follows the voltage.
TEST(SensorGas, VoltageNoiseStd) {
  sim::MqParams p = sim::mq4_methane_params();
  p.noise_std_v = 0.02;
  sim::MqGasSensor s(p, 3, 1);
  std::vector<double> v;
  for (int k = 0; v.size() < 5000; ++k) {
    if (s.step(k * 0.1, {0.0})) {
      v.push_back(s.reading().voltage_v);
      EXPECT_EQ(s.reading().adc, sim::adc_count(s.reading().voltage_v, 5.0, 10));
    }
  }
  EXPECT_NEAR(std_of(v), 0.02, 0.002);
}

// Tests faults on the MQ output: NaN → NaN volts and count 0; stuck → frozen voltage.
TEST(SensorGas, Faults) {
  sim::MqParams p = sim::mq4_methane_params();
  p.rate_hz = 1.0;
  p.warmup_s = 0.0;
  p.faults.nan = {{2.0, 2.0}};
  p.faults.stuck = {{4.0, 6.0}};
  sim::MqGasSensor s(p, 4, 1);
  std::vector<double> v;
  for (int k = 0; k <= 8; ++k) {
    s.step(k, {100.0 * k});
    v.push_back(s.reading().voltage_v);
    if (k == 2) {
      EXPECT_EQ(s.reading().adc, 0);
    }
  }
  EXPECT_TRUE(std::isnan(v[2]));
  EXPECT_EQ(v[4], v[3]);
  EXPECT_EQ(v[6], v[3]);
  EXPECT_NE(v[7], v[3]);
}

// Tests determinism of the MQ noise: same seed → same sequence; other seed → different.
TEST(SensorGas, SeedDeterminism) {
  auto run = [](uint64_t seed) {
    sim::MqGasSensor s(sim::mq4_methane_params(), seed, 5);
    std::vector<double> out;
    for (int k = 0; k < 200; ++k) {
      if (s.step(k * 0.1, {500.0})) out.push_back(s.reading().voltage_v);
    }
    return out;
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}

// Tests that bad MQ parameters are rejected.
TEST(SensorGas, BadParamsRejected) {
  sim::MqParams p;
  p.curve_b = 0.0;
  EXPECT_THROW(sim::MqGasSensor(p, 1, 1), std::invalid_argument);
  p = sim::MqParams{};
  p.adc_bits = 0;
  EXPECT_THROW(sim::MqGasSensor(p, 1, 1), std::invalid_argument);
  p = sim::MqParams{};
  p.tau_rise_s = -1.0;
  EXPECT_THROW(sim::MqGasSensor(p, 1, 1), std::invalid_argument);
}

// Tests the O2 cell: 63.2 % of a step at one time constant, noise std within 10 %, clipping and
// resolution.
TEST(SensorO2, LagNoiseClipResolution) {
  sim::O2Params p;
  p.noise_std_pct = 0.0;
  p.resolution_pct = 0.0;
  p.tau_s = 6.5;
  sim::O2Sensor s(p, 1, 1);
  s.step(0.0, {20.9});  // starts equilibrated
  EXPECT_NEAR(s.reading().oxygen_vol_pct, 20.9, 1e-12);
  for (int k = 1; k <= 650; ++k) s.step(0.01 * k, {15.0});  // step to 15 % at t = 0+
  EXPECT_NEAR(s.lagged_pct(), 15.0 + 5.9 * std::exp(-1.0), 1e-9);

  sim::O2Params q;
  q.noise_std_pct = 0.1;
  q.resolution_pct = 0.0;
  sim::O2Sensor n(q, 2, 1);
  std::vector<double> v;
  for (int k = 0; k < 5000; ++k) {
    n.step(k, {20.9});
    v.push_back(n.reading().oxygen_vol_pct);
  }
  EXPECT_NEAR(std_of(v), 0.1, 0.01);

  sim::O2Params r;
  r.noise_std_pct = 0.0;
  r.max_pct = 25.0;
  sim::O2Sensor c(r, 3, 1);
  c.step(0.0, {40.0});
  EXPECT_NEAR(c.reading().oxygen_vol_pct, 25.0, 1e-9);
  sim::O2Sensor d(r, 3, 1);
  d.step(0.0, {20.9449});
  EXPECT_NEAR(d.reading().oxygen_vol_pct, 20.94, 1e-9);  // 0.01 % resolution
  d.step(1.0, {std::nan("")});
  EXPECT_TRUE(std::isnan(d.reading().oxygen_vol_pct));
  d.step(2.0, {20.9449});
  EXPECT_NEAR(d.reading().oxygen_vol_pct, 20.94, 1e-9);  // the lag state survived the NaN
}

}  // namespace
