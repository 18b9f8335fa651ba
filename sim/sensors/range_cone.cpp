#include "sim/sensors/range_cone.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/sensors/sensor_common.h"

namespace sim {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.141592653589793238463;
constexpr double kGoldenAngle = 2.399963229728653;  // π (3 − √5)
constexpr double kMinSignalDistance_m = 1e-3;      // distances below count as this in 1/d²
constexpr double kMarchMinStep_m = 0.005;          // heightmap march: smallest step before bisection
constexpr double kGenericStep_m = 0.02;            // ground of unknown kind: sampling step
constexpr int kMarchMaxIterations = 2000;
constexpr int kBisections = 10;  // then one linear interpolation in the bracket
}  // namespace

void validate(const RangerMount& m) {
  const char* who = "RangerMount";
  if (!(std::fabs(m.x_m) <= 5.0)) throw std::invalid_argument("RangerMount: x_m must be in [-5, 5] m");
  require_positive(m.height_m, who, "height_m");
  if (!(m.height_m <= 5.0)) throw std::invalid_argument("RangerMount: height_m must be in (0, 5] m");
  if (!(std::fabs(m.pitch_rad) <= kPi / 2)) throw std::invalid_argument("RangerMount: pitch_rad must be in [-pi/2, pi/2]");
}

RangeCone::RangeCone(const Vl53l0xParams& p, const Obstacles* obstacles, const Ground* ground)
    : p_((validate(p), p)), obstacles_(obstacles), ground_(ground) {
  if (ground_) {
    terrain_ = dynamic_cast<const Terrain*>(ground_);
    if (terrain_) {
      lipschitz_ = std::tan(terrain_->max_slope_deg() * kPi / 180.0) * (1.0 + 1e-9) + 1e-12;
      terrain_max_z_ = terrain_->max_height_m();
    } else if (dynamic_cast<const PlaneGround*>(ground_)) {
      // z = gx·x + gy·y through the origin; its normal gives the grades.
      const GroundContact c = ground_->at(0.0, 0.0);
      plane_ = true;
      plane_gx_ = -c.normal_W.x() / c.normal_W.z();
      plane_gy_ = -c.normal_W.y() / c.normal_W.z();
    }
  }
  // Rays of equal solid angle on the spherical cap of half-angle α (a sunflower spiral: cos θ uniform
  // in [cos α, 1], azimuth advancing by the golden angle).
  const double half = 0.5 * p_.fov_rad;
  const int n = (p_.fov_rad > 0.0) ? p_.cone_rays : 1;
  dirs_S_.reserve(static_cast<size_t>(n));
  w_.assign(static_cast<size_t>(n), 1.0 / n);
  double c2 = 0.0, c3 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double ct = n == 1 ? 1.0 : 1.0 - (i + 0.5) / n * (1.0 - std::cos(half));
    const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
    const double ph = i * kGoldenAngle;
    dirs_S_.emplace_back(ct, st * std::cos(ph), st * std::sin(ph));
    c2 += w_[i] * ct * ct;
    c3 += w_[i] * ct * ct * ct;
  }
  floor_at_1m_ = c3;
  plane_ratio_ = c2 / c3;
  hits_.reserve(static_cast<size_t>(n));
}

Eigen::Matrix3d RangeCone::sensor_frame(const Eigen::Matrix3d& R_WB, double beam_yaw_B_rad, const RangerMount& m) {
  const double cy = std::cos(beam_yaw_B_rad), sy = std::sin(beam_yaw_B_rad);
  const double cp = std::cos(m.pitch_rad), sp = std::sin(m.pitch_rad);
  Eigen::Matrix3d rz, ry;
  rz << cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0;
  ry << cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp;  // positive pitch turns x towards −z (REP 103)
  return R_WB * rz * ry;
}

double RangeCone::ground_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& u, double t_max, double* cos_inc) const {
  if (plane_) {
    const double f0 = o.z() - plane_gx_ * o.x() - plane_gy_ * o.y();
    const double rate = u.z() - plane_gx_ * u.x() - plane_gy_ * u.y();
    double t;
    if (f0 <= 0.0) {
      t = 0.0;
    } else {
      if (rate >= 0.0) return kInf;
      t = -f0 / rate;
      if (t > t_max) return kInf;
    }
    const Eigen::Vector3d nrm = Eigen::Vector3d(-plane_gx_, -plane_gy_, 1.0).normalized();
    *cos_inc = t == 0.0 ? 1.0 : std::fabs(u.dot(nrm));
    return t;
  }
  auto f = [&](double t) {
    const double x = o.x() + t * u.x(), y = o.y() + t * u.y();
    return o.z() + t * u.z() - (terrain_ ? terrain_->height_m(x, y) : ground_->at(x, y).height_m);
  };
  auto normal = [&](double t) {
    const double x = o.x() + t * u.x(), y = o.y() + t * u.y();
    return terrain_ ? terrain_->normal_W(x, y) : ground_->at(x, y).normal_W;
  };
  double f_prev = f(0.0);
  if (f_prev <= 0.0) {
    *cos_inc = 1.0;
    return 0.0;
  }
  double rate = 0.0;  // terrain: bound on how fast the gap can close (m per m of ray)
  if (terrain_) {
    if (std::min(o.z(), o.z() + t_max * u.z()) > terrain_max_z_) return kInf;  // above the highest node
    rate = lipschitz_ * std::hypot(u.x(), u.y()) - u.z();
    if (rate <= 0.0) return kInf;  // the ray climbs faster than the steepest slope
  }
  double t_prev = 0.0;
  for (int it = 0; it < kMarchMaxIterations && t_prev < t_max; ++it) {
    // Heightmap: the gap f cannot close within f / rate (the surface is Lipschitz), so that step is
    // safe; the smallest step may cross it, which the bisection below resolves.
    const double step = terrain_ ? std::max(f_prev / rate, kMarchMinStep_m) : kGenericStep_m;
    const double t = std::min(t_prev + step, t_max);
    const double ft = f(t);
    if (ft <= 0.0) {
      double lo = t_prev, hi = t, f_lo = f_prev, f_hi = ft;
      for (int k = 0; k < kBisections; ++k) {
        const double mid = 0.5 * (lo + hi);
        const double fm = f(mid);
        if (fm > 0.0) {
          lo = mid;
          f_lo = fm;
        } else {
          hi = mid;
          f_hi = fm;
        }
      }
      const double th = f_lo - f_hi > 0.0 ? lo + (hi - lo) * f_lo / (f_lo - f_hi) : hi;
      *cos_inc = std::fabs(u.dot(normal(th)));
      return th;
    }
    t_prev = t;
    f_prev = ft;
  }
  return kInf;
}

ConeReturn RangeCone::cast(const Eigen::Vector3d& origin_W, const Eigen::Matrix3d& R_WS, double cast_range_m) {
  ConeReturn r;
  hits_.clear();
  if (!(cast_range_m > 0.0) || !std::isfinite(cast_range_m) || !origin_W.allFinite() || !R_WS.allFinite()) {
    r.distance_m = kInf;
    return r;
  }
  const Vec2 o2(origin_W.x(), origin_W.y());
  bool inside = false;
  double s_total = 0.0;
  for (size_t i = 0; i < dirs_S_.size(); ++i) {
    const Eigen::Vector3d u = R_WS * dirs_S_[i];
    double t = kInf, c = 0.0;
    bool ground = false;
    const double hn = std::hypot(u.x(), u.y());
    if (obstacles_ && hn > 1e-9) {
      // Obstacles are infinitely tall: the 3D ray meets one where its horizontal projection does.
      const RayHit h = obstacles_->ray_cast(o2, Vec2(u.x(), u.y()), cast_range_m * hn);
      if (h.hit) {
        t = h.distance_m / hn;
        c = t == 0.0 ? 1.0 : std::fabs(u.x() * h.normal_W.x() + u.y() * h.normal_W.y());
      }
    }
    if (ground_) {
      double cg = 0.0;
      const double tg = ground_hit(origin_W, u, std::min(t, cast_range_m), &cg);
      if (tg < t) {
        t = tg;
        c = cg;
        ground = true;
      }
    }
    if (!(t <= cast_range_m)) continue;
    if (t == 0.0) inside = true;
    const double d = std::max(t, kMinSignalDistance_m);
    const double s = w_[i] * c / (d * d);
    hits_.push_back({t, s, ground});
    s_total += s;
    ++r.rays_hit;
    r.rays_ground += ground;
  }
  const double threshold = floor_at_1m_ / (p_.max_range_m * p_.max_range_m);
  r.signal = s_total / threshold;
  if (inside) {
    r.distance_m = 0.0;
    r.reported_share = 1.0;
    return r;
  }
  if (!(s_total >= threshold) || hits_.empty()) {
    r.distance_m = kInf;
    return r;
  }
  std::sort(hits_.begin(), hits_.end(), [](const Hit& a, const Hit& b) { return a.d < b.d; });
  // Walk the surfaces from the nearest until they carry return_share of the signal.
  const double need = p_.return_share * s_total * (1.0 - 1e-12);
  double acc = 0.0, num = 0.0;
  size_t i = 0;
  while (i < hits_.size()) {
    size_t j = i;
    while (j + 1 < hits_.size() && hits_[j + 1].d - hits_[j].d <= p_.surface_gap_m) ++j;
    for (size_t k = i; k <= j; ++k) {
      acc += hits_[k].s;
      num += hits_[k].s * hits_[k].d;
      r.ground_in_return = r.ground_in_return || hits_[k].ground;
    }
    i = j + 1;
    if (acc >= need) break;
  }
  r.reported_share = acc / s_total;
  r.distance_m = acc > 0.0 ? num / acc / plane_ratio_ : kInf;
  return r;
}

}  // namespace sim
