#pragma once
/// \file tune.h
/// PID gain search by simulation: minimise the 95 % time of a speed step subject to an overshoot limit
/// and a steady-state error limit, with the controller's voltage saturated to the supply.
#include "analysis/motor_study.h"

namespace analysis {

/// What the tuner aims for and searches over.
struct TuneConfig {
  ClosedLoopConfig loop;               ///< motor, target, supply, dt (gains are the search's start)
  double max_overshoot_pct = 2.0;      ///< hard limit on overshoot (%)
  double max_final_error_pct = 1.0;    ///< |error| at the end of the run must stay below (%)
  int max_evaluations = 3000;          ///< simulation budget
};

/// The tuner's answer.
struct TuneResult {
  core::PidGains gains{0, 0, 0};
  StepMetrics metrics;          ///< of the found gains
  StepMetrics start_metrics;    ///< of the starting gains
  double lower_bound_t95_s = -1;  ///< full-voltage bound (min_t95_at_full_voltage_s)
  int evaluations = 0;          ///< simulations run
  bool feasible = false;        ///< true if the found gains meet both limits
};

/// Searches Kp, Ki, Kd ≥ 0 (log-space compass search from several starts, deterministic).
TuneResult tune_motor_pid(const TuneConfig& config);

}  // namespace analysis
