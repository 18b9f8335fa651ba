// Tests of nav/costmap: lethal cells, footprint inflation with the Nav2 exponential decay, unknown-cell
// policies, keep-out polygons, slope cost, and the exact distance transform.
#include "nav/costmap.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>

namespace {

// 4 m × 4 m at 0.05 m (80 × 80), every cell known free unless set otherwise.
nav::OccupancyGrid free_grid() {
  nav::OccupancyGrid g(nav::grid_from_bounds(-2, -2, 2, 2, 0.05));
  for (int cy = 0; cy < 80; ++cy)
    for (int cx = 0; cx < 80; ++cx) g.add_log_odds(cx, cy, -2.0);
  return g;
}

void set_occupied(nav::OccupancyGrid& g, int cx, int cy) { g.add_log_odds(cx, cy, 10.0); }

// Tests the footprint radii of the 0.35 × 0.25 m rover: 0.125 m and √(0.175² + 0.125²) = 0.2151 m.
TEST(Costmap, FootprintRadii) {
  const nav::CostmapParams p;
  EXPECT_DOUBLE_EQ(nav::inscribed_radius_m(p), 0.125);
  EXPECT_NEAR(nav::circumscribed_radius_m(p), 0.21506, 1e-5);
}

// Tests the inflation cost: 254 at the obstacle, 253 within the inscribed radius, 252 · e^(−3 (d − 0.125))
// beyond, 0 past the 0.55 m inflation radius.
TEST(Costmap, InflationCostDecaysExponentially) {
  const nav::CostmapParams p;
  EXPECT_EQ(nav::inflation_cost(p, 0.0), nav::kCostLethal);
  EXPECT_EQ(nav::inflation_cost(p, 0.1), nav::kCostInscribed);
  EXPECT_EQ(nav::inflation_cost(p, 0.125), nav::kCostInscribed);
  EXPECT_EQ(nav::inflation_cost(p, 0.3), 149);   // 252 · e^(−0.525) = 149.1
  EXPECT_EQ(nav::inflation_cost(p, 0.55), 70);   // 252 · e^(−1.275) = 70.4
  EXPECT_EQ(nav::inflation_cost(p, 0.56), 0);
  for (double d = 0.13; d < 0.55; d += 0.01) EXPECT_GE(nav::inflation_cost(p, d), nav::inflation_cost(p, d + 0.01));
}

// Tests a costmap around one occupied cell: the cell lethal, 2 cells (0.10 m) inscribed, 6 cells (0.30 m)
// 149, 12 cells (0.60 m) free; diagonal distances are Euclidean (4, 3 cells → 0.25 m → 252 · e^(−0.375)).
TEST(Costmap, OneObstacleIsInflatedByTheFootprint) {
  nav::OccupancyGrid g = free_grid();
  set_occupied(g, 40, 40);
  const nav::Costmap c = nav::build_costmap(g, nullptr, {});
  EXPECT_EQ(c.cost(40, 40), nav::kCostLethal);
  EXPECT_EQ(c.cost(42, 40), nav::kCostInscribed);
  EXPECT_EQ(c.cost(40, 38), nav::kCostInscribed);
  EXPECT_EQ(c.cost(46, 40), 149);
  EXPECT_EQ(c.cost(44, 43), uint8_t(std::lround(252 * std::exp(-3.0 * (0.25 - 0.125)))));
  EXPECT_EQ(c.cost(52, 40), 0);
  EXPECT_EQ(c.cost(0, 0), 0);
  EXPECT_EQ(c.cost(-1, 0), nav::kCostLethal);  // outside the grid
}

// Tests the unknown-cell policies on a never-observed cell far from obstacles.
TEST(Costmap, UnknownCellPolicy) {
  nav::OccupancyGrid g = free_grid();
  g.add_log_odds(10, 10, 2.0);  // back to log-odds 0: unknown
  nav::CostmapParams p;
  p.unknown_policy = nav::UnknownPolicy::kLethal;
  EXPECT_EQ(nav::build_costmap(g, nullptr, {}, p).cost(10, 10), nav::kCostLethal);
  EXPECT_EQ(nav::build_costmap(g, nullptr, {}, p).cost(11, 10), 0);  // unknown is not inflated
  p.unknown_policy = nav::UnknownPolicy::kHighCost;
  p.unknown_cost = 180;
  EXPECT_EQ(nav::build_costmap(g, nullptr, {}, p).cost(10, 10), 180);
  p.unknown_policy = nav::UnknownPolicy::kFree;
  EXPECT_EQ(nav::build_costmap(g, nullptr, {}, p).cost(10, 10), 0);
}

// Tests that a keep-out polygon given from outside is lethal inside and inflated like an obstacle.
TEST(Costmap, KeepOutPolygonIsLethalAndInflated) {
  const nav::OccupancyGrid g = free_grid();
  const nav::Polygon zone{{{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.5}, {0.0, 0.5}}};
  const nav::Costmap c = nav::build_costmap(g, nullptr, {zone});
  auto at = [&](double x, double y) { return c.cost_at(nav::PointXY{x, y}); };
  EXPECT_EQ(at(0.51, 0.26), nav::kCostLethal);
  EXPECT_EQ(at(0.02, 0.02), nav::kCostLethal);
  EXPECT_EQ(at(0.51, 0.56), nav::kCostInscribed);  // centre y 0.575, 0.10 m above the top row's (0.475)
  // Centre y −0.475, 0.50 m below the bottom row's (0.025): 252 · e^(−3 (0.5 − 0.125)) = 81.8.
  EXPECT_EQ(at(0.51, -0.49), 82);
  EXPECT_EQ(at(1.61, 0.26), 0);
}

// Tests point-in-polygon on a concave (L-shaped) polygon.
TEST(Costmap, PointInConcavePolygon) {
  const nav::Polygon l{{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}};
  EXPECT_TRUE(nav::point_in_polygon(l, {0.5, 0.5}));
  EXPECT_TRUE(nav::point_in_polygon(l, {0.5, 1.5}));
  EXPECT_FALSE(nav::point_in_polygon(l, {1.5, 1.5}));
  EXPECT_FALSE(nav::point_in_polygon(l, {-0.5, 0.5}));
  EXPECT_FALSE(nav::point_in_polygon(nav::Polygon{{{0, 0}, {1, 1}}}, {0.5, 0.5}));
}

// Tests the slope cost where the rover drove: flat ground free, a moderate slope on the ramp, a tip
// margin below the limit lethal, nothing measured no cost.
TEST(Costmap, SlopeAndTipMarginCost) {
  const nav::OccupancyGrid g = free_grid();
  nav::TraversabilityLayer t(g.geometry());
  t.add_measurement(-1.0, -1.0, 0.0, 0.0, 0.0);    // flat: margin 0.695 > comfortable 0.60
  t.add_measurement(0.0, -1.0, 0.0, 0.0, 0.2);     // slope 0.2: margin 0.495, slope ramp 0.2/0.35
  t.add_measurement(1.0, -1.0, 0.0, 0.4, 0.0);     // slope 0.4 > max_slope 0.35 (and margin 0.295 < 0.35)
  const nav::CostmapParams p;
  const nav::Costmap c = nav::build_costmap(g, &t, {}, p);
  auto at = [&](double x, double y) { return c.cost_at(nav::PointXY{x, y}); };
  EXPECT_EQ(at(-0.99, -0.99), 0);
  // max(margin ramp (0.60 − 0.495)/(0.60 − 0.35) = 0.42, slope ramp 0.2/0.35 = 0.571) · 200 = 114.
  EXPECT_EQ(at(0.01, -0.99), uint8_t(std::lround(200 * 0.2 / 0.35)));
  EXPECT_EQ(at(1.01, -0.99), nav::kCostLethal);
  EXPECT_EQ(at(1.01, 1.01), 0);
  // The margin alone decides when the slope limit is lenient.
  nav::CostmapParams q = p;
  q.max_slope_rad = 1.5;
  const nav::Costmap d = nav::build_costmap(g, &t, {}, q);
  const nav::CellXY k = g.geometry().cell_at(0.01, -0.99);
  const double margin = t.cell(k.cx, k.cy).tip_margin_rad;
  EXPECT_EQ(d.cost(k.cx, k.cy), uint8_t(std::lround(200 * (0.60 - margin) / 0.25)));
}

// Tests that a traversability layer over another geometry is refused.
TEST(Costmap, MismatchedGeometryIsRefused) {
  const nav::OccupancyGrid g = free_grid();
  const nav::TraversabilityLayer t(nav::grid_from_bounds(-2, -2, 2, 2.05, 0.05));
  EXPECT_THROW(nav::build_costmap(g, &t, {}), std::invalid_argument);
  nav::CostmapParams p;
  p.inflation_radius_m = 0.1;  // below the inscribed radius
  EXPECT_THROW(nav::build_costmap(g, nullptr, {}, p), std::invalid_argument);
  p = nav::CostmapParams{};
  p.unknown_cost = 253;
  EXPECT_THROW(nav::validate(p), std::invalid_argument);
}

// Tests (property) that the distance transform equals the brute-force nearest source distance.
RC_GTEST_PROP(CostmapProperty, DistanceTransformIsExact, ()) {
  const int w = *rc::gen::inRange(1, 24), h = *rc::gen::inRange(1, 24);
  const nav::GridGeometry g = nav::make_grid(0, 0, 0.05, w, h);
  std::vector<uint8_t> src(g.cell_count(), 0);
  const int n = *rc::gen::inRange(0, 6);
  for (int k = 0; k < n; ++k) src[std::size_t(*rc::gen::inRange(0, int(g.cell_count())))] = 1;
  const std::vector<float> d2 = nav::squared_distance_transform(g, src);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double best = 1e30;
      for (int yy = 0; yy < h; ++yy)
        for (int xx = 0; xx < w; ++xx)
          if (src[g.index(xx, yy)]) best = std::min(best, double((x - xx) * (x - xx) + (y - yy) * (y - yy)));
      if (best < 1e29) {
        RC_ASSERT(std::fabs(d2[g.index(x, y)] - best) < 1e-3);
      } else {
        RC_ASSERT(d2[g.index(x, y)] > 1e10f);
      }
    }
}

}  // namespace

namespace {

// Tests that the costmap computed over a window equals the whole build when everything known (obstacles,
// free cells, a keep-out polygon, slope measurements) lies inside the window shrunk by the inflation
// radius, and that cells outside the window get the unknown policy's cost.
TEST(Costmap, WindowedBuildEqualsTheWholeBuildInsideTheSeenPart) {
  nav::OccupancyGrid g(nav::grid_from_bounds(-5, -5, 5, 5, 0.05));  // all unknown
  const nav::GridGeometry& geo = g.geometry();
  const nav::CellXY lo = geo.cell_at(-1.5, -1.0), hi = geo.cell_at(1.5, 1.2);
  for (int cy = lo.cy; cy <= hi.cy; ++cy)
    for (int cx = lo.cx; cx <= hi.cx; ++cx) g.add_log_odds(cx, cy, -3.0);  // seen free
  for (int cx = lo.cx + 10; cx < lo.cx + 30; ++cx) g.add_log_odds(cx, lo.cy + 20, 10.0);  // a wall
  g.add_log_odds(hi.cx - 5, hi.cy - 5, 10.0);
  nav::TraversabilityLayer t(geo);
  t.add_measurement(0.5, 0.0, 0.3, 0.25, 0.1);
  const std::vector<nav::Polygon> keep_out{{{{-0.5, 0.5}, {0.0, 0.5}, {0.0, 0.9}}}};
  const nav::CostmapParams p;
  const nav::Costmap whole = nav::build_costmap(g, &t, keep_out, p);
  const int m = int(std::ceil(p.inflation_radius_m / geo.resolution_m)) + 1;
  const nav::Costmap win = nav::build_costmap_window(g, &t, keep_out, p, nav::CellWindow{lo.cx - m, lo.cy - m, hi.cx + m, hi.cy + m});
  int differ = 0;
  for (int cy = 0; cy < geo.height_cells; ++cy)
    for (int cx = 0; cx < geo.width_cells; ++cx) differ += whole.cost(cx, cy) != win.cost(cx, cy);
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(win.cost(0, 0), p.unknown_cost);  // outside the window: unknown
  // A window that cuts the wall off changes the costs near it (the equality needs the condition).
  const nav::Costmap cut = nav::build_costmap_window(g, &t, keep_out, p, nav::CellWindow{lo.cx + 25, lo.cy, hi.cx, hi.cy});
  int differ_cut = 0;
  for (int cy = 0; cy < geo.height_cells; ++cy)
    for (int cx = 0; cx < geo.width_cells; ++cx) differ_cut += whole.cost(cx, cy) != cut.cost(cx, cy);
  EXPECT_GT(differ_cut, 0);
}

}  // namespace

namespace {

// Property: a costmap brought up to date in place (update_costmap over the window of the grid's state changes,
// the traversability measurements and the zones added) equals a new build after every batch of changes —
// beams that mark and clear cells, single cells forced either way, slope measurements and keep-out zones —
// and a batch that changes no state leaves it as it was.
RC_GTEST_PROP(Costmap, UpdatedInPlaceEqualsANewBuild, ()) {
  nav::OccupancyGrid g(nav::grid_from_bounds(-3, -3, 3, 3, 0.05));
  const nav::GridGeometry& geo = g.geometry();
  nav::TraversabilityLayer t(geo);
  std::vector<nav::Polygon> zones;
  nav::CostmapParams p;
  p.unknown_policy = *rc::gen::element(nav::UnknownPolicy::kLethal, nav::UnknownPolicy::kHighCost, nav::UnknownPolicy::kFree);
  nav::Costmap c = nav::build_costmap(g, &t, zones, p);
  const nav::ConeBeamModel model;
  const int batches = *rc::gen::inRange(1, 6);
  for (int b = 0; b < batches; ++b) {
    nav::CellWindow layers;
    const int n = *rc::gen::inRange(0, 30);
    for (int k = 0; k < n; ++k) {
      const int what = *rc::gen::inRange(0, 10);
      const double x = *rc::gen::inRange(-300, 300) / 100.0, y = *rc::gen::inRange(-300, 300) / 100.0;
      if (what < 6) {
        nav::RangeBeam beam;
        beam.sensor_x_m = x, beam.sensor_y_m = y;
        beam.sensor_yaw_rad = *rc::gen::inRange(-314, 314) / 100.0;
        beam.range_m = *rc::gen::inRange(5, 250) / 100.0;
        beam.status = *rc::gen::element<uint8_t>(0, 4);
        g.update(beam, model);
      } else if (what < 8) {
        const nav::CellXY cell = geo.cell_at(x, y);
        g.add_log_odds(cell.cx, cell.cy, *rc::gen::element(-10.0, 10.0, 0.3));
      } else if (what < 9) {
        t.add_measurement(x, y, 0.4, *rc::gen::inRange(-40, 40) / 100.0, *rc::gen::inRange(-40, 40) / 100.0);
        const nav::CellXY lo = geo.cell_at(x - 0.6, y - 0.6), hi = geo.cell_at(x + 0.6, y + 0.6);
        layers.include(nav::CellWindow{lo.cx, lo.cy, hi.cx, hi.cy});
      } else {
        zones.push_back(nav::Polygon{{{x, y}, {x + 0.4, y}, {x + 0.2, y + 0.3}}});
        for (const nav::PointXY& v : zones.back().vertices) {
          const nav::CellXY cell = geo.cell_at(v.x_m, v.y_m);
          layers.include(cell.cx, cell.cy);
        }
      }
    }
    nav::CellWindow changed = g.take_state_changes();
    changed.include(layers);
    nav::update_costmap(c, g, &t, zones, p, changed);
    const nav::Costmap whole = nav::build_costmap(g, &t, zones, p);
    int differ = 0;
    for (int cy = 0; cy < geo.height_cells; ++cy)
      for (int cx = 0; cx < geo.width_cells; ++cx) differ += whole.cost(cx, cy) != c.cost(cx, cy);
    RC_ASSERT(differ == 0);
    RC_ASSERT(g.take_state_changes().empty());  // taken: a new window starts empty
  }
}

// Tests that the grid reports the window of the cells whose state changed: a log-odds change that leaves a
// cell unknown is not a change; one that makes it occupied is, and so is its return to free.
TEST(Costmap, TheGridReportsWhereItsStatesChanged) {
  nav::OccupancyGrid g(nav::grid_from_bounds(-1, -1, 1, 1, 0.05));
  g.add_log_odds(3, 4, 0.1);
  EXPECT_TRUE(g.take_state_changes().empty());
  g.add_log_odds(3, 4, 10.0);
  g.add_log_odds(17, 9, -10.0);
  const nav::CellWindow w = g.take_state_changes();
  EXPECT_EQ(w.cx0, 3);
  EXPECT_EQ(w.cy0, 4);
  EXPECT_EQ(w.cx1, 17);
  EXPECT_EQ(w.cy1, 9);
  EXPECT_TRUE(g.take_state_changes().empty());
  g.add_log_odds(3, 4, -20.0);
  const nav::CellWindow v = g.take_state_changes();
  EXPECT_EQ(v.cx0, 3);
  EXPECT_EQ(v.cx1, 3);
}

}  // namespace

namespace {

// Property: the scanline mask equals point_in_polygon() at every cell centre, for random (also self-crossing)
// polygons, vertices on cell centres' rows included.
RC_GTEST_PROP(Costmap, PolygonMaskEqualsPointInPolygon, ()) {
  const nav::GridGeometry g = nav::grid_from_bounds(-2, -2, 2, 2, 0.1);
  nav::Polygon poly;
  const int n = *rc::gen::inRange(0, 9);
  for (int k = 0; k < n; ++k)
    poly.vertices.push_back(nav::PointXY{*rc::gen::inRange(-25, 26) / 10.0 + 0.05 * *rc::gen::inRange(0, 2),
                                         *rc::gen::inRange(-25, 26) / 10.0 + 0.05 * *rc::gen::inRange(0, 2)});
  const bool everywhere = *rc::gen::arbitrary<bool>();
  const std::vector<uint8_t> mask = nav::polygon_mask(g, poly, everywhere);
  RC_ASSERT(mask.size() == g.cell_count());
  for (int cy = 0; cy < g.height_cells; ++cy)
    for (int cx = 0; cx < g.width_cells; ++cx) {
      const bool want = n < 3 ? everywhere : nav::point_in_polygon(poly, g.center(cx, cy));
      RC_ASSERT(bool(mask[g.index(cx, cy)]) == want);
    }
}

}  // namespace
