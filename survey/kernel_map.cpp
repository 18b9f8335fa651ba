#include "survey/kernel_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nav/param_check.h"

namespace survey {

std::string check(const KernelMapParams& p) {
  return nav::first_out_of_range({{"kernel_sigma_m", p.kernel_sigma_m, 1e-3, 1e3},
                                  {"cutoff_sigmas", p.cutoff_sigmas, 1.0, 10.0},
                                  {"confidence_scale", p.confidence_scale, 1e-9, 1e9},
                                  {"prior_mean", p.prior_mean, -1e12, 1e12},
                                  {"prior_variance", p.prior_variance, 0.0, 1e24}});
}

KernelMap::KernelMap(const nav::GridGeometry& grid, const KernelMapParams& params) : grid_(grid), p_(params) {
  const std::string bad = check(params);
  if (!bad.empty()) throw std::invalid_argument("KernelMap: " + bad);
  if (!(grid.resolution_m > 0.0) || grid.width_cells <= 0 || grid.height_cells <= 0)
    throw std::invalid_argument("KernelMap: the grid has no cells");
  omega_.assign(grid.cell_count(), 0.0);
  sum_r_ = sum_r2_ = sum_w2_ = omega_;
}

void KernelMap::add(double x_m, double y_m, double value) {
  if (!std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(value)) {
    ++rejected_;
    return;
  }
  ++readings_;
  const double reach_m = p_.cutoff_sigmas * p_.kernel_sigma_m;
  const double inv_two_s2 = 1.0 / (2.0 * p_.kernel_sigma_m * p_.kernel_sigma_m);
  const nav::CellXY lo = grid_.cell_at(x_m - reach_m, y_m - reach_m);
  const nav::CellXY hi = grid_.cell_at(x_m + reach_m, y_m + reach_m);
  const int cx0 = std::max(lo.cx, 0), cy0 = std::max(lo.cy, 0);
  const int cx1 = std::min(hi.cx, grid_.width_cells - 1), cy1 = std::min(hi.cy, grid_.height_cells - 1);
  const double reach2 = reach_m * reach_m;
  // The Gaussian is separable: exp(−(dx² + dy²)/2σ²) = exp(−dx²/2σ²) · exp(−dy²/2σ²), one exp per row and column.
  wx_.resize(std::size_t(std::max(0, cx1 - cx0 + 1)));
  for (int cx = cx0; cx <= cx1; ++cx) {
    const double dx = grid_.center(cx, 0).x_m - x_m;
    wx_[std::size_t(cx - cx0)] = std::exp(-dx * dx * inv_two_s2);
  }
  for (int cy = cy0; cy <= cy1; ++cy) {
    const double dy = grid_.center(0, cy).y_m - y_m;
    const double wy = std::exp(-dy * dy * inv_two_s2);
    for (int cx = cx0; cx <= cx1; ++cx) {
      const nav::PointXY c = grid_.center(cx, cy);
      const double d2 = (c.x_m - x_m) * (c.x_m - x_m) + dy * dy;
      if (d2 > reach2) continue;
      const double w = wx_[std::size_t(cx - cx0)] * wy;
      const std::size_t i = grid_.index(cx, cy);
      omega_[i] += w;
      sum_r_[i] += w * value;
      sum_r2_[i] += w * value * value;
      sum_w2_[i] += w * w;
    }
  }
}

void KernelMap::scale_values(double f) {
  for (double& v : sum_r_) v *= f;
  for (double& v : sum_r2_) v *= f * f;
  p_.prior_mean *= f;
  p_.prior_variance *= f * f;
}

double KernelMap::confidence(int cx, int cy) const {
  const double o = omega_[grid_.index(cx, cy)] / p_.confidence_scale;
  return 1.0 - std::exp(-o * o);
}

double KernelMap::weight_for_confidence(double c) const {
  if (!(c > 0)) return 0.0;
  if (c >= 1) return INFINITY;
  return p_.confidence_scale * std::sqrt(-std::log1p(-c));
}

double KernelMap::spread(std::size_t i) const {
  if (omega_[i] <= 0.0) return 0.0;
  const double m = sum_r_[i] / omega_[i];
  return std::max(0.0, sum_r2_[i] / omega_[i] - m * m);
}

double KernelMap::mean(int cx, int cy) const {
  const std::size_t i = grid_.index(cx, cy);
  if (omega_[i] <= 0.0) return p_.prior_mean;
  const double a = confidence(cx, cy);
  return a * sum_r_[i] / omega_[i] + (1.0 - a) * p_.prior_mean;
}

double KernelMap::weighted_mean(int cx, int cy) const {
  const std::size_t i = grid_.index(cx, cy);
  return omega_[i] <= 0.0 ? p_.prior_mean : sum_r_[i] / omega_[i];
}

double KernelMap::variance(int cx, int cy) const {
  const std::size_t i = grid_.index(cx, cy);
  const double a = omega_[i] <= 0.0 ? 0.0 : confidence(cx, cy);
  return a * spread(i) + (1.0 - a) * p_.prior_variance;
}

double KernelMap::standard_error(int cx, int cy) const {
  const std::size_t i = grid_.index(cx, cy);
  if (omega_[i] <= 0.0) return std::sqrt(p_.prior_variance);
  return std::sqrt(spread(i) * sum_w2_[i]) / omega_[i];
}

double KernelMap::mean_at(double x_m, double y_m) const {
  nav::CellXY c;
  if (!grid_.cell_of(x_m, y_m, c)) return p_.prior_mean;
  return mean(c.cx, c.cy);
}

Extremum KernelMap::find(double min_confidence, int sign, const CellFilter& where) const {
  Extremum e;
  std::size_t best = 0;
  double best_v = 0.0;
  const double w_min = weight_for_confidence(min_confidence);
  for (int cy = 0; cy < grid_.height_cells; ++cy) {
    for (int cx = 0; cx < grid_.width_cells; ++cx) {
      if (omega_[grid_.index(cx, cy)] <= 0.0 || omega_[grid_.index(cx, cy)] < w_min) continue;
      if (where) {
        const nav::PointXY p = grid_.center(cx, cy);
        if (!where(p.x_m, p.y_m)) continue;
      }
      const double v = sign * weighted_mean(cx, cy);
      if (!e.found || v > best_v) {
        e.found = true;
        best_v = v;
        best = grid_.index(cx, cy);
      }
    }
  }
  if (!e.found) return e;
  const int bcx = int(best % std::size_t(grid_.width_cells)), bcy = int(best / std::size_t(grid_.width_cells));
  const nav::PointXY c = grid_.center(bcx, bcy);
  e.x_m = c.x_m;
  e.y_m = c.y_m;
  e.value = weighted_mean(bcx, bcy);
  e.standard_error = standard_error(bcx, bcy);
  double sum_d2 = 0.0;
  int n = 0;
  for (int cy = 0; cy < grid_.height_cells; ++cy) {
    for (int cx = 0; cx < grid_.width_cells; ++cx) {
      if (omega_[grid_.index(cx, cy)] <= 0.0 || omega_[grid_.index(cx, cy)] < w_min) continue;
      if (sign * weighted_mean(cx, cy) < best_v - e.standard_error) continue;
      const nav::PointXY p = grid_.center(cx, cy);
      if (where && !where(p.x_m, p.y_m)) continue;
      sum_d2 += (p.x_m - c.x_m) * (p.x_m - c.x_m) + (p.y_m - c.y_m) * (p.y_m - c.y_m);
      ++n;
    }
  }
  e.uncertainty_m = std::max(0.5 * grid_.resolution_m, std::sqrt(sum_d2 / std::max(n, 1)));
  return e;
}

}  // namespace survey
