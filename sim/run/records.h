#pragma once
/// \file records.h
/// What a run hands to its observer: log samples (their columns defined once, in sim/run/stage_record.cpp),
/// scanner readings and events.
#include <cstddef>
#include <string>
#include <vector>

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

/// A log column: its name (units in the name) and SQL type.
struct LogColumn {
  const char* name;
  const char* sql_type;  ///< "REAL" or "INTEGER"
};

/// The scan log's columns, in order: t_s, beam_yaw_b_rad, range_m, status, valid, hit_x_m, hit_y_m,
/// index_pass.
const std::vector<LogColumn>& scan_columns();
constexpr size_t kScanColumnCount = 8;
/// A ScanRecord's values in scan_columns() order (kScanColumnCount of them) at out; returns their count.
size_t scan_values(const ScanRecord& record, double* out);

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

}  // namespace sim
