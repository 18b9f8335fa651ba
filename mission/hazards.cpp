#include "mission/hazards.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mission {

void PoseHistory::add(double t_s, double x_m, double y_m) {
  if (!std::isfinite(t_s) || !std::isfinite(x_m) || !std::isfinite(y_m)) return;
  if (!poses_.empty() && t_s <= poses_.back().t_s) return;
  poses_.push_back(Pose{t_s, x_m, y_m});
  while (poses_.size() > 2 && poses_.front().t_s < t_s - horizon_s) poses_.pop_front();
}

bool PoseHistory::at(double t_s, double& x_m, double& y_m) const {
  if (poses_.empty()) return false;
  if (t_s <= poses_.front().t_s) {
    x_m = poses_.front().x_m, y_m = poses_.front().y_m;
    return true;
  }
  if (t_s >= poses_.back().t_s) {
    x_m = poses_.back().x_m, y_m = poses_.back().y_m;
    return true;
  }
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t_s, [](const Pose& p, double t) { return p.t_s < t; });
  const Pose& b = *it;
  const Pose& a = *(it - 1);
  const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
  x_m = a.x_m + f * (b.x_m - a.x_m);
  y_m = a.y_m + f * (b.y_m - a.y_m);
  return true;
}

const char* to_string(HazardKind k) {
  switch (k) {
    case HazardKind::kMethane: return "methane";
    case HazardKind::kCo: return "co";
    case HazardKind::kH2s: return "h2s";
    case HazardKind::kOxygen: return "oxygen";
    case HazardKind::kRadiation: return "radiation";
    case HazardKind::kTemperature: return "temperature";
    case HazardKind::kSeismic: return "seismic";
    case HazardKind::kSlope: return "slope";
  }
  return "?";
}

namespace {
survey::KernelMapParams with_prior(survey::KernelMapParams p, double prior) {
  p.prior_mean = prior;
  return p;
}
}  // namespace

HazardSurvey::HazardSurvey(const nav::GridGeometry& grid, const HazardSurveyParams& params)
    : p_(params),
      methane_(grid, params.gas_kernel),
      co_(grid, params.gas_kernel),
      h2s_(grid, params.gas_kernel),
      oxygen_(grid, with_prior(params.field_kernel, 20.9)),
      temperature_(grid, params.field_kernel) {
  const std::string e = survey::check(params.radiation);
  if (!e.empty()) throw std::invalid_argument("HazardSurvey: radiation: " + e);
  if (!(params.min_confidence >= 0 && params.min_confidence <= 1))
    throw std::invalid_argument("HazardSurvey: min_confidence: must be a number in [0, 1]");
  for (const auto& [name, v] : {std::pair<const char*, double>{"gas_delay_s", params.gas_delay_s},
                                {"temperature_delay_s", params.temperature_delay_s},
                                {"oxygen_delay_s", params.oxygen_delay_s},
                                {"h2s_delay_s", params.h2s_delay_s}})
    if (!(v >= 0 && v <= 600)) throw std::invalid_argument(std::string("HazardSurvey: ") + name + ": must be a number in [0, 600]");
}

void HazardSurvey::add_pose(double t_s, double x_m, double y_m) { poses_.add(t_s, x_m, y_m); }

void HazardSurvey::add_gas(double t_s, double methane_ppm, double co_ppm, double h2s_ppm) {
  double x, y;
  if (!pose_at(t_s - p_.gas_delay_s, x, y)) return;
  if (std::isfinite(methane_ppm)) methane_.add(x, y, methane_ppm), keep(0, t_s, x, y, methane_ppm);
  if (std::isfinite(co_ppm)) co_.add(x, y, co_ppm), keep(1, t_s, x, y, co_ppm);
  if (std::isfinite(h2s_ppm)) h2s_.add(x, y, h2s_ppm), keep(2, t_s, x, y, h2s_ppm);
}

void HazardSurvey::add_h2s(double t_s, double h2s_ppm) {
  double x, y;
  if (std::isfinite(h2s_ppm) && pose_at(t_s - p_.h2s_delay_s, x, y)) h2s_.add(x, y, h2s_ppm), keep(2, t_s, x, y, h2s_ppm);
}

void HazardSurvey::add_oxygen(double t_s, double oxygen_vol_pct) {
  double x, y;
  if (std::isfinite(oxygen_vol_pct) && pose_at(t_s - p_.oxygen_delay_s, x, y))
    oxygen_.add(x, y, oxygen_vol_pct), keep(3, t_s, x, y, oxygen_vol_pct);
}

void HazardSurvey::add_temperature(double t_s, double temperature_c) {
  double x, y;
  if (std::isfinite(temperature_c) && pose_at(t_s - p_.temperature_delay_s, x, y))
    temperature_.add(x, y, temperature_c), keep(4, t_s, x, y, temperature_c);
}

void HazardSurvey::rescale_gas(HazardKind kind, double f) {
  if (kind != HazardKind::kMethane && kind != HazardKind::kCo) throw std::invalid_argument("HazardSurvey::rescale_gas: methane or co");
  const int k = kind == HazardKind::kMethane ? 0 : 1;
  (k == 0 ? methane_ : co_).scale_values(f);
  for (survey::FieldSample& q : fit_samples_[k]) q.value *= f;
  plume_cache_n_[k] = 0;  // its plume is refitted on the rescaled readings
}

void HazardSurvey::keep(int k, double t_s, double x, double y, double v) {
  if (t_s - fit_last_t_[k] < p_.fit_sample_period_s) return;
  fit_last_t_[k] = t_s;
  fit_samples_[k].push_back(survey::FieldSample{x, y, v});
}

void HazardSurvey::add_counts(double t_s, double duration_s, double counts) {
  double x, y;
  if (!(duration_s > 0) || !std::isfinite(counts) || !pose_at(t_s - 0.5 * duration_s, x, y)) return;
  counts_.push_back(survey::CountSample{x, y, duration_s, counts});
}

void HazardSurvey::add_tip_margin(double t_s, double margin_rad) {
  double x, y;
  if (!std::isfinite(margin_rad) || !pose_at(t_s, x, y)) return;
  if (margin_rad < worst_margin_rad_) {
    worst_margin_rad_ = margin_rad;
    worst_margin_x_ = x;
    worst_margin_y_ = y;
    worst_margin_t_ = t_s;
  }
}

void HazardSurvey::add_seismic(double t_s, double peak_mps2) {
  double x = 0, y = 0;
  pose_at(t_s, x, y);
  Hazard h;
  h.kind = HazardKind::kSeismic;
  h.x_m = x;
  h.y_m = y;
  h.peak = peak_mps2;
  h.unit = "m/s2";
  h.uncertainty_m = std::numeric_limits<double>::infinity();
  h.t_s = t_s;
  h.note = "felt at the rover; the hypocentre is not located by one sensor";
  seismic_.push_back(h);
}

const survey::KernelMap& HazardSurvey::layer(HazardKind k) const {
  switch (k) {
    case HazardKind::kMethane: return methane_;
    case HazardKind::kCo: return co_;
    case HazardKind::kH2s: return h2s_;
    case HazardKind::kOxygen: return oxygen_;
    case HazardKind::kTemperature: return temperature_;
    default: break;
  }
  throw std::invalid_argument(std::string("HazardSurvey: no kernel layer for ") + to_string(k));
}

survey::RadiationFit HazardSurvey::radiation_fit() const { return survey::fit_radiation_source(counts_, p_.radiation); }

namespace {

// Median of the weighted means of the confident cells: the layer's background.
double background(const survey::KernelMap& m, double min_confidence) {
  std::vector<double> v;
  const nav::GridGeometry& g = m.grid();
  const double w_min = m.weight_for_confidence(min_confidence);
  for (int cy = 0; cy < g.height_cells; ++cy)
    for (int cx = 0; cx < g.width_cells; ++cx)
      if (m.weight(cx, cy) > 0 && m.weight(cx, cy) >= w_min) v.push_back(m.weighted_mean(cx, cy));
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

std::vector<Hazard> HazardSurvey::report(const survey::CellFilter& where) const {
  std::vector<Hazard> out;
  struct Layer {
    HazardKind kind;
    const survey::KernelMap* map;
    int sign;
    double min_excess;
    const char* unit;
    int index;  // fit_samples_
  };
  const Layer layers[] = {{HazardKind::kMethane, &methane_, +1, p_.methane_min_excess_ppm, "ppm", 0},
                          {HazardKind::kCo, &co_, +1, p_.co_min_excess_ppm, "ppm", 1},
                          {HazardKind::kH2s, &h2s_, +1, p_.h2s_min_excess_ppm, "ppm", 2},
                          {HazardKind::kOxygen, &oxygen_, -1, p_.oxygen_min_drop_vol_pct, "%vol", 3},
                          {HazardKind::kTemperature, &temperature_, +1, p_.temperature_min_excess_c, "C", 4}};
  for (const Layer& l : layers) {
    const survey::Extremum e = l.sign > 0 ? l.map->find_max(p_.min_confidence, where) : l.map->find_min(p_.min_confidence, where);
    if (!e.found) continue;
    const double bg = background(*l.map, p_.min_confidence);
    const double excess = l.sign * (e.value - bg);
    const double floor = l.index == 0 ? p_.methane_floor_ppm : l.index == 1 ? p_.co_floor_ppm : 0.0;
    const bool ratio_ok = floor > 0 && e.value > p_.gas_min_ratio * std::max(std::isfinite(bg) ? bg : 0.0, floor);
    if (!((excess > l.min_excess || ratio_ok) && excess > 3.0 * e.standard_error)) continue;
    Hazard h;
    h.kind = l.kind;
    h.x_m = e.x_m;
    h.y_m = e.y_m;
    h.peak = e.value;
    h.unit = l.unit;
    h.uncertainty_m = e.uncertainty_m;
    std::ostringstream note;
    note << "background " << bg << " " << l.unit << ", standard error " << e.standard_error;
    if (p_.fit_sources) {
      survey::FieldFitParams fp = p_.fit;
      fp.sign = l.sign;
      fp.min_amplitude = l.min_excess;
      const survey::FieldFit f = survey::fit_field_source(fit_samples_[l.index], e.x_m, e.y_m, fp);
      const bool bump_ok = f.ok && (!where || where(f.x_m, f.y_m));
      // A gas is carried by the draught: the plume of a point source, fitted around the same extremum, replaces
      // the bump when it explains the same readings better by the Bayesian information criterion
      // (n ln(RSS/n) + k ln n: one more parameter must pay for itself).
      survey::PlumeFit pf;
      bool plume_better = false;
      if (l.index <= 2 && p_.fit_plumes) {
        const int k = l.index;
        const std::size_t n_kept = fit_samples_[k].size();
        if (plume_cache_n_[k] == 0 || n_kept >= plume_cache_n_[k] + std::size_t(std::max(1, p_.plume_refit_samples)) ||
            std::hypot(e.x_m - plume_cache_x_[k], e.y_m - plume_cache_y_[k]) > p_.plume_refit_move_m) {
          plume_cache_[k] = survey::fit_plume_source(fit_samples_[k], e.x_m, e.y_m, p_.plume);
          plume_cache_n_[k] = n_kept;
          plume_cache_x_[k] = e.x_m;
          plume_cache_y_[k] = e.y_m;
        }
        pf = plume_cache_[k];
        if (pf.ok && (!where || where(pf.x_m, pf.y_m))) {
          if (!bump_ok) {
            plume_better = true;
          } else {
            // Both models on the bump's readings (the plume may have been fitted some readings ago).
            double rss_plume = 0, rss_bump = 0;
            int n = 0;
            for (const survey::FieldSample& q : fit_samples_[k]) {
              if (!std::isfinite(q.value) || std::hypot(q.x_m - e.x_m, q.y_m - e.y_m) > fp.radius_m) continue;
              const double rp = q.value - survey::plume_value(p_.plume, q.x_m, q.y_m, pf.x_m, pf.y_m, pf.strength,
                                                              pf.background, pf.drift_x_per_m, pf.drift_y_per_m);
              const double rb = q.value - survey::field_value(f, q.x_m, q.y_m);
              rss_plume += rp * rp;
              rss_bump += rb * rb;
              ++n;
            }
            if (n > 6) {
              const double bic_plume = n * std::log(std::max(rss_plume, 1e-300) / n) + 6 * std::log(double(n));
              const double bic_bump = n * std::log(std::max(rss_bump, 1e-300) / n) + 5 * std::log(double(n));
              plume_better = bic_plume < bic_bump;
            }
          }
        }
      }
      if (plume_better) {
        h.x_m = pf.x_m;
        h.y_m = pf.y_m;
        h.peak = pf.peak;
        h.uncertainty_m = pf.uncertainty_m;
        note << "; plume fit: drift (" << pf.drift_x_per_m << ", " << pf.drift_y_per_m << ") 1/m (points downwind), strength "
             << pf.strength << " " << l.unit << " over " << pf.background << ", " << pf.samples << " readings";
      } else if (bump_ok) {
        h.x_m = f.x_m;
        h.y_m = f.y_m;
        h.peak = f.peak;
        h.uncertainty_m = f.uncertainty_m;
        note << "; Gaussian fit: width " << f.width_m << " m, amplitude " << f.amplitude << " " << l.unit << " over "
             << f.background << ", " << f.samples << " readings";
      } else {
        note << "; layer extremum (no source fit)";
      }
    }
    h.note = note.str();
    out.push_back(h);
  }
  if (counts_.size() >= 5) {
    if (radiation_cache_n_ == 0 || counts_.size() >= radiation_cache_n_ + std::size_t(std::max(1, p_.radiation_refit_samples))) {
      radiation_cache_ = radiation_fit();
      radiation_cache_n_ = counts_.size();
    }
    const survey::RadiationFit& f = radiation_cache_;
    if (f.detected) {
      Hazard h;
      h.kind = HazardKind::kRadiation;
      h.x_m = f.x_m;
      h.y_m = f.y_m;
      h.peak = f.dose_at_1m_usv_h;
      h.unit = "uSv/h at 1 m";
      h.uncertainty_m = f.uncertainty_m;
      std::ostringstream note;
      note << "likelihood ratio " << f.likelihood_ratio << ", background " << f.background_usv_h << " uSv/h";
      h.note = note.str();
      out.push_back(h);
    }
  }
  if (worst_margin_rad_ < p_.slope_warn_margin_rad) {
    Hazard h;
    h.kind = HazardKind::kSlope;
    h.x_m = worst_margin_x_;
    h.y_m = worst_margin_y_;
    h.peak = worst_margin_rad_;
    h.unit = "rad";
    h.uncertainty_m = 0.5 * p_.field_kernel.kernel_sigma_m;
    h.t_s = worst_margin_t_;
    h.note = "smallest tip-over margin measured";
    out.push_back(h);
  }
  out.insert(out.end(), seismic_.begin(), seismic_.end());
  return out;
}

}  // namespace mission
