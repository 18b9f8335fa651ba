#pragma once
/// \file cmd_navigate.h
/// The parts of `georover navigate` that tests call directly: the goal parser, the map's bounds and the
/// companion's parameters for a scenario's robot.
#include <optional>
#include <string>
#include <vector>

#include "nav/grid.h"
#include "nav/navigate.h"
#include "sim/scenario/scenario.h"

namespace georover_cli {

/// On unbounded ground (a plane) goals may lie at most this far from the start along x and y (m).
constexpr double kNavigateMaxReach_m = 200.0;
/// On unbounded ground the map covers the start and the goals with this margin (m).
constexpr double kNavigateMapMargin_m = 15.0;

/// Where goals may lie: the terrain's extent (heightmap or shapes terrain), else kNavigateMaxReach_m around
/// the start.
struct NavigateMapBounds {
  bool bounded = false;  ///< true: the terrain's extent
  double min_x_m = 0, min_y_m = 0, max_x_m = 0, max_y_m = 0;
};
NavigateMapBounds navigate_map_bounds(const sim::Scenario& sc);

/// Parses one --goal "X,Y" or "X,Y,YAW" strictly (each number as options.h parses numbers): X and Y inside
/// the bounds, YAW in [−6.2832, 6.2832] (±2π). On failure returns nullopt and sets *why to the message after "--goal: ",
/// e.g. "X must be a number in [-2, 32] m (got 'nan') (the terrain)".
std::optional<nav::NavGoal> parse_goal(const std::string& text, const NavigateMapBounds& bounds, std::string* why);

/// The companion's map: the terrain's extent, or on unbounded ground the start and goals plus the margin.
nav::GridGeometry navigate_map_geometry(const sim::Scenario& sc, const std::vector<nav::NavGoal>& goals,
                                        double resolution_m);

/// nav::navigate_defaults() configured with what the robot's owner knows of it: its geometry, payload (CoG),
/// scanner mounting, start pose, gains, and the map above.
nav::NavigateParams navigate_params_for(const sim::Scenario& sc, const std::vector<nav::NavGoal>& goals);

/// --calibration FILE for navigate and mission: with a path, its χ and gyro bias go into p (EKF with the slip
/// model, the follower's χ) and *note is the path; without one *note names the defaults. A file that cannot be
/// read prints "who: --calibration: …", sets *exit_code to kExitBadInput and returns false.
bool apply_calibration_arg(const std::string& path, nav::NavigateParams& p, std::string* note, const char* who,
                           int* exit_code);

}  // namespace georover_cli
