#include "nav/costmap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace nav {
namespace {

bool finite(double x) { return std::isfinite(x); }

constexpr float kFar = 1e20f;

// 1-D squared distance transform of f (n samples) into d: the lower envelope of the parabolas
// (x − q)² + f[q] (Felzenszwalb & Huttenlocher). v: the envelope's parabolas, z: their boundaries (n + 1).
void dt_1d(const float* f, int n, float* d, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -1e30;
  z[1] = 1e30;
  for (int q = 1; q < n; ++q) {
    double s;
    for (;;) {
      const int p = v[k];
      s = ((double(f[q]) + double(q) * q) - (double(f[p]) + double(p) * p)) / (2.0 * (q - p));
      if (s > z[k] || k == 0) break;
      --k;
    }
    if (s <= z[k]) {  // k == 0 and the new parabola is lower everywhere
      v[0] = q;
      z[1] = 1e30;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = 1e30;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = double(q - v[k]);
    d[q] = float(dq * dq + f[v[k]]);
  }
}

}  // namespace

void validate(const CostmapParams& p) {
  if (!(finite(p.footprint_length_m) && p.footprint_length_m > 0 && p.footprint_length_m <= 100))
    throw std::invalid_argument("footprint_length_m: must be in (0, 100] m");
  if (!(finite(p.footprint_width_m) && p.footprint_width_m > 0 && p.footprint_width_m <= 100))
    throw std::invalid_argument("footprint_width_m: must be in (0, 100] m");
  if (!(finite(p.inflation_radius_m) && p.inflation_radius_m >= inscribed_radius_m(p) && p.inflation_radius_m <= 100))
    throw std::invalid_argument("inflation_radius_m: must be in [inscribed radius, 100] m");
  if (!(finite(p.cost_scaling_factor_per_m) && p.cost_scaling_factor_per_m >= 0 && p.cost_scaling_factor_per_m <= 1000))
    throw std::invalid_argument("cost_scaling_factor_per_m: must be in [0, 1000] 1/m");
  if (p.unknown_cost > 252) throw std::invalid_argument("unknown_cost: must be in [0, 252]");
  if (!(finite(p.lethal_tip_margin_rad) && p.lethal_tip_margin_rad >= 0 && p.lethal_tip_margin_rad < 1.6))
    throw std::invalid_argument("lethal_tip_margin_rad: must be in [0, 1.6) rad");
  if (!(finite(p.comfortable_tip_margin_rad) && p.comfortable_tip_margin_rad > p.lethal_tip_margin_rad &&
        p.comfortable_tip_margin_rad <= 1.6))
    throw std::invalid_argument("comfortable_tip_margin_rad: must be in (lethal_tip_margin_rad, 1.6] rad");
  if (!(finite(p.max_slope_rad) && p.max_slope_rad > 0 && p.max_slope_rad <= 1.6))
    throw std::invalid_argument("max_slope_rad: must be in (0, 1.6] rad");
  if (p.max_slope_cost > 252) throw std::invalid_argument("max_slope_cost: must be in [0, 252]");
}

double inscribed_radius_m(const CostmapParams& p) { return 0.5 * std::min(p.footprint_length_m, p.footprint_width_m); }

double circumscribed_radius_m(const CostmapParams& p) {
  return 0.5 * std::hypot(p.footprint_length_m, p.footprint_width_m);
}

uint8_t inflation_cost(const CostmapParams& p, double d) {
  if (!(d > 0)) return kCostLethal;
  const double r = inscribed_radius_m(p);
  if (d <= r) return kCostInscribed;
  if (d > p.inflation_radius_m) return kCostFree;
  const double c = (kCostInscribed - 1) * std::exp(-p.cost_scaling_factor_per_m * (d - r));
  return uint8_t(std::clamp(std::lround(c), 0L, long(kCostInscribed - 1)));
}

uint8_t slope_cost(const CostmapParams& p, const TraversabilityCell& cell) {
  if (cell.samples == 0) return kCostFree;
  if (cell.tip_margin_rad < p.lethal_tip_margin_rad || cell.slope_rad > p.max_slope_rad) return kCostLethal;
  const double margin_ramp = std::clamp((p.comfortable_tip_margin_rad - cell.tip_margin_rad) /
                                            (p.comfortable_tip_margin_rad - p.lethal_tip_margin_rad), 0.0, 1.0);
  const double slope_ramp = std::clamp(cell.slope_rad / p.max_slope_rad, 0.0, 1.0);
  return uint8_t(std::lround(p.max_slope_cost * std::max(margin_ramp, slope_ramp)));
}

bool point_in_polygon(const Polygon& polygon, const PointXY& p) {
  const std::vector<PointXY>& v = polygon.vertices;
  const std::size_t n = v.size();
  if (n < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    if ((v[i].y_m > p.y_m) != (v[j].y_m > p.y_m)) {
      const double x = v[j].x_m + (p.y_m - v[j].y_m) * (v[i].x_m - v[j].x_m) / (v[i].y_m - v[j].y_m);
      if (p.x_m < x) inside = !inside;
    }
  }
  return inside;
}

std::vector<uint8_t> polygon_mask(const GridGeometry& g, const Polygon& polygon, bool empty_is_everywhere) {
  const std::vector<PointXY>& v = polygon.vertices;
  const std::size_t n = v.size();
  if (n < 3) return std::vector<uint8_t>(g.cell_count(), empty_is_everywhere ? 1 : 0);
  std::vector<uint8_t> out(g.cell_count(), 0);
  std::vector<double> xs;
  for (int cy = 0; cy < g.height_cells; ++cy) {
    const double y = g.center(0, cy).y_m;
    // The crossings point_in_polygon() counts for a point of this row: edges that straddle y, at x.
    xs.clear();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++)
      if ((v[i].y_m > y) != (v[j].y_m > y))
        xs.push_back(v[j].x_m + (y - v[j].y_m) * (v[i].x_m - v[j].x_m) / (v[i].y_m - v[j].y_m));
    if (xs.empty()) continue;
    std::sort(xs.begin(), xs.end());
    // Inside when the number of crossings strictly right of the centre (px < x) is odd.
    std::size_t at_or_left = 0;
    for (int cx = 0; cx < g.width_cells; ++cx) {
      const double px = g.center(cx, cy).x_m;
      while (at_or_left < xs.size() && !(px < xs[at_or_left])) ++at_or_left;
      out[g.index(cx, cy)] = (xs.size() - at_or_left) % 2 == 1 ? 1 : 0;
    }
  }
  return out;
}

std::vector<float> squared_distance_transform(const GridGeometry& g, const std::vector<uint8_t>& source) {
  const int w = g.width_cells, h = g.height_cells;
  std::vector<float> out(g.cell_count());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = source[i] ? 0.0f : kFar;
  const int n = std::max(w, h);
  const std::size_t un = static_cast<std::size_t>(n);
  std::vector<float> f(un), d(un);
  std::vector<double> z(un + 1);
  std::vector<int> v(un);
  // Columns (along y), then rows (along x).
  for (int cx = 0; cx < w; ++cx) {
    for (int cy = 0; cy < h; ++cy) f[std::size_t(cy)] = out[g.index(cx, cy)];
    dt_1d(f.data(), h, d.data(), v.data(), z.data());
    for (int cy = 0; cy < h; ++cy) out[g.index(cx, cy)] = d[std::size_t(cy)];
  }
  for (int cy = 0; cy < h; ++cy) {
    float* row = &out[g.index(0, cy)];
    std::copy(row, row + w, f.begin());
    dt_1d(f.data(), w, d.data(), v.data(), z.data());
    std::copy(d.begin(), d.begin() + w, row);
  }
  return out;
}

Costmap build_costmap(const OccupancyGrid& grid, const TraversabilityLayer* trav, const std::vector<Polygon>& keep_out,
                      const CostmapParams& p) {
  const GridGeometry& g = grid.geometry();
  return build_costmap_window(grid, trav, keep_out, p, CellWindow{0, 0, g.width_cells - 1, g.height_cells - 1});
}

namespace {

uint8_t unknown_cost_of(const CostmapParams& p) {
  return p.unknown_policy == UnknownPolicy::kLethal ? kCostLethal
         : p.unknown_policy == UnknownPolicy::kHighCost ? p.unknown_cost
                                                        : kCostFree;
}

// The costs of the cells of `win` (already clipped, not empty), as the grid of the window alone gives them,
// written into `out` for the cells of `write` (a part of win).
void compute_window(const OccupancyGrid& grid, const TraversabilityLayer* trav, const std::vector<Polygon>& keep_out,
                    const CostmapParams& p, const CellWindow& win, const CellWindow& write, Costmap& out) {
  const GridGeometry& g = grid.geometry();
  const uint8_t unknown = unknown_cost_of(p);
  // The window as a grid of its own.
  const GridGeometry wg{g.origin_x_m + win.cx0 * g.resolution_m, g.origin_y_m + win.cy0 * g.resolution_m, g.resolution_m,
                        win.cx1 - win.cx0 + 1, win.cy1 - win.cy0 + 1};
  const std::size_t n = wg.cell_count();

  // Lethal sources that are inflated: occupied cells and keep-out cells.
  std::vector<uint8_t> source(n, 0);
  for (int cy = 0; cy < wg.height_cells; ++cy)
    for (int cx = 0; cx < wg.width_cells; ++cx)
      if (grid.state(cx + win.cx0, cy + win.cy0) == CellState::kOccupied) source[wg.index(cx, cy)] = 1;
  for (const Polygon& poly : keep_out) {
    if (poly.vertices.size() < 3) continue;
    double min_x = poly.vertices[0].x_m, max_x = min_x, min_y = poly.vertices[0].y_m, max_y = min_y;
    for (const PointXY& q : poly.vertices) {
      min_x = std::min(min_x, q.x_m); max_x = std::max(max_x, q.x_m);
      min_y = std::min(min_y, q.y_m); max_y = std::max(max_y, q.y_m);
    }
    const CellXY lo = wg.cell_at(min_x, min_y), hi = wg.cell_at(max_x, max_y);
    for (int cy = std::max(lo.cy, 0); cy <= std::min(hi.cy, wg.height_cells - 1); ++cy)
      for (int cx = std::max(lo.cx, 0); cx <= std::min(hi.cx, wg.width_cells - 1); ++cx)
        if (point_in_polygon(poly, wg.center(cx, cy))) source[wg.index(cx, cy)] = 1;
  }

  const std::vector<float> d2 = squared_distance_transform(wg, source);
  // Inflation cost by squared distance in cells.
  const double res = g.resolution_m;
  const double radius_cells = p.inflation_radius_m / res;
  const float max_d2 = float(radius_cells * radius_cells);
  for (int gy = write.cy0; gy <= write.cy1; ++gy) {
    for (int gx = write.cx0; gx <= write.cx1; ++gx) {
      const std::size_t i = wg.index(gx - win.cx0, gy - win.cy0);
      uint8_t c = kCostFree;
      if (source[i]) {
        c = kCostLethal;
      } else if (d2[i] <= max_d2) {
        c = inflation_cost(p, std::sqrt(double(d2[i])) * res);
      }
      if (grid.state(gx, gy) == CellState::kUnknown) c = std::max(c, unknown);
      if (trav) c = std::max(c, slope_cost(p, trav->cell(gx, gy)));
      out.set_cost(gx, gy, c);
    }
  }
}

}  // namespace

Costmap build_costmap_window(const OccupancyGrid& grid, const TraversabilityLayer* trav,
                             const std::vector<Polygon>& keep_out, const CostmapParams& p, CellWindow win) {
  validate(p);
  const GridGeometry& g = grid.geometry();
  if (trav && !(trav->geometry() == g))
    throw std::invalid_argument("traversability: its geometry differs from the occupancy grid's");
  Costmap out(g, unknown_cost_of(p));
  win = win.clipped(g.width_cells, g.height_cells);
  if (win.empty()) return out;
  compute_window(grid, trav, keep_out, p, win, win, out);
  return out;
}

void update_costmap(Costmap& costmap, const OccupancyGrid& grid, const TraversabilityLayer* trav,
                    const std::vector<Polygon>& keep_out, const CostmapParams& p, const CellWindow& changed) {
  validate(p);
  const GridGeometry& g = grid.geometry();
  if (!(costmap.geometry() == g)) throw std::invalid_argument("update_costmap: the costmap's geometry differs from the grid's");
  if (trav && !(trav->geometry() == g))
    throw std::invalid_argument("traversability: its geometry differs from the occupancy grid's");
  // A cell's cost depends on its own state and on the sources within the inflation radius: the cells that can
  // have changed lie within that radius of the change, and their sources within it again.
  const int r = int(std::ceil(p.inflation_radius_m / g.resolution_m)) + 1;
  const CellWindow write = changed.grown(r).clipped(g.width_cells, g.height_cells);
  if (write.empty()) return;
  compute_window(grid, trav, keep_out, p, write.grown(r).clipped(g.width_cells, g.height_cells), write, costmap);
}

}  // namespace nav
