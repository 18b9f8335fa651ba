#include "sim/world/terrain.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/world/pgm.h"

namespace sim {
namespace {

constexpr double kRadToDeg = 57.295779513082320876798;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

void check_finite(double v, const char* where, const char* field) {
  if (!std::isfinite(v)) bad(std::string(where) + ": " + field + " must be finite");
}
void check_positive(double v, const char* where, const char* field) {
  if (!(v > 0) || !std::isfinite(v))
    bad(std::string(where) + ": " + field + " must be finite and > 0, got " + std::to_string(v));
}
void check_non_negative(double v, const char* where, const char* field) {
  if (!(v >= 0) || !std::isfinite(v))
    bad(std::string(where) + ": " + field + " must be finite and >= 0, got " + std::to_string(v));
}

void validate_surface(const Surface& s, const char* where) {
  check_non_negative(s.friction_coeff, where, "friction_coeff");
  check_non_negative(s.rolling_resistance_coeff, where, "rolling_resistance_coeff");
}

void validate_grid(const GridSpec& g) {
  if (g.rows < 2 || g.cols < 2) {
    bad("terrain grid: rows and cols must be >= 2, got " + std::to_string(g.rows) + "x" + std::to_string(g.cols));
  }
  check_positive(g.cell_m, "terrain grid", "cell_m");
  check_finite(g.origin_x_m, "terrain grid", "origin_x_m");
  check_finite(g.origin_y_m, "terrain grid", "origin_y_m");
}

// Distance from (x, y) to the segment (x0, y0)–(x1, y1).
double distance_to_segment(double x, double y, double x0, double y0, double x1, double y1) {
  const Vec2 p(x, y);
  return (p - closest_point_on_segment(p, Vec2(x0, y0), Vec2(x1, y1))).norm();
}

struct ShapeHeight {
  double x, y;
  double operator()(const PlaneShape& s) const { return s.height_m + s.grade_x * x + s.grade_y * y; }
  double operator()(const RampShape& s) const {
    if (!(s.length_m > 0) || !(s.width_m > 0)) return 0.0;
    const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
    const double dx = x - s.start_x_m, dy = y - s.start_y_m;
    const double along = c * dx + sn * dy, across = -sn * dx + c * dy;
    if (std::abs(across) > 0.5 * s.width_m || along < 0 || along > s.length_m + std::max(0.0, s.plateau_length_m)) {
      return 0.0;
    }
    return s.rise_m * std::min(along / s.length_m, 1.0);
  }
  double operator()(const GaussianHillShape& s) const {
    if (!(s.sigma_x_m > 0) || !(s.sigma_y_m > 0)) return 0.0;
    const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
    const double dx = x - s.center_x_m, dy = y - s.center_y_m;
    const double a = (c * dx + sn * dy) / s.sigma_x_m, b = (-sn * dx + c * dy) / s.sigma_y_m;
    return s.peak_m * std::exp(-0.5 * (a * a + b * b));
  }
  double operator()(const GaussianRidgeShape& s) const {
    if (!(s.sigma_m > 0)) return 0.0;
    const double d = distance_to_segment(x, y, s.x0_m, s.y0_m, s.x1_m, s.y1_m) / s.sigma_m;
    return s.height_m * std::exp(-0.5 * d * d);
  }
  double operator()(const ValleyShape& s) const {
    if (!(s.half_width_m > 0)) return 0.0;
    const double d = distance_to_segment(x, y, s.x0_m, s.y0_m, s.x1_m, s.y1_m) / s.half_width_m;
    return d < 1.0 ? -s.depth_m * (1.0 - d * d) : 0.0;
  }
};

struct ShapeValidator {
  void operator()(const PlaneShape& s) const {
    check_finite(s.height_m, "plane", "height_m");
    check_finite(s.grade_x, "plane", "grade_x");
    check_finite(s.grade_y, "plane", "grade_y");
  }
  void operator()(const RampShape& s) const {
    check_finite(s.start_x_m, "ramp", "start_x_m");
    check_finite(s.start_y_m, "ramp", "start_y_m");
    check_finite(s.yaw_rad, "ramp", "yaw_rad");
    check_positive(s.length_m, "ramp", "length_m");
    check_positive(s.width_m, "ramp", "width_m");
    check_finite(s.rise_m, "ramp", "rise_m");
    check_non_negative(s.plateau_length_m, "ramp", "plateau_length_m");
  }
  void operator()(const GaussianHillShape& s) const {
    check_finite(s.center_x_m, "hill", "center_x_m");
    check_finite(s.center_y_m, "hill", "center_y_m");
    check_finite(s.peak_m, "hill", "peak_m");
    check_positive(s.sigma_x_m, "hill", "sigma_x_m");
    check_positive(s.sigma_y_m, "hill", "sigma_y_m");
    check_finite(s.yaw_rad, "hill", "yaw_rad");
  }
  void operator()(const GaussianRidgeShape& s) const {
    check_finite(s.x0_m, "ridge", "x0_m");
    check_finite(s.y0_m, "ridge", "y0_m");
    check_finite(s.x1_m, "ridge", "x1_m");
    check_finite(s.y1_m, "ridge", "y1_m");
    check_finite(s.height_m, "ridge", "height_m");
    check_positive(s.sigma_m, "ridge", "sigma_m");
  }
  void operator()(const ValleyShape& s) const {
    check_finite(s.x0_m, "valley", "x0_m");
    check_finite(s.y0_m, "valley", "y0_m");
    check_finite(s.x1_m, "valley", "x1_m");
    check_finite(s.y1_m, "valley", "y1_m");
    check_finite(s.depth_m, "valley", "depth_m");
    check_positive(s.half_width_m, "valley", "half_width_m");
  }
};

}  // namespace

double shape_height_m(const TerrainShape& shape, double x_m, double y_m) {
  return std::visit(ShapeHeight{x_m, y_m}, shape);
}

double shapes_height_m(const std::vector<TerrainShape>& shapes, double x_m, double y_m) {
  double z = 0.0;
  for (const TerrainShape& s : shapes) z += shape_height_m(s, x_m, y_m);
  return z;
}

double gaussian_hill_max_grade(double peak_m, double sigma_m) { return std::abs(peak_m) * std::exp(-0.5) / sigma_m; }

Terrain::Terrain(const GridSpec& grid, std::vector<double> heights_m, const Surface& surface)
    : grid_(grid), h_(std::move(heights_m)) {
  validate_grid(grid_);
  validate_surface(surface, "terrain surface");
  const size_t n = static_cast<size_t>(grid_.rows) * static_cast<size_t>(grid_.cols);
  if (h_.size() != n) {
    bad("terrain: expected rows*cols = " + std::to_string(n) + " heights, got " + std::to_string(h_.size()));
  }
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(h_[k])) bad("terrain: height of node " + std::to_string(k) + " is not finite");
  }
  inv_cell_ = 1.0 / grid_.cell_m;
  s_.assign(n, surface);
}

Terrain Terrain::from_pgm(const std::string& path, double origin_x_m, double origin_y_m, double cell_m,
                          double height_min_m, double height_max_m, const Surface& surface) {
  check_finite(height_min_m, path.c_str(), "height_min_m");
  check_finite(height_max_m, path.c_str(), "height_max_m");
  if (height_max_m < height_min_m) bad(path + ": height_max_m is below height_min_m");
  const PgmImage img = read_pgm(path);
  if (img.width < 2 || img.height < 2) {
    bad(path + ": a heightmap needs at least 2x2 pixels, got " + std::to_string(img.width) + "x" +
        std::to_string(img.height));
  }
  GridSpec g;
  g.origin_x_m = origin_x_m;
  g.origin_y_m = origin_y_m;
  g.cell_m = cell_m;
  g.rows = img.height;
  g.cols = img.width;
  std::vector<double> h(static_cast<size_t>(g.rows) * g.cols);
  const double span = height_max_m - height_min_m;
  for (int i = 0; i < g.rows; ++i) {
    const int r = g.rows - 1 - i;  // image row 0 is the north edge
    for (int j = 0; j < g.cols; ++j)
      h[static_cast<size_t>(i) * g.cols + j] = height_min_m + span * img.normalized(r, j);
  }
  return Terrain(g, std::move(h), surface);
}

Terrain Terrain::from_shapes(const GridSpec& grid, const std::vector<TerrainShape>& shapes, const Surface& surface) {
  validate_grid(grid);
  for (const TerrainShape& s : shapes) std::visit(ShapeValidator{}, s);
  std::vector<double> h(static_cast<size_t>(grid.rows) * grid.cols);
  for (int i = 0; i < grid.rows; ++i) {
    const double y = grid.origin_y_m + i * grid.cell_m;
    for (int j = 0; j < grid.cols; ++j) {
      h[static_cast<size_t>(i) * grid.cols + j] = shapes_height_m(shapes, grid.origin_x_m + j * grid.cell_m, y);
    }
  }
  return Terrain(grid, std::move(h), surface);
}

Terrain::Local Terrain::locate(double x_m, double y_m) const {
  double fx = (x_m - grid_.origin_x_m) * inv_cell_;
  double fy = (y_m - grid_.origin_y_m) * inv_cell_;
  const double max_fx = grid_.cols - 1, max_fy = grid_.rows - 1;
  if (!(fx >= 0.0)) fx = 0.0;  // also catches NaN
  if (!(fx <= max_fx)) fx = max_fx;
  if (!(fy >= 0.0)) fy = 0.0;
  if (!(fy <= max_fy)) fy = max_fy;
  Local l;
  l.j = std::min(static_cast<int>(fx), grid_.cols - 2);
  l.i = std::min(static_cast<int>(fy), grid_.rows - 2);
  l.u = fx - l.j;
  l.v = fy - l.i;
  return l;
}

Eigen::Vector2d Terrain::patch_gradient(int i, int j, double u, double v) const {
  const size_t k = static_cast<size_t>(i) * grid_.cols + j;
  const double z00 = h_[k], z10 = h_[k + 1], z01 = h_[k + grid_.cols], z11 = h_[k + grid_.cols + 1];
  return Eigen::Vector2d(((z10 - z00) * (1.0 - v) + (z11 - z01) * v) * inv_cell_,
                         ((z01 - z00) * (1.0 - u) + (z11 - z10) * u) * inv_cell_);
}

GroundContact Terrain::at(double x_m, double y_m) const {
  const Local l = locate(x_m, y_m);
  const size_t k = static_cast<size_t>(l.i) * grid_.cols + l.j;
  const double z00 = h_[k], z10 = h_[k + 1], z01 = h_[k + grid_.cols], z11 = h_[k + grid_.cols + 1];
  GroundContact c;
  c.height_m = z00 * (1.0 - l.u) * (1.0 - l.v) + z10 * l.u * (1.0 - l.v) + z01 * (1.0 - l.u) * l.v + z11 * l.u * l.v;
  const double gx = ((z10 - z00) * (1.0 - l.v) + (z11 - z01) * l.v) * inv_cell_;
  const double gy = ((z01 - z00) * (1.0 - l.u) + (z11 - z10) * l.u) * inv_cell_;
  const double inv_norm = 1.0 / std::sqrt(gx * gx + gy * gy + 1.0);
  c.normal_W = Eigen::Vector3d(-gx * inv_norm, -gy * inv_norm, inv_norm);
  const size_t kn = k + (l.v >= 0.5 ? grid_.cols : 0) + (l.u >= 0.5 ? 1 : 0);  // nearest node
  c.friction_coeff = s_[kn].friction_coeff;
  c.rolling_resistance_coeff = s_[kn].rolling_resistance_coeff;
  return c;
}

double Terrain::height_m(double x_m, double y_m) const {
  const Local l = locate(x_m, y_m);
  const size_t k = static_cast<size_t>(l.i) * grid_.cols + l.j;
  return h_[k] * (1.0 - l.u) * (1.0 - l.v) + h_[k + 1] * l.u * (1.0 - l.v) + h_[k + grid_.cols] * (1.0 - l.u) * l.v +
         h_[k + grid_.cols + 1] * l.u * l.v;
}

Eigen::Vector2d Terrain::gradient(double x_m, double y_m) const {
  const Local l = locate(x_m, y_m);
  return patch_gradient(l.i, l.j, l.u, l.v);
}

Eigen::Vector3d Terrain::normal_W(double x_m, double y_m) const {
  const Eigen::Vector2d g = gradient(x_m, y_m);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

double Terrain::slope_deg(double x_m, double y_m) const { return std::atan(gradient(x_m, y_m).norm()) * kRadToDeg; }

Surface Terrain::surface_at(double x_m, double y_m) const {
  const Local l = locate(x_m, y_m);
  return s_[static_cast<size_t>(l.i + (l.v >= 0.5 ? 1 : 0)) * grid_.cols + l.j + (l.u >= 0.5 ? 1 : 0)];
}

double Terrain::max_slope_deg(double x0_m, double y0_m, double x1_m, double y1_m) const {
  // Box in grid coordinates, clamped to the grid (like every other query).
  auto to_fx = [&](double x) { return std::clamp((x - grid_.origin_x_m) * inv_cell_, 0.0, grid_.cols - 1.0); };
  auto to_fy = [&](double y) { return std::clamp((y - grid_.origin_y_m) * inv_cell_, 0.0, grid_.rows - 1.0); };
  if (!std::isfinite(x0_m) || !std::isfinite(x1_m) || !std::isfinite(y0_m) || !std::isfinite(y1_m)) return 0.0;
  const double fx0 = to_fx(std::min(x0_m, x1_m)), fx1 = to_fx(std::max(x0_m, x1_m));
  const double fy0 = to_fy(std::min(y0_m, y1_m)), fy1 = to_fy(std::max(y0_m, y1_m));
  const int j0 = std::min(static_cast<int>(fx0), grid_.cols - 2), j1 = std::min(static_cast<int>(fx1), grid_.cols - 2);
  const int i0 = std::min(static_cast<int>(fy0), grid_.rows - 2), i1 = std::min(static_cast<int>(fy1), grid_.rows - 2);
  double best2 = 0.0;
  for (int i = i0; i <= i1; ++i) {
    const double v0 = std::clamp(fy0 - i, 0.0, 1.0), v1 = std::clamp(fy1 - i, 0.0, 1.0);
    for (int j = j0; j <= j1; ++j) {
      const double u0 = std::clamp(fx0 - j, 0.0, 1.0), u1 = std::clamp(fx1 - j, 0.0, 1.0);
      best2 = std::max({best2, patch_gradient(i, j, u0, v0).squaredNorm(), patch_gradient(i, j, u1, v0).squaredNorm(),
                        patch_gradient(i, j, u0, v1).squaredNorm(), patch_gradient(i, j, u1, v1).squaredNorm()});
    }
  }
  return std::atan(std::sqrt(best2)) * kRadToDeg;
}

double Terrain::max_slope_deg() const { return max_slope_deg(min_x_m(), min_y_m(), max_x_m(), max_y_m()); }

double Terrain::min_height_m() const { return *std::min_element(h_.begin(), h_.end()); }
double Terrain::max_height_m() const { return *std::max_element(h_.begin(), h_.end()); }

void Terrain::set_uniform_surface(const Surface& surface) {
  validate_surface(surface, "uniform surface");
  std::fill(s_.begin(), s_.end(), surface);
}

int Terrain::paint_rect(double x0_m, double y0_m, double x1_m, double y1_m, const Surface& surface) {
  validate_surface(surface, "friction rectangle");
  check_finite(x0_m, "friction rectangle", "x0_m");
  check_finite(y0_m, "friction rectangle", "y0_m");
  check_finite(x1_m, "friction rectangle", "x1_m");
  check_finite(y1_m, "friction rectangle", "y1_m");
  const double xa = std::min(x0_m, x1_m), xb = std::max(x0_m, x1_m);
  const double ya = std::min(y0_m, y1_m), yb = std::max(y0_m, y1_m);
  int n = 0;
  for (int i = 0; i < grid_.rows; ++i) {
    const double y = grid_.origin_y_m + i * grid_.cell_m;
    if (y < ya || y > yb) continue;
    for (int j = 0; j < grid_.cols; ++j) {
      const double x = grid_.origin_x_m + j * grid_.cell_m;
      if (x < xa || x > xb) continue;
      s_[static_cast<size_t>(i) * grid_.cols + j] = surface;
      ++n;
    }
  }
  return n;
}

int Terrain::paint_polygon(const std::vector<Vec2>& polygon_W, const Surface& surface) {
  validate_surface(surface, "friction polygon");
  if (polygon_W.size() < 3) bad("friction polygon: needs at least 3 vertices, got " + std::to_string(polygon_W.size()));
  Vec2 lo = polygon_W[0], hi = polygon_W[0];
  for (const Vec2& v : polygon_W) {
    if (!std::isfinite(v.x()) || !std::isfinite(v.y())) bad("friction polygon: vertex is not finite");
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  int n = 0;
  for (int i = 0; i < grid_.rows; ++i) {
    const double y = grid_.origin_y_m + i * grid_.cell_m;
    if (y < lo.y() || y > hi.y()) continue;
    for (int j = 0; j < grid_.cols; ++j) {
      const double x = grid_.origin_x_m + j * grid_.cell_m;
      if (x < lo.x() || x > hi.x() || !point_in_polygon(Vec2(x, y), polygon_W)) continue;
      s_[static_cast<size_t>(i) * grid_.cols + j] = surface;
      ++n;
    }
  }
  return n;
}

void Terrain::paint_from_pgm(const std::string& path, double mu_black, double mu_white, double crr_black,
                             double crr_white) {
  validate_surface(Surface{mu_black, crr_black}, (path + " (black)").c_str());
  validate_surface(Surface{mu_white, crr_white}, (path + " (white)").c_str());
  const PgmImage img = read_pgm(path);
  for (int i = 0; i < grid_.rows; ++i) {
    const int from_bottom = static_cast<int>(std::lround(static_cast<double>(i) * (img.height - 1) / (grid_.rows - 1)));
    const int r = img.height - 1 - from_bottom;
    for (int j = 0; j < grid_.cols; ++j) {
      const int c = static_cast<int>(std::lround(static_cast<double>(j) * (img.width - 1) / (grid_.cols - 1)));
      const double g = img.normalized(r, c);
      s_[static_cast<size_t>(i) * grid_.cols + j] =
          Surface{mu_black + (mu_white - mu_black) * g, crr_black + (crr_white - crr_black) * g};
    }
  }
}

}  // namespace sim
