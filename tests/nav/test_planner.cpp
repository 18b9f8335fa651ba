// Tests of nav/planner: Lazy Theta* on the costmap — any-angle paths, cost awareness, the statuses, the
// replanning check — and properties checked against an independent sampler of the path.
#include "nav/planner.h"
#include "nav/navigate.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>

namespace {

// A costmap of w × h cells of 0.05 m from (0, 0), all free.
nav::Costmap free_map(int w = 100, int h = 60) { return nav::Costmap(nav::make_grid(0, 0, 0.05, w, h), 0); }

void fill(nav::Costmap& m, int x0, int y0, int x1, int y1, uint8_t c) {
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) m.set_cost(x, y, c);
}

// Independent check: walks every segment in steps of 1/200 of a cell and returns the highest cost met
// (255 when a sample leaves the grid).
int max_cost_along(const nav::Costmap& m, const std::vector<nav::PointXY>& path) {
  int worst = 0;
  const double step = m.geometry().resolution_m / 200.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double dx = path[i + 1].x_m - path[i].x_m, dy = path[i + 1].y_m - path[i].y_m;
    const int n = std::max(1, int(std::ceil(std::hypot(dx, dy) / step)));
    for (int k = 0; k <= n; ++k) {
      const nav::PointXY p{path[i].x_m + dx * k / n, path[i].y_m + dy * k / n};
      nav::CellXY c;
      if (!m.geometry().cell_of(p.x_m, p.y_m, c)) return 255;
      worst = std::max(worst, int(m.cost(c.cx, c.cy)));
    }
  }
  return worst;
}

double distance(const nav::PointXY& a, const nav::PointXY& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

// Tests that on open ground the plan is the straight segment (two points, length = distance), where
// 8-connected A* must zig-zag (octile length ≈ 5 % longer for this 3:1 direction).
TEST(Planner, OpenGroundGivesTheStraightLine) {
  const nav::Costmap m = free_map();
  const nav::PointXY a{0.31, 0.52}, b{4.21, 1.83};
  nav::Planner theta;
  const nav::PlanResult r = theta.plan(m, a, b);
  ASSERT_EQ(r.status, nav::PlanStatus::kOk);
  ASSERT_EQ(r.path.size(), 2u);
  EXPECT_DOUBLE_EQ(r.path.front().x_m, a.x_m);
  EXPECT_DOUBLE_EQ(r.path.back().y_m, b.y_m);
  EXPECT_NEAR(r.length_m, distance(a, b), 1e-9);
  EXPECT_NEAR(r.cost, distance(a, b), 1e-9);
  nav::PlannerParams grid;
  grid.any_angle = false;
  const nav::PlanResult q = nav::Planner(grid).plan(m, a, b);
  ASSERT_EQ(q.status, nav::PlanStatus::kOk);
  EXPECT_GT(q.length_m, 1.03 * distance(a, b));
}

// Tests that a wall with one gap is passed through the gap, touching no blocked cell.
TEST(Planner, WallWithAGap) {
  nav::Costmap m = free_map();
  fill(m, 50, 0, 52, 59, nav::kCostLethal);
  fill(m, 50, 40, 52, 44, 0);  // gap at y 2.0 .. 2.25 m
  const nav::PointXY a{0.5, 0.5}, b{4.5, 0.5};
  const nav::PlanResult r = nav::Planner().plan(m, a, b);
  ASSERT_EQ(r.status, nav::PlanStatus::kOk);
  EXPECT_LT(max_cost_along(m, r.path), nav::kCostInscribed);
  // At least 2.5 m up to the gap's corner (2.5, 2.0), 0.15 m through the wall, 2.38 m down to the goal.
  EXPECT_GT(r.length_m, 5.02);
  EXPECT_LT(r.length_m, 5.2);
  EXPECT_LE(r.path.size(), 6u);                      // any-angle: a few turning points, not a staircase
  EXPECT_FALSE(nav::check_path(m, r.path, nav::PlannerParams{}).blocked);
}

// Tests that the planner weighs cost: a band of cost 200 across the straight line is avoided by a detour
// when it is cheaper, and crossed when costs are ignored (cost_weight 0).
TEST(Planner, HighCostIsAvoidedWhenCheaper) {
  nav::Costmap m = free_map();
  fill(m, 40, 0, 60, 39, 200);  // 1 m wide band, open above y = 2 m
  const nav::PointXY a{0.5, 1.0}, b{4.5, 1.0};
  const nav::PlanResult r = nav::Planner().plan(m, a, b);
  ASSERT_EQ(r.status, nav::PlanStatus::kOk);
  EXPECT_EQ(max_cost_along(m, r.path), 0);
  // Straight through: 4 m with 1.05 m at factor 1 + 2 · 200/252 = 2.59 → 5.7; the detour is cheaper.
  EXPECT_LT(r.cost, nav::segment_cost(m, a, b, nav::PlannerParams{}).cost);
  nav::PlannerParams flat;
  flat.cost_weight = 0.0;
  const nav::PlanResult s = nav::Planner(flat).plan(m, a, b);
  ASSERT_EQ(s.status, nav::PlanStatus::kOk);
  EXPECT_EQ(s.path.size(), 2u);
  EXPECT_NEAR(s.length_m, 4.0, 1e-9);
}

// Tests that a diagonal gap between two blocked cells touching at a corner is not squeezed through.
TEST(Planner, NoCornerCutting) {
  nav::Costmap m = free_map(3, 3);
  m.set_cost(1, 0, nav::kCostLethal);
  m.set_cost(0, 1, nav::kCostLethal);
  // From (0,0) the only free neighbour route to (2,2) is the diagonal between two blocked cells.
  const nav::PlanResult r = nav::Planner().plan(m, {0.025, 0.025}, {0.125, 0.125});
  EXPECT_EQ(r.status, nav::PlanStatus::kNoPath);
  EXPECT_TRUE(nav::segment_cost(m, {0.025, 0.025}, {0.075, 0.075}, nav::PlannerParams{}).blocked);
}

// Tests the clear statuses: out of bounds (also NaN), start or goal in a lethal or inscribed cell, no
// path (goal walled in), and the search limit; all without a path.
TEST(Planner, StatusesAreClear) {
  nav::Costmap m = free_map();
  fill(m, 70, 20, 80, 20, nav::kCostLethal);
  fill(m, 70, 30, 80, 30, nav::kCostLethal);
  fill(m, 70, 20, 70, 30, nav::kCostLethal);
  fill(m, 80, 20, 80, 30, nav::kCostLethal);  // a closed box around (3.75, 1.25)
  m.set_cost(20, 10, nav::kCostInscribed);
  nav::Planner p;
  const nav::PointXY a{0.5, 0.5};
  EXPECT_EQ(p.plan(m, {-0.1, 0.5}, a).status, nav::PlanStatus::kStartOutOfBounds);
  EXPECT_EQ(p.plan(m, a, {5.0, 0.5}).status, nav::PlanStatus::kGoalOutOfBounds);
  EXPECT_EQ(p.plan(m, a, {std::nan(""), 0.5}).status, nav::PlanStatus::kGoalOutOfBounds);
  EXPECT_EQ(p.plan(m, {3.51, 1.01}, a).status, nav::PlanStatus::kStartInLethal);
  EXPECT_EQ(p.plan(m, a, {1.01, 0.51}).status, nav::PlanStatus::kGoalInLethal);  // cell (20,10): inscribed
  const nav::PlanResult none = p.plan(m, a, {3.76, 1.26});
  EXPECT_EQ(none.status, nav::PlanStatus::kNoPath);
  EXPECT_TRUE(none.path.empty());
  EXPECT_LE(none.expansions, m.geometry().cell_count());
  nav::PlannerParams limited;
  limited.max_expansions = 10;
  EXPECT_EQ(nav::Planner(limited).plan(m, a, {4.5, 2.5}).status, nav::PlanStatus::kSearchLimit);
  EXPECT_STREQ(nav::to_string(nav::PlanStatus::kGoalInLethal), "goal_in_lethal");
}

// Tests the replanning check: a path is blocked from the segment where a cell became lethal on, and not
// blocked when checked past it.
TEST(Planner, ReplanCheckFindsNewlyBlockedSegment) {
  nav::Costmap m = free_map();
  const std::vector<nav::PointXY> path{{0.5, 0.5}, {2.5, 0.5}, {2.5, 2.5}, {4.5, 2.5}};
  EXPECT_FALSE(nav::check_path(m, path, nav::PlannerParams{}).blocked);
  m.set_cost(50, 30, nav::kCostLethal);  // on segment 1 (x 2.5 .. 2.55, y 1.5 .. 1.55)
  const nav::PathCheck c = nav::check_path(m, path, nav::PlannerParams{});
  EXPECT_TRUE(c.blocked);
  EXPECT_EQ(c.first_blocked_segment, 1u);
  EXPECT_FALSE(nav::check_path(m, path, nav::PlannerParams{}, 2).blocked);
  m.set_cost(50, 30, 252);  // high cost but passable
  EXPECT_FALSE(nav::check_path(m, path, nav::PlannerParams{}).blocked);
}

// Tests that the segment cost is the line integral of the factor: 1 m in cost 0, 0.5 m in cost 126
// (factor 1 + 2 · 0.5 = 2) → 1 + 1.
TEST(Planner, SegmentCostIsTheLineIntegral) {
  nav::Costmap m = free_map();
  fill(m, 20, 0, 29, 59, 126);
  const nav::SegmentCost c = nav::segment_cost(m, {0.5, 1.01}, {2.0, 1.01}, nav::PlannerParams{});
  EXPECT_FALSE(c.blocked);
  EXPECT_NEAR(c.length_m, 1.5, 1e-12);
  EXPECT_NEAR(c.cost, 1.0 + 0.5 * 2.0, 1e-9);
}

// Tests that a weighted heuristic expands fewer cells and stays within ε of the admissible plan's cost.
TEST(Planner, WeightedHeuristicTradesCostForExpansions) {
  nav::Costmap m = free_map();
  fill(m, 50, 0, 52, 59, nav::kCostLethal);
  fill(m, 50, 40, 52, 44, 0);
  fill(m, 20, 10, 45, 50, 120);
  const nav::PointXY a{0.5, 0.5}, b{4.5, 0.5};
  const nav::PlanResult exact = nav::Planner().plan(m, a, b);
  nav::PlannerParams p;
  p.heuristic_weight = 2.0;
  const nav::PlanResult fast = nav::Planner(p).plan(m, a, b);
  ASSERT_EQ(exact.status, nav::PlanStatus::kOk);
  ASSERT_EQ(fast.status, nav::PlanStatus::kOk);
  EXPECT_LT(fast.expansions, exact.expansions);
  EXPECT_LE(fast.cost, 2.0 * exact.cost);
  EXPECT_LT(max_cost_along(m, fast.path), nav::kCostInscribed);
  p.heuristic_weight = 0.5;
  EXPECT_THROW(nav::Planner{p}, std::invalid_argument);
}

// Random maps for the properties: 60 × 40 cells with a few lethal boxes and a cost ramp around them.
nav::Costmap random_map() {
  nav::Costmap m = free_map(60, 40);
  const int boxes = *rc::gen::inRange(0, 10);
  for (int k = 0; k < boxes; ++k) {
    const int x = *rc::gen::inRange(0, 60), y = *rc::gen::inRange(0, 40);
    const int w = *rc::gen::inRange(1, 15), h = *rc::gen::inRange(1, 15);
    fill(m, x - 2, y - 2, x + w + 1, y + h + 1, uint8_t(*rc::gen::inRange(0, 253)));
    fill(m, x, y, x + w - 1, y + h - 1, nav::kCostLethal);
  }
  return m;
}

nav::PointXY random_point() {
  return nav::PointXY{*rc::gen::inRange(1, 2999) * 1e-3, *rc::gen::inRange(1, 1999) * 1e-3};
}

// Tests (property) that a plan never crosses a blocked cell (independent sampler), starts and ends at the
// requested points, and that cost ≥ length ≥ straight-line distance, with the cost equal to its segments'.
RC_GTEST_PROP(PlannerProperty, PathIsValidAndNoShorterThanTheLine, ()) {
  const nav::Costmap m = random_map();
  const nav::PointXY a = random_point(), b = random_point();
  nav::Planner p;
  const nav::PlanResult r = p.plan(m, a, b);
  if (r.status != nav::PlanStatus::kOk) {
    RC_ASSERT(r.path.empty());
    return;
  }
  RC_ASSERT(r.path.front().x_m == a.x_m && r.path.front().y_m == a.y_m);
  RC_ASSERT(r.path.back().x_m == b.x_m && r.path.back().y_m == b.y_m);
  RC_ASSERT(max_cost_along(m, r.path) < int(nav::kCostInscribed));
  RC_ASSERT(r.length_m >= distance(a, b) - 1e-9);
  RC_ASSERT(r.cost >= r.length_m - 1e-9);
  double sum = 0;
  for (std::size_t i = 0; i + 1 < r.path.size(); ++i) sum += nav::segment_cost(m, r.path[i], r.path[i + 1], p.params()).cost;
  RC_ASSERT(std::fabs(sum - r.cost) < 1e-6 * (1 + r.cost));
}

// Tests (property) that any-angle smoothing never makes a plan dearer than the optimal 8-connected path,
// and finds a path exactly when A* does.
RC_GTEST_PROP(PlannerProperty, AnyAngleIsNoDearerThanGridAStar, ()) {
  const nav::Costmap m = random_map();
  const nav::PointXY a = random_point(), b = random_point();
  nav::PlannerParams grid;
  grid.any_angle = false;
  const nav::PlanResult astar = nav::Planner(grid).plan(m, a, b);
  const nav::PlanResult theta = nav::Planner().plan(m, a, b);
  RC_ASSERT(astar.status == theta.status);
  if (astar.status == nav::PlanStatus::kOk) RC_ASSERT(theta.cost <= astar.cost * (1 + 1e-9) + 1e-9);
}

}  // namespace

namespace {
// Tests where a rover that cannot plan from where it stands plans from instead (nav::nearest_passable): from
// inside an obstacle's inflated zone, the nearest cell below the blocked cost; from an estimate 1 cm outside
// the map (hillside seed 18 stood there for 740 s, every plan start_out_of_bounds), the map's nearest
// passable cell; nothing when no such cell lies within the radius, or the point is not finite.
TEST(NearestPassable, FromAnInflatedZoneOrJustOutsideTheMap) {
  nav::GridGeometry g;
  g.origin_x_m = -1.0;
  g.origin_y_m = -1.0;
  g.resolution_m = 0.05;
  g.width_cells = 40;
  g.height_cells = 40;
  nav::Costmap m(g, 0);
  // A blocked band x in [0, 0.3) (cells 20..25) over the whole height.
  for (int cy = 0; cy < 40; ++cy)
    for (int cx = 20; cx < 26; ++cx) m.set_cost(cx, cy, 200);
  nav::PointXY out;
  ASSERT_TRUE(nav::nearest_passable(m, {0.02, 0.5}, 150, 0.5, out));
  EXPECT_NEAR(out.x_m, -0.025, 1e-9) << "the band's near edge";
  EXPECT_NEAR(out.y_m, 0.475, 0.03);
  EXPECT_LT(m.cost_at(out), 150);
  ASSERT_TRUE(nav::nearest_passable(m, {-0.5, -1.01}, 150, 0.5, out)) << "1 cm below the map";
  EXPECT_NEAR(out.x_m, -0.525, 0.03);
  EXPECT_NEAR(out.y_m, -0.975, 1e-9);
  EXPECT_LT(m.cost_at(out), 150);
  EXPECT_FALSE(nav::nearest_passable(m, {-0.5, -1.6}, 150, 0.5, out)) << "0.6 m outside";
  EXPECT_FALSE(nav::nearest_passable(m, {0.15, 0.5}, 150, 0.1, out)) << "the band's middle, a small radius";
  EXPECT_FALSE(nav::nearest_passable(m, {NAN, 0.5}, 150, 0.5, out));
}

}  // namespace
