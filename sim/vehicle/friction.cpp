#include "sim/vehicle/friction.h"

#include <limits>

namespace sim {
namespace {
bool positive(double x) { return std::isfinite(x) && x > 0.0; }
}  // namespace

std::string validate(const FrictionParams& p) {
  if (!positive(p.regularisation_mps)) return "friction.regularisation_mps must be finite and > 0";
  if (!positive(p.lateral_ratio)) return "friction.lateral_ratio must be finite and > 0";
  if (!positive(p.rolling_regularisation_mps)) return "friction.rolling_regularisation_mps must be finite and > 0";
  if (!(std::isfinite(p.stiction_time_s) && p.stiction_time_s >= 0.0))
    return "friction.stiction_time_s must be finite and >= 0";
  return "";
}

Force2 contact_force(double mu, double normal_n, double lateral_ratio, double eps_mps, double slip_x_mps,
                     double slip_y_mps) {
  const ContactDamping d = contact_damping(mu, normal_n, lateral_ratio, eps_mps, slip_x_mps, slip_y_mps);
  return Force2{-d.x_nspm * slip_x_mps, -d.y_nspm * slip_y_mps};
}

double rolling_resistance_torque_nm(double crr, double normal_n, double wheel_radius_m, double wheel_speed_radps,
                                    double eps_mps) {
  if (!(normal_n > 0.0)) return 0.0;
  return crr * normal_n * wheel_radius_m * smooth_sign(wheel_radius_m * wheel_speed_radps, eps_mps);
}

double DampingCorrector::next_log(double log_c, double log_t) {
  const double x = log_c, f = log_t;
  double slope = 1.0;
  if (have_last_ && x != x_last_) {
    slope = (f - f_last_) / (x - x_last_);
    slope = !(slope > 0.0) ? 1.0 : (slope < 1.0 / 64 ? 1.0 / 64 : (slope > 1.0 ? 1.0 : slope));
  }
  have_last_ = true;
  x_last_ = x;
  f_last_ = f;
  ++age_lo_;
  ++age_hi_;
  if (f < 0.0) {
    x_lo_ = x;
    age_lo_ = 0;
  } else {
    x_hi_ = x;
    age_hi_ = 0;
  }
  double step = -f / slope;
  step = step > 20.0 ? 20.0 : (step < -20.0 ? -20.0 : step);
  const double xn = x + step;
  if (age_lo_ <= 3 && age_hi_ <= 3 && x_lo_ < x_hi_ && !(xn > x_lo_ && xn < x_hi_)) return 0.5 * (x_lo_ + x_hi_);
  return xn;
}

double creep_speed_mps(double load_ratio, double eps_mps) {
  if (!(load_ratio > 0.0)) return 0.0;
  if (load_ratio >= 1.0) return std::numeric_limits<double>::infinity();
  return eps_mps * load_ratio / std::sqrt(1.0 - load_ratio * load_ratio);
}

}  // namespace sim
