#pragma once
/// \file terrain.h
/// A heightmap terrain with a friction map: implements sim::Ground for the vehicle dynamics.
///
/// Grid: heights are samples at the nodes of a regular grid in the horizontal plane of W. Node (i, j)
/// (row i, column j) lies at x = origin_x_m + j·cell_m, y = origin_y_m + i·cell_m; row 0 is the south
/// (lowest y) edge. Between nodes the height is the bilinear patch of the four surrounding nodes, and the
/// normal is the exact normal of that patch, (−∂z/∂x, −∂z/∂y, 1)/‖·‖ (continuous height, normal
/// continuous inside a cell and across a cell edge only in the edge's own direction).
/// Outside the grid every query is answered at the nearest point of the grid (clamped to the edge).
///
/// Friction: every node carries a Coulomb friction coefficient μ and a rolling-resistance coefficient
/// C_rr; a query returns the values of the nearest node (so a patch boundary is a sharp step, placed
/// half a cell outside the last node inside the patch).
///
/// From an image (PGM): pixel column c → grid column j = c, image row r → grid row i = rows − 1 − r (the
/// image is a map seen from above with north up; like ROS map_server, the origin is the lower-left
/// pixel). Grey level g maps linearly: z = height_min_m + (height_max_m − height_min_m)·g/maxval.
#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

#include "sim/world/geometry.h"
#include "sim/world/ground.h"

namespace sim {

/// Placement of a heightmap grid in W.
struct GridSpec {
  double origin_x_m = 0.0;  ///< x of node (0, 0) (m)
  double origin_y_m = 0.0;  ///< y of node (0, 0) (m)
  double cell_m = 0.1;      ///< node spacing (m), > 0
  int rows = 2;             ///< nodes along y (-), ≥ 2
  int cols = 2;             ///< nodes along x (-), ≥ 2
};

/// Friction values of a surface (one node, or a patch).
struct Surface {
  double friction_coeff = 0.8;             ///< Coulomb μ (-), ≥ 0 (dry rock ≈ 0.8, wet rock ≈ 0.5, mud ≈ 0.3)
  double rolling_resistance_coeff = 0.02;  ///< C_rr (-), ≥ 0 (hard ground ≈ 0.02, gravel ≈ 0.05, mud ≈ 0.15)
};

// --- Analytic shapes: each adds its height to the terrain; a terrain is the sum of its shapes. ---------

/// z = height_m + grade_x·x + grade_y·y (grades in m per m; 30° is a grade of tan 30° = 0.577).
struct PlaneShape {
  double height_m = 0.0;  ///< height at x = y = 0 (m)
  double grade_x = 0.0;   ///< ∂z/∂x (m/m)
  double grade_y = 0.0;   ///< ∂z/∂y (m/m)
};

/// A ramp: a band of width width_m starting at (start_x_m, start_y_m) and climbing along heading
/// yaw_rad: the height rises linearly by rise_m over length_m, then stays at rise_m for plateau_length_m.
/// Zero outside the band (so its sides and far end are steps — a loading ramp onto a ledge).
struct RampShape {
  double start_x_m = 0.0;         ///< foot of the ramp, centre of its width (m)
  double start_y_m = 0.0;         ///< (m)
  double yaw_rad = 0.0;           ///< uphill direction, counter-clockwise from W's x (rad)
  double length_m = 1.0;          ///< horizontal length of the slope (m), > 0
  double width_m = 1.0;           ///< width of the band (m), > 0
  double rise_m = 0.2;            ///< height gained at the top (m); negative makes a descending ramp
  double plateau_length_m = 0.0;  ///< flat top beyond the slope (m), ≥ 0
};

/// A Gaussian hill (or a pit with negative peak_m): z = peak·exp(−a²/(2σx²) − b²/(2σy²)) with (a, b) the
/// position relative to the centre in axes rotated by yaw_rad. Steepest slope (σx = σy = σ):
/// atan(peak·e^(−1/2)/σ) at distance σ from the centre (see gaussian_hill_max_grade).
struct GaussianHillShape {
  double center_x_m = 0.0;  ///< (m)
  double center_y_m = 0.0;  ///< (m)
  double peak_m = 1.0;      ///< height at the centre (m)
  double sigma_x_m = 1.0;   ///< standard deviation along the rotated x axis (m), > 0
  double sigma_y_m = 1.0;   ///< standard deviation along the rotated y axis (m), > 0
  double yaw_rad = 0.0;     ///< rotation of the axes (rad)
};

/// A ridge along the segment (x0, y0)–(x1, y1): z = height·exp(−d²/(2σ²)) with d the distance to the
/// segment (rounded ends). Steepest flank: atan(height·e^(−1/2)/σ) at d = σ.
struct GaussianRidgeShape {
  double x0_m = 0.0, y0_m = 0.0;  ///< one end of the crest (m)
  double x1_m = 1.0, y1_m = 0.0;  ///< other end of the crest (m)
  double height_m = 1.0;          ///< crest height (m)
  double sigma_m = 1.0;           ///< cross-section standard deviation (m), > 0
};

/// A U-shaped valley along the segment (x0, y0)–(x1, y1): z = −depth·(1 − (d/half_width)²) for
/// d < half_width (d the distance to the segment), 0 beyond. Steepest side: atan(2·depth/half_width)
/// at the rim.
struct ValleyShape {
  double x0_m = 0.0, y0_m = 0.0;  ///< one end of the valley floor line (m)
  double x1_m = 1.0, y1_m = 0.0;  ///< other end (m)
  double depth_m = 1.0;           ///< depth of the floor below the surroundings (m)
  double half_width_m = 1.0;      ///< distance from the axis to the rim (m), > 0
};

/// One analytic terrain element.
using TerrainShape = std::variant<PlaneShape, RampShape, GaussianHillShape, GaussianRidgeShape, ValleyShape>;

/// Height contribution of one shape at (x, y) (m). Pure; shapes with invalid parameters (σ ≤ 0 …)
/// contribute nothing — Terrain::from_shapes rejects them first.
double shape_height_m(const TerrainShape& shape, double x_m, double y_m);

/// Sum of shape_height_m over all shapes (m).
double shapes_height_m(const std::vector<TerrainShape>& shapes, double x_m, double y_m);

/// Steepest grade (m/m) of a round Gaussian hill of the given peak and σ: |peak|·e^(−1/2)/σ.
double gaussian_hill_max_grade(double peak_m, double sigma_m);

/// A heightmap with a friction map. Build with the constructor, from_pgm or from_shapes, then paint
/// friction. Queries never throw and never allocate.
class Terrain final : public Ground {
 public:
  /// A grid with the given node heights (rows·cols values, row-major: index i·cols + j) and a uniform
  /// surface. Throws std::invalid_argument (message names the bad field) for rows/cols < 2, a
  /// non-positive or non-finite cell, a wrong number of heights, a non-finite height, or a bad surface.
  Terrain(const GridSpec& grid, std::vector<double> heights_m, const Surface& surface = Surface{});

  /// Loads heights from a PGM (P2/P5, 8/16-bit); the grid size is the image size. Throws
  /// std::runtime_error("<path>: …") for an unreadable or malformed image, std::invalid_argument for a
  /// bad cell size, height range (height_max_m < height_min_m or non-finite) or an image smaller than 2×2.
  static Terrain from_pgm(const std::string& path, double origin_x_m, double origin_y_m, double cell_m,
                          double height_min_m, double height_max_m, const Surface& surface = Surface{});

  /// Samples the sum of `shapes` at every node. Throws std::invalid_argument for a bad grid, surface or
  /// shape parameter (message names the shape and field).
  static Terrain from_shapes(const GridSpec& grid, const std::vector<TerrainShape>& shapes,
                             const Surface& surface = Surface{});

  // --- Ground interface and fast queries -------------------------------------------------------------
  /// Height, unit normal and friction at (x, y); outside the grid, at the nearest edge point.
  GroundContact at(double x_m, double y_m) const override;
  /// Bilinear height at (x, y) (m).
  double height_m(double x_m, double y_m) const;
  /// Unit normal of the bilinear patch at (x, y) (W, z > 0).
  Eigen::Vector3d normal_W(double x_m, double y_m) const;
  /// Gradient (∂z/∂x, ∂z/∂y) of the bilinear patch at (x, y) (m/m).
  Eigen::Vector2d gradient(double x_m, double y_m) const;
  /// Slope angle at (x, y): atan(|∇z|) (deg).
  double slope_deg(double x_m, double y_m) const;
  /// Surface (μ, C_rr) of the nearest node.
  Surface surface_at(double x_m, double y_m) const;

  /// Steepest slope (deg) of the bilinear surface over the axis-aligned box [x0, x1]×[y0, y1] (corners in
  /// any order; clamped onto the grid like every query, so a box outside sees the edge cells). Exact: the
  /// gradient magnitude of a bilinear patch is convex, so its maximum over a box lies at a corner of the
  /// box's overlap with a cell. 0 for non-finite corners.
  double max_slope_deg(double x0_m, double y0_m, double x1_m, double y1_m) const;
  /// Steepest slope over the whole grid (deg).
  double max_slope_deg() const;

  // --- Friction map ----------------------------------------------------------------------------------
  /// Sets every node to `surface`. Throws std::invalid_argument for negative or non-finite values.
  void set_uniform_surface(const Surface& surface);
  /// Sets nodes with x0 ≤ x ≤ x1 and y0 ≤ y ≤ y1 (corners in any order) to `surface`; returns how
  /// many nodes changed. Throws std::invalid_argument for a bad surface or non-finite corners.
  int paint_rect(double x0_m, double y0_m, double x1_m, double y1_m, const Surface& surface);
  /// Sets nodes inside the polygon (even–odd rule, ≥ 3 vertices) to `surface`; returns how many.
  /// Throws std::invalid_argument for a bad surface or polygon.
  int paint_polygon(const std::vector<Vec2>& polygon_W, const Surface& surface);
  /// Sets every node from a PGM stretched over the grid's extent (nearest pixel; any image size):
  /// grey g → μ = mu_black + (mu_white − mu_black)·g/maxval, C_rr likewise. Throws std::runtime_error
  /// ("<path>: …") for a bad image, std::invalid_argument for a negative or non-finite coefficient.
  void paint_from_pgm(const std::string& path, double mu_black, double mu_white, double crr_black, double crr_white);

  // --- Introspection ---------------------------------------------------------------------------------
  const GridSpec& grid() const { return grid_; }
  /// Height of node (i, j) (m). Precondition: 0 ≤ i < rows, 0 ≤ j < cols.
  double node_height_m(int i, int j) const { return h_[static_cast<size_t>(i) * grid_.cols + j]; }
  /// Surface of node (i, j). Precondition as node_height_m.
  const Surface& node_surface(int i, int j) const { return s_[static_cast<size_t>(i) * grid_.cols + j]; }
  /// Extent of the grid: x from min_x_m() to max_x_m(), y from min_y_m() to max_y_m() (m).
  double min_x_m() const { return grid_.origin_x_m; }
  double min_y_m() const { return grid_.origin_y_m; }
  double max_x_m() const { return grid_.origin_x_m + (grid_.cols - 1) * grid_.cell_m; }
  double max_y_m() const { return grid_.origin_y_m + (grid_.rows - 1) * grid_.cell_m; }
  /// Lowest and highest node heights (m).
  double min_height_m() const;
  double max_height_m() const;

 private:
  // Cell lookup: cell (i, j) and local coordinates u, v ∈ [0, 1] of the (clamped) point.
  struct Local {
    int i, j;
    double u, v;
  };
  Local locate(double x_m, double y_m) const;
  Eigen::Vector2d patch_gradient(int i, int j, double u, double v) const;

  GridSpec grid_;
  double inv_cell_ = 10.0;
  std::vector<double> h_;   // rows·cols heights (m)
  std::vector<Surface> s_;  // rows·cols surfaces
};

}  // namespace sim
