#pragma once
/// \file cmd_mission.h
/// The parts of `georover mission` that tests call directly: the companion's parameters for a scenario and
/// the truth-side figures (coverage mask, hazard errors) computed outside the companion layer.
#include <cstdint>
#include <string>
#include <vector>

#include "mission/mission_companion.h"
#include "nav/grid.h"
#include "sim/scenario/scenario.h"

namespace georover_cli {

/// The embedded scenario `georover mission` runs without one.
constexpr const char* kDefaultMissionScenario = "mine_mission";

/// The mission's map: the [mission] area's bounding box with a 1 m margin; without an area the terrain's
/// extent, else the obstacles' bounding box with the same margin; on open ground without any, 15 m around the
/// start.
nav::GridGeometry mission_map_geometry(const sim::Scenario& sc, double resolution_m);

/// mission::MissionParams configured with what the robot's owner knows: the navigation for this robot
/// (navigate_params_for), the [mission] spec, the battery's capacity and the board's gas tube constants.
mission::MissionParams mission_params_for(const sim::Scenario& sc);

/// The truth the coverage is measured against, on the mission map's cells: 1 for a free cell the rover could
/// observe — its centre lies inside the exploration area and in free space, and it is within 0.5 m (through
/// free space) of a place the rover's centre can reach from the start (clearance from every obstacle at
/// least the planner's blocked radius, ground no steeper than the slope at which the worst-heading tip-over
/// margin falls below the navigation's stop margin); 0 otherwise.
std::vector<uint8_t> reachable_free_mask(const sim::Scenario& sc, const mission::MissionParams& p);

/// The fraction of the mask's cells the companion's map knows (free or occupied); NaN for an empty mask.
double coverage_fraction(const std::vector<uint8_t>& mask, const mission::MissionCompanion& m);

/// A true hazard source of the scenario (for true_error_m and the acceptance checks).
struct TrueSource {
  std::string kind;  ///< as mission::to_string(HazardKind)
  double x_m = 0, y_m = 0;
};
std::vector<TrueSource> true_sources(const sim::Scenario& sc);

}  // namespace georover_cli
