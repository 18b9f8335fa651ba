#pragma once
/// \file dashboard_feed.h
/// What a run shows on its dashboard (station::Dashboard) and how the page's commands reach the robot: the
/// state and map as JSON built from the companion's own knowledge (never the simulator's truth), published at
/// a steady wall-clock rate, and the operator's commands applied to the companion::OperatorGate (and to the
/// mission, which then waits).
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "companion/operator_gate.h"
#include "mission/mission_companion.h"
#include <nlohmann/json.hpp>

#include "station/dashboard.h"

namespace georover_cli {

/// The mission's sensor gauges (value, scale, level at the thresholds) for the page.
nlohmann::json mission_gauges(const mission::Readings& readings, double battery_v, double battery_a, double soc,
                              const mission::Thresholds& thresholds);

class DashboardFeed {
 public:
  /// mission may be null (navigate: then the operator's hold pauses the navigation itself, and goals are the
  /// goals it was given, drawn on the map). real: a real robot (the page says "on the robot").
  DashboardFeed(station::Dashboard& dash, companion::OperatorGate& gate, nav::NavigateCompanion& nav,
                mission::MissionCompanion* mission, bool real, std::vector<nav::NavGoal> goals = {});

  /// Every step of the run at t_s (its clock): applies the page's commands, then publishes the state at
  /// state_hz and the map every map_period_s of wall clock.
  void tick(double t_s);
  /// Publishes now, whatever the rate (the run's end).
  void publish(double t_s);

  double state_hz = 10.0, map_period_s = 2.0;

 private:
  std::string state_json(double t_s) const;
  std::string map_json() const;

  station::Dashboard& dash_;
  companion::OperatorGate& gate_;
  void hold(bool held, double t_s, const char* why);

  nav::NavigateCompanion& nav_;
  mission::MissionCompanion* mission_;
  bool real_;
  std::vector<nav::NavGoal> goals_;
  std::chrono::steady_clock::time_point next_state_, next_map_;
  std::vector<std::pair<float, float>> track_;  // the estimated path, a point per 0.05 m
};

/// A run's dashboard: the server, the operator's gate in front of the companion, and the feed. The run drives
/// `driven` instead of its companion.
struct ServedRun {
  std::unique_ptr<station::Dashboard> dash;
  std::unique_ptr<companion::OperatorGate> gate;
  std::unique_ptr<DashboardFeed> feed;
  companion::Companion* driven = nullptr;
  /// The JSON block of the run's result: URL, request counters, the operator's mode and last e-stop.
  nlohmann::json summary() const;
};

/// `--serve [ADDR:]PORT` of a run whose companion is `inner` (its navigation `nav`; `mission` or null): starts
/// the dashboard and prints its URL on stderr. An empty `serve` is no dashboard (driven = &inner). A bad
/// address or one that cannot be bound: one line on stderr, *exit_code = 2, false.
bool serve_run(const std::string& serve, const char* who, const std::string& title, companion::Companion& inner,
               nav::NavigateCompanion& nav, mission::MissionCompanion* mission, const companion::RobotConfig& robot, bool real,
               const std::vector<nav::NavGoal>& goals, int* exit_code, ServedRun* out);

}  // namespace georover_cli
