#pragma once
/// \file reproduce.h
/// The paper's Table 2 side by side with what this implementation computes. Every "ours" value is
/// computed here from the models (nothing is copied from the paper); the note says how.
#include <optional>
#include <string>
#include <vector>

#include "analysis/avoidance.h"
#include "analysis/motor_study.h"
#include "analysis/tune.h"
#include "core/params.h"
#include "core/pose.h"
#include "sim/vehicle/turn.h"

namespace analysis {

/// One metric of Table 2.
struct ReproRow {
  std::string metric;                 ///< e.g. "linear_velocity"
  std::optional<double> paper_value;  ///< the paper's number, if it gives one
  std::string paper_text;             ///< the paper's value as printed ("0.2 s", "< 3%", "Stable")
  std::optional<double> ours_value;   ///< our number; empty when pending or not numeric
  std::string ours_text;              ///< our value as text (number with unit, "pending", "oscillates")
  std::string unit;                   ///< unit of paper_value and ours_value
  std::optional<bool> agrees;         ///< empty when pending
  std::string note;                   ///< how ours was obtained, and why it differs if it does
};

/// Inputs of the reproduction. Defaults: Table 1, §5.1, §4.3 wheel speeds, §4.4 gains.
struct ReproduceOptions {
  core::RobotParams robot;
  double omega_left_radps = 10.0;
  double omega_right_radps = 12.0;
  double target_radps = 12.0;        ///< speed-step target (rad/s); the paper states none: ωR of §4.3
  double supply_v = 12.0;            ///< controller voltage limit (V)
  double control_dt_s = 1e-3;        ///< PID period in the closed-loop study (s)
  double max_overshoot_pct = 2.0;    ///< for the tuned gains
  bool with_simulator = true;        ///< compute the rows that need the vehicle simulator
};

/// A sampled planar trajectory.
struct PathTrace {
  std::vector<double> t_s, x_m, y_m, yaw_rad;
};

/// One point of the turning sweep: the §4.3 wheel speeds scaled by speed_scale.
struct SweepPoint {
  double speed_scale = 1.0;
  sim::TurnMeasurement turn;
};

/// The vehicle's yaw-rate response to a wheel-speed step from rest.
struct YawRateMetrics {
  double steady_radps = 0.0;      ///< mean ω_z over the measurement window (rad/s)
  double peak_radps = 0.0;        ///< largest ω_z in the direction of steady (rad/s)
  double overshoot_pct = 0.0;     ///< (peak − steady)/steady·100, ≥ 0 (%)
  int crossings = 0;              ///< crossings of steady, counted with a ±2 % hysteresis band (-)
  double settling_5pct_s = -1.0;  ///< time from which |ω_z − steady| ≤ 5 % of |steady| holds (s); −1 if never
  bool moves = false;             ///< |steady| ≥ 1e-3 rad/s: the vehicle turns at all
};

/// Metrics of a yaw-rate trace w(t) (same sizes, t increasing) against its steady value. A trace that never
/// leaves ±2 % of steady has no crossings; one that rises from rest and ends inside the band without going
/// above +2 % has none either; each pass from one side of the band to the other is one crossing.
YawRateMetrics yaw_rate_metrics(const std::vector<double>& t_s, const std::vector<double>& w_radps, double steady_radps);

/// Everything reproduce computes: the rows and the traces behind them (for CSV/SVG).
struct ReproduceResult {
  std::vector<ReproRow> rows;
  Trace open_loop_paper;       ///< §5.1: U = 2.5 V, paper Euler, dt = 0.01 s, 10 s (Figs 9–12)
  Trace closed_loop_paper;     ///< §4.4 gains, target, supply, exact motor
  Trace full_voltage;          ///< the physical bound: full supply from rest
  Trace closed_loop_tuned;     ///< tuned gains
  TuneResult tune;             ///< the tuner's result
  StepMetrics paper_metrics;   ///< metrics of closed_loop_paper
  PathTrace circle_analytic;   ///< §4.5 X = R sin ωt, Y = R(1 − cos ωt)
  PathTrace circle_integrated; ///< the same from integrate_exact at 10 ms steps
  PathTrace circle_simulated;  ///< the vehicle simulator's path for the same wheel speeds (with slip)
  sim::TurnMeasurement turn;   ///< the simulator's steady-turn measurement
  sim::TurnMeasurement yaw_step;  ///< the yaw_stability run: the §4.3 wheel-speed step at supply_v, 10 s
  YawRateMetrics yaw_metrics;     ///< its yaw-rate metrics
  AvoidanceResult avoidance;   ///< the §4.13 avoidance trial
  std::vector<SweepPoint> sweep;  ///< radius, χ and ICR shift against speed at a fixed wheel-speed ratio
};

/// Runs the whole reproduction. Deterministic.
ReproduceResult reproduce(const ReproduceOptions& options);

/// Writes the traces as CSV files and SVG plots into `dir` (created if missing); returns the paths
/// written. Throws std::runtime_error naming the path on failure.
std::vector<std::string> write_reproduction_files(const ReproduceResult& result, const std::string& dir);

}  // namespace analysis
