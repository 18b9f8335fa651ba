#pragma once
/// \file costmap.h
/// The planner's costmap: one cost 0..254 per cell, built from the occupancy grid, the traversability
/// layer and keep-out polygons, in the Nav2 convention:
///  - 254 lethal: an occupied cell, a cell inside a keep-out polygon, an unknown cell under the lethal
///    policy, a cell whose slope or tip-over margin is beyond its limit;
///  - 253 inscribed: the robot's centre there would put its footprint on a lethal occupied or keep-out
///    cell whatever its heading (distance to it ≤ the footprint's inscribed radius);
///  - 252 .. 1 near obstacles: (253 − 1) · exp(−k (d − r_inscribed)) at distance d from the nearest lethal
///    occupied or keep-out cell, for r_inscribed < d ≤ inflation_radius_m (k = cost_scaling_factor_per_m,
///    as Nav2's inflation layer); 0 beyond;
///  - slope cost where the rover drove: max_slope_cost · clamp((comfortable − margin) / (comfortable −
///    lethal), 0, 1) for its worst-heading tip-over margin (traversability.h), and the same ramp for the
///    slope itself up to max_slope_rad; lethal past either limit;
///  - unknown cells (neither free nor occupied in the grid): lethal, unknown_cost or free by policy.
/// A cell's cost is the largest of these. Distances are between cell centres (exact Euclidean distance
/// transform), so inflation is exact to the cell.
#include <cstdint>
#include <vector>

#include "nav/grid.h"
#include "nav/occupancy_grid.h"
#include "nav/traversability.h"

namespace nav {

constexpr uint8_t kCostFree = 0;
constexpr uint8_t kCostInscribed = 253;
constexpr uint8_t kCostLethal = 254;

/// What an unknown cell costs.
enum class UnknownPolicy : uint8_t { kLethal, kHighCost, kFree };

/// Costmap parameters.
struct CostmapParams {
  double footprint_length_m = 0.35;         ///< rover footprint along x (m), > 0
  double footprint_width_m = 0.25;          ///< rover footprint along y (m), > 0
  double inflation_radius_m = 0.55;         ///< cost drops to 0 beyond (m), ≥ inscribed radius
  double cost_scaling_factor_per_m = 3.0;   ///< k of the exponential decay (1/m), ≥ 0
  UnknownPolicy unknown_policy = UnknownPolicy::kHighCost;
  uint8_t unknown_cost = 128;               ///< cost of an unknown cell under kHighCost, 0..252
  double lethal_tip_margin_rad = 0.35;      ///< worst-heading tip-over margin below which a cell is lethal (rad)
  double comfortable_tip_margin_rad = 0.60; ///< margin from which there is no slope cost (rad), > lethal
  double max_slope_rad = 0.35;              ///< slope beyond which a cell is lethal (traction) (rad), > 0
  uint8_t max_slope_cost = 200;             ///< cost at the limits of both ramps, 0..252
};

/// Throws std::invalid_argument naming the field when a parameter is out of its range.
void validate(const CostmapParams& p);

/// Inscribed radius of the footprint rectangle: half its smaller side (m).
double inscribed_radius_m(const CostmapParams& p);
/// Circumscribed radius: half its diagonal (m).
double circumscribed_radius_m(const CostmapParams& p);
/// The inflation cost at distance d (m) from a lethal cell (see the file comment).
uint8_t inflation_cost(const CostmapParams& p, double distance_m);
/// The slope cost of a measured cell (see the file comment); 0 when nothing was measured.
uint8_t slope_cost(const CostmapParams& p, const TraversabilityCell& cell);

/// A simple polygon in the world frame (m), vertices in order (either direction), implicitly closed.
struct Polygon {
  std::vector<PointXY> vertices;
};

/// True when p is inside the polygon (even-odd rule; a polygon of fewer than 3 vertices has no inside).
bool point_in_polygon(const Polygon& polygon, const PointXY& p);

/// 1 for every cell whose centre point_in_polygon() puts inside the polygon, else 0 (row-major), computed by
/// scanlines — the same crossings, once per row instead of once per cell. A polygon of fewer than 3 vertices
/// gives all 1 when `empty_is_everywhere` (an area not given: everything), else all 0.
std::vector<uint8_t> polygon_mask(const GridGeometry& geometry, const Polygon& polygon, bool empty_is_everywhere);

/// The costs over a grid geometry.
class Costmap {
 public:
  Costmap() = default;
  /// All cells at `fill`.
  explicit Costmap(const GridGeometry& geometry, uint8_t fill = kCostFree)
      : geometry_(geometry), cost_(geometry.cell_count(), fill) {}
  const GridGeometry& geometry() const { return geometry_; }
  /// Cost of (cx, cy); lethal outside the grid.
  uint8_t cost(int cx, int cy) const { return geometry_.contains(cx, cy) ? cost_[geometry_.index(cx, cy)] : kCostLethal; }
  /// Cost of the cell holding world point p; lethal outside the grid or for a non-finite point.
  uint8_t cost_at(const PointXY& p) const {
    CellXY c;
    return geometry_.cell_of(p.x_m, p.y_m, c) ? cost_[geometry_.index(c.cx, c.cy)] : kCostLethal;
  }
  void set_cost(int cx, int cy, uint8_t c) {
    if (geometry_.contains(cx, cy)) cost_[geometry_.index(cx, cy)] = c;
  }
  const std::vector<uint8_t>& data() const { return cost_; }
  std::vector<uint8_t>& data() { return cost_; }

 private:
  GridGeometry geometry_{};
  std::vector<uint8_t> cost_;
};

/// Builds the costmap (see the file comment). traversability may be null; when given it must have the
/// grid's geometry. Throws std::invalid_argument for invalid params or mismatched geometries.
Costmap build_costmap(const OccupancyGrid& grid, const TraversabilityLayer* traversability,
                      const std::vector<Polygon>& keep_out, const CostmapParams& params = CostmapParams{});

/// The same costs computed only inside `window` (clipped to the grid); every cell outside it gets the unknown
/// policy's cost. Equal to build_costmap() when every cell that is not unknown or has a traversability
/// measurement, and every keep-out polygon, lies inside the window shrunk by inflation_radius_m (the cost
/// then scales with the part of the map that has been seen, not with its bounds).
Costmap build_costmap_window(const OccupancyGrid& grid, const TraversabilityLayer* traversability,
                             const std::vector<Polygon>& keep_out, const CostmapParams& params, CellWindow window);

/// Brings `costmap` up to date, in place, after the grid's cell states, the traversability layer or the keep-out
/// zones changed only inside `changed` (grid cells): recomputes the cells within inflation_radius_m of it (from
/// the sources within twice that) and leaves the rest, whose costs cannot have changed. When `costmap` was what
/// build_costmap() gives for the state before the change, under the same params, it is then equal to
/// build_costmap() of the new state — at a cost that scales with the change, not with the map. An empty window
/// changes nothing. Throws std::invalid_argument for invalid params or mismatched geometries.
void update_costmap(Costmap& costmap, const OccupancyGrid& grid, const TraversabilityLayer* traversability,
                    const std::vector<Polygon>& keep_out, const CostmapParams& params, const CellWindow& changed);

/// Squared Euclidean distance (in cells²) from every cell centre to the nearest cell with source[i] true
/// (exact, Felzenszwalb & Huttenlocher 2012); a huge value when there is none.
std::vector<float> squared_distance_transform(const GridGeometry& geometry, const std::vector<uint8_t>& source);

}  // namespace nav
