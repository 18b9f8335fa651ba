#include "survey/field_fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "survey/fit_covariance.h"

namespace survey {

namespace {

using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;

// Parameters: b, a, cx, cy, log s.
double model(const Vec5& p, double x, double y, Vec5* grad) {
  const double s = std::exp(p[4]);
  const double dx = x - p[2], dy = y - p[3];
  const double r2 = dx * dx + dy * dy;
  const double g = std::exp(-r2 / (2 * s * s));
  if (grad) {
    (*grad)[0] = 1;
    (*grad)[1] = g;
    (*grad)[2] = p[1] * g * dx / (s * s);
    (*grad)[3] = p[1] * g * dy / (s * s);
    (*grad)[4] = p[1] * g * r2 / (s * s);  // d/d(log s)
  }
  return p[0] + p[1] * g;
}

double cost(const std::vector<FieldSample>& d, const Vec5& p) {
  double c = 0;
  for (const FieldSample& q : d) {
    const double r = q.value - model(p, q.x_m, q.y_m, nullptr);
    c += r * r;
  }
  return c;
}

}  // namespace

double field_value(const FieldFit& f, double x, double y) {
  const double dx = x - f.x_m, dy = y - f.y_m;
  return f.background + f.amplitude * std::exp(-(dx * dx + dy * dy) / (2 * f.width_m * f.width_m));
}

FieldFit fit_field_source(const std::vector<FieldSample>& samples, double gx, double gy, const FieldFitParams& prm) {
  FieldFit f;
  std::vector<FieldSample> d;
  for (const FieldSample& q : samples)
    if (std::isfinite(q.value) && std::hypot(q.x_m - gx, q.y_m - gy) <= prm.radius_m) d.push_back(q);
  f.samples = int(d.size());
  if (f.samples < prm.min_samples) return f;
  // First guess: the background is the median, the amplitude the extreme reading's excess over it, centred on
  // the guess, half the fit radius wide.
  std::vector<double> v;
  for (const FieldSample& q : d) v.push_back(q.value);
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  const double med = v[v.size() / 2];
  double extreme = med;
  for (const FieldSample& q : d) extreme = prm.sign > 0 ? std::max(extreme, q.value) : std::min(extreme, q.value);
  if (prm.sign * (extreme - med) <= 0) return f;
  Vec5 p;
  p << med, extreme - med, gx, gy, std::log(std::clamp(0.25 * prm.radius_m, prm.min_width_m, prm.max_width_m));
  double c = cost(d, p), lambda = 1e-2;
  Mat5 jtj;
  int it = 0;
  bool converged = false;
  for (; it < prm.max_iterations; ++it) {
    jtj.setZero();
    Vec5 jtr = Vec5::Zero(), g;
    for (const FieldSample& q : d) {
      const double r = q.value - model(p, q.x_m, q.y_m, &g);
      jtj += g * g.transpose();
      jtr += g * r;
    }
    bool stepped = false;
    for (int k = 0; k < 10 && !stepped; ++k) {
      Mat5 a = jtj;
      for (int i = 0; i < 5; ++i) a(i, i) += lambda * std::max(jtj(i, i), 1e-12);
      const Vec5 step = a.ldlt().solve(jtr);
      Vec5 q = p + step;
      q[4] = std::clamp(q[4], std::log(prm.min_width_m), std::log(prm.max_width_m));
      const double cq = cost(d, q);
      if (std::isfinite(cq) && cq < c) {
        const double rel = (c - cq) / std::max(c, 1e-300);
        p = q;
        c = cq;
        lambda = std::max(lambda * 0.3, 1e-9);
        stepped = true;
        if (rel < 1e-9 || step.head<4>().norm() < 1e-6) converged = true;
      } else {
        lambda *= 10;
      }
    }
    if (!stepped) converged = true;  // no descent left: a minimum (of the damped problem)
    if (converged) break;
  }
  f.iterations = it + 1;
  const int dof = f.samples - 5;
  if (!converged || dof <= 0) return f;
  const double var = c / dof;
  // The covariance of the final point.
  const auto cov = least_squares_covariance<5>(d, var, [&](const FieldSample& q, Vec5& g) {
    model(p, q.x_m, q.y_m, &g);
  });
  if (!cov) return f;
  const double sigma_a = std::sqrt(std::max(0.0, (*cov)(1, 1)));
  f.x_m = p[2];
  f.y_m = p[3];
  f.background = p[0];
  f.amplitude = p[1];
  f.width_m = std::exp(p[4]);
  f.peak = p[0] + p[1];
  f.uncertainty_m = position_sigma_radius_m(cov->block<2, 2>(2, 2));
  f.residual_std = std::sqrt(var);
  double nearest = INFINITY;
  for (const FieldSample& q : d) nearest = std::min(nearest, std::hypot(q.x_m - p[2], q.y_m - p[3]));
  const double width_tol = 1.001;
  f.ok = std::isfinite(f.uncertainty_m) && prm.sign * f.amplitude > std::max(prm.min_amplitude, 3 * sigma_a) &&
         f.width_m > prm.min_width_m * width_tol && f.width_m < prm.max_width_m / width_tol &&
         nearest <= prm.max_extrapolation_m;
  return f;
}

}  // namespace survey
