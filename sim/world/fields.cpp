#include "sim/world/fields.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void bad(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}
void need_finite(double v, const char* where, const char* field) {
  if (!std::isfinite(v)) bad(where, std::string(field) + " must be finite");
}
void need_positive(double v, const char* where, const char* field) {
  if (!(v > 0) || !std::isfinite(v))
    bad(where, std::string(field) + " must be finite and > 0, got " + std::to_string(v));
}
void need_non_negative(double v, const char* where, const char* field) {
  if (!(v >= 0) || !std::isfinite(v))
    bad(where, std::string(field) + " must be finite and >= 0, got " + std::to_string(v));
}
void need_finite(const Eigen::Vector3d& v, const char* where, const char* field) {
  if (!v.allFinite()) bad(where, std::string(field) + " must be finite");
}
void need_finite(const Eigen::Vector2d& v, const char* where, const char* field) {
  if (!v.allFinite()) bad(where, std::string(field) + " must be finite");
}
void need_gas(Gas g, const char* where) {
  const int i = static_cast<int>(g);
  if (i < 0 || i >= kGasCount) bad(where, "unknown gas");
}

// ln K₀(z) for z > 0, without overflow/underflow for large z (asymptotic series beyond z = 50, where
// its truncation error is below 2e-8).
double log_bessel_k0(double z) {
  if (z < 50.0) return std::log(std::cyl_bessel_k(0.0, z));
  const double iz = 1.0 / (8.0 * z);
  const double series = 1.0 - iz + 4.5 * iz * iz - 37.5 * iz * iz * iz;  // 1 − 1/(8z) + 9/(128z²) − 225/(3072z³)
  return -z + 0.5 * std::log(kPi / (2.0 * z)) + std::log(series);
}

// One steady plume term from a source at p0 (3D or planar), before capping.
double plume_term(const GasPlume& s, const Eigen::Vector3d& p0, const Eigen::Vector3d& p) {
  const double D = s.diffusivity_m2_s;
  const Eigen::Vector2d U = s.wind_W_mps;
  const double speed = U.norm();
  const double beta = std::sqrt(speed * speed / (4.0 * D * D) + s.removal_rate_per_s / D);
  Eigen::Vector3d x = p - p0;
  if (s.planar) x.z() = 0.0;
  double r = x.norm();
  if (r < s.min_distance_m) {
    // Hold the value at min_distance_m in the same direction (downwind when at the source itself).
    if (r > 0.0) {
      x *= s.min_distance_m / r;
    } else {
      const Eigen::Vector2d dir = speed > 0 ? Eigen::Vector2d(U / speed) : Eigen::Vector2d::UnitX();
      x = Eigen::Vector3d(dir.x(), dir.y(), 0.0) * s.min_distance_m;
    }
    r = s.min_distance_m;
  }
  const double ux = U.x() * x.x() + U.y() * x.y();
  if (s.planar) {
    const double q2 = s.emission_m3_s / s.mixing_height_m;  // m²/s per unit height
    return q2 / (2.0 * kPi * D) * std::exp(ux / (2.0 * D) + log_bessel_k0(beta * r));
  }
  // ux ≤ |U| r ≤ 2Dβ r, so the exponent is ≤ 0: no overflow.
  return s.emission_m3_s / (4.0 * kPi * D * r) * std::exp(ux / (2.0 * D) - beta * r);
}

double puff_term(const GasPuff& s, const Eigen::Vector3d& centre, const Eigen::Vector3d& p, double tau, double var) {
  Eigen::Vector3d x = p - centre;
  if (s.planar) x.z() = 0.0;
  const double decay = std::exp(-s.removal_rate_per_s * tau);
  if (s.planar) {
    return s.released_m3 / s.mixing_height_m / (2.0 * kPi * var) * std::exp(-x.squaredNorm() / (2.0 * var)) * decay;
  }
  return s.released_m3 / std::pow(2.0 * kPi * var, 1.5) * std::exp(-x.squaredNorm() / (2.0 * var)) * decay;
}

}  // namespace

const char* gas_name(Gas gas) {
  switch (gas) {
    case Gas::kMethane:
      return "CH4";
    case Gas::kCarbonMonoxide:
      return "CO";
    case Gas::kHydrogenSulfide:
      return "H2S";
  }
  return "?";
}

double plume_fraction(const GasPlume& s, const Eigen::Vector3d& p) {
  double c = plume_term(s, s.position_W_m, p);
  if (!s.planar && s.ground_reflection) {
    const Eigen::Vector3d image(s.position_W_m.x(), s.position_W_m.y(), -s.position_W_m.z());
    c += plume_term(s, image, p);
  }
  return std::min(c, 1.0);
}

double puff_fraction(const GasPuff& s, const Eigen::Vector3d& p, double t_s) {
  const double tau = t_s - s.t0_s;
  if (!(tau > 0.0) && !(s.initial_sigma_m > 0.0 && tau == 0.0)) return 0.0;
  const double var = s.initial_sigma_m * s.initial_sigma_m + 2.0 * s.diffusivity_m2_s * tau;
  if (!(var > 0.0)) return 0.0;
  const Eigen::Vector3d drift(s.wind_W_mps.x() * tau, s.wind_W_mps.y() * tau, 0.0);
  Eigen::Vector3d centre = s.position_W_m + drift;
  double c = puff_term(s, centre, p, tau, var);
  if (!s.planar && s.ground_reflection) {
    centre.z() = -centre.z();
    c += puff_term(s, centre, p, tau, var);
  }
  return std::min(c, 1.0);
}

double point_dose_rate_usv_h(const RadiationSource& s, const Eigen::Vector3d& p) {
  const double r = (p - s.position_W_m).norm();
  const double r_eff = std::max(r, s.min_distance_m);
  return s.dose_rate_at_1m_usv_h / (r_eff * r_eff) * std::exp(-s.attenuation_per_m * r);
}

double geiger_expected_cps(double dose_rate_usv_h, double sensitivity_cps_per_usv_h, double dead_time_s) {
  const double n = std::max(0.0, dose_rate_usv_h) * std::max(0.0, sensitivity_cps_per_usv_h);
  if (!std::isfinite(n)) return 0.0;
  return n / (1.0 + n * std::max(0.0, dead_time_s));
}

double seismic_pga_mps2(const SeismicLaw& law, double magnitude, double distance_m) {
  const double r = std::max(distance_m, law.min_distance_m);
  return std::pow(10.0, law.a + law.b * magnitude - law.c * std::log10(r));
}

double seismic_arrival_s(const SeismicEvent& e, const Eigen::Vector3d& p) {
  return e.t0_s + (p - e.hypocentre_W_m).norm() / e.wave_speed_mps;
}

double seismic_envelope_mps2(const SeismicEvent& e, const SeismicLaw& law, const Eigen::Vector3d& p, double t_s) {
  const double ta = seismic_arrival_s(e, p);
  if (!(t_s >= ta)) return 0.0;
  return seismic_pga_mps2(law, e.magnitude, (p - e.hypocentre_W_m).norm()) * std::exp(-(t_s - ta) / e.decay_time_s);
}

Eigen::Vector3d seismic_accel_mps2(const SeismicEvent& e, const SeismicLaw& law, const Eigen::Vector3d& p, double t_s) {
  const double env = seismic_envelope_mps2(e, law, p, t_s);
  if (env == 0.0) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d ray = p - e.hypocentre_W_m;
  const double n = ray.norm();
  const Eigen::Vector3d dir = n > 1e-9 ? Eigen::Vector3d(ray / n) : Eigen::Vector3d::UnitZ();
  const double ta = seismic_arrival_s(e, p);
  return env * std::sin(2.0 * kPi * e.frequency_hz * (t_s - ta)) * dir;
}

Eigen::Vector3d vibration_accel_mps2(const VibrationSource& s, const Eigen::Vector3d& p, double t_s) {
  if (!(t_s >= s.start_s && t_s <= s.stop_s)) return Eigen::Vector3d::Zero();
  const double r = std::max((p - s.position_W_m).norm(), s.min_distance_m);
  const double amp = s.accel_at_1m_mps2 * std::sqrt(1.0 / r);
  return Eigen::Vector3d(0.0, 0.0, amp * std::sin(2.0 * kPi * s.frequency_hz * t_s + s.phase_rad));
}

// --- Fields -------------------------------------------------------------------------------------------

Fields::Fields(const FieldsParams& p) : params_(p) {
  const char* w = "fields";
  need_non_negative(p.methane_background_ppm, w, "methane_background_ppm");
  need_non_negative(p.co_background_ppm, w, "co_background_ppm");
  need_non_negative(p.h2s_background_ppm, w, "h2s_background_ppm");
  need_non_negative(p.oxygen_background_vol_pct, w, "oxygen_background_vol_pct");
  if (p.oxygen_background_vol_pct > 100.0) bad(w, "oxygen_background_vol_pct must be <= 100");
  need_non_negative(p.dose_background_usv_h, w, "dose_background_usv_h");
  need_finite(p.ambient_temperature_c, w, "ambient_temperature_c");
  need_finite(p.geothermal_gradient_c_per_m, w, "geothermal_gradient_c_per_m");
  need_finite(p.geothermal_reference_z_m, w, "geothermal_reference_z_m");
  need_finite(p.seismic.a, "seismic law", "a");
  need_non_negative(p.seismic.b, "seismic law", "b");
  need_non_negative(p.seismic.c, "seismic law", "c");
  need_positive(p.seismic.min_distance_m, "seismic law", "min_distance_m");
}

void Fields::add_plume(const GasPlume& s) {
  const char* w = "gas plume";
  need_gas(s.gas, w);
  need_finite(s.position_W_m, w, "position_W_m");
  need_non_negative(s.emission_m3_s, w, "emission_m3_s");
  need_positive(s.diffusivity_m2_s, w, "diffusivity_m2_s");
  need_finite(s.wind_W_mps, w, "wind_W_mps");
  need_non_negative(s.removal_rate_per_s, w, "removal_rate_per_s");
  need_positive(s.min_distance_m, w, "min_distance_m");
  if (s.planar) {
    need_positive(s.mixing_height_m, w, "mixing_height_m");
    if (s.wind_W_mps.norm() == 0.0 && s.removal_rate_per_s == 0.0) {
      bad(w, "a planar plume in still air without removal has no steady state: set wind_W_mps or removal_rate_per_s");
    }
  }
  plumes_.push_back(s);
}

void Fields::add_puff(const GasPuff& s) {
  const char* w = "gas puff";
  need_gas(s.gas, w);
  need_finite(s.position_W_m, w, "position_W_m");
  need_non_negative(s.released_m3, w, "released_m3");
  need_finite(s.t0_s, w, "t0_s");
  need_positive(s.diffusivity_m2_s, w, "diffusivity_m2_s");
  need_non_negative(s.initial_sigma_m, w, "initial_sigma_m");
  need_finite(s.wind_W_mps, w, "wind_W_mps");
  need_non_negative(s.removal_rate_per_s, w, "removal_rate_per_s");
  if (s.planar) need_positive(s.mixing_height_m, w, "mixing_height_m");
  puffs_.push_back(s);
}

void Fields::add_oxygen_depletion(const OxygenDepletion& s) {
  const char* w = "oxygen depletion";
  need_finite(s.position_W_m, w, "position_W_m");
  need_non_negative(s.drop_vol_pct, w, "drop_vol_pct");
  need_positive(s.sigma_m, w, "sigma_m");
  depletions_.push_back(s);
}

void Fields::add_radiation(const RadiationSource& s) {
  const char* w = "radiation source";
  need_finite(s.position_W_m, w, "position_W_m");
  need_non_negative(s.dose_rate_at_1m_usv_h, w, "dose_rate_at_1m_usv_h");
  need_positive(s.min_distance_m, w, "min_distance_m");
  need_non_negative(s.attenuation_per_m, w, "attenuation_per_m");
  radiation_.push_back(s);
}

void Fields::add_hot_spot(const HotSpot& s) {
  const char* w = "hot spot";
  need_finite(s.position_W_m, w, "position_W_m");
  need_finite(s.excess_c, w, "excess_c");
  need_positive(s.sigma_m, w, "sigma_m");
  hot_spots_.push_back(s);
}

void Fields::add_sample_site(const SampleSite& s) {
  const std::string w = "sample site '" + s.name + "'";
  need_finite(s.position_W_m, w.c_str(), "position_W_m");
  need_non_negative(s.radius_m, w.c_str(), "radius_m");
  if (!(s.ph >= 0.0 && s.ph <= 14.0)) bad(w, "ph must be in 0..14");
  if (!(s.moisture_pct >= 0.0 && s.moisture_pct <= 100.0)) bad(w, "moisture_pct must be in 0..100");
  need_non_negative(s.conductivity_us_cm, w.c_str(), "conductivity_us_cm");
  need_finite(s.temperature_c, w.c_str(), "temperature_c");
  sites_.push_back(s);
}

void Fields::add_seismic_event(const SeismicEvent& s) {
  const char* w = "seismic event";
  need_finite(s.t0_s, w, "t0_s");
  need_finite(s.hypocentre_W_m, w, "hypocentre_W_m");
  need_finite(s.magnitude, w, "magnitude");
  need_positive(s.frequency_hz, w, "frequency_hz");
  need_positive(s.decay_time_s, w, "decay_time_s");
  need_positive(s.wave_speed_mps, w, "wave_speed_mps");
  events_.push_back(s);
}

void Fields::add_vibration(const VibrationSource& s) {
  const char* w = "vibration source";
  need_finite(s.position_W_m, w, "position_W_m");
  need_non_negative(s.accel_at_1m_mps2, w, "accel_at_1m_mps2");
  need_positive(s.frequency_hz, w, "frequency_hz");
  need_finite(s.phase_rad, w, "phase_rad");
  need_positive(s.min_distance_m, w, "min_distance_m");
  if (std::isnan(s.start_s) || std::isnan(s.stop_s) || !(s.stop_s >= s.start_s)) bad(w, "needs start_s <= stop_s");
  vibration_.push_back(s);
}

double Fields::background_ppm(Gas gas) const {
  switch (gas) {
    case Gas::kMethane:
      return params_.methane_background_ppm;
    case Gas::kCarbonMonoxide:
      return params_.co_background_ppm;
    case Gas::kHydrogenSulfide:
      return params_.h2s_background_ppm;
  }
  return 0.0;
}

void Fields::emitted_fractions(const Eigen::Vector3d& p, double t_s, double out[kGasCount]) const {
  for (int g = 0; g < kGasCount; ++g) out[g] = 0.0;
  for (const GasPlume& s : plumes_) out[static_cast<int>(s.gas)] += plume_fraction(s, p);
  for (const GasPuff& s : puffs_) out[static_cast<int>(s.gas)] += puff_fraction(s, p, t_s);
  double total = 0.0;
  for (int g = 0; g < kGasCount; ++g) total += out[g];
  if (total > 1.0) {
    for (int g = 0; g < kGasCount; ++g) out[g] /= total;  // cannot exceed pure gas
  }
}

double Fields::gas_ppm(Gas gas, const Eigen::Vector3d& p, double t_s) const {
  const int g = static_cast<int>(gas);
  if (g < 0 || g >= kGasCount) return 0.0;
  double f[kGasCount];
  emitted_fractions(p, t_s, f);
  return std::min(1e6, background_ppm(gas) + 1e6 * f[g]);
}

FieldSample Fields::assemble(const Eigen::Vector3d& p, double t_s, const double f[kGasCount]) const {
  FieldSample s;
  s.methane_ppm = std::min(1e6, params_.methane_background_ppm + 1e6 * f[0]);
  s.co_ppm = std::min(1e6, params_.co_background_ppm + 1e6 * f[1]);
  s.h2s_ppm = std::min(1e6, params_.h2s_background_ppm + 1e6 * f[2]);
  double o2 = params_.oxygen_background_vol_pct * (1.0 - (f[0] + f[1] + f[2]));
  for (const OxygenDepletion& d : depletions_) {
    const double r2 = (p - d.position_W_m).squaredNorm();
    o2 -= d.drop_vol_pct * std::exp(-r2 / (2.0 * d.sigma_m * d.sigma_m));
  }
  s.oxygen_vol_pct = std::max(0.0, o2);
  s.dose_rate_usv_h = dose_rate_usv_h(p);
  s.temperature_c = temperature_c(p);
  s.ground_accel_mps2 = ground_accel_mps2(p, t_s);
  return s;
}

FieldSample Fields::sample(const Eigen::Vector3d& p, double t_s) const {
  double f[kGasCount];
  emitted_fractions(p, t_s, f);
  return assemble(p, t_s, f);
}

double Fields::oxygen_vol_pct(const Eigen::Vector3d& p, double t_s) const { return sample(p, t_s).oxygen_vol_pct; }

double Fields::dose_rate_usv_h(const Eigen::Vector3d& p) const {
  double d = params_.dose_background_usv_h;
  for (const RadiationSource& s : radiation_) d += point_dose_rate_usv_h(s, p);
  return d;
}

double Fields::geiger_expected_cps_at(const Eigen::Vector3d& p, double sensitivity_cps_per_usv_h,
                                      double dead_time_s) const {
  return geiger_expected_cps(dose_rate_usv_h(p), sensitivity_cps_per_usv_h, dead_time_s);
}

double Fields::temperature_c(const Eigen::Vector3d& p) const {
  double t =
      params_.ambient_temperature_c + params_.geothermal_gradient_c_per_m * (params_.geothermal_reference_z_m - p.z());
  for (const HotSpot& h : hot_spots_) {
    t += h.excess_c * std::exp(-(p - h.position_W_m).squaredNorm() / (2.0 * h.sigma_m * h.sigma_m));
  }
  return t;
}

Eigen::Vector3d Fields::ground_accel_mps2(const Eigen::Vector3d& p, double t_s) const {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (const SeismicEvent& e : events_) a += seismic_accel_mps2(e, params_.seismic, p, t_s);
  for (const VibrationSource& v : vibration_) a += vibration_accel_mps2(v, p, t_s);
  return a;
}

const SampleSite* Fields::site_within_reach(double x_m, double y_m, double reach_m) const {
  const SampleSite* best = nullptr;
  double best_d = 0.0;
  const Eigen::Vector2d q(x_m, y_m);
  for (const SampleSite& s : sites_) {
    const double d = (q - s.position_W_m).norm();
    if (d <= s.radius_m + std::max(0.0, reach_m) && (best == nullptr || d < best_d)) {
      best = &s;
      best_d = d;
    }
  }
  return best;
}

}  // namespace sim
