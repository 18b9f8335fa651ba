#pragma once
/// \file battery.h
/// The traction battery: open-circuit voltage as a function of state of charge (table), a series internal
/// resistance, and a capacity over which the drawn current integrates. The motors draw power through the
/// H-bridges, so the bus voltage V solves V = V_oc(SoC) − R_int · (P / V + I_q), i.e.
///     V = (V_oc − R_int I_q + sqrt((V_oc − R_int I_q)² − 4 R_int P)) / 2,
/// and collapses to half of (V_oc − R_int I_q) when P exceeds the maximum power the cell can deliver.
///
/// The default is a 4-cell LiFePO4 pack ("12 V class", 12.8 V nominal, 6 Ah), an assumption: the paper
/// only says the motors run from an external supply and the driver accepts 3–14 V.
#include <array>
#include <string>

namespace sim {

/// Number of points in the open-circuit-voltage table (SoC 0, 0.1, …, 1).
constexpr int kOcvPoints = 11;

/// Constant battery parameters.
struct BatteryParams {
  double capacity_ah = 6.0;                ///< usable capacity (A·h), > 0
  double internal_resistance_ohm = 0.08;   ///< pack + wiring + fuse series resistance (Ω), ≥ 0
  double quiescent_current_a = 0.2;        ///< electronics (Arduino, sensors, driver logic) (A), ≥ 0
  /// Open-circuit voltage (V) at SoC = 0, 0.1, …, 1.0, non-decreasing. Default: 4 × a LiFePO4 cell's
  /// rested voltage (2.50, 3.00, 3.20, 3.22, 3.25, 3.26, 3.27, 3.30, 3.32, 3.35, 3.40 V).
  std::array<double, kOcvPoints> ocv_v{{10.0, 12.0, 12.8, 12.88, 13.0, 13.04, 13.08, 13.2, 13.28, 13.4, 13.6}};
};

/// "" when valid (finite, positive capacity, non-negative resistance and current, positive
/// non-decreasing table), otherwise a message naming the field.
std::string validate(const BatteryParams& p);

/// Open-circuit voltage at state of charge soc (-), linear between table points; soc is clamped to [0, 1].
double battery_ocv_v(const BatteryParams& p, double soc);

/// Terminal (bus) voltage (V) when the loads other than the quiescent current draw power load_power_w
/// (W; negative = regenerating). Sets *collapsed (if given) when the demanded power exceeds what the
/// source can deliver; the voltage is then the maximum-power point (half the open-circuit value).
double battery_bus_voltage_v(const BatteryParams& p, double soc, double load_power_w, bool* collapsed = nullptr);

/// State of charge after drawing current_a (A, negative charges) for dt_s (s): soc − I dt / (3600 C),
/// clamped to [0, 1].
double battery_soc_after(const BatteryParams& p, double soc, double current_a, double dt_s);

}  // namespace sim
