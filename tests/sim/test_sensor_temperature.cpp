// Tests of sim/sensor_temperature: DS18B20 resolution, raw values, conversion-time rate limit, lag,
// noise, range and faults.
#include "sim/sensors/sensor_temperature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

// Tests LSB and conversion time per resolution against the DS18B20 datasheet table.
TEST(SensorTemperature, ResolutionTable) {
  EXPECT_DOUBLE_EQ(sim::ds18b20_lsb_c(9), 0.5);
  EXPECT_DOUBLE_EQ(sim::ds18b20_lsb_c(12), 0.0625);
  EXPECT_DOUBLE_EQ(sim::ds18b20_conversion_s(9), 0.09375);
  EXPECT_DOUBLE_EQ(sim::ds18b20_conversion_s(12), 0.75);
  EXPECT_THROW(sim::ds18b20_lsb_c(8), std::invalid_argument);
}

// Tests raw scratchpad values against the datasheet's temperature/data table.
TEST(SensorTemperature, RawMatchesDatasheet) {
  EXPECT_EQ(sim::ds18b20_raw(125.0, 12), 0x07D0);
  EXPECT_EQ(sim::ds18b20_raw(85.0, 12), 0x0550);
  EXPECT_EQ(sim::ds18b20_raw(25.0625, 12), 0x0191);
  EXPECT_EQ(sim::ds18b20_raw(10.125, 12), 0x00A2);
  EXPECT_EQ(sim::ds18b20_raw(0.5, 12), 0x0008);
  EXPECT_EQ(sim::ds18b20_raw(0.0, 12), 0x0000);
  EXPECT_EQ(sim::ds18b20_raw(-0.5, 12), static_cast<int16_t>(0xFFF8));
  EXPECT_EQ(sim::ds18b20_raw(-10.125, 12), static_cast<int16_t>(0xFF5E));
  EXPECT_EQ(sim::ds18b20_raw(-25.0625, 12), static_cast<int16_t>(0xFE6F));
  EXPECT_EQ(sim::ds18b20_raw(-55.0, 12), static_cast<int16_t>(0xFC90));
  EXPECT_EQ(sim::ds18b20_raw(200.0, 12), 0x07D0);              // clipped to +125
  EXPECT_EQ(sim::ds18b20_raw(25.3, 9), 408);                   // 25.5 °C at 0.5 °C steps
  EXPECT_EQ(sim::ds18b20_raw(std::nan(""), 12), sim::kDs18b20PowerOnRaw);
  EXPECT_DOUBLE_EQ(sim::ds18b20_celsius(0x0191), 25.0625);
}

// Tests that the conversion time limits the rate: 10 Hz requested at 12 bits gives 1/0.75 s.
TEST(SensorTemperature, ConversionTimeLimitsRate) {
  sim::TemperatureParams p;
  p.rate_hz = 10.0;
  sim::TemperatureProbe s(p, 1, 1);
  EXPECT_DOUBLE_EQ(s.period_s(), 0.75);
  int n = 0;
  for (int k = 0; k <= 1500; ++k) n += s.step(0.01 * k, {20.0}) ? 1 : 0;  // 15 s
  EXPECT_EQ(n, 21);  // 0, 0.75, ..., 15
  p.resolution_bits = 9;
  sim::TemperatureProbe fast(p, 1, 1);
  EXPECT_DOUBLE_EQ(fast.period_s(), 0.1);  // 9 bits: 93.75 ms < 100 ms, so 10 Hz is kept
}

// Tests the lag (63.2 % at τ), quantisation to the LSB, and range clipping.
TEST(SensorTemperature, LagQuantisationRange) {
  sim::TemperatureParams p;
  p.noise_std_c = 0.0;
  p.tau_s = 15.0;
  sim::TemperatureProbe s(p, 2, 1);
  s.step(0.0, {10.0});
  for (int k = 1; k <= 1500; ++k) s.step(0.01 * k, {30.0});  // 15 s = τ, also a sample time (20 × 0.75 s)
  EXPECT_NEAR(s.reading().t_s, 15.0, 1e-9);
  EXPECT_NEAR(s.lagged_c(), 30.0 - 20.0 * std::exp(-1.0), 1e-9);
  EXPECT_NEAR(s.reading().temperature_c, s.lagged_c(), 0.0625 / 2 + 1e-12);
  const double q = s.reading().temperature_c / 0.0625;
  EXPECT_NEAR(q, std::round(q), 1e-9);
  sim::TemperatureParams r = p;
  r.tau_s = 0.0;
  sim::TemperatureProbe hot(r, 3, 1);
  hot.step(0.0, {300.0});
  EXPECT_DOUBLE_EQ(hot.reading().temperature_c, 125.0);
  hot.step(1.0, {-80.0});
  EXPECT_DOUBLE_EQ(hot.reading().temperature_c, -55.0);
}

// Tests that the noise std is the configured one within 10 %.
TEST(SensorTemperature, NoiseStd) {
  sim::TemperatureParams p;
  p.noise_std_c = 0.5;
  sim::TemperatureProbe s(p, 4, 1);
  std::vector<double> v;
  for (int k = 0; v.size() < 5000; ++k) {
    if (s.step(0.75 * k, {21.0})) v.push_back(s.reading().temperature_c);
  }
  double m = 0, var = 0;
  for (double x : v) m += x;
  m /= v.size();
  for (double x : v) var += (x - m) * (x - m);
  EXPECT_NEAR(std::sqrt(var / (v.size() - 1)), 0.5, 0.05);
  EXPECT_NEAR(m, 21.0, 4.0 * 0.5 / std::sqrt(5000.0) + 0.01);
}

// Tests faults: NaN reads NaN with the 85 °C power-on raw value; dropout holds and invalidates.
TEST(SensorTemperature, Faults) {
  sim::TemperatureParams p;
  p.faults.nan = {{1.5, 1.5}};
  p.faults.dropout = {{3.0, 3.0}};
  sim::TemperatureProbe s(p, 5, 1);
  s.step(0.0, {20.0});
  s.step(0.75, {20.0});
  s.step(1.5, {20.0});
  EXPECT_TRUE(std::isnan(s.reading().temperature_c));
  EXPECT_EQ(s.reading().raw, 0x0550);
  EXPECT_TRUE(s.reading().valid);
  s.step(2.25, {20.0});
  const double before = s.reading().temperature_c;
  s.step(3.0, {40.0});
  EXPECT_FALSE(s.reading().valid);
  EXPECT_EQ(s.reading().temperature_c, before);
}

// Tests determinism: same seed → same readings; different seed → different.
TEST(SensorTemperature, SeedDeterminism) {
  auto run = [](uint64_t seed) {
    sim::TemperatureParams p;
    p.noise_std_c = 0.3;
    sim::TemperatureProbe s(p, seed, 1);
    std::vector<double> out;
    for (int k = 0; k < 100; ++k) {
      s.step(0.75 * k, {20.0});
      out.push_back(s.reading().temperature_c);
    }
    return out;
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}

// Tests that bad parameters are rejected.
TEST(SensorTemperature, BadParamsRejected) {
  sim::TemperatureParams p;
  p.resolution_bits = 13;
  EXPECT_THROW(sim::TemperatureProbe(p, 1, 1), std::invalid_argument);
  p = sim::TemperatureParams{};
  p.max_c = 200.0;
  EXPECT_THROW(sim::TemperatureProbe(p, 1, 1), std::invalid_argument);
  p = sim::TemperatureParams{};
  p.min_c = 50.0;
  p.max_c = 40.0;
  EXPECT_THROW(sim::TemperatureProbe(p, 1, 1), std::invalid_argument);
}

}  // namespace
