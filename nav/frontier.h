#pragma once
/// \file frontier.h
/// Frontier-based exploration (Yamauchi 1997) for a bounded area, with what explore_lite's users miss: it does
/// not quit while a reachable frontier is left, blacklists a goal it failed to reach only until the map near it
/// changes, and does not flip-flop between goals.
///
/// - A frontier cell is a free cell of the occupancy grid, inside the exploration area, with an unknown
///   4-neighbour that is inside the area too. Frontier cells are grouped by 8-connectivity into clusters;
///   clusters of fewer than min_cluster_cells are noise and are reported, not chosen. A cluster longer than
///   max_segment_m (in x or y) is cut into pieces of at most that size (squares of a grid; pieces too small
///   to count join a piece they touch): in open ground the frontier is one ring around all that was seen, and
///   one goal for the whole ring would blacklist all of it when one stretch cannot be reached.
/// - Travel cost: one Dijkstra wavefront from the robot over the costmap (8-connected, a step of length l
///   into a cell of cost c costs l·(1 + cost_weight·c/252), cells at or above blocked_cost impassable) gives
///   the cost of reaching every cell; a cluster is reachable when one of its cells is.
/// - The goal of a cluster is its reachable cell nearest to the cluster's centroid. Its information gain is
///   the unknown area (m²) inside the exploration area within sensor_range_m of the goal.
/// - Utility = gain_m² − distance_weight·travel (m); the best cluster wins. The current goal is kept while its
///   cluster still exists and no other beats it by more than switch_margin (a fraction of the current
///   utility) plus switch_margin_m2, so two frontiers of nearly equal worth do not alternate.
/// - A goal reported unreachable (the caller could not plan to it or was stuck) is blacklisted with the number
///   of known cells within sensor_range_m at that time; it is retried when that count has changed by at least
///   retry_changed_cells (the map there changed), at most max_attempts times in all.
/// - Exploration is complete when no reachable, non-blacklisted cluster of at least min_cluster_cells is left.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "nav/costmap.h"
#include "nav/grid.h"
#include "nav/occupancy_grid.h"

namespace nav {

struct FrontierParams {
  int min_cluster_cells = 4;         ///< clusters smaller than this are ignored (cells), ≥ 1
  double sensor_range_m = 1.5;       ///< radius of the information-gain disc (m), > 0
  double max_segment_m = 2.0;        ///< longest cluster (m) before it is cut, > 0
  double distance_weight = 0.5;      ///< m² of gain one metre of travel is worth (m²/m), ≥ 0
  double switch_margin = 0.25;       ///< relative utility a new goal needs over the current one (-), ≥ 0
  double switch_margin_m2 = 0.5;     ///< and absolute (m²), ≥ 0
  double goal_reached_m = 0.3;       ///< a goal this close to the robot is done (m), > 0
  int retry_changed_cells = 20;      ///< known cells near a blacklisted goal that must change to retry it, ≥ 1
  int max_attempts = 3;              ///< attempts per goal before it stays blacklisted, ≥ 1
  double cost_weight = 2.0;          ///< as PlannerParams::cost_weight (-), ≥ 0
  uint8_t blocked_cost = kCostInscribed;  ///< as PlannerParams::blocked_cost, 1..254
};

/// Empty when every field is in range, else "field: must be … (got …)".
std::string check(const FrontierParams& p);

/// One cluster of frontier cells.
struct FrontierCluster {
  std::vector<CellXY> cells;
  PointXY centroid;           ///< mean of the cells' centres (m)
  PointXY goal;               ///< reachable cell nearest the centroid (m); the centroid when unreachable
  bool reachable = false;
  double travel_cost_m = 0.0; ///< Dijkstra cost to the goal (m-equivalent); inf when unreachable
  double gain_m2 = 0.0;       ///< unknown area in the gain disc (m²)
  double utility = 0.0;       ///< gain − distance_weight · travel
  bool blacklisted = false;
};

/// Frontier cells and their clusters for a grid, an exploration area (empty polygon = the whole grid) and a
/// robot position, with travel costs over the costmap (same geometry as the grid). travel: the costs
/// travel_costs(costmap, robot, params.cost_weight, params.blocked_cost) gives, when the caller has them
/// already (one wavefront per decision); null: computed here.
std::vector<FrontierCluster> find_frontiers(const OccupancyGrid& grid, const Costmap& costmap, const Polygon& area,
                                            const PointXY& robot, const FrontierParams& params,
                                            const std::vector<float>* travel = nullptr);

/// Costs of reaching every cell from start over the costmap (see the file comment); inf where unreachable.
/// A robot standing in a cell at or above blocked_cost may leave it through such cells (but not lethal ones)
/// until it reaches a passable cell, as a robot backs out of an inflated zone; cells reached only that way
/// stay inf.
std::vector<float> travel_costs(const Costmap& costmap, const PointXY& start, double cost_weight, uint8_t blocked_cost);

/// What the explorer says to do.
struct ExplorationStep {
  enum class Kind : uint8_t {
    kGoTo,      ///< drive to goal
    kComplete,  ///< no reachable, non-blacklisted frontier is left
  };
  Kind kind = Kind::kComplete;
  PointXY goal;
  bool new_goal = false;          ///< the goal differs from the previous step's
  std::size_t clusters = 0;       ///< clusters of at least min_cluster_cells
  std::size_t unreachable = 0;    ///< of which not reachable now
  std::size_t blacklisted = 0;    ///< of which blacklisted
  double gain_m2 = 0.0;           ///< the chosen cluster's gain
  std::string reason;             ///< why this goal (or why complete), for the decision log
};

/// The explorer: remembers the current goal and the blacklist between calls.
class FrontierExplorer {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit FrontierExplorer(const FrontierParams& params = FrontierParams{});
  /// Chooses what to do now (see the file comment); travel as for find_frontiers.
  ExplorationStep step(const OccupancyGrid& grid, const Costmap& costmap, const Polygon& area, const PointXY& robot,
                       const std::vector<float>* travel = nullptr);
  /// The caller could not reach the current goal (no plan, stuck, timeout): blacklist it.
  void report_unreachable(const OccupancyGrid& grid, const PointXY& goal);
  bool has_goal() const { return has_goal_; }
  const PointXY& goal() const { return goal_; }
  const FrontierParams& params() const { return params_; }
  std::size_t blacklist_size() const { return blacklist_.size(); }

 private:
  struct Blacklisted {
    PointXY goal;
    int known_cells = 0;
    int attempts = 0;
  };
  int known_cells_near(const OccupancyGrid& grid, const PointXY& p) const;
  const Blacklisted* blacklist_entry(const PointXY& p) const;
  bool blocked_by_blacklist(const OccupancyGrid& grid, const PointXY& p) const;

  FrontierParams params_;
  bool has_goal_ = false;
  PointXY goal_;
  std::vector<Blacklisted> blacklist_;
};

}  // namespace nav
