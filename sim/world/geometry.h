#pragma once
/// \file geometry.h
/// 2D obstacles in the horizontal plane of the world frame W (x, y): walls (thin polylines, e.g. the two
/// sides of a mine gallery), solid polygons (pillars, rock outcrops) and solid circles (boulders, posts).
/// Obstacles are infinitely tall (walls reach the roof). Queries: ray cast for the scanning range sensor,
/// penetration of a circle or an oriented rectangle (the chassis) for collision response, point-inside
/// and distance to the nearest obstacle.
///
/// Conventions:
/// - A wall has no inside: a closed wall loop bounds free space (a room), it is not solid.
/// - A solid polygon is simple (not self-intersecting), either winding; its inside is solid.
/// - Push-out normals are unit vectors in W along which the *queried shape* must move by depth_m to
///   separate from the obstacle.
/// - Degenerate input never produces NaN: zero-length wall segments act as points (they collide but a
///   ray, being infinitely thin, never hits them), a ray from inside a solid reports a hit at distance 0,
///   a zero direction reports no hit.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace sim {

using Vec2 = Eigen::Vector2d;

/// Closest point to p on the segment [a, b] (a when the segment has zero length).
Vec2 closest_point_on_segment(const Vec2& p, const Vec2& a, const Vec2& b);

/// True when p is inside the simple polygon (even–odd rule); points exactly on an edge may go either way.
/// Fewer than 3 vertices: always false.
bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& polygon);

/// Signed area of a polygon (m²): positive for counter-clockwise winding.
double polygon_signed_area(const std::vector<Vec2>& polygon);

/// A disc, e.g. the robot footprint approximation.
struct Circle {
  Vec2 center_W = Vec2::Zero();  ///< centre in W (m)
  double radius_m = 0.0;         ///< radius (m), ≥ 0
};

/// A rectangle at a pose, e.g. the chassis (0.35 m long along body x, 0.25 m wide).
struct OrientedRect {
  Vec2 center_W = Vec2::Zero();  ///< centre in W (m)
  double yaw_rad = 0.0;          ///< orientation of the length axis, counter-clockwise from W's x (rad)
  double length_m = 0.35;        ///< extent along the body x axis (m), ≥ 0
  double width_m = 0.25;         ///< extent along the body y axis (m), ≥ 0
};

/// Result of a ray cast.
struct RayHit {
  bool hit = false;              ///< false: nothing within range (distance_m is then the max range)
  double distance_m = 0.0;       ///< distance along the ray to the first hit (m), 0 if it starts inside
  Vec2 point_W = Vec2::Zero();   ///< hit point in W (m); the range-limited end point when !hit
  Vec2 normal_W = Vec2::Zero();  ///< unit surface normal at the hit, facing the ray (zero when !hit)
  int obstacle_id = -1;          ///< id returned by add_*, -1 when !hit
};

/// One contact between a queried shape and an obstacle.
struct Contact {
  bool colliding = false;        ///< false: no overlap (the other fields are then zero / -1)
  double depth_m = 0.0;          ///< penetration depth (m), > 0 when colliding
  Vec2 normal_W = Vec2::Zero();  ///< unit push-out direction for the queried shape (W)
  Vec2 point_W = Vec2::Zero();   ///< approximate contact point in W (m), where a reaction force would act
  int obstacle_id = -1;          ///< id returned by add_*
};

/// The set of obstacles of a scene. Build with add_*, then (optionally, recommended for large scenes)
/// build_index(). Queries are const and thread-safe; adding invalidates the index (queries then fall
/// back to a linear scan until build_index() is called again; results are identical either way).
class Obstacles {
 public:
  /// Adds a thin wall through `points` (≥ 2, finite); `closed` adds the segment last → first.
  /// Returns its obstacle id. Throws std::invalid_argument on fewer than 2 or non-finite points.
  int add_wall(const std::vector<Vec2>& points, bool closed = false);
  /// Adds a solid simple polygon (≥ 3 finite vertices, non-zero area). Returns its id.
  /// Throws std::invalid_argument otherwise.
  int add_polygon(const std::vector<Vec2>& vertices);
  /// Adds a solid circle (finite centre, radius ≥ 0). Returns its id. Throws std::invalid_argument otherwise.
  int add_circle(const Vec2& center_W, double radius_m);

  /// Builds a uniform grid over all obstacles. cell_m ≤ 0 chooses a size from the scene (about one
  /// segment per cell, at least 0.25 m); the cell count is capped at about 10^6 by enlarging the cells.
  void build_index(double cell_m = 0.0);
  /// True when the grid index is up to date.
  bool indexed() const { return index_valid_; }
  /// Grid cell size (m), 0 when not indexed.
  double index_cell_m() const { return index_valid_ ? grid_.cell_m : 0.0; }

  /// Number of obstacles added (ids are 0 … count−1).
  int obstacle_count() const { return next_id_; }
  /// Number of straight segments (wall segments and polygon edges).
  size_t segment_count() const { return segments_.size(); }
  /// True when nothing was added.
  bool empty() const { return next_id_ == 0; }

  /// Casts a ray from origin_W along direction_W (any length > 0; normalised internally) up to
  /// max_range_m. Returns the first hit, or hit = false with distance_m = max_range_m when nothing is in
  /// range, the direction is zero/non-finite, or max_range_m ≤ 0 / non-finite (then distance_m = 0 for a
  /// non-finite range). A ray starting inside a solid hits at distance 0 with normal −direction.
  RayHit ray_cast(const Vec2& origin_W, const Vec2& direction_W, double max_range_m) const;
  /// Same, with the direction as a yaw angle counter-clockwise from W's x axis (rad).
  RayHit ray_cast(const Vec2& origin_W, double yaw_rad, double max_range_m) const;

  /// True when p is inside a solid polygon or circle (walls have no inside).
  bool inside(const Vec2& p_W) const;
  /// Distance from p to the nearest obstacle surface (m); 0 inside a solid; +infinity when empty.
  double distance_m(const Vec2& p_W) const;
  /// The bounding box of every obstacle (walls, polygons, circles); false when there are none.
  bool bounds(Vec2* lo_W, Vec2* hi_W) const;

  /// The deepest contact of a circle with any obstacle (colliding = false when it touches nothing).
  Contact penetration(const Circle& shape) const;
  /// The deepest contact of an oriented rectangle with any obstacle.
  Contact penetration(const OrientedRect& shape) const;
  /// All contacts of a circle: one per wall segment / polygon edge / circle it overlaps, or a single one
  /// for a solid polygon that contains the shape's centre. `out` is cleared first (reuse it to avoid
  /// allocation).
  void contacts(const Circle& shape, std::vector<Contact>& out) const;
  /// All contacts of an oriented rectangle (same rules as for a circle).
  void contacts(const OrientedRect& shape, std::vector<Contact>& out) const;

 private:
  struct Segment {
    Vec2 a, b;
    Vec2 normal;  // unit left normal (walls) or outward normal (polygon edges); zero if zero length
    int obstacle_id;
    int polygon;  // index into polygons_, -1 for a wall
  };
  struct Disc {
    Vec2 c;
    double r;
    int obstacle_id;
  };
  struct Polygon {
    std::vector<Vec2> vertices;
    Vec2 lo, hi;  // bounding box
    size_t first_segment, segment_count;
    int obstacle_id;
  };
  struct CellRange {
    int x0, y0, x1, y1;  // inclusive
  };
  struct Grid {
    Vec2 lo = Vec2::Zero();
    double cell_m = 0.0;
    int nx = 0, ny = 0;
    std::vector<uint32_t> start;   // nx·ny + 1 offsets into items
    std::vector<uint32_t> items;   // primitive index: segment i, or segments_.size() + disc j
    std::vector<CellRange> range;  // per primitive, its cells
  };

  template <class Shape, class Fn>
  void for_each_contact(const Shape& shape, Fn&& fn) const;
  CellRange cells_of_box(const Vec2& lo, const Vec2& hi) const;
  void invalidate() { index_valid_ = false; }

  std::vector<Segment> segments_;
  std::vector<Disc> discs_;
  std::vector<Polygon> polygons_;
  Grid grid_;
  bool index_valid_ = false;
  int next_id_ = 0;
};

}  // namespace sim
