#pragma once
/// \file runner.h
/// Runs a scenario: the fixed pipeline of one physics step — command (scripted drive → wheel-speed loop)
/// → actuate and integrate (vehicle) → contacts with obstacles → sense (every sensor, from the world's
/// truth) — and hands log records to an observer at the scenario's log rate.
#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/scenario.h"
#include "sim/sensor_vibration.h"

namespace sim {

/// One row of the simulation log: truth and sensor readings at one instant. Column names and order
/// are sample_columns(); units are in the names.
struct SimSample {
  double values[96];
  int count;
};

/// Names of the log columns, in order (units in the names).
const std::vector<std::string>& sample_columns();

/// One completed scanner loop: the §4.13 sketch's reading and where it lands in the world.
struct ScanRecord {
  double t_s;
  double beam_yaw_B_rad;  ///< where the beam pointed, in the body frame (rad)
  double range_m;         ///< reported distance (m); max range for status 4
  int status;             ///< VL53L0X RangeStatus (0 valid, 4 phase fail / out of range)
  bool valid;             ///< a target was measured
  double hit_x_m, hit_y_m;  ///< world position of the return (m) (beam end for no return)
  bool index;             ///< the index magnet passed during this loop
};

/// Something that happened: a collision started, the robot tipped over, a sensor fault began.
struct EventRecord {
  double t_s;
  std::string kind;    ///< "collision", "tip_over", "slide", "fault", "segment"
  std::string detail;  ///< human-readable
};

/// Receives the run's records. Default implementations ignore them.
class SimObserver {
 public:
  virtual ~SimObserver() = default;
  virtual void on_sample(const SimSample& /*sample*/) {}
  virtual void on_scan(const ScanRecord& /*scan*/) {}
  virtual void on_event(const EventRecord& /*event*/) {}
};

/// What a run reports at the end.
struct RunSummary {
  double sim_time_s = 0, wall_s = 0;
  uint64_t steps = 0;
  double final_x_m = 0, final_y_m = 0, final_yaw_rad = 0;
  double distance_m = 0;          ///< path length of the chassis centre (m)
  double max_tilt_deg = 0;        ///< largest tilt of the body from vertical (deg)
  double min_stability_margin_nm = 0;
  bool tipped_over = false;
  double tip_over_time_s = -1;
  int collisions = 0;             ///< contacts with obstacles that started
  double max_methane_ppm = 0, max_co_ppm = 0, max_h2s_ppm = 0, min_oxygen_vol_pct = 100;
  double max_dose_rate_usv_h = 0, max_temperature_c = -300;
  uint64_t geiger_pulses = 0;
  uint64_t scan_points = 0;
  uint64_t seismic_triggers = 0;
  double final_soc = 1, energy_wh = 0;
};

/// Options of one run.
struct RunOptions {
  double duration_s = -1;  ///< < 0: the scenario's duration
  bool override_seed = false;
  uint64_t seed = 0;
  /// Called about every 1 % of the run with (sim time, duration) — for a progress bar.
  std::function<void(double, double)> progress;
};

/// The simulation of one scenario. Owns the vehicle, sensors and controller state.
class Simulation {
 public:
  /// Builds everything from the scenario (which must outlive the simulation). Throws
  /// std::invalid_argument for parameters a model rejects.
  Simulation(const Scenario& scenario, uint64_t seed);
  ~Simulation();

  /// One physics step of scenario.step_s (the drive holds after its last segment).
  void step(SimObserver* observer);
  /// Runs to `duration_s` (or the scenario's), reporting to `observer` (may be null).
  RunSummary run(const RunOptions& options, SimObserver* observer);

  const Vehicle& vehicle() const;
  const RunSummary& summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: build and run.
RunSummary run_scenario(const Scenario& scenario, const RunOptions& options, SimObserver* observer);

}  // namespace sim
