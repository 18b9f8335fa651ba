#include "survey/plume_fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "survey/fit_covariance.h"

namespace survey {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

}  // namespace

// Abramowitz & Stegun 9.8.1–9.8.8 (|error| below about 2e−7 relative): e^{−z}·K₀ and K₁ are formed as
// e^{shift − z}·poly/√z for z ≥ 2, so that the plume's exp(κ·d) and the decay combine without overflow.
void bessel_k01_scaled(double z, double shift, double& k0, double& k1) {
  if (z <= 2.0) {
    const double t = z / 3.75, t2 = t * t;
    const double i0 = 1.0 + t2 * (3.5156229 + t2 * (3.0899424 + t2 * (1.2067492 + t2 * (0.2659732 + t2 * (0.0360768 + t2 * 0.0045813)))));
    const double i1 = z * (0.5 + t2 * (0.87890594 + t2 * (0.51498869 + t2 * (0.15084934 + t2 * (0.02658733 + t2 * (0.00301532 + t2 * 0.00032411))))));
    const double h = 0.5 * z, h2 = h * h, lg = std::log(h);
    const double e = std::exp(shift);
    k0 = e * (-lg * i0 - 0.57721566 + h2 * (0.42278420 + h2 * (0.23069756 + h2 * (0.03488590 + h2 * (0.00262698 + h2 * (0.00010750 + h2 * 0.00000740))))));
    k1 = e * (z * lg * i1 + 1.0 + h2 * (0.15443144 + h2 * (-0.67278579 + h2 * (-0.18156897 + h2 * (-0.01919402 + h2 * (-0.00110404 + h2 * -0.00004686)))))) / z;
    return;
  }
  const double u = 2.0 / z;
  const double e = std::exp(shift - z) / std::sqrt(z);
  k0 = e * (1.25331414 + u * (-0.07832358 + u * (0.02189568 + u * (-0.01062446 + u * (0.00587872 + u * (-0.00251540 + u * 0.00053208))))));
  k1 = e * (1.25331414 + u * (0.23498619 + u * (-0.03655620 + u * (0.01504268 + u * (-0.00780353 + u * (0.00325614 + u * -0.00068245))))));
}

namespace {

// Parameters θ: b, ln A, sx, sy, κx, κy.
double model(const PlumeFitParams& p, const Vec6& th, double x, double y, Vec6* grad) {
  const double dx = x - th[2], dy = y - th[3];
  const double kx = th[4], ky = th[5];
  const double rho = std::sqrt(dx * dx + dy * dy + p.core_m * p.core_m);
  const double beta = std::sqrt(kx * kx + ky * ky + p.min_decay_per_m * p.min_decay_per_m);
  const double a = std::exp(th[1]);
  const double z = beta * rho;
  double ek0, ek1;  // exp(κ·d)·K₀(z), exp(κ·d)·K₁(z)
  bessel_k01_scaled(z, kx * dx + ky * dy, ek0, ek1);
  const double aek = a * ek0;
  if (grad) {
    (*grad)[0] = 1.0;
    (*grad)[1] = aek;
    (*grad)[2] = a * (-kx * ek0 + ek1 * beta * dx / rho);
    (*grad)[3] = a * (-ky * ek0 + ek1 * beta * dy / rho);
    (*grad)[4] = a * (dx * ek0 - ek1 * rho * kx / beta);
    (*grad)[5] = a * (dy * ek0 - ek1 * rho * ky / beta);
  }
  return th[0] + aek;
}

double cost(const PlumeFitParams& p, const std::vector<FieldSample>& d, const Vec6& th) {
  double c = 0;
  for (const FieldSample& q : d) {
    const double r = q.value - model(p, th, q.x_m, q.y_m, nullptr);
    c += r * r;
  }
  return c;
}

// Levenberg–Marquardt from th; returns whether it converged, with the cost and iterations.
bool descend(const PlumeFitParams& p, const std::vector<FieldSample>& d, Vec6& th, double& c, int& iterations) {
  c = cost(p, d, th);
  if (!std::isfinite(c)) return false;
  double lambda = 1e-2;
  Mat6 jtj;
  for (iterations = 0; iterations < p.max_iterations; ++iterations) {
    jtj.setZero();
    Vec6 jtr = Vec6::Zero(), g;
    for (const FieldSample& q : d) {
      const double r = q.value - model(p, th, q.x_m, q.y_m, &g);
      jtj += g * g.transpose();
      jtr += g * r;
    }
    bool stepped = false, done = false;
    for (int k = 0; k < 12 && !stepped; ++k) {
      Mat6 a = jtj;
      for (int i = 0; i < 6; ++i) a(i, i) += lambda * std::max(jtj(i, i), 1e-12);
      const Vec6 step = a.ldlt().solve(jtr);
      Vec6 t = th + step;
      t[1] = std::clamp(t[1], -40.0, 40.0);
      const double kn = std::hypot(t[4], t[5]);
      if (kn > p.max_drift_per_m) t.tail<2>() *= p.max_drift_per_m / kn;
      const double ct = cost(p, d, t);
      if (std::isfinite(ct) && ct < c) {
        const double rel = (c - ct) / std::max(c, 1e-300);
        th = t;
        c = ct;
        lambda = std::max(lambda * 0.3, 1e-9);
        stepped = true;
        if (rel < 1e-10 || step.segment<2>(2).norm() < 1e-6) done = true;
      } else {
        lambda *= 10;
      }
    }
    if (!stepped || done) return true;  // no descent left, or settled
  }
  return false;
}

}  // namespace

double plume_value(const PlumeFitParams& p, double x_m, double y_m, double sx_m, double sy_m, double strength,
                   double background, double kx, double ky) {
  Vec6 th;
  th << background, std::log(std::max(strength, 1e-300)), sx_m, sy_m, kx, ky;
  return model(p, th, x_m, y_m, nullptr);
}

PlumeFit fit_plume_source(const std::vector<FieldSample>& samples, double gx, double gy, const PlumeFitParams& prm) {
  PlumeFit f;
  std::vector<FieldSample> d;
  for (const FieldSample& q : samples)
    if (std::isfinite(q.value) && std::isfinite(q.x_m) && std::isfinite(q.y_m) &&
        std::hypot(q.x_m - gx, q.y_m - gy) <= prm.radius_m)
      d.push_back(q);
  f.samples = int(d.size());
  if (f.samples < prm.min_samples || !(prm.core_m > 0) || !(prm.min_decay_per_m > 0)) return f;
  // Start: the median as background; a strength that puts the highest reading's excess where it was read.
  std::vector<double> v;
  for (const FieldSample& q : d) v.push_back(q.value);
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  const double med = v[v.size() / 2];
  const FieldSample* top = &d[0];
  for (const FieldSample& q : d)
    if (q.value > top->value) top = &q;
  if (!(top->value > med)) return f;
  const double rho_top = std::sqrt(std::pow(top->x_m - gx, 2) + std::pow(top->y_m - gy, 2) + prm.core_m * prm.core_m);
  const double k = prm.start_drift_per_m;
  const double starts[5][2] = {{0, 0}, {k, 0}, {-k, 0}, {0, k}, {0, -k}};
  Vec6 best;
  double best_c = INFINITY;
  int best_it = 0;
  bool best_conv = false;
  for (const auto& s : starts) {
    const double beta = std::sqrt(s[0] * s[0] + s[1] * s[1] + prm.min_decay_per_m * prm.min_decay_per_m);
    double ek0, ek1;
    bessel_k01_scaled(beta * rho_top, s[0] * (top->x_m - gx) + s[1] * (top->y_m - gy), ek0, ek1);
    const double a0 = (top->value - med) / std::max(1e-300, ek0);
    Vec6 th;
    th << med, std::log(std::max(a0, 1e-300)), gx, gy, s[0], s[1];
    double c = INFINITY;
    int it = 0;
    const bool conv = descend(prm, d, th, c, it);
    if (std::isfinite(c) && c < best_c) best = th, best_c = c, best_it = it, best_conv = conv;
  }
  f.iterations = best_it;
  const int dof = f.samples - 6;
  if (!best_conv || dof <= 0 || !std::isfinite(best_c)) return f;
  const double var = best_c / dof;
  const auto cov = least_squares_covariance<6>(d, var, [&](const FieldSample& q, Vec6& g) {
    model(prm, best, q.x_m, q.y_m, &g);
  });
  if (!cov) return f;
  f.x_m = best[2];
  f.y_m = best[3];
  f.background = best[0];
  f.strength = std::exp(best[1]);
  f.drift_x_per_m = best[4];
  f.drift_y_per_m = best[5];
  f.peak = model(prm, best, best[2], best[3], nullptr);
  f.uncertainty_m = position_sigma_radius_m(cov->block<2, 2>(2, 2));
  f.residual_std = std::sqrt(var);
  f.rss = best_c;
  double nearest = INFINITY;
  for (const FieldSample& q : d) nearest = std::min(nearest, std::hypot(q.x_m - best[2], q.y_m - best[3]));
  const double sigma_ln_a = std::sqrt(std::max(0.0, (*cov)(1, 1)));  // relative standard error of A
  f.ok = std::isfinite(f.uncertainty_m) && sigma_ln_a < 1.0 / 3.0 &&
         std::hypot(best[4], best[5]) < prm.max_drift_per_m * 0.999 && nearest <= prm.max_extrapolation_m;
  return f;
}

}  // namespace survey
