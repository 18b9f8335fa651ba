#include "nav/scan_matcher.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "nav/param_check.h"

namespace nav {

namespace {

// One-dimensional squared Euclidean distance transform of f (Felzenszwalb & Huttenlocher 2012): d[q] =
// min_p (q − p)² + f[p], with "no site" as a large finite value. v, z are scratch of sizes n and n + 1.
constexpr double kFar = 1e20;

void edt_1d(const double* f, double* d, int n, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -kFar * 10;
  z[1] = kFar * 10;
  for (int q = 1; q < n; ++q) {
    double s;
    for (;;) {
      const int r = v[k];
      s = ((f[q] + double(q) * q) - (f[r] + double(r) * r)) / (2.0 * (q - r));
      if (s > z[k] || k == 0) break;
      --k;
    }
    if (s <= z[k]) {  // k == 0 and the new parabola is lower everywhere: replace
      v[0] = q;
      z[1] = kFar * 10;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kFar * 10;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = double(q) - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

LikelihoodField::LikelihoodField(const OccupancyGridView& g, double max_distance_m)
    : res_(g.resolution_m), ox_(g.origin_x_m), oy_(g.origin_y_m), w_(g.width), h_(g.height),
      max_distance_m_(max_distance_m) {
  if (!(std::isfinite(g.resolution_m) && g.resolution_m > 0 && g.resolution_m <= 100))
    throw std::invalid_argument("resolution_m: must be a number in (0, 100] m");
  if (!(std::isfinite(g.origin_x_m) && std::isfinite(g.origin_y_m)))
    throw std::invalid_argument("origin: must be finite");
  if (g.width < 1 || g.height < 1 || double(g.width) * g.height > double(1 << 26))
    throw std::invalid_argument("width, height: must be ≥ 1 with at most 2^26 cells");
  if (!g.occupied) throw std::invalid_argument("occupied: no function given");
  if (!(max_distance_m > 0 && max_distance_m <= 100))
    throw std::invalid_argument("max_distance_m: must be a number in (0, 100] m");
  const int n = std::max(w_, h_);
  std::vector<double> grid(size_t(w_) * h_), f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  for (int iy = 0; iy < h_; ++iy)
    for (int ix = 0; ix < w_; ++ix) {
      const bool occ = g.occupied(ix, iy);
      occupied_cells_ += occ;
      grid[size_t(iy) * w_ + ix] = occ ? 0.0 : kFar;
    }
  for (int ix = 0; ix < w_; ++ix) {  // columns
    for (int iy = 0; iy < h_; ++iy) f[iy] = grid[size_t(iy) * w_ + ix];
    edt_1d(f.data(), d.data(), h_, v.data(), z.data());
    for (int iy = 0; iy < h_; ++iy) grid[size_t(iy) * w_ + ix] = d[iy];
  }
  dist_.resize(size_t(w_) * h_);
  for (int iy = 0; iy < h_; ++iy) {  // rows
    for (int ix = 0; ix < w_; ++ix) f[ix] = grid[size_t(iy) * w_ + ix];
    edt_1d(f.data(), d.data(), w_, v.data(), z.data());
    for (int ix = 0; ix < w_; ++ix)
      dist_[size_t(iy) * w_ + ix] = static_cast<float>(std::min(max_distance_m_, std::sqrt(d[ix]) * res_));
  }
}

double LikelihoodField::at(int ix, int iy) const {
  if (ix < 0 || iy < 0 || ix >= w_ || iy >= h_) return max_distance_m_;
  return dist_[size_t(iy) * w_ + ix];
}

double LikelihoodField::distance_nearest_m(double x, double y) const {
  const double u = (x - ox_) / res_, w = (y - oy_) / res_;
  if (!(u >= 0 && w >= 0 && u < w_ && w < h_)) return max_distance_m_;
  return dist_[size_t(w) * w_ + size_t(u)];
}

double LikelihoodField::distance_m(double x, double y) const {
  double gx, gy;
  return distance_m(x, y, gx, gy);
}

double LikelihoodField::distance_m(double x, double y, double& gx, double& gy) const {
  gx = gy = 0;
  if (!(std::isfinite(x) && std::isfinite(y))) return max_distance_m_;
  const double u = (x - ox_) / res_ - 0.5, w = (y - oy_) / res_ - 0.5;
  if (u < -1 || w < -1 || u > w_ || w > h_) return max_distance_m_;
  const int i0 = static_cast<int>(std::floor(u)), j0 = static_cast<int>(std::floor(w));
  const double fx = u - i0, fy = w - j0;
  const double d00 = at(i0, j0), d10 = at(i0 + 1, j0), d01 = at(i0, j0 + 1), d11 = at(i0 + 1, j0 + 1);
  gx = ((1 - fy) * (d10 - d00) + fy * (d11 - d01)) / res_;
  gy = ((1 - fx) * (d01 - d00) + fx * (d11 - d10)) / res_;
  return (1 - fy) * ((1 - fx) * d00 + fx * d10) + fy * ((1 - fx) * d01 + fx * d11);
}

std::string validate(const ScanMatchParams& p) {
  const std::string e = first_out_of_range({
      {"search_xy_m", p.search_xy_m, 0, 10},
      {"search_yaw_rad", p.search_yaw_rad, 0, 3.2},
      {"search_step_xy_m", p.search_step_xy_m, 1e-3, 1},
      {"search_step_yaw_rad", p.search_step_yaw_rad, 1e-4, 1},
      {"sigma_m", p.sigma_m, 1e-4, 1},
      {"huber_m", p.huber_m, 1e-4, 10},
      {"max_iterations", double(p.max_iterations), 0, 1000},
      {"inlier_distance_m", p.inlier_distance_m, 1e-4, 10},
      {"min_inlier_fraction", p.min_inlier_fraction, 0, 1},
      {"min_points", double(p.min_points), 3, 1e6},
      {"normal_radius_m", p.normal_radius_m, 1e-3, 10},
      {"max_sigma_m", p.max_sigma_m, 1e-5, 100},
      {"min_information_ratio", p.min_information_ratio, 0, 1},
      {"max_correction_m", p.max_correction_m, 0, 100},
      {"max_correction_rad", p.max_correction_rad, 0, 4},
      {"correlative_gain", p.correlative_gain, 1e-6, 1},
      {"min_normal_agreement", p.min_normal_agreement, 0, 1},
  });
  if (!e.empty()) return e;
  if (p.search_xy_m / p.search_step_xy_m > 200 || p.search_yaw_rad / p.search_step_yaw_rad > 200)
    return "search_step_xy_m, search_step_yaw_rad: at most 200 steps each side";
  return {};
}

const char* to_string(ScanMatchStatus s) {
  switch (s) {
    case ScanMatchStatus::kOk: return "ok";
    case ScanMatchStatus::kTooFewPoints: return "too_few_points";
    case ScanMatchStatus::kPoorMatch: return "poor_match";
    case ScanMatchStatus::kDegenerate: return "degenerate";
  }
  return "?";
}

ScanMatchResult match_scan(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points_B,
                           const Pose2d& prior, const ScanMatchParams& p) {
  const std::string err = validate(p);
  if (!err.empty()) throw std::invalid_argument(err);
  ScanMatchResult res;
  res.pose = prior;
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(points_B.size());
  for (const auto& q : points_B)
    if (q.allFinite()) pts.push_back(q);
  res.points = static_cast<int>(pts.size());
  if (res.points < p.min_points || !(std::isfinite(prior.x_m) && std::isfinite(prior.y_m) &&
                                     std::isfinite(prior.yaw_rad)))
    return res;
  const size_t n = pts.size();

  // --- Correlative search: the best cell-level alignment in the window (ties go to the prior) ---
  const double sc2 = 2 * std::pow(std::max(p.sigma_m, p.search_step_xy_m), 2);
  const int nxy = static_cast<int>(std::floor(p.search_xy_m / p.search_step_xy_m + 1e-9));
  const int nyaw = p.estimate_yaw ? static_cast<int>(std::floor(p.search_yaw_rad / p.search_step_yaw_rad + 1e-9)) : 0;
  std::vector<Eigen::Vector2d> rot(n);
  double best = -1;
  Pose2d best_pose = prior;
  for (int a = -nyaw; a <= nyaw; ++a) {
    const double yaw = prior.yaw_rad + a * p.search_step_yaw_rad;
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (size_t i = 0; i < n; ++i)
      rot[i] = Eigen::Vector2d(prior.x_m + c * pts[i].x() - s * pts[i].y(), prior.y_m + s * pts[i].x() + c * pts[i].y());
    for (int bx = -nxy; bx <= nxy; ++bx)
      for (int by = -nxy; by <= nxy; ++by) {
        const double dx = bx * p.search_step_xy_m, dy = by * p.search_step_xy_m;
        double score = 0;
        for (size_t i = 0; i < n; ++i) {
          const double d = field.distance_nearest_m(rot[i].x() + dx, rot[i].y() + dy);
          score += 1.0 / (1.0 + d * d / sc2);
        }
        // A tiny preference for small corrections breaks ties on flat (degenerate) landscapes.
        score -= 1e-6 * n * (std::abs(bx) + std::abs(by) + std::abs(a));
        if (score > best) {
          best = score;
          best_pose = Pose2d{prior.x_m + dx, prior.y_m + dy, yaw};
        }
      }
  }

  // --- Surface normals of the sweep ---
  // The information uses each point's surface normal from its neighbours in the sweep (a line fit within
  // normal_radius_m), not the field's gradient: a wall drawn into cells is a staircase whose gradient has
  // components along the wall, which would make a featureless corridor look constrained along its axis.
  std::vector<Eigen::Vector2d> normal_B(n, Eigen::Vector2d::Zero());
  {
    const double r2max = p.normal_radius_m * p.normal_radius_m;
    for (size_t i = 0; i < n; ++i) {
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      int k = 0;
      for (size_t j = 0; j < n; ++j)
        if ((pts[j] - pts[i]).squaredNorm() <= r2max) {
          mean += pts[j];
          ++k;
        }
      if (k < 3) continue;
      mean /= k;
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      for (size_t j = 0; j < n; ++j)
        if ((pts[j] - pts[i]).squaredNorm() <= r2max) cov += (pts[j] - mean) * (pts[j] - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e2(cov);
      // A line: the smaller spread across it than along it; else (a corner, a blob) no normal.
      if (e2.eigenvalues()(0) <= 0.1 * e2.eigenvalues()(1)) normal_B[i] = e2.eigenvectors().col(0);
    }
  }
  // --- Gauss–Newton (Levenberg-damped) on the point-to-map distances with Huber weights ---
  auto cost_and_system = [&](const Pose2d& q, Eigen::Matrix3d* H, Eigen::Vector3d* g) {
    const double c = std::cos(q.yaw_rad), s = std::sin(q.yaw_rad);
    double cost = 0;
    if (H) H->setZero();
    if (g) g->setZero();
    for (size_t i = 0; i < n; ++i) {
      const double sx = c * pts[i].x() - s * pts[i].y(), sy = s * pts[i].x() + c * pts[i].y();
      double gx, gy;
      const double d = field.distance_m(q.x_m + sx, q.y_m + sy, gx, gy);
      if (d >= field.max_distance_m()) {  // no information outside the field's reach: a constant cost
        cost += p.huber_m * (field.max_distance_m() - 0.5 * p.huber_m);
        continue;
      }
      // A point on a line of the sweep is pulled only across that line: the residual is its offset from
      // the nearest wall (d along the field's gradient) projected on its own normal. Near the end of a wall
      // the map has drawn so far, the gradient runs along the wall, not across it, and such a point would
      // otherwise drag the sweep back onto the mapped part (a pull along a featureless corridor).
      double r = d;
      Eigen::Vector3d J(gx, gy, -gx * sy + gy * sx);
      if (normal_B[i].squaredNorm() > 0) {
        const double nx = c * normal_B[i].x() - s * normal_B[i].y(), ny = s * normal_B[i].x() + c * normal_B[i].y();
        const double gn = std::hypot(gx, gy);
        const double along = gn > 1e-9 ? (gx * nx + gy * ny) / gn : 0.0;
        // The signed offset along the normal (the gradient points away from the wall); none where the map's
        // nearest wall does not run along the sweep's line (the end of a wall drawn so far, a corner).
        r = std::abs(along) >= p.min_normal_agreement || d < 0.5 * field.resolution_m() ? d * along : 0.0;
        J = r != 0.0 ? Eigen::Vector3d(nx, ny, -nx * sy + ny * sx) : Eigen::Vector3d::Zero();
      }
      const double ad = std::abs(r);
      const double w = ad <= p.huber_m ? 1.0 : p.huber_m / ad;
      cost += ad <= p.huber_m ? 0.5 * r * r : p.huber_m * (ad - 0.5 * p.huber_m);
      if (H) {
        *H += w * J * J.transpose();
        *g += w * J * r;
      }
    }
    return cost;
  };
  auto refine = [&](Pose2d q, double& cost, int& iterations) {
    Eigen::Matrix3d H;
    Eigen::Vector3d g;
    cost = cost_and_system(q, &H, &g);
    double mu = 1e-3;
    iterations = 0;
    for (int it = 0; it < p.max_iterations; ++it) {
      iterations = it + 1;
      Eigen::Matrix3d A = H;
      A.diagonal() += mu * H.diagonal() + Eigen::Vector3d::Constant(1e-9);
      Eigen::Vector3d rhs = g;
      if (!p.estimate_yaw) {  // the heading is held: solve for the translation alone
        A.row(2).setZero();
        A.col(2).setZero();
        A(2, 2) = 1;
        rhs(2) = 0;
      }
      const Eigen::Vector3d delta = -A.ldlt().solve(rhs);
      if (!delta.allFinite()) break;
      const Pose2d cand{q.x_m + delta(0), q.y_m + delta(1), q.yaw_rad + delta(2)};
      Eigen::Matrix3d Hc;
      Eigen::Vector3d gc;
      const double cc = cost_and_system(cand, &Hc, &gc);
      if (cc <= cost) {
        q = cand;
        cost = cc;
        H = Hc;
        g = gc;
        mu = std::max(1e-6, mu * 0.3);
        if (std::abs(delta(0)) < 1e-5 && std::abs(delta(1)) < 1e-5 && std::abs(delta(2)) < 1e-5) break;
      } else {
        mu *= 10;
        if (mu > 1e6) break;
      }
    }
    return q;
  };
  // From the correlative optimum and from the prior: the correlative score counts a point by its distance
  // to any wall, so points just beyond the end of a wall the map has drawn so far pull the sweep back along
  // it; the projected residuals do not. The correlative start wins only by a clearly lower cost.
  double cost_corr = 0, cost_prior = 0;
  int it_corr = 0, it_prior = 0;
  const Pose2d q_corr = refine(best_pose, cost_corr, it_corr);
  const Pose2d q_prior = refine(prior, cost_prior, it_prior);
  const bool use_corr = cost_corr < p.correlative_gain * cost_prior;
  const Pose2d q = use_corr ? q_corr : q_prior;
  res.iterations = use_corr ? it_corr : it_prior;
  res.pose = q;

  // --- Quality, information, covariance, degeneracy ---
  const double c = std::cos(q.yaw_rad), s = std::sin(q.yaw_rad);
  Eigen::Matrix3d Hi = Eigen::Matrix3d::Zero();
  int inliers = 0;
  double sum_d2 = 0, score = 0, r2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const double sx = c * pts[i].x() - s * pts[i].y(), sy = s * pts[i].x() + c * pts[i].y();
    double gx, gy;
    const double d = field.distance_m(q.x_m + sx, q.y_m + sy, gx, gy);
    score += std::exp(-d * d / (2 * p.sigma_m * p.sigma_m));
    r2 += pts[i].squaredNorm();
    if (d < p.inlier_distance_m) {
      ++inliers;
      sum_d2 += d * d;
      if (normal_B[i].squaredNorm() > 0) {
        const double nx = c * normal_B[i].x() - s * normal_B[i].y(), ny = s * normal_B[i].x() + c * normal_B[i].y();
        // Only where the map's wall runs the same way as the sweep's line (not at the end of a mapped wall,
        // where the nearest occupied cell lies along the line): the projected residual's weight.
        const double gn = std::hypot(gx, gy);
        const double along = d < 0.5 * field.resolution_m() ? 1.0 : (gn > 1e-9 ? std::abs(gx * nx + gy * ny) / gn : 0.0);
        const Eigen::Vector3d J = along * Eigen::Vector3d(nx, ny, -nx * sy + ny * sx);
        Hi += J * J.transpose();
      }
    }
  }
  res.inlier_fraction = double(inliers) / n;
  res.score = score / n;
  res.rms_m = inliers ? std::sqrt(sum_d2 / inliers) : 0;
  const double sigma = std::max(p.sigma_m, res.rms_m);
  Hi /= sigma * sigma;
  if (!p.estimate_yaw) {
    // The heading was not matched: no information about it, and the translation's alone.
    Hi.row(2).setZero();
    Hi.col(2).setZero();
  }
  const double radius = std::max(0.1, std::sqrt(r2 / n));
  const Eigen::Vector3d scale(1, 1, 1 / radius);
  const Eigen::Matrix3d Hs = scale.asDiagonal() * Hi * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Hs);
  double lmin = std::max(0.0, es.eigenvalues()(0)), lmax = std::max(0.0, es.eigenvalues()(2));
  res.degenerate_direction = es.eigenvectors().col(0).normalized();
  if (!p.estimate_yaw) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e2(Hs.topLeftCorner<2, 2>());
    lmin = std::max(0.0, e2.eigenvalues()(0));
    lmax = std::max(0.0, e2.eigenvalues()(1));
    res.degenerate_direction = Eigen::Vector3d(e2.eigenvectors()(0, 0), e2.eigenvectors()(1, 0), 0).normalized();
  }
  {
    Eigen::Index imax;
    res.degenerate_direction.cwiseAbs().maxCoeff(&imax);
    if (res.degenerate_direction(imax) < 0) res.degenerate_direction = -res.degenerate_direction;  // largest +
  }
  res.weakest_sigma_m = lmin > 0 ? 1 / std::sqrt(lmin) : std::numeric_limits<double>::infinity();
  if (!p.estimate_yaw) {
    res.covariance = Eigen::Matrix3d::Identity() * 1e6;
    const Eigen::Matrix2d h2 = Hi.topLeftCorner<2, 2>();
    if (lmin > 0 && std::abs(h2.determinant()) > 0) {
      const Eigen::Matrix2d c2 = h2.inverse();
      res.covariance.topLeftCorner<2, 2>() = 0.5 * (c2 + c2.transpose());
    }
  }
  Eigen::LDLT<Eigen::Matrix3d> ldlt(Hi);
  if (!p.estimate_yaw) {
  } else if (lmin > 0 && ldlt.info() == Eigen::Success) {
    res.covariance = ldlt.solve(Eigen::Matrix3d::Identity());
    res.covariance = 0.5 * (res.covariance + res.covariance.transpose()).eval();
  } else {
    res.covariance = Eigen::Matrix3d::Identity() * 1e6;
  }
  const double corr_xy = std::hypot(q.x_m - prior.x_m, q.y_m - prior.y_m);
  const double corr_yaw = std::abs(wrap_angle_rad(q.yaw_rad - prior.yaw_rad));
  if (res.inlier_fraction < p.min_inlier_fraction || corr_xy > p.max_correction_m ||
      corr_yaw > p.max_correction_rad)
    res.status = ScanMatchStatus::kPoorMatch;
  else if (res.weakest_sigma_m > p.max_sigma_m || lmin < p.min_information_ratio * lmax)
    res.status = ScanMatchStatus::kDegenerate;
  else
    res.status = ScanMatchStatus::kOk;
  return res;
}

std::string validate(const RelocaliseParams& p) {
  std::string e = first_out_of_range({{"search_xy_m", p.search_xy_m, 1e-3, 10},
                                      {"search_yaw_rad", p.search_yaw_rad, 0, M_PI},
                                      {"step_xy_m", p.step_xy_m, 1e-3, p.search_xy_m},
                                      {"step_yaw_rad", p.step_yaw_rad, 1e-4, M_PI},
                                      {"sigma_m", p.sigma_m, 1e-4, 10},
                                      {"rival_ratio", p.rival_ratio, 1e-3, 0.999},
                                      {"rival_distance_m", p.rival_distance_m, 1e-3, 100},
                                      {"line_spread_m", p.line_spread_m, 1e-4, 100},
                                      {"min_score", p.min_score, 0, 1}});
  if (!e.empty()) return e;
  e = validate(p.refine);
  return e.empty() ? e : "refine." + e;
}

RelocaliseResult relocalise_scan(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points_B,
                                 const Pose2d& prior, const RelocaliseParams& p) {
  const std::string err = validate(p);
  if (!err.empty()) throw std::invalid_argument(err);
  RelocaliseResult out;
  out.match.pose = prior;
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(points_B.size());
  for (const auto& q : points_B)
    if (q.allFinite()) pts.push_back(q);
  out.match.points = int(pts.size());
  if (out.match.points < p.refine.min_points ||
      !(std::isfinite(prior.x_m) && std::isfinite(prior.y_m) && std::isfinite(prior.yaw_rad)))
    return out;
  const size_t n = pts.size();
  const int nxy = int(std::floor(p.search_xy_m / p.step_xy_m + 1e-9));
  const int nyaw = int(std::floor(p.search_yaw_rad / p.step_yaw_rad + 1e-9));
  const int side = 2 * nxy + 1;
  const double sc2 = 2 * p.sigma_m * p.sigma_m;
  // Best score over the headings at each translation (rivals are told apart by where, not how turned).
  std::vector<double> best_at(size_t(side) * side, -1.0);
  std::vector<Eigen::Vector2d> rot(n);
  double best = -1;
  Pose2d best_pose = prior;
  int best_bx = 0, best_by = 0, best_a = 0;
  for (int a = -nyaw; a <= nyaw; ++a) {
    const double yaw = prior.yaw_rad + a * p.step_yaw_rad;
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (size_t i = 0; i < n; ++i)
      rot[i] = Eigen::Vector2d(prior.x_m + c * pts[i].x() - s * pts[i].y(), prior.y_m + s * pts[i].x() + c * pts[i].y());
    for (int bx = -nxy; bx <= nxy; ++bx)
      for (int by = -nxy; by <= nxy; ++by) {
        const double dx = bx * p.step_xy_m, dy = by * p.step_xy_m;
        double score = 0;
        for (size_t i = 0; i < n; ++i) {
          const double d = field.distance_nearest_m(rot[i].x() + dx, rot[i].y() + dy);
          score += 1.0 / (1.0 + d * d / sc2);
        }
        score /= double(n);
        double& cell = best_at[size_t(by + nxy) * side + size_t(bx + nxy)];
        cell = std::max(cell, score);
        // Ties go to the smaller correction.
        if (score > best + 1e-12 || (std::abs(score - best) <= 1e-12 && std::abs(bx) + std::abs(by) + std::abs(a) <
                                                                           std::abs(best_bx) + std::abs(best_by) + std::abs(best_a))) {
          best = score;
          best_pose = Pose2d{prior.x_m + dx, prior.y_m + dy, yaw};
          best_bx = bx, best_by = by, best_a = a;
        }
      }
  }
  out.best_score = best;
  // Rivals: translations far from the best that fit nearly as well.
  std::vector<Eigen::Vector2d> offsets;
  for (int by = -nxy; by <= nxy; ++by)
    for (int bx = -nxy; bx <= nxy; ++bx) {
      const double sc = best_at[size_t(by + nxy) * side + size_t(bx + nxy)];
      const Eigen::Vector2d o((bx - best_bx) * p.step_xy_m, (by - best_by) * p.step_xy_m);
      if (o.norm() <= p.rival_distance_m || sc < p.rival_ratio * best) continue;
      offsets.push_back(o);
      out.rival_score = std::max(out.rival_score, sc);
    }
  out.rivals = int(offsets.size());
  Eigen::Vector2d line = Eigen::Vector2d::Zero();
  if (!offsets.empty()) {
    // Spread of the rivals' offsets about the best (not their mean: a line must pass through the best).
    Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
    for (const Eigen::Vector2d& o : offsets) m += o * o.transpose();
    m /= double(offsets.size());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(m);
    // A line needs points along it: one or two rivals are other places the sweep fits, not a corridor.
    if (offsets.size() >= 3 && std::sqrt(std::max(0.0, es.eigenvalues()(0))) <= p.line_spread_m) line = es.eigenvectors().col(1);
    else out.ambiguous = true;
  }
  // The best on the window's edge: the optimum may lie beyond it.
  const bool on_edge = std::abs(best_bx) == nxy || std::abs(best_by) == nxy || (nyaw > 0 && std::abs(best_a) == nyaw);
  if (out.ambiguous || on_edge || best < p.min_score) {
    out.match.status = ScanMatchStatus::kPoorMatch;
    out.match.pose = best_pose;
    return out;
  }
  ScanMatchParams r = p.refine;
  r.search_xy_m = p.step_xy_m;
  r.search_step_xy_m = std::min(r.search_step_xy_m, p.step_xy_m);
  r.search_yaw_rad = p.step_yaw_rad;
  r.search_step_yaw_rad = std::min(r.search_step_yaw_rad, p.step_yaw_rad);
  r.max_correction_m = 1.5 * p.step_xy_m;
  r.max_correction_rad = 1.5 * p.step_yaw_rad;
  // match_scan takes body-frame points and a prior to place them: the best candidate is that prior.
  out.match = match_scan(field, pts, best_pose, r);
  if (line.squaredNorm() > 0 && out.match.status == ScanMatchStatus::kOk) {
    out.match.status = ScanMatchStatus::kDegenerate;
    out.match.degenerate_direction = Eigen::Vector3d(line.x(), line.y(), 0).normalized();
  }
  return out;
}

}  // namespace nav
