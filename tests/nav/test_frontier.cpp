#include "nav/frontier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <queue>
#include <random>
#include <vector>

namespace {

using nav::CellState;
using nav::CellXY;
using nav::FrontierExplorer;
using nav::FrontierParams;
using nav::GridGeometry;
using nav::OccupancyGrid;
using nav::PointXY;
using nav::Polygon;

GridGeometry geometry(double size_m, double res = 0.1) {
  GridGeometry g;
  g.origin_x_m = 0;
  g.origin_y_m = 0;
  g.resolution_m = res;
  g.width_cells = g.height_cells = int(std::lround(size_m / res));
  return g;
}

void set_free(OccupancyGrid& m, int cx, int cy) { m.add_log_odds(cx, cy, -10.0); }
void set_occupied(OccupancyGrid& m, int cx, int cy) { m.add_log_odds(cx, cy, 10.0); }

void free_rect(OccupancyGrid& m, double x0, double y0, double x1, double y1) {
  const GridGeometry& g = m.geometry();
  for (int cy = 0; cy < g.height_cells; ++cy)
    for (int cx = 0; cx < g.width_cells; ++cx) {
      const PointXY c = g.center(cx, cy);
      if (c.x_m >= x0 && c.x_m <= x1 && c.y_m >= y0 && c.y_m <= y1) set_free(m, cx, cy);
    }
}

nav::Costmap costmap_of(const OccupancyGrid& m) {
  nav::CostmapParams p;
  p.unknown_policy = nav::UnknownPolicy::kHighCost;
  return nav::build_costmap(m, nullptr, {}, p);
}

TEST(Frontier, AKnownSquareInUnknownGroundIsOneFrontier) {
  OccupancyGrid m(geometry(6.0));
  free_rect(m, 2.0, 2.0, 4.0, 4.0);
  const auto clusters = nav::find_frontiers(m, costmap_of(m), Polygon{}, PointXY{3, 3}, FrontierParams{});
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_TRUE(clusters[0].reachable);
  EXPECT_GT(clusters[0].gain_m2, 1.0);
  // The border of a 20 × 20-cell square: 76 cells.
  EXPECT_EQ(clusters[0].cells.size(), 76u);
}

TEST(Frontier, TheAreaBoundsTheExploration) {
  OccupancyGrid m(geometry(6.0));
  free_rect(m, 1.0, 1.0, 3.0, 3.0);
  Polygon area{{{0.99, 0.99}, {3.01, 0.99}, {3.01, 3.01}, {0.99, 3.01}}};
  // Everything inside the area is known: nothing to explore, although the grid has unknown cells beyond.
  FrontierExplorer ex;
  const auto step = ex.step(m, costmap_of(m), area, PointXY{2, 2});
  EXPECT_EQ(step.kind, nav::ExplorationStep::Kind::kComplete);
  EXPECT_EQ(step.clusters, 0u);
  // Without the area the square's border is a frontier.
  EXPECT_EQ(FrontierExplorer().step(m, costmap_of(m), Polygon{}, PointXY{2, 2}).kind, nav::ExplorationStep::Kind::kGoTo);
}

TEST(Frontier, AFrontierBehindAWallIsUnreachableAndNotChased) {
  OccupancyGrid m(geometry(8.0));
  const GridGeometry& g = m.geometry();
  // The robot's room [1, 3]² walled all round; a second free patch with a frontier at [5, 7]² outside it.
  free_rect(m, 1.0, 1.0, 3.0, 3.0);
  for (int i = 9; i <= 30; ++i) {  // cells 10..29 are the free room
    set_occupied(m, i, 9), set_occupied(m, i, 30), set_occupied(m, 9, i), set_occupied(m, 30, i);
  }
  free_rect(m, 5.0, 5.0, 7.0, 7.0);
  (void)g;
  FrontierExplorer ex;
  const auto step = ex.step(m, costmap_of(m), Polygon{}, PointXY{2, 2});
  EXPECT_EQ(step.kind, nav::ExplorationStep::Kind::kComplete);
  EXPECT_GE(step.unreachable, 1u);
  EXPECT_NE(step.reason.find("unreachable"), std::string::npos);
}

TEST(Frontier, PrefersTheNearerOfTwoEqualFrontiersAndDoesNotFlipFlop) {
  OccupancyGrid m(geometry(12.0));
  // A corridor along y = 6 from x = 2 to x = 10, open (unknown) at both ends; the robot at x = 4.
  free_rect(m, 2.0, 5.5, 10.0, 6.5);
  const GridGeometry& g = m.geometry();
  for (int cx = 15; cx <= 105; ++cx) set_occupied(m, cx, 54), set_occupied(m, cx, 65);
  FrontierExplorer ex;
  auto step = ex.step(m, costmap_of(m), Polygon{}, PointXY{4.0, 6.0});
  ASSERT_EQ(step.kind, nav::ExplorationStep::Kind::kGoTo);
  EXPECT_LT(step.goal.x_m, 3.0);  // the west end, 2 m away, not the east end 6 m away
  EXPECT_TRUE(step.new_goal);
  // The robot moves to x = 6.2, where the east end becomes slightly nearer: it keeps going west.
  step = ex.step(m, costmap_of(m), Polygon{}, PointXY{6.2, 6.0});
  EXPECT_LT(step.goal.x_m, 3.0);
  EXPECT_FALSE(step.new_goal);
  // Much nearer to the east end (x = 9.5): it switches.
  step = ex.step(m, costmap_of(m), Polygon{}, PointXY{9.5, 6.0});
  EXPECT_GT(step.goal.x_m, 9.0);
  EXPECT_TRUE(step.new_goal);
  (void)g;
}

TEST(Frontier, BlacklistsAnUnreachableGoalUntilTheMapNearItChanges) {
  OccupancyGrid m(geometry(12.0));
  free_rect(m, 2.0, 5.5, 10.0, 6.5);
  for (int cx = 15; cx <= 105; ++cx) set_occupied(m, cx, 54), set_occupied(m, cx, 65);
  FrontierParams p;
  p.max_attempts = 2;
  FrontierExplorer ex(p);
  auto step = ex.step(m, costmap_of(m), Polygon{}, PointXY{4.0, 6.0});
  const PointXY west = step.goal;
  ex.report_unreachable(m, west);
  step = ex.step(m, costmap_of(m), Polygon{}, PointXY{4.0, 6.0});
  ASSERT_EQ(step.kind, nav::ExplorationStep::Kind::kGoTo);
  EXPECT_GT(step.goal.x_m, 9.0);  // the east end now
  EXPECT_EQ(step.blacklisted, 1u);
  ex.report_unreachable(m, step.goal);
  step = ex.step(m, costmap_of(m), Polygon{}, PointXY{4.0, 6.0});
  EXPECT_EQ(step.kind, nav::ExplorationStep::Kind::kComplete) << step.reason;  // both blacklisted, the map unchanged
  // The map near the west end changes (a block beside the corridor is seen): it is tried again.
  const auto occupy_rect = [&](double x0, double y0, double x1, double y1) {
    const GridGeometry& g = m.geometry();
    for (int cy = 0; cy < g.height_cells; ++cy)
      for (int cx = 0; cx < g.width_cells; ++cx) {
        const PointXY c = g.center(cx, cy);
        if (c.x_m >= x0 && c.x_m <= x1 && c.y_m >= y0 && c.y_m <= y1) set_occupied(m, cx, cy);
      }
  };
  occupy_rect(1.5, 4.7, 2.5, 5.3);
  step = ex.step(m, costmap_of(m), Polygon{}, PointXY{4.0, 6.0});
  ASSERT_EQ(step.kind, nav::ExplorationStep::Kind::kGoTo) << step.reason;
  EXPECT_NEAR(step.goal.x_m, west.x_m, 0.11);
  ex.report_unreachable(m, step.goal);  // the second attempt failed too: max_attempts reached
  occupy_rect(1.5, 6.7, 2.5, 7.3);
  step = ex.step(m, costmap_of(m), Polygon{}, PointXY{4.0, 6.0});
  EXPECT_EQ(step.kind, nav::ExplorationStep::Kind::kComplete) << step.reason;
}

TEST(Frontier, ALongFrontierIsCutSoThatOneUnreachableStretchDoesNotEndTheExploration) {
  // Open ground: a 6 m × 6 m seen square inside unknown ground, its whole border one 8-connected ring.
  OccupancyGrid m(geometry(10.0));
  free_rect(m, 2.0, 2.0, 8.0, 8.0);
  const nav::Costmap cm = costmap_of(m);
  FrontierParams p;  // max_segment_m 2 m: the 6 m sides are cut
  const auto clusters = nav::find_frontiers(m, cm, Polygon{}, PointXY{5, 5}, p);
  ASSERT_GE(clusters.size(), 8u);
  std::size_t cells = 0;
  for (const auto& c : clusters) {
    cells += c.cells.size();
    EXPECT_GE(int(c.cells.size()), p.min_cluster_cells);  // the cut makes no noise-sized pieces
    int x0 = 1 << 30, x1 = -x0, y0 = x0, y1 = -x0;
    for (const CellXY& cell : c.cells) x0 = std::min(x0, cell.cx), x1 = std::max(x1, cell.cx), y0 = std::min(y0, cell.cy), y1 = std::max(y1, cell.cy);
    EXPECT_LE((x1 - x0) * 0.1, p.max_segment_m + 1e-9);
    EXPECT_LE((y1 - y0) * 0.1, p.max_segment_m + 1e-9);
  }
  EXPECT_EQ(cells, 4u * 60u - 4u);  // every cell of the ring is in one piece
  // Travel costs given by the caller give the same clusters.
  const std::vector<float> travel = nav::travel_costs(cm, PointXY{5, 5}, p.cost_weight, p.blocked_cost);
  const auto again = nav::find_frontiers(m, cm, Polygon{}, PointXY{5, 5}, p, &travel);
  ASSERT_EQ(again.size(), clusters.size());
  for (std::size_t i = 0; i < again.size(); ++i) EXPECT_DOUBLE_EQ(again[i].travel_cost_m, clusters[i].travel_cost_m);
  const std::vector<float> short_travel(7, 0.0f);
  EXPECT_THROW(nav::find_frontiers(m, cm, Polygon{}, PointXY{5, 5}, p, &short_travel), std::invalid_argument);
  // One stretch reported unreachable: the explorer goes on with another.
  FrontierExplorer ex(p);
  auto step = ex.step(m, cm, Polygon{}, PointXY{5, 5});
  ASSERT_EQ(step.kind, nav::ExplorationStep::Kind::kGoTo);
  const PointXY first = step.goal;
  ex.report_unreachable(m, first);
  step = ex.step(m, cm, Polygon{}, PointXY{5, 5});
  ASSERT_EQ(step.kind, nav::ExplorationStep::Kind::kGoTo) << step.reason;
  EXPECT_GT(std::hypot(step.goal.x_m - first.x_m, step.goal.y_m - first.y_m), 1.0);
  EXPECT_EQ(step.blacklisted, 1u);
  // Uncut (max_segment_m larger than the ring), the same report ends the exploration: the defect it fixes.
  p.max_segment_m = 20.0;
  FrontierExplorer whole(p);
  step = whole.step(m, cm, Polygon{}, PointXY{5, 5});
  ASSERT_EQ(step.kind, nav::ExplorationStep::Kind::kGoTo);
  whole.report_unreachable(m, step.goal);
  EXPECT_EQ(whole.step(m, cm, Polygon{}, PointXY{5, 5}).kind, nav::ExplorationStep::Kind::kComplete);
}

TEST(Frontier, RejectsBadParams) {
  FrontierParams p;
  p.sensor_range_m = NAN;
  EXPECT_THROW(FrontierExplorer{p}, std::invalid_argument);
  EXPECT_NE(nav::check(p).find("sensor_range_m"), std::string::npos);
  p = FrontierParams{};
  p.max_segment_m = 0;
  EXPECT_NE(nav::check(p).find("max_segment_m"), std::string::npos);
  p = FrontierParams{};
  p.min_cluster_cells = 0;
  EXPECT_NE(nav::check(p).find("min_cluster_cells"), std::string::npos);
}

// A world the explorer has never seen: a walled room with random boxes. The robot "drives" to each goal (it
// teleports along the travel-cost field's reachable cells) and there sees every cell within 1.5 m in line of
// sight. Exploration must end with every reachable free cell known, without revisiting a goal.
struct World {
  GridGeometry g;
  std::vector<uint8_t> occupied;
  bool occ(int cx, int cy) const { return !g.contains(cx, cy) || occupied[g.index(cx, cy)]; }
};

World random_world(uint64_t seed) {
  World w;
  w.g = geometry(10.0);
  w.occupied.assign(w.g.cell_count(), 0);
  for (int i = 0; i < 100; ++i) {
    w.occupied[w.g.index(i, 0)] = w.occupied[w.g.index(i, 99)] = 1;
    w.occupied[w.g.index(0, i)] = w.occupied[w.g.index(99, i)] = 1;
  }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pos(5, 85), size(3, 14);
  for (int b = 0; b < 12; ++b) {
    const int x0 = pos(rng), y0 = pos(rng), sx = size(rng), sy = size(rng);
    for (int cy = y0; cy < y0 + sy; ++cy)
      for (int cx = x0; cx < x0 + sx; ++cx)
        if (std::hypot(cx - 50, cy - 50) > 8) w.occupied[w.g.index(cx, cy)] = 1;
  }
  return w;
}

void sense(const World& w, OccupancyGrid& m, const PointXY& at, double range_m) {
  const GridGeometry& g = w.g;
  const int r = int(range_m / g.resolution_m);
  const CellXY c = g.cell_at(at.x_m, at.y_m);
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r) continue;
      // Walk the line from the robot's cell; stop at the first occupied cell (marked).
      const int n = std::max(std::abs(dx), std::abs(dy));
      for (int k = 0; k <= n; ++k) {
        const int x = c.cx + (n ? int(std::lround(double(dx) * k / n)) : 0);
        const int y = c.cy + (n ? int(std::lround(double(dy) * k / n)) : 0);
        if (!g.contains(x, y)) break;
        if (w.occ(x, y)) {
          if (m.state(x, y) != CellState::kOccupied) set_occupied(m, x, y);
          break;
        }
        if (m.state(x, y) != CellState::kFree) set_free(m, x, y);
      }
    }
}

TEST(Frontier, ExploresUnseenRoomsCompletely) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const World w = random_world(seed);
    OccupancyGrid m(w.g);
    FrontierExplorer ex;
    PointXY robot{5.05, 5.05};
    sense(w, m, robot, 1.5);
    std::vector<PointXY> goals;
    int steps = 0;
    for (; steps < 400; ++steps) {
      const nav::Costmap cm = costmap_of(m);
      const auto s = ex.step(m, cm, Polygon{}, robot);
      if (s.kind == nav::ExplorationStep::Kind::kComplete) {
        std::printf("seed %d: %s\n", int(seed), s.reason.c_str());
        break;
      }
      if (s.new_goal) goals.push_back(s.goal);
      // Drive: the goal is reachable over known or unknown cells; if it is really inside an obstacle or
      // behind one in truth, say so.
      const CellXY gc = w.g.cell_at(s.goal.x_m, s.goal.y_m);
      if (w.occ(gc.cx, gc.cy)) {
        ex.report_unreachable(m, s.goal);
        continue;
      }
      robot = s.goal;
      sense(w, m, robot, 1.5);
    }
    ASSERT_LT(steps, 400) << "seed " << seed;
    std::printf("seed %d: %d steps, %zu goals, %zu blacklisted\n", int(seed), steps, goals.size(), ex.blacklist_size());
    // Every cell the robot's centre can reach in truth (no obstacle within its inscribed radius, 0.125 m, of
    // the cell centre; connected to the start) is known.
    const auto fits = [&](int cx, int cy) {
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (w.occ(cx + dx, cy + dy)) return false;
      return true;
    };
    std::vector<uint8_t> seen(w.g.cell_count(), 0);
    std::vector<CellXY> stack{w.g.cell_at(5.05, 5.05)};
    int reachable = 0, known = 0;
    while (!stack.empty()) {
      const CellXY c = stack.back();
      stack.pop_back();
      if (!w.g.contains(c.cx, c.cy) || seen[w.g.index(c.cx, c.cy)] || !fits(c.cx, c.cy)) continue;
      seen[w.g.index(c.cx, c.cy)] = 1;
      ++reachable;
      known += m.state(c.cx, c.cy) != CellState::kUnknown;
      stack.push_back({c.cx + 1, c.cy}), stack.push_back({c.cx - 1, c.cy});
      stack.push_back({c.cx, c.cy + 1}), stack.push_back({c.cx, c.cy - 1});
    }
    EXPECT_GE(double(known) / reachable, 0.97) << "seed " << seed << ": " << known << " of " << reachable;
    std::printf("seed %d: %d of %d reachable cells known\n", int(seed), known, reachable);
    // No oscillation: a goal is never chosen again once the robot went somewhere else.
    for (std::size_t i = 0; i + 2 < goals.size(); ++i)
      for (std::size_t j = i + 2; j < goals.size(); ++j)
        EXPECT_GT(std::hypot(goals[i].x_m - goals[j].x_m, goals[i].y_m - goals[j].y_m), 0.05) << "seed " << seed;
  }
}

}  // namespace

namespace {

// A plain Dijkstra with a binary heap over the same graph as travel_costs (8 neighbours, no corner cutting,
// steps into a cell of cost c cost len·(1 + w·c/252), blocked cells entered only while escaping from a
// blocked start), as the reference the bucket queue must equal.
std::vector<double> reference_travel(const nav::Costmap& cm, const CellXY& s, double w, uint8_t blocked) {
  const GridGeometry& g = cm.geometry();
  std::vector<double> dist(g.cell_count(), INFINITY);
  std::vector<uint8_t> escape(g.cell_count(), 0);
  using E = std::pair<double, size_t>;
  std::priority_queue<E, std::vector<E>, std::greater<E>> open;
  const size_t si = g.index(s.cx, s.cy);
  dist[si] = 0;
  escape[si] = cm.cost(s.cx, s.cy) >= blocked;
  open.push({0, si});
  const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d > dist[i]) continue;
    const int cx = int(i % size_t(g.width_cells)), cy = int(i / size_t(g.width_cells));
    const uint8_t limit = escape[i] ? nav::kCostLethal : blocked;
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + dx[k], ny = cy + dy[k];
      const uint8_t c = cm.cost(nx, ny);
      if (c >= limit || (k >= 4 && (cm.cost(nx, cy) >= limit || cm.cost(cx, ny) >= limit))) continue;
      const double nd = d + (k < 4 ? 1.0 : std::sqrt(2.0)) * g.resolution_m * (1.0 + w * c / 252.0);
      const size_t ni = g.index(nx, ny);
      if (nd < dist[ni]) dist[ni] = nd, escape[ni] = c >= blocked, open.push({nd, ni});
    }
  }
  for (size_t i = 0; i < dist.size(); ++i)
    if (escape[i] && i != si) dist[i] = INFINITY;
  return dist;
}

// Tests the travel-cost wavefront against the reference on random costmaps (walls, cost gradients, lethal
// and blocked patches, a start inside a blocked patch, several cost weights): the same cells reachable, the
// same costs to float precision.
TEST(Frontier, TravelCostsEqualAPlainDijkstra) {
  std::mt19937 rng(7);
  int total_reachable = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const GridGeometry g = nav::make_grid(0, 0, 0.05, 20 + int(rng() % 60), 20 + int(rng() % 60));
    nav::Costmap cm(g, 0);
    std::uniform_int_distribution<int> cost(0, 254);
    for (int cy = 0; cy < g.height_cells; ++cy)
      for (int cx = 0; cx < g.width_cells; ++cx) {
        const int r = int(rng() % 10);
        cm.set_cost(cx, cy, uint8_t(r < 2 ? nav::kCostLethal : r < 3 ? nav::kCostInscribed : r < 6 ? 0 : cost(rng) % 253));
      }
    const CellXY s{int(rng() % unsigned(g.width_cells)), int(rng() % unsigned(g.height_cells))};
    const double weights[4] = {0.0, 2.0, 10.0, 1000.0};
    const double w = weights[trial % 4];
    const uint8_t blocked = trial % 3 == 0 ? nav::kCostInscribed : uint8_t(200);
    const std::vector<float> got = nav::travel_costs(cm, g.center(s.cx, s.cy), w, blocked);
    const std::vector<double> want = reference_travel(cm, s, w, blocked);
    int reachable = 0;
    for (size_t i = 0; i < want.size(); ++i) {
      ASSERT_EQ(std::isfinite(got[i]), std::isfinite(want[i])) << "trial " << trial << " cell " << i;
      if (!std::isfinite(want[i])) continue;
      ++reachable;
      ASSERT_NEAR(got[i], want[i], 1e-5 * (1.0 + want[i])) << "trial " << trial << " cell " << i;
    }
    total_reachable += reachable;
  }
  EXPECT_GT(total_reachable, 10000);  // the graphs were not trivial
}

}  // namespace
