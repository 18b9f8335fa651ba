#include "sim/vehicle/battery.h"

#include <cmath>

namespace sim {

std::string validate(const BatteryParams& p) {
  if (!std::isfinite(p.capacity_ah) || p.capacity_ah <= 0) return "battery.capacity_ah must be finite and > 0";
  if (!std::isfinite(p.internal_resistance_ohm) || p.internal_resistance_ohm < 0)
    return "battery.internal_resistance_ohm must be finite and >= 0";
  if (!std::isfinite(p.quiescent_current_a) || p.quiescent_current_a < 0)
    return "battery.quiescent_current_a must be finite and >= 0";
  for (int k = 0; k < kOcvPoints; ++k) {
    if (!std::isfinite(p.ocv_v[k]) || p.ocv_v[k] <= 0) return "battery.ocv_v entries must be finite and > 0";
    if (k > 0 && p.ocv_v[k] < p.ocv_v[k - 1]) return "battery.ocv_v must be non-decreasing in SoC";
  }
  return "";
}

double battery_ocv_v(const BatteryParams& p, double soc) {
  if (!(soc > 0.0)) return p.ocv_v[0];  // also catches NaN
  if (soc >= 1.0) return p.ocv_v[kOcvPoints - 1];
  const double x = soc * (kOcvPoints - 1);
  const int k = static_cast<int>(x);
  const double t = x - k;
  return p.ocv_v[k] + t * (p.ocv_v[k + 1] - p.ocv_v[k]);
}

double battery_bus_voltage_v(const BatteryParams& p, double soc, double load_power_w, bool* collapsed) {
  const double r = p.internal_resistance_ohm;
  // Thevenin source seen by the power load: E = V_oc − R I_q behind R.
  const double e = battery_ocv_v(p, soc) - r * p.quiescent_current_a;
  const double disc = e * e - 4.0 * r * load_power_w;
  if (collapsed) *collapsed = disc < 0.0;
  if (disc < 0.0) return 0.5 * e;
  return 0.5 * (e + std::sqrt(disc));
}

double battery_soc_after(const BatteryParams& p, double soc, double current_a, double dt_s) {
  const double next = soc - current_a * dt_s / (3600.0 * p.capacity_ah);
  return next < 0.0 ? 0.0 : (next > 1.0 ? 1.0 : next);
}

}  // namespace sim
