#include "survey/radiation_fit.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include <Eigen/Dense>

#include "nav/param_check.h"
#include "survey/fit_covariance.h"

namespace survey {

std::string check(const RadiationFitParams& p) {
  return nav::first_out_of_range({{"sensitivity_cps_per_usv_h", p.sensitivity_cps_per_usv_h, 1e-9, 1e9},
                                  {"dead_time_s", p.dead_time_s, 0.0, 1.0},
                                  {"tube_background_cps", p.tube_background_cps, 0.0, 1e9},
                                  {"height_m", p.height_m, 0.0, 100.0},
                                  {"min_distance_m", p.min_distance_m, 1e-4, 100.0},
                                  {"search_margin_m", p.search_margin_m, 0.0, 1000.0},
                                  {"search_step_m", p.search_step_m, 1e-3, 100.0},
                                  {"detection_threshold", p.detection_threshold, 0.0, 1e9}});
}

namespace {

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat4 = Eigen::Matrix<double, 4, 4>;

// 1/max(r², r_min²) and its derivative with respect to r² (0 inside r_min).
struct Geometry {
  double g = 0.0, dg_dr2 = 0.0;
};
Geometry geometry(const CountSample& s, const RadiationFitParams& p, double x_m, double y_m) {
  const double r2 = (s.x_m - x_m) * (s.x_m - x_m) + (s.y_m - y_m) * (s.y_m - y_m) + p.height_m * p.height_m;
  const double r2min = p.min_distance_m * p.min_distance_m;
  if (r2 <= r2min) return Geometry{1.0 / r2min, 0.0};
  return Geometry{1.0 / r2, -1.0 / (r2 * r2)};
}

double dead_time_loss(double n_cps, double tau_s) { return n_cps / (1.0 + n_cps * tau_s); }

// Σ k ln μ − μ (without the ln k! constant) and, when asked, its gradient and Fisher information in
// θ = (x, y, ln D₁, ln B).
double log_likelihood(const std::vector<CountSample>& ss, const RadiationFitParams& p, const Vec4& th,
                      Vec4* grad, Mat4* fisher) {
  const double d1 = std::exp(th[2]), b = std::exp(th[3]);
  double ll = 0.0;
  if (grad) grad->setZero();
  if (fisher) fisher->setZero();
  for (const CountSample& s : ss) {
    const Geometry geo = geometry(s, p, th[0], th[1]);
    const double n = p.sensitivity_cps_per_usv_h * (d1 * geo.g + b) + p.tube_background_cps;
    const double mu = std::max(1e-300, s.duration_s * dead_time_loss(n, p.dead_time_s));
    ll += s.counts * std::log(mu) - mu;
    if (!grad && !fisher) continue;
    const double dmu_dn = s.duration_s / ((1.0 + n * p.dead_time_s) * (1.0 + n * p.dead_time_s));
    const double k = p.sensitivity_cps_per_usv_h * dmu_dn;
    Vec4 dmu;
    dmu[0] = k * d1 * geo.dg_dr2 * (-2.0 * (s.x_m - th[0]));
    dmu[1] = k * d1 * geo.dg_dr2 * (-2.0 * (s.y_m - th[1]));
    dmu[2] = k * d1 * geo.g;
    dmu[3] = k * b;
    if (grad) *grad += (s.counts / mu - 1.0) * dmu;
    if (fisher) *fisher += dmu * dmu.transpose() / mu;
  }
  return ll;
}

// Samples merged by place (counts and durations add where the tube stood within a tenth of the search step).
std::vector<CountSample> merge_by_place(const std::vector<CountSample>& in, double cell_m) {
  std::map<std::pair<long, long>, CountSample> bins;
  for (const CountSample& s : in) {
    const auto key = std::make_pair(long(std::floor(s.x_m / cell_m)), long(std::floor(s.y_m / cell_m)));
    auto it = bins.find(key);
    if (it == bins.end()) {
      bins.emplace(key, s);
      continue;
    }
    CountSample& m = it->second;
    const double w = s.duration_s / (m.duration_s + s.duration_s);
    m.x_m += w * (s.x_m - m.x_m);
    m.y_m += w * (s.y_m - m.y_m);
    m.duration_s += s.duration_s;
    m.counts += s.counts;
  }
  std::vector<CountSample> out;
  out.reserve(bins.size());
  for (const auto& kv : bins) out.push_back(kv.second);
  return out;
}

}  // namespace

double expected_counts(const CountSample& s, const RadiationFitParams& p, double x_m, double y_m,
                       double dose_at_1m_usv_h, double background_usv_h) {
  const Geometry geo = geometry(s, p, x_m, y_m);
  const double n = p.sensitivity_cps_per_usv_h * (dose_at_1m_usv_h * geo.g + background_usv_h) + p.tube_background_cps;
  return s.duration_s * dead_time_loss(n, p.dead_time_s);
}

RadiationFit fit_radiation_source(const std::vector<CountSample>& samples, const RadiationFitParams& p) {
  const std::string bad = check(p);
  if (!bad.empty()) throw std::invalid_argument("fit_radiation_source: " + bad);
  std::vector<CountSample> usable;
  usable.reserve(samples.size());
  for (const CountSample& s : samples) {
    if (std::isfinite(s.x_m) && std::isfinite(s.y_m) && std::isfinite(s.duration_s) && s.duration_s > 0.0 &&
        std::isfinite(s.counts) && s.counts >= 0.0)
      usable.push_back(s);
  }
  RadiationFit fit;
  fit.samples = int(usable.size());
  if (usable.size() < 5) return fit;
  const std::vector<CountSample> ss = merge_by_place(usable, std::max(0.02, 0.1 * p.search_step_m));

  // Background only: one rate for every sample.
  double total_counts = 0.0, total_time = 0.0;
  double min_x = ss[0].x_m, max_x = min_x, min_y = ss[0].y_m, max_y = min_y;
  for (const CountSample& s : ss) {
    total_counts += s.counts;
    total_time += s.duration_s;
    min_x = std::min(min_x, s.x_m);
    max_x = std::max(max_x, s.x_m);
    min_y = std::min(min_y, s.y_m);
    max_y = std::max(max_y, s.y_m);
  }
  const double m_bg = total_counts / total_time;
  double ll_bg = 0.0;
  for (const CountSample& s : ss) {
    const double mu = std::max(1e-300, s.duration_s * m_bg);
    ll_bg += s.counts * std::log(mu) - mu;
  }
  const double bg_guess = std::max(1e-6, (m_bg - p.tube_background_cps) / p.sensitivity_cps_per_usv_h);

  // 1. Coarse search: D₁ and B by EM of μ_i = a_i·D₁ + b_i·B + c_i at each candidate (dead time ignored here).
  Vec4 best = Vec4::Zero();
  double best_ll = -INFINITY;
  std::vector<double> a(ss.size());
  // The EM's sums run over the samples that recorded counts (the others add nothing to them): their indices,
  // background coefficients b_i and tube terms c_i once for every candidate.
  std::vector<std::size_t> counted;
  std::vector<double> b_i, c_i;
  for (std::size_t i = 0; i < ss.size(); ++i)
    if (ss[i].counts > 0.0) {
      counted.push_back(i);
      b_i.push_back(ss[i].duration_s * p.sensitivity_cps_per_usv_h);
      c_i.push_back(ss[i].duration_s * p.tube_background_cps);
    }
  const double margin = p.search_margin_m;
  for (double y = min_y - margin; y <= max_y + margin + 1e-9; y += p.search_step_m) {
    for (double x = min_x - margin; x <= max_x + margin + 1e-9; x += p.search_step_m) {
      double sum_a = 0.0;
      for (std::size_t i = 0; i < ss.size(); ++i) {
        a[i] = ss[i].duration_s * p.sensitivity_cps_per_usv_h * geometry(ss[i], p, x, y).g;
        sum_a += a[i];
      }
      const double sum_b = total_time * p.sensitivity_cps_per_usv_h;
      double d1 = bg_guess, b = bg_guess;
      for (int it = 0; it < 20; ++it) {
        double num_a = 0.0, num_b = 0.0;
        for (std::size_t j = 0; j < counted.size(); ++j) {
          const std::size_t i = counted[j];
          const double bi = b_i[j];
          const double mu = a[i] * d1 + bi * b + c_i[j];
          if (mu <= 0.0) continue;
          num_a += ss[i].counts * a[i] / mu;
          num_b += ss[i].counts * bi / mu;
        }
        d1 *= num_a / sum_a;
        b *= num_b / sum_b;
      }
      const Vec4 th(x, y, std::log(std::max(d1, 1e-9)), std::log(std::max(b, 1e-9)));
      const double ll = log_likelihood(ss, p, th, nullptr, nullptr);
      if (ll > best_ll) {
        best_ll = ll;
        best = th;
      }
    }
  }

  // 2. Levenberg–Marquardt on the full model.
  Vec4 th = best, grad;
  Mat4 fisher;
  double ll = log_likelihood(ss, p, th, &grad, &fisher);
  double lambda = 1e-3;
  int it = 0;
  for (; it < 200; ++it) {
    Mat4 h = fisher;
    for (int k = 0; k < 4; ++k) h(k, k) *= 1.0 + lambda;
    for (int k = 0; k < 4; ++k) h(k, k) += 1e-12;
    const Vec4 step = h.ldlt().solve(grad);
    Vec4 trial = th + step;
    trial[2] = std::clamp(trial[2], -30.0, 30.0);
    trial[3] = std::clamp(trial[3], -30.0, 30.0);
    Vec4 g2;
    Mat4 f2;
    const double ll2 = log_likelihood(ss, p, trial, &g2, &f2);
    if (std::isfinite(ll2) && ll2 >= ll) {
      const bool done = ll2 - ll < 1e-9 && step.head<2>().norm() < 1e-6;
      th = trial;
      ll = ll2;
      grad = g2;
      fisher = f2;
      lambda = std::max(1e-9, lambda / 3.0);
      if (done) {
        fit.converged = true;
        break;
      }
    } else {
      lambda *= 4.0;
      if (lambda > 1e12) {
        fit.converged = true;  // no step improves: at the optimum to working precision
        break;
      }
    }
  }
  fit.iterations = it;

  // 3. Uncertainty from the inverse Fisher information.
  fit.x_m = th[0];
  fit.y_m = th[1];
  fit.dose_at_1m_usv_h = std::exp(th[2]);
  fit.background_usv_h = std::exp(th[3]);
  fit.likelihood_ratio = 2.0 * (ll - ll_bg);
  fit.detected = fit.converged && fit.likelihood_ratio >= p.detection_threshold;
  Eigen::FullPivLU<Mat4> lu(fisher);
  if (lu.isInvertible()) {
    const Mat4 cov = lu.inverse();
    fit.sigma_x_m = std::sqrt(std::max(0.0, cov(0, 0)));
    fit.sigma_y_m = std::sqrt(std::max(0.0, cov(1, 1)));
    fit.uncertainty_m = position_sigma_radius_m(cov.topLeftCorner<2, 2>());
    fit.dose_sigma_rel = std::sqrt(std::max(0.0, cov(2, 2)));
  } else {
    fit.uncertainty_m = INFINITY;
    fit.dose_sigma_rel = INFINITY;
  }
  return fit;
}

}  // namespace survey
