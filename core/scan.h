#pragma once
/// \file scan.h
/// Assembly of the stepper-swept VL53L0X range scan (§4.13, Fig. 8 sketch). Each loop of the sketch makes one
/// stepper step and one ranging; a magnet on D8 marks angle 0 once per revolution.
///
/// Differences from the sketch, on purpose:
///  - The sketch advances `angle` only when RangeStatus != 4, but the stepper stepped on every loop, so after
///    each phase-fail reading the printed angles lag the real ones by one step until the next index. Here
///    the angle advances on every reading, valid or not: reading k after the index is at k·angle_step_rad.
///  - A status-4 reading (phase fail: no usable return, usually nothing in range) is not dropped: it is stored
///    as an invalid point ("no return"), so every stored point keeps its angle and consumers can still use
///    it as weak free-space evidence. Other statuses are accepted as valid, as in the sketch.
///  - The sketch's PCINT fires on "any" change of D8, i.e. on both edges of the magnet; a second index
///    within half a revolution of an index is ignored as that second edge (see on_index()).
///
/// Memory: two revolutions of uint16_t ranges, 4·Capacity bytes (800 B for 200 points) plus ~24 B; angles
/// are implied by the index. Storage is inside the object, no heap.
#include "core/types.h"

namespace core {

/// VL53L0X RangeStatus value for "phase fail" (the sketch's `!= 4` test).
constexpr uint8_t kRangeStatusPhaseFail = 4;
/// The stored range (mm) that marks an invalid point; real ranges are clamped below it.
constexpr uint16_t kScanNoReturnMm = 0xFFFFu;
/// A capacity that holds one revolution of a 200-step (1.8°) stepper.
constexpr uint16_t kDefaultScanCapacity = 200;

/// Scan configuration.
struct ScanConfig {
  real angle_step_rad;  ///< stepper angle per reading (rad), > 0 and ≤ 2π; e.g. 2π/200
  real max_range_m;     ///< the sketch's maxdist (m), > 0; ranges above it are clamped to it; ≤ 65.534 m
};

/// True when the configuration is usable (finite, step in (0, 2π], max range in (0, 65.534] m).
bool scan_config_ok(const ScanConfig& config);

/// Readings per revolution for a step: round(2π / angle_step_rad), at least 1, at most 65535.
/// Returns 0 for an invalid step.
uint16_t scan_steps_per_revolution(real angle_step_rad);

/// One point of a scan, in the scanner frame (angle counted from the index magnet, direction of the stepper).
struct ScanPoint {
  real angle_rad;  ///< k · angle_step_rad for the k-th reading after the index
  real range_m;    ///< clamped to max_range_m; equal to max_range_m for an invalid point
  bool valid;      ///< false for RangeStatus 4 ("no return")
};

/// Facts about one stored revolution.
struct ScanRevolutionInfo {
  uint16_t points;        ///< stored points (≤ capacity)
  uint16_t steps;         ///< readings taken (> points when the capacity overflowed)
  uint16_t invalid;       ///< stored points with valid == false
  bool index_aligned;     ///< its angle 0 was an index pulse (false: start-up or restarted after a missed index)
  bool closed_by_index;   ///< ended by an index pulse (false: a full turn of steps without an index)
  bool overflowed;        ///< more readings than capacity: the readings past the end were not stored
};

/// Collects readings into revolutions. Capacity = points stored per revolution (1..65535).
/// Usage per loop of the firmware: step the stepper, range, add_reading(); from the index interrupt's flag,
/// on_index() before the next add_reading(). Not thread-safe (call from the loop, not from the ISR).
template <uint16_t Capacity>
class ScanAssembler {
  static_assert(Capacity > 0, "ScanAssembler needs a capacity of at least one point");

 public:
  /// An invalid config (see scan_config_ok) leaves the assembler inert: add_reading stores nothing and
  /// config_ok() is false.
  explicit ScanAssembler(const ScanConfig& config)
      : config_(config),
        ok_(scan_config_ok(config)),
        steps_per_rev_(ok_ ? scan_steps_per_revolution(config.angle_step_rad) : 0),
        max_range_mm_(ok_ ? static_cast<uint16_t>(config.max_range_m * 1000.0f + 0.5f) : 0) {
    reset();
  }

  /// Forgets all data and counters; the next revolution again starts unaligned.
  void reset() {
    cur_ = 0;
    synced_ = false;
    has_complete_ = false;
    current_ = ScanRevolutionInfo{0, 0, 0, false, false, false};
    complete_ = current_;
    revolutions_ = 0;
    missed_index_count_ = 0;
    spurious_index_count_ = 0;
  }

  /// The index magnet passed: angle 0. Normally this closes the current revolution, publishes it as the
  /// last complete revolution and restarts at angle 0. Exceptions:
  ///  - the first index after start-up: the partial revolution before it has no known angle origin and is
  ///    discarded;
  ///  - fewer than half a revolution of steps since an index: the second edge of the same magnet pass (or
  ///    bounce); ignored and counted in spurious_index_count();
  ///  - fewer than half a revolution since a missed-index restart: the late index of that turn; the angle is
  ///    re-synchronised to 0 and the few points since the restart are discarded.
  void on_index() {
    if (!ok_) return;
    const bool short_turn = current_.steps < steps_per_rev_ / 2;
    if (synced_ && short_turn && current_.index_aligned) {
      ++spurious_index_count_;
      return;
    }
    if (synced_ && !short_turn) {
      current_.closed_by_index = true;
      publish();
    }
    synced_ = true;
    start_revolution(true);
  }

  /// Stores one reading at the current angle and advances the angle by one step (always, see the file
  /// comment). range_mm is clamped to max_range_m; status 4 stores an invalid point. When a full turn of
  /// steps has passed without an index, the turn is closed as a missed index (published, counted) and this
  /// reading starts the next turn at angle 0. Past Capacity points the reading is not stored (the turn is
  /// flagged overflowed) but the angle still advances. Returns the point as stored or, if not stored, as it
  /// would have been. With an invalid config returns an invalid point at angle 0.
  ScanPoint add_reading(uint16_t range_mm, uint8_t range_status) {
    if (!ok_) return ScanPoint{0, 0, false};
    if (current_.steps >= steps_per_rev_) {
      ++missed_index_count_;
      current_.closed_by_index = false;
      publish();
      start_revolution(false);
    }
    const bool valid = range_status != kRangeStatusPhaseFail;
    const uint16_t stored = valid ? (range_mm > max_range_mm_ ? max_range_mm_ : range_mm) : kScanNoReturnMm;
    const uint16_t k = current_.steps;
    if (k < Capacity) {
      buffer_[cur_][k] = stored;
      ++current_.points;
      if (!valid) ++current_.invalid;
    } else {
      current_.overflowed = true;
    }
    ++current_.steps;
    return make_point(k, stored);
  }

  bool config_ok() const { return ok_; }
  const ScanConfig& config() const { return config_; }
  static constexpr uint16_t capacity() { return Capacity; }
  /// Readings per revolution expected between index pulses (see scan_steps_per_revolution).
  uint16_t steps_per_revolution() const { return steps_per_rev_; }
  /// max_range_m in whole millimetres (rounded), the clamp applied to stored ranges.
  uint16_t max_range_mm() const { return max_range_mm_; }

  /// The angle (rad) the next reading will be stored at.
  real next_angle_rad() const { return static_cast<real>(current_.steps) * config_.angle_step_rad; }
  /// The revolution being filled.
  const ScanRevolutionInfo& current_info() const { return current_; }
  /// Point i (< current_info().points) of the revolution being filled; out of range gives an invalid point.
  ScanPoint current_point(uint16_t i) const { return point_in(cur_, current_, i); }

  /// True once a revolution has been completed (by an index after the first one, or by a missed index).
  bool has_complete() const { return has_complete_; }
  /// The last complete revolution (all zero before has_complete()).
  const ScanRevolutionInfo& complete_info() const { return complete_; }
  /// Point i (< complete_info().points) of the last complete revolution; out of range gives an invalid point.
  ScanPoint complete_point(uint16_t i) const { return point_in(cur_ ^ 1u, complete_, i); }
  /// Revolutions completed so far.
  uint32_t revolutions() const { return revolutions_; }
  /// Turns closed because no index came within a full turn of steps (stalled stepper or dead index sensor).
  uint16_t missed_index_count() const { return missed_index_count_; }
  /// Index pulses ignored as a second edge or bounce.
  uint16_t spurious_index_count() const { return spurious_index_count_; }

 private:
  void publish() {
    complete_ = current_;
    has_complete_ = true;
    ++revolutions_;
    cur_ ^= 1u;  // the filled buffer becomes the complete one; fill the other
  }

  void start_revolution(bool index_aligned) {
    current_ = ScanRevolutionInfo{0, 0, 0, index_aligned, false, false};
  }

  ScanPoint make_point(uint16_t k, uint16_t stored) const {
    const real angle = static_cast<real>(k) * config_.angle_step_rad;
    if (stored == kScanNoReturnMm) return ScanPoint{angle, config_.max_range_m, false};
    return ScanPoint{angle, static_cast<real>(stored) * 0.001f, true};
  }

  ScanPoint point_in(uint8_t buffer, const ScanRevolutionInfo& info, uint16_t i) const {
    if (i >= info.points || i >= Capacity) return ScanPoint{0, 0, false};
    return make_point(i, buffer_[buffer][i]);
  }

  ScanConfig config_;
  bool ok_;
  uint16_t steps_per_rev_;
  uint16_t max_range_mm_;
  uint16_t buffer_[2][Capacity];  // range in mm, kScanNoReturnMm for "no return"
  uint8_t cur_;                   // buffer being filled; the other holds the complete revolution
  bool synced_;                   // an index has been seen since reset
  bool has_complete_;
  ScanRevolutionInfo current_;
  ScanRevolutionInfo complete_;
  uint32_t revolutions_;
  uint16_t missed_index_count_;
  uint16_t spurious_index_count_;
};

/// Writes the sketch's Serial Monitor line "angle,range," (no line ending; print it with Serial.println as
/// the sketch does), the angle in degrees with one decimal, rounded to nearest (half away from zero) with
/// integer arithmetic — no float printf on AVR. Example: (12.34, 340) → "12.3,340,"; (−0.04, 0) → "0.0,0,".
/// Always NUL-terminates when n > 0. Returns the characters written (without the NUL). All or nothing: if
/// the whole line does not fit in n bytes including the NUL, or angle_deg is not finite or |angle_deg| ≥
/// 1e6, writes an empty string and returns 0.
int format_console_line(char* buf, size_t n, real angle_deg, uint16_t range_mm);

extern template class ScanAssembler<kDefaultScanCapacity>;

}  // namespace core
