#include "nav/frontier.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <queue>
#include <sstream>
#include <stdexcept>

#include "nav/param_check.h"

namespace nav {

std::string check(const FrontierParams& p) {
  std::string e = first_out_of_range({{"min_cluster_cells", double(p.min_cluster_cells), 1, 1e6},
                                      {"sensor_range_m", p.sensor_range_m, 1e-3, 100.0},
                                      {"max_segment_m", p.max_segment_m, 1e-3, 1000.0},
                                      {"distance_weight", p.distance_weight, 0.0, 1e6},
                                      {"switch_margin", p.switch_margin, 0.0, 100.0},
                                      {"switch_margin_m2", p.switch_margin_m2, 0.0, 1e6},
                                      {"goal_reached_m", p.goal_reached_m, 1e-3, 100.0},
                                      {"retry_changed_cells", double(p.retry_changed_cells), 1, 1e9},
                                      {"max_attempts", double(p.max_attempts), 1, 1e6},
                                      {"cost_weight", p.cost_weight, 0.0, 1000.0},
                                      {"blocked_cost", double(p.blocked_cost), 1, kCostLethal}});
  return e;
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

double distance2(const PointXY& a, const PointXY& b) {
  return (a.x_m - b.x_m) * (a.x_m - b.x_m) + (a.y_m - b.y_m) * (a.y_m - b.y_m);
}


/// Cuts one 8-connected component into pieces: cells are bucketed by a square grid of seg cells, each bucket's
/// 8-connected parts are pieces, and pieces smaller than min_cells join a touching piece (so the cut makes no
/// noise-sized clusters of its own). A component that fits one square stays whole.
std::vector<std::vector<CellXY>> split_component(const std::vector<CellXY>& cells, int seg, int min_cells) {
  int x0 = cells[0].cx, x1 = x0, y0 = cells[0].cy, y1 = y0;
  for (const CellXY& c : cells) {
    x0 = std::min(x0, c.cx), x1 = std::max(x1, c.cx);
    y0 = std::min(y0, c.cy), y1 = std::max(y1, c.cy);
  }
  if (x1 - x0 < seg && y1 - y0 < seg) return {cells};
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<int> piece_of(std::size_t(w) * h, -2);  // -2: not in the component, -1: not yet assigned
  auto at = [&](int cx, int cy) -> int& { return piece_of[std::size_t(cy - y0) * w + (cx - x0)]; };
  for (const CellXY& c : cells) at(c.cx, c.cy) = -1;
  auto bucket = [&](const CellXY& c) { return std::make_pair((c.cx - x0) / seg, (c.cy - y0) / seg); };
  std::vector<std::vector<CellXY>> pieces;
  std::vector<CellXY> stack;
  for (const CellXY& start : cells) {
    if (at(start.cx, start.cy) != -1) continue;
    const int id = int(pieces.size());
    pieces.emplace_back();
    const auto b = bucket(start);
    at(start.cx, start.cy) = id;
    stack.assign(1, start);
    while (!stack.empty()) {
      const CellXY c = stack.back();
      stack.pop_back();
      pieces[id].push_back(c);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const CellXY n{c.cx + dx, c.cy + dy};
          if (n.cx < x0 || n.cx > x1 || n.cy < y0 || n.cy > y1 || at(n.cx, n.cy) != -1 || bucket(n) != b) continue;
          at(n.cx, n.cy) = id;
          stack.push_back(n);
        }
    }
  }
  // Small pieces join the largest piece they touch.
  for (std::size_t id = 0; id < pieces.size(); ++id) {
    if (pieces[id].empty() || int(pieces[id].size()) >= min_cells) continue;
    int best = -1;
    for (const CellXY& c : pieces[id])
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = c.cx + dx, ny = c.cy + dy;
          if (nx < x0 || nx > x1 || ny < y0 || ny > y1) continue;
          const int o = at(nx, ny);
          if (o >= 0 && o != int(id) && !pieces[o].empty() && (best < 0 || pieces[o].size() > pieces[best].size())) best = o;
        }
    if (best < 0) continue;
    for (const CellXY& c : pieces[id]) at(c.cx, c.cy) = best;
    pieces[best].insert(pieces[best].end(), pieces[id].begin(), pieces[id].end());
    pieces[id].clear();
  }
  std::vector<std::vector<CellXY>> out;
  for (std::vector<CellXY>& piece : pieces)
    if (!piece.empty()) out.push_back(std::move(piece));
  return out;
}

}  // namespace

std::vector<float> travel_costs(const Costmap& costmap, const PointXY& start, double cost_weight, uint8_t blocked_cost) {
  const GridGeometry& g = costmap.geometry();
  std::vector<float> dist(g.cell_count(), kInf);
  CellXY s;
  if (!g.cell_of(start.x_m, start.y_m, s)) return dist;
  const int w = g.width_cells, h = g.height_cells;
  const uint8_t* cost = costmap.data().data();
  // A robot standing in a blocked (inscribed) cell may leave it through blocked but not lethal cells until it
  // reaches a passable one: escape[i] marks such cells reached only that way.
  std::vector<uint8_t> escape(g.cell_count(), 0);
  // Step lengths by neighbour kind and cost, as len · (1 + cost_weight · c / 252) (m).
  std::vector<double> step(2 * 256);
  const double res = g.resolution_m;
  for (int k = 0; k < 2; ++k)
    for (int c = 0; c < 256; ++c) step[size_t(k * 256 + c)] = (k == 0 ? 1.0 : std::sqrt(2.0)) * res * (1.0 + cost_weight * c / 252.0);
  // Dijkstra with a bucket queue (Dial): every step is at least one cell long (res), so the cells whose
  // distance lies in [k·res, (k+1)·res) cannot shorten each other's and are final, in any order, once the
  // buckets below k are done. The buckets form a ring as long as the longest step.
  const double step_max = step.back();
  // A power of two at least as long as the longest step in buckets, + 2 (indexed by a mask).
  size_t ring = 1;
  while (ring < size_t(std::ceil(step_max / res)) + 2) ring <<= 1;
  const size_t mask = ring - 1;
  const double inv_res = 1.0 / res;
  std::vector<std::vector<uint32_t>> bucket(ring);
  std::vector<uint8_t> done(g.cell_count(), 0);
  const uint32_t si = uint32_t(g.index(s.cx, s.cy));
  dist[si] = 0.0f;
  escape[si] = cost[si] >= blocked_cost;
  bucket[0].push_back(si);
  size_t pending = 1;
  static const int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  for (long k = 0; pending > 0; ++k) {
    std::vector<uint32_t>& here = bucket[size_t(k) & mask];
    while (!here.empty()) {
      const uint32_t i = here.back();
      here.pop_back();
      --pending;
      if (done[i]) continue;
      done[i] = 1;
      const float d = dist[i];
      const int cx = int(i % uint32_t(w)), cy = int(i / uint32_t(w));
      const uint8_t limit = escape[i] ? kCostLethal : blocked_cost;
      const bool inner = cx > 0 && cy > 0 && cx < w - 1 && cy < h - 1;
      // Outside the grid is lethal: a cell on the border tests its neighbours' bounds.
      const auto cost_of = [&](int x, int y) -> uint8_t {
        return (inner || (x >= 0 && y >= 0 && x < w && y < h)) ? cost[size_t(y) * size_t(w) + size_t(x)] : kCostLethal;
      };
      for (int n = 0; n < 8; ++n) {
        const int nx = cx + kDx[n], ny = cy + kDy[n];
        const uint8_t c = cost_of(nx, ny);
        if (c >= limit) continue;
        // A diagonal step may not cut the corner of a cell it could not enter.
        if (n >= 4 && (cost_of(nx, cy) >= limit || cost_of(cx, ny) >= limit)) continue;
        const std::size_t ni = size_t(ny) * size_t(w) + size_t(nx);
        if (done[ni]) continue;
        const float nd = float(d + step[size_t((n < 4 ? 0 : 256) + c)]);
        if (nd < dist[ni]) {
          dist[ni] = nd;
          escape[ni] = c >= blocked_cost;
          const long kb = std::max(k + 1, long(double(nd) * inv_res));  // nd ≥ 0: truncation is floor
          bucket[size_t(kb) & mask].push_back(uint32_t(ni));
          ++pending;
        }
      }
    }
  }
  // Cells reached only by escaping are not places to go.
  for (std::size_t i = 0; i < dist.size(); ++i)
    if (escape[i] && i != si) dist[i] = kInf;
  return dist;
}

std::vector<FrontierCluster> find_frontiers(const OccupancyGrid& grid, const Costmap& costmap, const Polygon& area,
                                            const PointXY& robot, const FrontierParams& p,
                                            const std::vector<float>* travel) {
  const GridGeometry& g = grid.geometry();
  if (!(costmap.geometry() == g)) throw std::invalid_argument("find_frontiers: the costmap's geometry differs from the grid's");
  const std::vector<uint8_t> in = polygon_mask(g, area, true);
  if (travel && travel->size() != g.cell_count())
    throw std::invalid_argument("find_frontiers: the travel costs do not cover the grid");
  std::vector<float> own;
  if (!travel) own = travel_costs(costmap, robot, p.cost_weight, p.blocked_cost);
  const std::vector<float>& dist = travel ? *travel : own;
  std::vector<uint8_t> frontier(g.cell_count(), 0);
  static const int kDx4[4] = {1, -1, 0, 0};
  static const int kDy4[4] = {0, 0, 1, -1};
  for (int cy = 0; cy < g.height_cells; ++cy) {
    for (int cx = 0; cx < g.width_cells; ++cx) {
      const std::size_t i = g.index(cx, cy);
      if (!in[i] || grid.state(cx, cy) != CellState::kFree) continue;
      for (int k = 0; k < 4; ++k) {
        const int nx = cx + kDx4[k], ny = cy + kDy4[k];
        if (g.contains(nx, ny) && in[g.index(nx, ny)] && grid.state(nx, ny) == CellState::kUnknown) {
          frontier[i] = 1;
          break;
        }
      }
    }
  }
  // Clusters by 8-connectivity (flood fill); a component longer than max_segment_m is cut into pieces of at
  // most that size, so one unreachable stretch of a long frontier (in open ground the frontier is one ring
  // around everything seen) does not take the rest with it when it is blacklisted.
  std::vector<FrontierCluster> clusters;
  std::vector<uint8_t> seen(g.cell_count(), 0);
  std::vector<CellXY> stack, component;
  const int gain_r = int(std::ceil(p.sensor_range_m / g.resolution_m));
  const double cell_area = g.resolution_m * g.resolution_m;
  const int seg = std::max(1, int(std::round(p.max_segment_m / g.resolution_m)));
  // Unknown cells of the area counted along each row (prefix sums, width + 1 per row), and the disc's half
  // width at each row offset: the cells with dx² + dy² ≤ gain_r².
  std::vector<int> unknown_prefix(std::size_t(g.width_cells + 1) * std::size_t(g.height_cells), 0);
  for (int cy = 0; cy < g.height_cells; ++cy) {
    int* row = &unknown_prefix[std::size_t(cy) * std::size_t(g.width_cells + 1)];
    for (int cx = 0; cx < g.width_cells; ++cx)
      row[cx + 1] = row[cx] + (in[g.index(cx, cy)] && grid.state(cx, cy) == CellState::kUnknown ? 1 : 0);
  }
  std::vector<int> span(std::size_t(2 * gain_r + 1));
  for (int dy = -gain_r; dy <= gain_r; ++dy) {
    int half = 0;
    while ((half + 1) * (half + 1) + dy * dy <= gain_r * gain_r) ++half;
    span[std::size_t(dy + gain_r)] = half;
  }
  // One cluster: its goal (the reachable cell nearest its centroid), travel cost, gain and utility.
  auto make_cluster = [&](std::vector<CellXY> cells) {
    FrontierCluster cl;
    cl.cells = std::move(cells);
    double sx = 0, sy = 0;
    for (const CellXY& c : cl.cells) {
      const PointXY pc = g.center(c.cx, c.cy);
      sx += pc.x_m;
      sy += pc.y_m;
    }
    cl.centroid = PointXY{sx / cl.cells.size(), sy / cl.cells.size()};
    cl.goal = cl.centroid;
    cl.travel_cost_m = std::numeric_limits<double>::infinity();
    double best_d2 = std::numeric_limits<double>::infinity();
    for (const CellXY& c : cl.cells) {
      const float d = dist[g.index(c.cx, c.cy)];
      if (!std::isfinite(d)) continue;
      const PointXY pc = g.center(c.cx, c.cy);
      const double d2 = distance2(pc, cl.centroid);
      if (d2 < best_d2) {
        best_d2 = d2;
        cl.goal = pc;
        cl.travel_cost_m = d;
        cl.reachable = true;
      }
    }
    // Gain: unknown area inside the exploration area within the sensor range of the goal (the disc row by row,
    // each row's span from the prefix counts).
    const CellXY gc = g.cell_at(cl.goal.x_m, cl.goal.y_m);
    int unknown = 0;
    for (int dy = -gain_r; dy <= gain_r; ++dy) {
      const int ny = gc.cy + dy;
      if (ny < 0 || ny >= g.height_cells) continue;
      const int half = span[std::size_t(dy + gain_r)];
      const int x0 = std::max(gc.cx - half, 0), x1 = std::min(gc.cx + half, g.width_cells - 1);
      if (x1 < x0) continue;
      const std::size_t row = std::size_t(ny) * std::size_t(g.width_cells + 1);
      unknown += unknown_prefix[row + std::size_t(x1) + 1] - unknown_prefix[row + std::size_t(x0)];
    }
    cl.gain_m2 = unknown * cell_area;
    cl.utility = cl.reachable ? cl.gain_m2 - p.distance_weight * cl.travel_cost_m
                              : -std::numeric_limits<double>::infinity();
    return cl;
  };
  for (int cy = 0; cy < g.height_cells; ++cy) {
    for (int cx = 0; cx < g.width_cells; ++cx) {
      const std::size_t i0 = g.index(cx, cy);
      if (!frontier[i0] || seen[i0]) continue;
      component.clear();
      stack.assign(1, CellXY{cx, cy});
      seen[i0] = 1;
      while (!stack.empty()) {
        const CellXY c = stack.back();
        stack.pop_back();
        component.push_back(c);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = c.cx + dx, ny = c.cy + dy;
            if (!g.contains(nx, ny)) continue;
            const std::size_t ni = g.index(nx, ny);
            if (frontier[ni] && !seen[ni]) {
              seen[ni] = 1;
              stack.push_back(CellXY{nx, ny});
            }
          }
      }
      for (std::vector<CellXY>& piece : split_component(component, seg, p.min_cluster_cells))
        clusters.push_back(make_cluster(std::move(piece)));
    }
  }
  return clusters;
}

FrontierExplorer::FrontierExplorer(const FrontierParams& params) : params_(params) {
  const std::string e = check(params);
  if (!e.empty()) throw std::invalid_argument("FrontierParams: " + e);
}

int FrontierExplorer::known_cells_near(const OccupancyGrid& grid, const PointXY& p) const {
  const GridGeometry& g = grid.geometry();
  const int r = int(std::ceil(params_.sensor_range_m / g.resolution_m));
  const CellXY c = g.cell_at(p.x_m, p.y_m);
  int known = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (dx * dx + dy * dy <= r * r && g.contains(c.cx + dx, c.cy + dy) &&
          grid.state(c.cx + dx, c.cy + dy) != CellState::kUnknown)
        ++known;
  return known;
}

const FrontierExplorer::Blacklisted* FrontierExplorer::blacklist_entry(const PointXY& p) const {
  const double r2 = params_.sensor_range_m * params_.sensor_range_m * 0.25;
  for (const Blacklisted& b : blacklist_)
    if (distance2(b.goal, p) <= r2) return &b;
  return nullptr;
}

bool FrontierExplorer::blocked_by_blacklist(const OccupancyGrid& grid, const PointXY& p) const {
  const Blacklisted* b = blacklist_entry(p);
  if (!b) return false;
  if (b->attempts >= params_.max_attempts) return true;
  return std::abs(known_cells_near(grid, b->goal) - b->known_cells) < params_.retry_changed_cells;
}

void FrontierExplorer::report_unreachable(const OccupancyGrid& grid, const PointXY& goal) {
  const int known = known_cells_near(grid, goal);
  for (Blacklisted& b : blacklist_) {
    if (distance2(b.goal, goal) <= params_.sensor_range_m * params_.sensor_range_m * 0.25) {
      b.goal = goal;
      b.known_cells = known;
      ++b.attempts;
      if (has_goal_ && distance2(goal_, goal) < 1e-12) has_goal_ = false;
      return;
    }
  }
  blacklist_.push_back(Blacklisted{goal, known, 1});
  if (has_goal_ && distance2(goal_, goal) < 1e-12) has_goal_ = false;
}

ExplorationStep FrontierExplorer::step(const OccupancyGrid& grid, const Costmap& costmap, const Polygon& area,
                                       const PointXY& robot, const std::vector<float>* travel) {
  std::vector<FrontierCluster> clusters = find_frontiers(grid, costmap, area, robot, params_, travel);
  ExplorationStep out;
  const FrontierCluster* best = nullptr;
  const FrontierCluster* current = nullptr;
  double current_d2 = std::numeric_limits<double>::infinity();
  for (FrontierCluster& c : clusters) {
    if (int(c.cells.size()) < params_.min_cluster_cells) continue;
    ++out.clusters;
    if (!c.reachable) {
      ++out.unreachable;
      continue;
    }
    if (distance2(c.goal, robot) <= params_.goal_reached_m * params_.goal_reached_m && c.gain_m2 <= 0.0) continue;
    c.blacklisted = blocked_by_blacklist(grid, c.goal);
    if (c.blacklisted) {
      ++out.blacklisted;
      continue;
    }
    if (!best || c.utility > best->utility) best = &c;
    if (has_goal_) {
      // The current goal's cluster is the one whose cells come nearest to it.
      for (const CellXY& cell : c.cells) {
        const double d2 = distance2(grid.geometry().center(cell.cx, cell.cy), goal_);
        if (d2 < current_d2) {
          current_d2 = d2;
          current = &c;
        }
      }
    }
  }
  std::ostringstream why;
  if (!best) {
    has_goal_ = false;
    out.kind = ExplorationStep::Kind::kComplete;
    why << "no reachable frontier left (" << out.clusters << " clusters: " << out.unreachable << " unreachable, "
        << out.blacklisted << " blacklisted)";
    out.reason = why.str();
    return out;
  }
  // Hysteresis: keep the current goal's cluster unless the best one is clearly better.
  const double keep_r = 2.0 * params_.sensor_range_m;
  const FrontierCluster* chosen = best;
  if (current && current != best && current_d2 <= keep_r * keep_r &&
      best->utility <= current->utility + params_.switch_margin * std::fabs(current->utility) + params_.switch_margin_m2)
    chosen = current;
  const bool had = has_goal_;
  // Within the kept cluster the goal moves with the frontier; it is a new goal when the cluster changes.
  goal_ = chosen->goal;
  has_goal_ = true;
  out.kind = ExplorationStep::Kind::kGoTo;
  out.goal = goal_;
  out.gain_m2 = chosen->gain_m2;
  out.new_goal = !had || chosen != current;
  why << (chosen == current ? "keep frontier" : "frontier") << " at (" << goal_.x_m << ", " << goal_.y_m << "): gain "
      << chosen->gain_m2 << " m2, travel " << chosen->travel_cost_m << " m, " << out.clusters << " clusters";
  out.reason = why.str();
  return out;
}

}  // namespace nav
