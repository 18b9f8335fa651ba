#include "sim/vehicle/bridge_driver.h"

#include <cmath>
#include <stdexcept>

namespace sim {

namespace {
bool finite(double x) { return std::isfinite(x); }
}  // namespace

std::string validate(const BridgeDriverParams& p) {
  if (!finite(p.current_limit_a) || !(p.current_limit_a > 0)) return "driver.current_limit_a must be finite and > 0";
  if (!finite(p.on_resistance_ohm) || p.on_resistance_ohm < 0) return "driver.on_resistance_ohm must be finite and >= 0";
  if (!finite(p.thermal_resistance_c_per_w) || !(p.thermal_resistance_c_per_w > 0))
    return "driver.thermal_resistance_c_per_w must be finite and > 0";
  if (!finite(p.thermal_capacitance_j_per_c) || !(p.thermal_capacitance_j_per_c > 0))
    return "driver.thermal_capacitance_j_per_c must be finite and > 0";
  if (!finite(p.shutdown_c)) return "driver.shutdown_c must be finite";
  if (!finite(p.hysteresis_c) || !(p.hysteresis_c > 0)) return "driver.hysteresis_c must be finite and > 0";
  return "";
}

double open_circuit_voltage_v(const DrivetrainParams& p, double wheel_speed_radps) {
  return double(p.motor.back_emf_vs_per_rad) * double(p.motor.gear_ratio) * wheel_speed_radps;
}

BridgeDriver::BridgeDriver(const BridgeDriverParams& params, const VehicleParams& vehicle, int wheel_a, int wheel_b,
                           double ambient_c, double dt_s)
    : p_(params), drive_(vehicle.drivetrain), disc_{}, rho_(0), wheel_{wheel_a, wheel_b}, junction_c_(ambient_c) {
  const std::string why = validate(params);
  if (!why.empty()) throw std::invalid_argument(why);
  if (wheel_a < 0 || wheel_a > 3 || wheel_b < 0 || wheel_b > 3 || wheel_a == wheel_b)
    throw std::invalid_argument("BridgeDriver: wheels must be two distinct indices 0..3");
  if (!(dt_s > 0) || !finite(dt_s)) throw std::invalid_argument("BridgeDriver: dt_s must be finite and > 0");
  if (!finite(ambient_c)) throw std::invalid_argument("BridgeDriver: ambient_c must be finite");
  disc_ = drivetrain_discretize(drive_, dt_s);
  rho_ = double(vehicle.robot.wheel_radius_m) / double(drive_.motor.gear_ratio);
}

double BridgeDriver::output_current_a(const VehicleState& v) const {
  return v.motor_current_a[wheel_[0]] + v.motor_current_a[wheel_[1]];
}

void BridgeDriver::actuate(VehicleInput& in, bool open_circuit, const VehicleState& v) {
  limiting_ = false;
  const bool remembered = last_valid_;
  last_valid_ = false;
  if (shutdown_ && p_.enabled) open_circuit = true;
  if (open_circuit) {
    for (int w : wheel_) in.voltage_v[w] = open_circuit_voltage_v(drive_, v.wheel_speed_radps[w]);
    return;
  }
  if (!p_.enabled || in.hold[wheel_[0]] || in.hold[wheel_[1]]) return;
  // The vehicle's ZOH step of each motor, i⁺ = φ00 i + φ01 Ω + γ00 U + γ01 τ_load, with the voltage
  // saturated as the vehicle does and the load torque of the last step: inferred exactly from that step's
  // speed change, Ω = φ10 i⁻ + φ11 Ω⁻ + γ10 U⁻ + γ11 τ_load (contact force and rolling resistance alike),
  // or the contact force alone when the last step was not powered through here.
  const double bus = v.bus_voltage_v > 0 ? v.bus_voltage_v : 0.0;
  const double g = drive_.motor.gear_ratio;
  const DrivetrainDiscrete& d = disc_;
  double u[2], predicted = 0.0;
  for (int k = 0; k < 2; ++k) {
    const int w = wheel_[k];
    double cmd = finite(in.voltage_v[w]) ? in.voltage_v[w] : 0.0;
    u[k] = cmd > bus ? bus : (cmd < -bus ? -bus : cmd);
    const double omega = g * v.wheel_speed_radps[w];
    const double load = remembered && d.gamma[1][1] != 0.0
                            ? (omega - d.phi[1][0] * last_i_[k] - d.phi[1][1] * last_omega_[k] - d.gamma[1][0] * last_u_[k]) /
                                  d.gamma[1][1]
                            : rho_ * v.force_x_n[w];
    predicted += d.phi[0][0] * v.motor_current_a[w] + d.phi[0][1] * omega + d.gamma[0][0] * u[k] + d.gamma[0][1] * load;
  }
  const double lim = p_.current_limit_a;
  if (std::fabs(predicted) > lim && d.gamma[0][0] != 0.0) {
    // Both outputs carry the same shift δ: the predicted total moves by 2 γ00 δ onto ±limit.
    const double delta = ((predicted > 0 ? lim : -lim) - predicted) / (2.0 * d.gamma[0][0]);
    for (int k = 0; k < 2; ++k) {
      const double x = u[k] + delta;
      u[k] = x > bus ? bus : (x < -bus ? -bus : x);
      in.voltage_v[wheel_[k]] = u[k];
    }
    limiting_ = true;
  }
  for (int k = 0; k < 2; ++k) {
    last_i_[k] = v.motor_current_a[wheel_[k]];
    last_omega_[k] = g * v.wheel_speed_radps[wheel_[k]];
    last_u_[k] = u[k];
  }
  last_valid_ = true;
}

void BridgeDriver::heat(double i0, double i1, double ambient_c) {
  const bool open = shutdown_ && p_.enabled;
  // Mean of I² over the step for a current moving linearly from i0 to i1.
  const double i2 = (i0 * i0 + i0 * i1 + i1 * i1) / 3.0;
  const double power_w = open ? 0.0 : p_.on_resistance_ohm * i2;
  const double steady_c = ambient_c + power_w * p_.thermal_resistance_c_per_w;
  const double tau_s = p_.thermal_resistance_c_per_w * p_.thermal_capacitance_j_per_c;
  junction_c_ = steady_c + (junction_c_ - steady_c) * std::exp(-disc_.dt_s / tau_s);
  if (!p_.enabled) return;
  if (!shutdown_ && junction_c_ >= p_.shutdown_c) {
    shutdown_ = true;
    ++shutdowns_;
  } else if (shutdown_ && junction_c_ <= p_.shutdown_c - p_.hysteresis_c) {
    shutdown_ = false;
  }
}

}  // namespace sim
