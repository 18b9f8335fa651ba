#pragma once
/// \file spec.h
/// What a user asks of a mission, from the scenario's [mission] table: the area to explore, the points to
/// sample, budgets and the hazard thresholds. Known to the companion as a user's instructions are (the
/// simulator's truth is not in it).
#include <string>
#include <utility>
#include <vector>

#include "mission/executive.h"

namespace mission {

/// A place the user wants sampled with the probe.
struct SamplePoint {
  std::string name;
  double x_m = 0.0, y_m = 0.0;  ///< in the map frame: the scenario's world frame (m)
};

struct MissionSpec {
  /// Exploration area polygon in the map frame (m); empty: what the walls and terrain enclose.
  std::vector<std::pair<double, double>> area;
  std::vector<SamplePoint> samples;
  ExecutiveParams executive;  ///< budgets, timing and thresholds
};

}  // namespace mission
