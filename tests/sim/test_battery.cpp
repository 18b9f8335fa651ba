// Tests of sim/battery: open-circuit voltage table, bus-voltage sag under a power load, SoC integration.
#include "sim/vehicle/battery.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

// Tests that the OCV interpolates the table linearly and clamps outside [0, 1].
TEST(Battery, OcvInterpolatesAndClamps) {
  const sim::BatteryParams p;
  EXPECT_DOUBLE_EQ(sim::battery_ocv_v(p, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(sim::battery_ocv_v(p, 1.0), 13.6);
  EXPECT_DOUBLE_EQ(sim::battery_ocv_v(p, 1.5), 13.6);
  EXPECT_DOUBLE_EQ(sim::battery_ocv_v(p, -0.2), 10.0);
  EXPECT_DOUBLE_EQ(sim::battery_ocv_v(p, NAN), 10.0);
  // Halfway between SoC 0.1 (12.0 V) and 0.2 (12.8 V).
  EXPECT_NEAR(sim::battery_ocv_v(p, 0.15), 12.4, 1e-12);
  EXPECT_NEAR(sim::battery_ocv_v(p, 0.95), 13.5, 1e-12);
}

// Tests that the bus voltage satisfies V = V_oc − R (P/V + I_q) and sags as the power rises.
TEST(Battery, BusVoltageSagsWithLoad) {
  sim::BatteryParams p;
  p.internal_resistance_ohm = 0.1;
  p.quiescent_current_a = 0.5;
  const double soc = 0.6, voc = sim::battery_ocv_v(p, soc);  // 13.08 V
  double last = voc;
  for (double power : {0.0, 50.0, 120.0, 300.0}) {
    bool collapsed = true;
    const double v = sim::battery_bus_voltage_v(p, soc, power, &collapsed);
    EXPECT_FALSE(collapsed);
    const double current = power / v + p.quiescent_current_a;
    EXPECT_NEAR(v, voc - p.internal_resistance_ohm * current, 1e-9) << power;
    EXPECT_LT(v, last + 1e-12);
    last = v;
  }
  // Regenerating raises the bus above the open-circuit voltage.
  EXPECT_GT(sim::battery_bus_voltage_v(p, soc, -100.0), voc);
}

// Tests that a power above the maximum-power point collapses the bus to half the source voltage.
TEST(Battery, OverloadCollapses) {
  sim::BatteryParams p;
  p.internal_resistance_ohm = 0.5;
  p.quiescent_current_a = 0.0;
  const double voc = sim::battery_ocv_v(p, 1.0);  // 13.6 V: P_max = V²/(4R) = 92.48 W
  bool collapsed = false;
  const double v = sim::battery_bus_voltage_v(p, 1.0, 93.0, &collapsed);
  EXPECT_TRUE(collapsed);
  EXPECT_DOUBLE_EQ(v, 0.5 * voc);
  EXPECT_FALSE([&] { bool c = true; sim::battery_bus_voltage_v(p, 1.0, 92.0, &c); return c; }());
}

// Tests that drawing 6 A for 10 minutes from a 6 A·h pack uses 1/6 of its charge, and clamping.
TEST(Battery, SocIntegratesCharge) {
  const sim::BatteryParams p;  // 6 A·h
  double soc = 1.0;
  for (int k = 0; k < 600; ++k) soc = sim::battery_soc_after(p, soc, 6.0, 1.0);
  EXPECT_NEAR(soc, 1.0 - 1.0 / 6.0, 1e-12);
  EXPECT_DOUBLE_EQ(sim::battery_soc_after(p, 0.001, 100.0, 3600.0), 0.0);
  EXPECT_DOUBLE_EQ(sim::battery_soc_after(p, 0.999, -100.0, 3600.0), 1.0);
}

// Tests that validation rejects a decreasing table and a non-positive capacity.
TEST(Battery, ValidationNamesField) {
  sim::BatteryParams p;
  EXPECT_EQ(sim::validate(p), "");
  p.ocv_v[5] = 9.0;
  EXPECT_NE(sim::validate(p).find("non-decreasing"), std::string::npos);
  p = sim::BatteryParams{};
  p.capacity_ah = 0.0;
  EXPECT_NE(sim::validate(p).find("capacity_ah"), std::string::npos);
}

}  // namespace
