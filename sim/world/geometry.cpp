#include "sim/world/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
Vec2 perp_left(const Vec2& v) { return Vec2(-v.y(), v.x()); }
bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

// The rectangle as centre, unit axes and half extents.
struct RectFrame {
  Vec2 c, ux, uy;
  double hl, hw;
  explicit RectFrame(const OrientedRect& r)
      : c(r.center_W),
        ux(std::cos(r.yaw_rad), std::sin(r.yaw_rad)),
        uy(-std::sin(r.yaw_rad), std::cos(r.yaw_rad)),
        hl(0.5 * std::max(0.0, r.length_m)),
        hw(0.5 * std::max(0.0, r.width_m)) {}
  double extent_along(const Vec2& n) const { return hl * std::abs(ux.dot(n)) + hw * std::abs(uy.dot(n)); }
  Vec2 vertex(int i) const {
    const double sx = (i == 0 || i == 3) ? 1.0 : -1.0;
    const double sy = (i < 2) ? 1.0 : -1.0;
    return c + sx * hl * ux + sy * hw * uy;
  }
};

// Bounding boxes of the query shapes.
void box_of(const Circle& s, Vec2* lo, Vec2* hi) {
  const double r = std::max(0.0, s.radius_m);
  *lo = s.center_W - Vec2(r, r);
  *hi = s.center_W + Vec2(r, r);
}
void box_of(const RectFrame& f, Vec2* lo, Vec2* hi) {
  const Vec2 e(f.extent_along(Vec2::UnitX()), f.extent_along(Vec2::UnitY()));
  *lo = f.c - e;
  *hi = f.c + e;
}

Vec2 center_of(const Circle& s) { return s.center_W; }
Vec2 center_of(const RectFrame& f) { return f.c; }
double extent_along(const Circle& s, const Vec2&) { return std::max(0.0, s.radius_m); }
double extent_along(const RectFrame& f, const Vec2& n) { return f.extent_along(n); }

Contact make_contact(double depth, const Vec2& n, const Vec2& p, int id) {
  Contact c;
  c.colliding = true;
  c.depth_m = depth;
  c.normal_W = n;
  c.point_W = p;
  c.obstacle_id = id;
  return c;
}

// Circle against one segment. `seg_normal` is used only when the centre lies on the segment.
Contact circle_vs_segment(const Circle& s, const Vec2& a, const Vec2& b, const Vec2& seg_normal, int id) {
  const double r = std::max(0.0, s.radius_m);
  const Vec2 q = closest_point_on_segment(s.center_W, a, b);
  const Vec2 dv = s.center_W - q;
  const double d = dv.norm();
  if (d >= r) return Contact{};
  Vec2 n = d > 1e-12 ? Vec2(dv / d) : seg_normal;
  if (n.squaredNorm() == 0.0) n = Vec2::UnitX();
  return make_contact(r - d, n, q, id);
}

Contact circle_vs_disc(const Circle& s, const Vec2& c0, double r0, int id) {
  const double r = std::max(0.0, s.radius_m);
  const Vec2 dv = s.center_W - c0;
  const double d = dv.norm();
  const double depth = r + r0 - d;
  if (depth <= 0.0) return Contact{};
  const Vec2 n = d > 1e-12 ? Vec2(dv / d) : Vec2(Vec2::UnitX());
  return make_contact(depth, n, c0 + r0 * n, id);
}

// Separating-axis test of the rectangle against the segment [a, b] (a thin convex body). Axes: the two
// rectangle axes and the segment normal (skipped for a zero-length segment).
Contact rect_vs_segment(const RectFrame& f, const Vec2& a, const Vec2& b, int id) {
  Vec2 axes[3] = {f.ux, f.uy, Vec2::Zero()};
  int n_axes = 2;
  const Vec2 e = b - a;
  const double len = e.norm();
  if (len > 1e-12) axes[n_axes++] = perp_left(e / len);
  double best = kInf;
  Vec2 best_n = Vec2::Zero();
  int best_axis = 0;
  for (int i = 0; i < n_axes; ++i) {
    const Vec2& k = axes[i];
    const double rc = f.c.dot(k), re = f.extent_along(k);
    const double sa = a.dot(k), sb = b.dot(k);
    const double smin = std::min(sa, sb), smax = std::max(sa, sb);
    const double rmin = rc - re, rmax = rc + re;
    if (rmax <= smin || smax <= rmin) return Contact{};  // separated (touching is not a contact)
    // Moving the rectangle +k by (smax - rmin) or -k by (rmax - smin) separates it along k; the smaller
    // is the one on the side of the rectangle's centre.
    const double d_pos = smax - rmin, d_neg = rmax - smin;
    if (d_pos < best) {
      best = d_pos;
      best_n = k;
      best_axis = i;
    }
    if (d_neg < best) {
      best = d_neg;
      best_n = -k;
      best_axis = i;
    }
  }
  Vec2 p;
  if (best_axis < 2) {
    // A rectangle face: the segment end deepest inside the rectangle (the obstacle lies towards -n, so
    // its deepest point has the largest projection on n), clipped into the rectangle.
    const double pa = a.dot(best_n), pb = b.dot(best_n);
    p = std::abs(pa - pb) < 1e-12 ? Vec2(0.5 * (a + b)) : (pa > pb ? a : b);
    const Vec2 l = p - f.c;
    const double lx = std::clamp(l.dot(f.ux), -f.hl, f.hl), ly = std::clamp(l.dot(f.uy), -f.hw, f.hw);
    p = f.c + lx * f.ux + ly * f.uy;
  } else {
    // The segment's normal: the rectangle corner(s) deepest behind the segment, projected onto it.
    double lo = kInf;
    for (int i = 0; i < 4; ++i) lo = std::min(lo, f.vertex(i).dot(best_n));
    Vec2 sum = Vec2::Zero();
    int cnt = 0;
    for (int i = 0; i < 4; ++i) {
      const Vec2 v = f.vertex(i);
      if (v.dot(best_n) <= lo + 1e-9) {
        sum += v;
        ++cnt;
      }
    }
    p = closest_point_on_segment(sum / cnt, a, b);
  }
  return make_contact(best, best_n, p, id);
}

Contact rect_vs_disc(const RectFrame& f, const Vec2& c0, double r0, int id) {
  const Vec2 d = c0 - f.c;
  const double px = d.dot(f.ux), py = d.dot(f.uy);
  const double qx = std::clamp(px, -f.hl, f.hl), qy = std::clamp(py, -f.hw, f.hw);
  if (qx != px || qy != py) {
    const Vec2 q = f.c + qx * f.ux + qy * f.uy;  // closest point of the rectangle to the disc centre
    const Vec2 dv = q - c0;
    const double dist = dv.norm();
    if (dist >= r0) return Contact{};
    const Vec2 n = dist > 1e-12 ? Vec2(dv / dist) : Vec2(Vec2::UnitX());
    return make_contact(r0 - dist, n, q, id);
  }
  // Disc centre inside the rectangle: push the rectangle so the disc leaves through the nearest face.
  const double dx = f.hl - std::abs(px), dy = f.hw - std::abs(py);
  if (dx <= dy) {
    const Vec2 n = (px >= 0 ? -1.0 : 1.0) * f.ux;
    return make_contact(dx + r0, n, c0, id);
  }
  const Vec2 n = (py >= 0 ? -1.0 : 1.0) * f.uy;
  return make_contact(dy + r0, n, c0, id);
}

Contact shape_vs_segment(const Circle& s, const Vec2& a, const Vec2& b, const Vec2& n, int id) {
  return circle_vs_segment(s, a, b, n, id);
}
Contact shape_vs_segment(const RectFrame& f, const Vec2& a, const Vec2& b, const Vec2&, int id) {
  return rect_vs_segment(f, a, b, id);
}
Contact shape_vs_disc(const Circle& s, const Vec2& c, double r, int id) { return circle_vs_disc(s, c, r, id); }
Contact shape_vs_disc(const RectFrame& f, const Vec2& c, double r, int id) { return rect_vs_disc(f, c, r, id); }

// Ray o + t·d (|d| = 1) against a segment; returns t ≥ 0 or +inf.
double ray_vs_segment(const Vec2& o, const Vec2& d, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double len = e.norm();
  if (len <= 1e-12) return kInf;  // a point: measure zero for a ray
  const Vec2 ao = a - o;
  const double denom = cross(d, e);
  if (std::abs(denom) <= 1e-12 * len) {
    // Parallel: only a collinear segment can be hit, end-on.
    if (std::abs(cross(ao, d)) > 1e-9 * (1.0 + ao.norm())) return kInf;
    const double ta = ao.dot(d), tb = (b - o).dot(d);
    if (ta < 0 && tb < 0) return kInf;
    if ((ta <= 0) != (tb <= 0) || ta == 0 || tb == 0) return 0.0;
    return std::min(ta, tb);
  }
  const double t = cross(ao, e) / denom;
  const double s = cross(ao, d) / denom;
  constexpr double kTol = 1e-12;  // so a ray cannot slip through the joint of two segments
  if (t < 0 || s < -kTol || s > 1 + kTol) return kInf;
  return t;
}

// Ray against a disc from outside; +inf when missed.
double ray_vs_disc(const Vec2& o, const Vec2& d, const Vec2& c, double r) {
  if (r <= 0) return kInf;
  const Vec2 f = o - c;
  const double b = f.dot(d);
  const double cc = f.squaredNorm() - r * r;
  if (cc <= 0) return 0.0;
  const double disc = b * b - cc;
  if (disc < 0) return kInf;
  const double t = -b - std::sqrt(disc);
  return t >= 0 ? t : kInf;
}

}  // namespace

Vec2 closest_point_on_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double ee = e.squaredNorm();
  if (ee <= 0.0) return a;
  const double s = std::clamp((p - a).dot(e) / ee, 0.0, 1.0);
  return a + s * e;
}

bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& poly) {
  const size_t n = poly.size();
  if (n < 3) return false;
  bool in = false;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) in = !in;
    }
  }
  return in;
}

double polygon_signed_area(const std::vector<Vec2>& poly) {
  double s = 0.0;
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) s += cross(poly[i], poly[(i + 1) % n]);
  return 0.5 * s;
}

int Obstacles::add_wall(const std::vector<Vec2>& points, bool closed) {
  if (points.size() < 2)
    throw std::invalid_argument("wall: needs at least 2 points, got " + std::to_string(points.size()));
  for (size_t i = 0; i < points.size(); ++i) {
    if (!finite(points[i])) throw std::invalid_argument("wall: point " + std::to_string(i) + " is not finite");
  }
  const int id = next_id_++;
  const size_t n = points.size();
  const size_t n_seg = closed && n > 2 ? n : n - 1;
  for (size_t i = 0; i < n_seg; ++i) {
    const Vec2& a = points[i];
    const Vec2& b = points[(i + 1) % n];
    const double len = (b - a).norm();
    const Vec2 nrm = len > 1e-12 ? perp_left((b - a) / len) : Vec2(Vec2::Zero());
    segments_.push_back(Segment{a, b, nrm, id, -1});
  }
  invalidate();
  return id;
}

int Obstacles::add_polygon(const std::vector<Vec2>& vertices) {
  if (vertices.size() < 3) {
    throw std::invalid_argument("polygon: needs at least 3 vertices, got " + std::to_string(vertices.size()));
  }
  for (size_t i = 0; i < vertices.size(); ++i) {
    if (!finite(vertices[i])) throw std::invalid_argument("polygon: vertex " + std::to_string(i) + " is not finite");
  }
  const double area = polygon_signed_area(vertices);
  if (!(std::abs(area) > 1e-12)) throw std::invalid_argument("polygon: zero area (collinear or repeated vertices)");
  const int id = next_id_++;
  Polygon poly;
  poly.vertices = vertices;
  poly.lo = poly.hi = vertices[0];
  for (const Vec2& v : vertices) {
    poly.lo = poly.lo.cwiseMin(v);
    poly.hi = poly.hi.cwiseMax(v);
  }
  poly.first_segment = segments_.size();
  poly.segment_count = vertices.size();
  poly.obstacle_id = id;
  const double outward = area > 0 ? -1.0 : 1.0;  // CCW: outward is the right-hand side of each edge
  for (size_t i = 0; i < vertices.size(); ++i) {
    const Vec2& a = vertices[i];
    const Vec2& b = vertices[(i + 1) % vertices.size()];
    const double len = (b - a).norm();
    const Vec2 nrm = len > 1e-12 ? Vec2(outward * perp_left((b - a) / len)) : Vec2(Vec2::Zero());
    segments_.push_back(Segment{a, b, nrm, id, static_cast<int>(polygons_.size())});
  }
  polygons_.push_back(std::move(poly));
  invalidate();
  return id;
}

int Obstacles::add_circle(const Vec2& center_W, double radius_m) {
  if (!finite(center_W)) throw std::invalid_argument("circle: centre is not finite");
  if (!(radius_m >= 0) || !std::isfinite(radius_m)) {
    throw std::invalid_argument("circle: radius_m must be finite and >= 0, got " + std::to_string(radius_m));
  }
  const int id = next_id_++;
  discs_.push_back(Disc{center_W, radius_m, id});
  invalidate();
  return id;
}

Obstacles::CellRange Obstacles::cells_of_box(const Vec2& lo, const Vec2& hi) const {
  const Grid& g = grid_;
  CellRange r{0, 0, -1, -1};
  if (g.nx == 0 || g.ny == 0) return r;
  const double fx0 = (lo.x() - g.lo.x()) / g.cell_m, fx1 = (hi.x() - g.lo.x()) / g.cell_m;
  const double fy0 = (lo.y() - g.lo.y()) / g.cell_m, fy1 = (hi.y() - g.lo.y()) / g.cell_m;
  if (!(fx1 >= 0 && fy1 >= 0 && fx0 < g.nx && fy0 < g.ny)) return r;  // also rejects NaN
  r.x0 = std::max(0, static_cast<int>(std::floor(fx0)));
  r.y0 = std::max(0, static_cast<int>(std::floor(fy0)));
  r.x1 = std::min(g.nx - 1, static_cast<int>(std::floor(fx1)));
  r.y1 = std::min(g.ny - 1, static_cast<int>(std::floor(fy1)));
  return r;
}

void Obstacles::build_index(double cell_m) {
  grid_ = Grid{};
  const size_t n_prim = segments_.size() + discs_.size();
  if (n_prim == 0) {
    index_valid_ = true;
    return;
  }
  Vec2 lo(kInf, kInf), hi(-kInf, -kInf);
  std::vector<std::pair<Vec2, Vec2>> boxes(n_prim);
  for (size_t i = 0; i < segments_.size(); ++i) {
    boxes[i] = {segments_[i].a.cwiseMin(segments_[i].b), segments_[i].a.cwiseMax(segments_[i].b)};
  }
  for (size_t j = 0; j < discs_.size(); ++j) {
    const Vec2 r(discs_[j].r, discs_[j].r);
    boxes[segments_.size() + j] = {discs_[j].c - r, discs_[j].c + r};
  }
  for (const auto& b : boxes) {
    lo = lo.cwiseMin(b.first);
    hi = hi.cwiseMax(b.second);
  }
  // Pad every box a little so that a hit point rounded onto a cell boundary is still in a listed cell.
  const double pad = 1e-9 * (1.0 + (hi - lo).maxCoeff());
  for (auto& b : boxes) {
    b.first -= Vec2(pad, pad);
    b.second += Vec2(pad, pad);
  }
  lo -= Vec2(pad, pad);
  hi += Vec2(pad, pad);
  const double wx = std::max(hi.x() - lo.x(), 1e-6), wy = std::max(hi.y() - lo.y(), 1e-6);
  double cell = cell_m;
  if (!(cell > 0) || !std::isfinite(cell)) cell = std::max(0.25, std::sqrt(wx * wy / static_cast<double>(n_prim)));
  constexpr double kMaxCells = 1e6;
  if ((wx / cell + 1) * (wy / cell + 1) > kMaxCells) cell = std::sqrt(wx * wy / kMaxCells) * 1.01 + 1e-9;
  Grid& g = grid_;
  g.cell_m = cell;
  g.lo = lo;
  g.nx = static_cast<int>(std::floor(wx / cell)) + 1;
  g.ny = static_cast<int>(std::floor(wy / cell)) + 1;
  g.range.resize(n_prim);
  std::vector<uint32_t> count(static_cast<size_t>(g.nx) * g.ny + 1, 0);
  for (size_t i = 0; i < n_prim; ++i) {
    g.range[i] = cells_of_box(boxes[i].first, boxes[i].second);
    const CellRange& r = g.range[i];
    for (int y = r.y0; y <= r.y1; ++y)
      for (int x = r.x0; x <= r.x1; ++x) ++count[static_cast<size_t>(y) * g.nx + x];
  }
  g.start.assign(count.size(), 0);
  for (size_t c = 1; c < count.size(); ++c) g.start[c] = g.start[c - 1] + count[c - 1];
  g.items.resize(g.start.back());
  std::vector<uint32_t> fill(g.start.begin(), g.start.end() - 1);
  for (size_t i = 0; i < n_prim; ++i) {
    const CellRange& r = g.range[i];
    for (int y = r.y0; y <= r.y1; ++y)
      for (int x = r.x0; x <= r.x1; ++x) g.items[fill[static_cast<size_t>(y) * g.nx + x]++] = static_cast<uint32_t>(i);
  }
  index_valid_ = true;
}

template <class Shape, class Fn>
void Obstacles::for_each_contact(const Shape& shape, Fn&& fn) const {
  const Vec2 c = center_of(shape);
  // Solid polygons that contain the shape's centre give one deep contact each, instead of edge contacts.
  constexpr int kMaxDeep = 8;
  int deep[kMaxDeep];
  int n_deep = 0;
  for (size_t k = 0; k < polygons_.size() && n_deep < kMaxDeep; ++k) {
    const Polygon& poly = polygons_[k];
    if ((c.array() < poly.lo.array()).any() || (c.array() > poly.hi.array()).any()) continue;
    if (!point_in_polygon(c, poly.vertices)) continue;
    deep[n_deep++] = static_cast<int>(k);
    double best = kInf;
    Vec2 q_best = c, n_best = Vec2::UnitX();
    for (size_t s = poly.first_segment; s < poly.first_segment + poly.segment_count; ++s) {
      const Vec2 q = closest_point_on_segment(c, segments_[s].a, segments_[s].b);
      const double d = (q - c).norm();
      if (d < best) {
        best = d;
        q_best = q;
        n_best = d > 1e-12 ? Vec2((q - c) / d) : segments_[s].normal;
      }
    }
    if (n_best.squaredNorm() == 0.0) n_best = Vec2::UnitX();
    fn(make_contact(best + extent_along(shape, n_best), n_best, q_best, poly.obstacle_id));
  }
  auto is_deep = [&](int polygon) {
    for (int i = 0; i < n_deep; ++i)
      if (deep[i] == polygon) return true;
    return false;
  };
  auto visit = [&](size_t prim) {
    if (prim < segments_.size()) {
      const Segment& s = segments_[prim];
      if (s.polygon >= 0 && is_deep(s.polygon)) return;
      const Contact ct = shape_vs_segment(shape, s.a, s.b, s.normal, s.obstacle_id);
      if (ct.colliding) fn(ct);
    } else {
      const Disc& d = discs_[prim - segments_.size()];
      const Contact ct = shape_vs_disc(shape, d.c, d.r, d.obstacle_id);
      if (ct.colliding) fn(ct);
    }
  };
  if (!index_valid_) {
    for (size_t i = 0; i < segments_.size() + discs_.size(); ++i) visit(i);
    return;
  }
  Vec2 lo, hi;
  box_of(shape, &lo, &hi);
  const CellRange q = cells_of_box(lo, hi);
  for (int y = q.y0; y <= q.y1; ++y) {
    for (int x = q.x0; x <= q.x1; ++x) {
      const size_t cell = static_cast<size_t>(y) * grid_.nx + x;
      for (uint32_t k = grid_.start[cell]; k < grid_.start[cell + 1]; ++k) {
        const uint32_t prim = grid_.items[k];
        const CellRange& r = grid_.range[prim];
        // Visit each primitive once: in the first cell of its overlap with the query range.
        if (x != std::max(r.x0, q.x0) || y != std::max(r.y0, q.y0)) continue;
        visit(prim);
      }
    }
  }
}

Contact Obstacles::penetration(const Circle& shape) const {
  Contact best;
  for_each_contact(shape, [&](const Contact& c) {
    if (c.depth_m > best.depth_m) best = c;
  });
  return best;
}

Contact Obstacles::penetration(const OrientedRect& shape) const {
  const RectFrame f(shape);
  Contact best;
  for_each_contact(f, [&](const Contact& c) {
    if (c.depth_m > best.depth_m) best = c;
  });
  return best;
}

void Obstacles::contacts(const Circle& shape, std::vector<Contact>& out) const {
  out.clear();
  for_each_contact(shape, [&](const Contact& c) { out.push_back(c); });
}

void Obstacles::contacts(const OrientedRect& shape, std::vector<Contact>& out) const {
  out.clear();
  const RectFrame f(shape);
  for_each_contact(f, [&](const Contact& c) { out.push_back(c); });
}

bool Obstacles::bounds(Vec2* lo, Vec2* hi) const {
  if (segments_.empty() && discs_.empty()) return false;
  Vec2 l(INFINITY, INFINITY), h(-INFINITY, -INFINITY);
  for (const Segment& s : segments_) {
    l = l.cwiseMin(s.a).cwiseMin(s.b);
    h = h.cwiseMax(s.a).cwiseMax(s.b);
  }
  for (const Disc& d : discs_) {
    l = l.cwiseMin(d.c - Vec2(d.r, d.r));
    h = h.cwiseMax(d.c + Vec2(d.r, d.r));
  }
  *lo = l;
  *hi = h;
  return true;
}

bool Obstacles::inside(const Vec2& p) const {
  for (const Disc& d : discs_) {
    if ((p - d.c).squaredNorm() <= d.r * d.r && d.r > 0) return true;
  }
  for (const Polygon& poly : polygons_) {
    if ((p.array() < poly.lo.array()).any() || (p.array() > poly.hi.array()).any()) continue;
    if (point_in_polygon(p, poly.vertices)) return true;
  }
  return false;
}

double Obstacles::distance_m(const Vec2& p) const {
  if (inside(p)) return 0.0;
  double best = kInf;
  for (const Segment& s : segments_) best = std::min(best, (p - closest_point_on_segment(p, s.a, s.b)).norm());
  for (const Disc& d : discs_) best = std::min(best, std::max(0.0, (p - d.c).norm() - d.r));
  return best;
}

RayHit Obstacles::ray_cast(const Vec2& origin, double yaw_rad, double max_range_m) const {
  return ray_cast(origin, Vec2(std::cos(yaw_rad), std::sin(yaw_rad)), max_range_m);
}

RayHit Obstacles::ray_cast(const Vec2& o, const Vec2& direction, double max_range_m) const {
  RayHit h;
  h.distance_m = std::isfinite(max_range_m) ? std::max(0.0, max_range_m) : 0.0;
  h.point_W = o;
  const double dn = direction.norm();
  if (!finite(o) || !(dn > 0) || !std::isfinite(dn) || !(max_range_m > 0) || !std::isfinite(max_range_m)) return h;
  const Vec2 d = direction / dn;
  h.point_W = o + max_range_m * d;

  if (inside(o)) {
    int id = -1;
    for (const Disc& disc : discs_)
      if (id < 0 && disc.r > 0 && (o - disc.c).squaredNorm() <= disc.r * disc.r) id = disc.obstacle_id;
    for (const Polygon& poly : polygons_)
      if (id < 0 && point_in_polygon(o, poly.vertices)) id = poly.obstacle_id;
    h.hit = true;
    h.distance_m = 0.0;
    h.point_W = o;
    h.normal_W = -d;
    h.obstacle_id = id;
    return h;
  }

  double best_t = kInf;
  size_t best_prim = 0;
  auto test = [&](size_t prim) {
    double t;
    if (prim < segments_.size()) {
      t = ray_vs_segment(o, d, segments_[prim].a, segments_[prim].b);
    } else {
      const Disc& disc = discs_[prim - segments_.size()];
      t = ray_vs_disc(o, d, disc.c, disc.r);
    }
    if (t < best_t) {
      best_t = t;
      best_prim = prim;
    }
  };

  if (!index_valid_) {
    for (size_t i = 0; i < segments_.size() + discs_.size(); ++i) test(i);
  } else if (grid_.nx > 0) {
    // Clip the ray to the grid box, then walk the cells it crosses (Amanatides & Woo).
    const Grid& g = grid_;
    const Vec2 glo = g.lo, ghi = g.lo + Vec2(g.nx * g.cell_m, g.ny * g.cell_m);
    double t0 = 0.0, t1 = max_range_m;
    bool in_box = true;
    for (int a = 0; a < 2 && in_box; ++a) {
      if (d[a] == 0.0) {
        if (o[a] < glo[a] || o[a] > ghi[a]) in_box = false;
      } else {
        double ta = (glo[a] - o[a]) / d[a], tb = (ghi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) in_box = false;
      }
    }
    if (in_box) {
      const Vec2 p = o + t0 * d;
      int ix = std::clamp(static_cast<int>(std::floor((p.x() - glo.x()) / g.cell_m)), 0, g.nx - 1);
      int iy = std::clamp(static_cast<int>(std::floor((p.y() - glo.y()) / g.cell_m)), 0, g.ny - 1);
      const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
      double t_max_x = kInf, t_max_y = kInf, dt_x = kInf, dt_y = kInf;
      if (d.x() != 0.0) {
        const double bx = glo.x() + (ix + (step_x > 0 ? 1 : 0)) * g.cell_m;
        t_max_x = (bx - o.x()) / d.x();
        dt_x = g.cell_m / std::abs(d.x());
      }
      if (d.y() != 0.0) {
        const double by = glo.y() + (iy + (step_y > 0 ? 1 : 0)) * g.cell_m;
        t_max_y = (by - o.y()) / d.y();
        dt_y = g.cell_m / std::abs(d.y());
      }
      for (int guard = 0; guard < g.nx + g.ny + 4; ++guard) {
        const size_t cell = static_cast<size_t>(iy) * g.nx + ix;
        for (uint32_t k = g.start[cell]; k < g.start[cell + 1]; ++k) test(g.items[k]);
        const double t_exit = std::min(t_max_x, t_max_y);
        if (best_t <= t_exit || t_exit > t1) break;
        if (t_max_x < t_max_y) {
          ix += step_x;
          t_max_x += dt_x;
        } else {
          iy += step_y;
          t_max_y += dt_y;
        }
        if (ix < 0 || iy < 0 || ix >= g.nx || iy >= g.ny) break;
      }
    }
  }

  if (!(best_t <= max_range_m)) return h;
  h.hit = true;
  h.distance_m = best_t;
  h.point_W = o + best_t * d;
  if (best_prim < segments_.size()) {
    const Segment& s = segments_[best_prim];
    Vec2 n = s.normal;
    if (n.dot(d) > 0) n = -n;
    if (std::abs(n.dot(d)) < 1e-12) n = -d;  // end-on hit of a collinear segment
    h.normal_W = n;
    h.obstacle_id = s.obstacle_id;
  } else {
    const Disc& disc = discs_[best_prim - segments_.size()];
    const Vec2 n = h.point_W - disc.c;
    h.normal_W = n.norm() > 1e-12 ? Vec2(n.normalized()) : Vec2(-d);
    h.obstacle_id = disc.obstacle_id;
  }
  return h;
}

}  // namespace sim
