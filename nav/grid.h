#pragma once
/// \file grid.h
/// The geometry shared by every navigation layer: a bounded, axis-aligned grid of square cells in the world
/// (= map) frame, REP 103 (x forward/east, y left/north, z up). Cell (0, 0) is the lower-left cell: it spans
/// [origin_x_m, origin_x_m + resolution_m) × [origin_y_m, origin_y_m + resolution_m). Cells are stored
/// row-major, index = cy · width_cells + cx (row cy = y, column cx = x).
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace nav {

/// A point in the world frame (m).
struct PointXY {
  double x_m = 0.0;
  double y_m = 0.0;
};

/// A cell's integer coordinates (column cx along x, row cy along y).
struct CellXY {
  int cx = 0;
  int cy = 0;
};

/// Bounded grid geometry. Use make_grid() or grid_from_bounds(), which validate.
struct GridGeometry {
  double origin_x_m = 0.0;    ///< world x of the lower-left corner of cell (0, 0) (m)
  double origin_y_m = 0.0;    ///< world y of that corner (m)
  double resolution_m = 0.05; ///< cell side (m), > 0
  int width_cells = 0;        ///< cells along x, > 0
  int height_cells = 0;       ///< cells along y, > 0

  std::size_t cell_count() const { return std::size_t(width_cells) * std::size_t(height_cells); }
  bool contains(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width_cells && cy < height_cells; }
  std::size_t index(int cx, int cy) const { return std::size_t(cy) * std::size_t(width_cells) + std::size_t(cx); }
  /// The cell that holds world point (x, y) (floor); may be outside the grid (check contains()).
  CellXY cell_at(double x_m, double y_m) const {
    return CellXY{int(std::floor((x_m - origin_x_m) / resolution_m)),
                  int(std::floor((y_m - origin_y_m) / resolution_m))};
  }
  /// True and the cell when (x, y) is finite and inside the grid.
  bool cell_of(double x_m, double y_m, CellXY& out) const {
    if (!std::isfinite(x_m) || !std::isfinite(y_m)) return false;
    const double fx = (x_m - origin_x_m) / resolution_m, fy = (y_m - origin_y_m) / resolution_m;
    if (fx < 0 || fy < 0 || fx >= width_cells || fy >= height_cells) return false;
    out = CellXY{int(fx), int(fy)};
    return true;
  }
  /// World position of a cell's centre (m).
  PointXY center(int cx, int cy) const {
    return PointXY{origin_x_m + (cx + 0.5) * resolution_m, origin_y_m + (cy + 0.5) * resolution_m};
  }
  double max_x_m() const { return origin_x_m + width_cells * resolution_m; }
  double max_y_m() const { return origin_y_m + height_cells * resolution_m; }
};

/// A rectangle of cells, corners included (cx0 ≤ cx ≤ cx1, cy0 ≤ cy ≤ cy1); empty when cx1 < cx0 or cy1 < cy0.
struct CellWindow {
  int cx0 = 0, cy0 = 0, cx1 = -1, cy1 = -1;

  bool empty() const { return cx1 < cx0 || cy1 < cy0; }
  /// Grows the window to hold (cx, cy).
  void include(int cx, int cy) {
    if (empty()) {
      cx0 = cx1 = cx, cy0 = cy1 = cy;
      return;
    }
    if (cx < cx0) cx0 = cx;
    if (cx > cx1) cx1 = cx;
    if (cy < cy0) cy0 = cy;
    if (cy > cy1) cy1 = cy;
  }
  /// Grows the window to hold w.
  void include(const CellWindow& w) {
    if (w.empty()) return;
    include(w.cx0, w.cy0);
    include(w.cx1, w.cy1);
  }
  /// The window grown by `cells` on every side (an empty window stays empty).
  CellWindow grown(int cells) const {
    return empty() ? *this : CellWindow{cx0 - cells, cy0 - cells, cx1 + cells, cy1 + cells};
  }
  /// The part inside a grid of the geometry's size (possibly empty).
  CellWindow clipped(int width_cells, int height_cells) const {
    CellWindow w{cx0 < 0 ? 0 : cx0, cy0 < 0 ? 0 : cy0, cx1 >= width_cells ? width_cells - 1 : cx1,
                 cy1 >= height_cells ? height_cells - 1 : cy1};
    return w;
  }
};

inline bool operator==(const GridGeometry& a, const GridGeometry& b) {
  return a.origin_x_m == b.origin_x_m && a.origin_y_m == b.origin_y_m && a.resolution_m == b.resolution_m &&
         a.width_cells == b.width_cells && a.height_cells == b.height_cells;
}

/// Cells at most on a side, so that a grid stays below 2^28 cells.
constexpr int kMaxGridSideCells = 16384;

/// A validated geometry. Throws std::invalid_argument naming the field when the origin is not finite, the
/// resolution is not in (0, 100] m or a side is not in [1, kMaxGridSideCells] cells.
inline GridGeometry make_grid(double origin_x_m, double origin_y_m, double resolution_m, int width_cells,
                              int height_cells) {
  if (!std::isfinite(origin_x_m)) throw std::invalid_argument("origin_x_m: must be finite");
  if (!std::isfinite(origin_y_m)) throw std::invalid_argument("origin_y_m: must be finite");
  if (!(resolution_m > 0 && resolution_m <= 100))
    throw std::invalid_argument("resolution_m: must be in (0, 100] m");
  if (width_cells < 1 || width_cells > kMaxGridSideCells)
    throw std::invalid_argument("width_cells: must be in [1, " + std::to_string(kMaxGridSideCells) + "]");
  if (height_cells < 1 || height_cells > kMaxGridSideCells)
    throw std::invalid_argument("height_cells: must be in [1, " + std::to_string(kMaxGridSideCells) + "]");
  return GridGeometry{origin_x_m, origin_y_m, resolution_m, width_cells, height_cells};
}

/// The smallest grid of the given resolution whose cells cover [min_x, max_x] × [min_y, max_y] (m), its
/// origin at (min_x, min_y). Throws std::invalid_argument naming the field for non-finite or empty bounds
/// (max ≤ min) and for what make_grid() refuses.
inline GridGeometry grid_from_bounds(double min_x_m, double min_y_m, double max_x_m, double max_y_m,
                                     double resolution_m = 0.05) {
  if (!std::isfinite(min_x_m) || !std::isfinite(max_x_m) || !(max_x_m > min_x_m))
    throw std::invalid_argument("max_x_m: must be finite and > min_x_m");
  if (!std::isfinite(min_y_m) || !std::isfinite(max_y_m) || !(max_y_m > min_y_m))
    throw std::invalid_argument("max_y_m: must be finite and > min_y_m");
  if (!(resolution_m > 0 && resolution_m <= 100))
    throw std::invalid_argument("resolution_m: must be in (0, 100] m");
  const double w = std::ceil((max_x_m - min_x_m) / resolution_m - 1e-9);
  const double h = std::ceil((max_y_m - min_y_m) / resolution_m - 1e-9);
  if (!(w >= 1 && w <= kMaxGridSideCells)) throw std::invalid_argument("max_x_m: the grid would be too wide");
  if (!(h >= 1 && h <= kMaxGridSideCells)) throw std::invalid_argument("max_y_m: the grid would be too tall");
  return make_grid(min_x_m, min_y_m, resolution_m, int(w), int(h));
}

}  // namespace nav
