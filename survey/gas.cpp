#include "survey/gas.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "nav/param_check.h"

namespace survey {

MqCurve mq4_methane_curve() {
  MqCurve c;
  c.gas = "CH4";
  c.curve_b = 0.36;
  c.curve_a = std::pow(1000.0, c.curve_b);
  c.clean_air_ratio = 4.4;
  return c;
}

MqCurve mq7_co_curve() {
  MqCurve c;
  c.gas = "CO";
  c.curve_b = 0.66;
  c.curve_a = std::pow(100.0, c.curve_b);
  c.clean_air_ratio = 27.0;
  return c;
}

std::string check(const MqCurve& c) {
  constexpr double kBig = 1e12;
  return nav::first_out_of_range({{"curve_a", c.curve_a, 1e-12, kBig},
                                  {"curve_b", c.curve_b, 1e-6, 100.0},
                                  {"clean_air_ratio", c.clean_air_ratio, 1e-9, kBig},
                                  {"load_ohm", c.load_ohm, 1e-3, kBig},
                                  {"supply_v", c.supply_v, 1e-3, 1000.0},
                                  {"tau_rise_s", c.tau_rise_s, 0.0, 3600.0},
                                  {"tau_fall_s", c.tau_fall_s, 0.0, 3600.0}});
}

double mq_rs_ohm(const MqCurve& c, double voltage_v) {
  if (std::isnan(voltage_v)) return voltage_v;
  if (voltage_v <= 0.0) return std::numeric_limits<double>::infinity();
  if (voltage_v >= c.supply_v) return 0.0;
  return c.load_ohm * (c.supply_v - voltage_v) / voltage_v;
}

double mq_ppm_from_ratio(const MqCurve& c, double rs_over_r0) {
  if (std::isnan(rs_over_r0)) return rs_over_r0;
  if (rs_over_r0 <= 0.0) return std::numeric_limits<double>::infinity();
  if (rs_over_r0 >= c.clean_air_ratio) return 0.0;
  return std::pow(rs_over_r0 / c.curve_a, -1.0 / c.curve_b);
}

double mq_detection_floor_ppm(const MqCurve& c) { return std::pow(c.clean_air_ratio / c.curve_a, -1.0 / c.curve_b); }

void MqR0Calibration::add(double voltage_v) {
  const double rs = mq_rs_ohm(curve_, voltage_v);
  if (!std::isfinite(rs) || rs <= 0.0) {
    ++rejected_;
    return;
  }
  ++n_;
  sum_ += rs;
  sum_sq_ += rs * rs;
}

double MqR0Calibration::r0_ohm() const {
  if (n_ == 0) return std::numeric_limits<double>::quiet_NaN();
  return sum_ / n_ / curve_.clean_air_ratio;
}

double MqR0Calibration::r0_relative_error() const {
  if (n_ < 2) return std::numeric_limits<double>::quiet_NaN();
  const double mean = sum_ / n_;
  const double var = std::max(0.0, (sum_sq_ - n_ * mean * mean) / (n_ - 1));
  return std::sqrt(var / n_) / mean;
}

LagCompensator::LagCompensator(double tau_rise_s, double tau_fall_s, double smoothing_s)
    : tau_rise_s_(tau_rise_s), tau_fall_s_(tau_fall_s), smoothing_s_(smoothing_s) {
  const std::string bad = nav::first_out_of_range({{"tau_rise_s", tau_rise_s, 0.0, 3600.0},
                                                   {"tau_fall_s", tau_fall_s, 0.0, 3600.0},
                                                   {"smoothing_s", smoothing_s, 1e-6, 3600.0}});
  if (!bad.empty()) throw std::invalid_argument("LagCompensator: " + bad);
}

double LagCompensator::add(double t_s, double y) {
  if (!std::isfinite(t_s) || !std::isfinite(y)) return estimate_;
  if (!started_) {
    started_ = true;
    last_t_s_ = t_s;
    smoothed_ = y;
    estimate_ = std::max(0.0, y);
    return estimate_;
  }
  const double dt = t_s - last_t_s_;
  if (!(dt > 0.0)) return estimate_;
  last_t_s_ = t_s;
  // Stage 1: y_s, the reading through a first-order low-pass (exact for y held over dt).
  const double alpha = 1.0 - std::exp(-dt / smoothing_s_);
  smoothed_ += alpha * (y - smoothed_);
  // Its slope is (y − y_s)/T; the sensor's own time constant depends on the direction it moves.
  const double slope_per_s = (y - smoothed_) / smoothing_s_;
  const double tau = slope_per_s >= 0.0 ? tau_rise_s_ : tau_fall_s_;
  const double inverse = smoothed_ + tau * slope_per_s;
  // Stage 2: the same low-pass on the inverse.
  estimate_ += alpha * (inverse - estimate_);
  estimate_ = std::max(0.0, estimate_);
  return estimate_;
}

MqChannel::MqChannel(const MqCurve& curve, double r0_ohm, double smoothing_s)
    : curve_(curve), r0_ohm_(r0_ohm), lag_(curve.tau_rise_s, curve.tau_fall_s, smoothing_s) {
  const std::string bad = check(curve);
  if (!bad.empty()) throw std::invalid_argument("MqChannel: " + bad);
  if (!(std::isfinite(r0_ohm) && r0_ohm > 0.0))
    throw std::invalid_argument("MqChannel: r0_ohm: must be a finite number > 0");
}

double MqChannel::add(double t_s, double voltage_v) {
  const double ppm = mq_ppm_from_ratio(curve_, mq_rs_ohm(curve_, voltage_v) / r0_ohm_);
  if (!std::isfinite(ppm)) {
    ++invalid_;
    return lag_.value();
  }
  raw_ppm_ = ppm;
  return lag_.add(t_s, ppm);
}

}  // namespace survey

namespace survey {

double MqChannel::set_r0_ohm(double r0_ohm) {
  if (!(r0_ohm > 0) || !std::isfinite(r0_ohm)) throw std::invalid_argument("MqChannel::set_r0_ohm: R0 must be a positive number");
  // C = (Rs / (R0 A))^(−1/b): C scales as R0^(1/b).
  const double f = std::pow(r0_ohm / r0_ohm_, 1.0 / curve_.curve_b);
  r0_ohm_ = r0_ohm;
  lag_.scale(f);
  raw_ppm_ *= f;
  return f;
}

}  // namespace survey
