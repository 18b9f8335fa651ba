// The companion's gas pipeline (survey/gas.h) against the simulator's MQ-4 model (sim/sensors/sensor_gas.h): the
// sensor's voltage, quantised by the ADC as the firmware reads it, becomes a concentration whose peak is placed
// where the rover met the gas, not a response time later.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sim/sensors/sensor_gas.h"
#include "survey/gas.h"

namespace {

TEST(GasPipelineOnTheSimulatedMq4, CalibratesR0AndPlacesThePeak) {
  sim::MqParams sp = sim::mq4_methane_params();
  sp.r0_ohm = 26000.0;  // this part's own R0, unknown to the companion until calibrated
  sim::MqGasSensor sensor(sp, 42, 1);
  const survey::MqCurve curve = survey::mq4_methane_curve();
  survey::MqR0Calibration cal(curve);
  const double dt = 0.001;
  const double vref = sp.adc_ref_v;
  double t = 0.0;
  // Warm up, then 30 s in clean air for R0.
  for (; t < sp.warmup_s + 30.0; t += dt) {
    if (sensor.step(t, sim::GasTruth{1.9}) && sensor.reading().valid && t > sp.warmup_s)
      cal.add(sensor.reading().adc * vref / 1024.0);
  }
  ASSERT_GT(cal.samples(), 250);
  EXPECT_NEAR(cal.r0_ohm(), 26000.0, 0.03 * 26000.0);
  survey::MqChannel ch(curve, cal.r0_ohm(), 1.5);
  // The rover passes a methane pocket: 2000 ppm peak at t_peak, ±5 s wide.
  const double t_peak = t + 60.0;
  double best_raw = 0, t_raw = 0, best_est = 0, t_est = 0;
  for (; t < t_peak + 120.0; t += dt) {
    const double c = 1.9 + 2000.0 * std::exp(-0.5 * std::pow((t - t_peak) / 5.0, 2));
    if (!sensor.step(t, sim::GasTruth{c}) || !sensor.reading().valid) continue;
    const double e = ch.add(t, sensor.reading().adc * vref / 1024.0);
    if (ch.raw_ppm() > best_raw) best_raw = ch.raw_ppm(), t_raw = t;
    if (e > best_est) best_est = e, t_est = t;
  }
  const double delay = 2.0 * 1.5;
  std::printf("R0 %.0f ohm; raw peak %.0f ppm %.2f s late; compensated %.0f ppm %.2f s late (delay %.1f s)\n", cal.r0_ohm(),
              best_raw, t_raw - t_peak, best_est, t_est - t_peak, delay);
  EXPECT_GT(t_raw - t_peak, 5.0);
  EXPECT_NEAR(t_est - delay - t_peak, 0.0, 1.5);
  EXPECT_NEAR(best_est, 2000.0, 0.3 * 2000.0);
  EXPECT_LT(best_raw, 0.6 * 2000.0);
}

}  // namespace
