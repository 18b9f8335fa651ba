#pragma once
/// \file runner.h
/// Runs a scenario: the fixed pipeline of one physics step — command (scripted drive → wheel-speed loop)
/// → actuate and integrate (vehicle) → contacts with obstacles → sense (every sensor, from the world's
/// truth) — and hands log records to an observer at the scenario's log rate.
#include <array>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "companion/board_link.h"
#include "companion/companion.h"
#include "companion/robot_link.h"
#include "core/controller.h"
#include "core/loop_plan.h"
#include "core/protocol.h"
#include "sim/run/board.h"
#include "sim/run/core_loop_controller.h"
#include "sim/run/records.h"
#include "sim/scenario/scenario.h"
#include "sim/run/scripted_companion.h"
#include "sim/sensors/sensor_board.h"
#include "sim/sensors/sensor_vibration.h"

namespace sim {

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
  /// The H-bridge drivers (sim/vehicle/bridge_driver.h): largest |output current| of the left (0) and right (1)
  /// driver at the end of a step (A), hottest junction (°C), thermal shutdowns (both drivers), and the
  /// time (s, summed over both drivers) spent shut down and limiting the current.
  std::array<double, 2> driver_peak_current_a{{0.0, 0.0}};
  double driver_peak_junction_c = -300;
  uint64_t driver_thermal_shutdowns = 0;
  double driver_shutdown_s = 0, driver_current_limit_s = 0;
  /// The sensor board's link as the companion's end decoded it (controller-in-the-loop runs with
  /// [sensor_board] enabled; all 0 otherwise): telemetry frames, probe results, acks, malformed frames
  /// dropped (every class), sequence gaps, and the board's confirmed seismic triggers.
  uint64_t board_telemetry = 0, board_probe_results = 0, board_acks = 0, board_frame_errors = 0, board_seq_gaps = 0;
  uint64_t board_seismic_triggers = 0;
  /// Bytes the serial line corrupted (both ways; [controller] byte_error_rate).
  uint64_t link_bytes_corrupted = 0;
  /// The steady turn of the second half of the run: the radius of a circle fitted to the chassis-centre path
  /// (sim::fit_circle on samples every 20 ms), the fit's RMS residual (m; small when the rover holds one circle)
  /// and the mean yaw rate (rad/s) over that half. NaN when the rover turned by less than 90° in it.
  double turn_radius_m = std::numeric_limits<double>::quiet_NaN();
  double turn_fit_rms_m = std::numeric_limits<double>::quiet_NaN();
  double turn_yaw_rate_radps = std::numeric_limits<double>::quiet_NaN();
  /// The run ended before its duration because RunOptions::stop_requested returned true; the other
  /// fields cover the steps that ran.
  bool stopped_early = false;
};

/// Options of one run.
struct RunOptions {
  double duration_s = -1;  ///< < 0: the scenario's duration
  bool override_seed = false;
  uint64_t seed = 0;
  /// Called about every 1 % of the run with (sim time, duration) — for a progress bar.
  std::function<void(double, double)> progress;
  /// Called after every physics step (e.g. to watch a controller-in-the-loop's telemetry).
  std::function<void()> on_step;
  /// Asked after every physics step: true ends the run at that step boundary (RunSummary::stopped_early),
  /// e.g. when the user pressed Ctrl-C. Empty: the run always goes to its duration.
  std::function<bool()> stop_requested;
};

/// The simulation of one scenario. Owns the vehicle, sensors and controller state.
class Simulation {
 public:
  /// Builds everything from the scenario (which must outlive the simulation). With scenario.controller.loop
  /// = kCore the wheels are driven by an in-process CoreLoopController (core_loop_params) commanded by a
  /// ScriptedCompanion of the scenario's [[drive]]. Throws std::invalid_argument for parameters a model
  /// rejects.
  Simulation(const Scenario& scenario, uint64_t seed);
  /// As above, but the wheels are driven by `controller` (not owned; it must outlive the simulation),
  /// whatever scenario.controller.loop says, and commanded by `companion` (not owned, must outlive the
  /// simulation; null: a ScriptedCompanion of the scenario's [[drive]]). Each physics step at t the
  /// companion is advanced to t and its bytes go on the line at t; the robot's bytes reach it with the
  /// times they were received. The log's setpoint columns and the seismic gate's commands are those of the
  /// scenario's [[drive]] whichever companion drives. A companion without a controller in the loop (null
  /// controller and a speed-loop scenario) throws std::invalid_argument.
  Simulation(const Scenario& scenario, uint64_t seed, RobotController* controller,
             companion::Companion* companion = nullptr);
  ~Simulation();

  /// One physics step of scenario.step_s (the drive holds after its last segment).
  void step(SimObserver* observer);
  /// Runs to `duration_s` (or the scenario's), reporting to `observer` (may be null).
  RunSummary run(const RunOptions& options, SimObserver* observer);

  const Vehicle& vehicle() const;
  const RunSummary& summary() const;
  /// The scripted companion of a controller-in-the-loop run (null in the scripted mode, or when the
  /// companion came from outside).
  ScriptedCompanion* companion();
  /// The controller in the loop (null in the scripted mode).
  RobotController* controller();
  /// The simulated sensor board (null unless a controller is in the loop and [sensor_board] is enabled).
  const SimSensorBoard* sensor_board() const;

 private:
  struct Impl;
  friend const std::vector<std::string>& sample_columns();  // the columns are the Impl's (stage_record.cpp)
  std::unique_ptr<Impl> impl_;
};

/// Convenience: build and run.
RunSummary run_scenario(const Scenario& scenario, const RunOptions& options, SimObserver* observer);

}  // namespace sim
