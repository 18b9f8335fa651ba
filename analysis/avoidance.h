#pragma once
/// \file avoidance.h
/// The paper's obstacle-avoidance demonstration (§4.13, Table 2) made measurable: the rover follows a
/// straight reference line towards a boulder; a VL53L0X swept across the forward sector by the stepper
/// triggers core::ReactiveAvoider, which bypasses by differential wheel speeds and rejoins the line.
/// Everything runs in the skid-steer simulator; the avoider sees only what the robot would: the range
/// readings and a pose from wheel odometry plus the gyro.
#include <cstdint>
#include <vector>

#include "core/avoid.h"

namespace analysis {

/// One trial's set-up.
struct AvoidanceTrial {
  double obstacle_x_m = 4.0;        ///< boulder centre, ahead on the line (m)
  double obstacle_y_m = -0.05;      ///< boulder centre offset from the line, left positive (m)
  double obstacle_radius_m = 0.3;   ///< boulder radius (m)
  double duration_s = 40.0;         ///< simulated time (s)
  double sweep_half_angle_rad = 0.8;  ///< the stepper sweeps the sensor over ±this (rad)
  uint64_t seed = 1;                ///< sensor noise seed
  core::AvoidParams params;         ///< avoider tunables
};

/// What the trial measured.
struct AvoidanceResult {
  bool collided = false;              ///< the chassis touched the boulder
  double min_clearance_m = 0;         ///< closest chassis–boulder distance (m)
  double max_cross_track_m = 0;       ///< largest |distance from the line| (m)
  bool passed = false;                ///< got 2 m past the boulder along the line
  double rejoin_after_m = -1;         ///< along-track distance past the boulder where |cross-track| < 0.05 m again (m)
  double final_cross_track_m = 0;     ///< cross-track error at the end (m), truth
  double odometry_error_m = 0;        ///< |estimated − true| position at the end (m)
  int bypasses = 0;                   ///< bypasses the avoider started
  int range_readings = 0;             ///< VL53L0X measurements taken
  std::vector<double> t_s, x_m, y_m;  ///< true path, 20 Hz
};

/// Runs one trial. Deterministic for a seed.
AvoidanceResult run_avoidance_trial(const AvoidanceTrial& trial);

}  // namespace analysis
