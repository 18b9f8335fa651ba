#pragma once
/// \file occupancy_grid.h
/// Log-odds occupancy grid built from the swept VL53L0X's range beams, with a cone inverse sensor model.
///
/// Each cell holds L = log(p / (1 − p)) of "occupied", 0 (p = 0.5) before any evidence, clamped to
/// [log_odds_min, log_odds_max] after every update so that the map can change its mind (a moved obstacle,
/// a wrong pose) after a bounded number of readings.
///
/// Inverse sensor model (ConeBeamModel). The VL53L0X does not measure along a thin ray: it reports the
/// nearest surface anywhere in its cone (about 25° full field of view). So one reading at range r says
///  - every cell of the cone sector closer than r − hit_band_m/2 is empty (had anything reflective been
///    there, the sensor would have reported it instead): free evidence;
///  - somewhere on the arc at range r (radial thickness hit_band_m) there is a surface, but not where:
///    occupied evidence spread over the arc, not given in full to each of its cells.
/// The evidence a cell gets is weighted by its angle φ off the beam axis, w(φ) = exp(−φ² / (2 σ²)) with
/// σ = axis_sigma_fraction · (field_of_view_rad / 2): the sensor's sensitivity falls towards the edge of
/// its field of view, so the axis is the likeliest place of the reported surface and a weak reflector at
/// the edge may go unseen. A hit adds w·log_odds_hit, a free cell w·log_odds_free. With the defaults one
/// hit makes only the central part of the arc occupied (w·log_odds_hit above logit(occupied_probability)
/// for |φ| below about 0.4 of the half field of view); the edges of the arc need the same surface seen
/// again from other angles, as the sweep does. The cell holding the axis point at range r always gets
/// the full hit (it is never marked free by the same reading).
///
/// Readings by VL53L0X RangeStatus (the low 4 bits of a ScanPointWire's status_flags):
///  - 0 (valid) and 3 (min-range fail, the range is then the minimum range): a hit at range_m when
///    0 < range_m < max_range_m; a valid range at or beyond max_range_m (the scanner clamps to its maxdist)
///    is treated as "no return";
///  - 4 (phase fail, core::kRangeStatusPhaseFail: no usable return, usually nothing in range): free up to
///    no_return_free_fraction · max_range_m within the cone's core (|φ| ≤ no_return_core_fraction of the half
///    field of view), no hit — a dark or glancing surface can also give status 4, hence only a fraction of
///    the range and of the cone — and a no-return never lowers a cell that is occupied (its log-odds at or
///    above logit(occupied_probability)): a thin wall seen at a glancing angle gives no return, and the beams
///    that pass along it would otherwise erase the wall that the hits from nearer views had drawn;
///  - every other status (1 sigma fail, 2 signal fail, 5 hardware fail, 15 timeout, ...), a non-finite
///    pose or range, a negative range: nothing is marked.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "nav/grid.h"

namespace nav {

/// Log-odds increments, bounds and the classification thresholds.
struct OccupancyParams {
  double log_odds_hit = 0.85;          ///< added at the hit arc's axis (-), > 0
  double log_odds_free = -0.4;         ///< added to a free cell on the axis (-), < 0
  double log_odds_min = -2.0;          ///< clamp (-), < 0
  double log_odds_max = 3.5;           ///< clamp (-), > 0
  double occupied_probability = 0.65;  ///< p above which a cell is occupied (map_server occupied_thresh), in (0.5, 1)
  double free_probability = 0.25;      ///< p below which a cell is free (map_server free_thresh), in (0, 0.5)
};

/// Throws std::invalid_argument naming the field when a parameter is out of its range.
void validate(const OccupancyParams& p);

/// The VL53L0X's cone and how its readings are turned into evidence (see the file comment).
struct ConeBeamModel {
  double field_of_view_rad = 25.0 * 3.14159265358979323846 / 180.0;  ///< full cone angle (rad), in (0, π/2]
  double max_range_m = 2.0;              ///< the scanner's maximum (maxdist) (m), > 0
  double no_return_free_fraction = 0.5;  ///< status 4 frees up to this fraction of max_range_m (-), in [0, 1]
  double hit_band_m = 0.075;             ///< radial thickness of the hit arc (m), > 0
  double axis_sigma_fraction = 0.5;      ///< σ of the angular weight, fraction of the half field of view (-), > 0
  /// A no-return frees only the cone's core, |φ| up to this fraction of the half field of view (-), in [0, 1]:
  /// a surface at the cone's edge seen at a glancing angle need not return anything, and freeing the whole
  /// sector cleared a thin wall's face 0.95 m away at the cone's edge from beams 16–23° off it
  /// (pillar_maze seed 10, whose rover then crept into that wall).
  double no_return_core_fraction = 0.4;
};

/// Throws std::invalid_argument naming the field when a parameter is out of its range.
void validate(const ConeBeamModel& m);

/// One range reading with the sensor's pose in the world frame at the time it was taken.
struct RangeBeam {
  double sensor_x_m = 0.0;     ///< sensor position, world x (m)
  double sensor_y_m = 0.0;     ///< sensor position, world y (m)
  double sensor_yaw_rad = 0.0; ///< beam axis direction in the world, CCW from +x (rad)
  double range_m = 0.0;        ///< measured range (m)
  uint8_t status = 0;          ///< VL53L0X RangeStatus (0..15)
};

/// What a reading is evidence of.
enum class BeamKind : uint8_t {
  kHit,       ///< a surface at range_m
  kNoReturn,  ///< nothing within the free fraction of the maximum range
  kIgnored,   ///< no evidence
};

/// Classifies a reading by its status, range and pose (see the file comment).
BeamKind classify_beam(const RangeBeam& beam, const ConeBeamModel& model);

/// The angular weight w(φ) of the model for an angle φ off the axis (rad); 0 outside the cone.
double cone_weight(const ConeBeamModel& model, double off_axis_rad);

/// Trinary state of a cell, as map_server reads it.
enum class CellState : uint8_t { kFree, kUnknown, kOccupied };

/// Log-odds occupancy grid over a bounded region; readings outside it are clipped to it.
class OccupancyGrid {
 public:
  /// Throws std::invalid_argument when params are invalid (see validate()).
  explicit OccupancyGrid(const GridGeometry& geometry, const OccupancyParams& params = OccupancyParams{});

  /// Adds one reading's evidence (see the file comment). Returns its kind. The model must be valid
  /// (validate() it once; not checked here for speed).
  BeamKind update(const RangeBeam& beam, const ConeBeamModel& model);
  /// Adds a batch of readings in order.
  void update(const std::vector<RangeBeam>& beams, const ConeBeamModel& model);

  const GridGeometry& geometry() const { return geometry_; }
  const OccupancyParams& params() const { return params_; }
  /// Log-odds of cell (cx, cy); 0 outside the grid.
  double log_odds(int cx, int cy) const { return geometry_.contains(cx, cy) ? log_odds_[geometry_.index(cx, cy)] : 0.0; }
  /// Probability of occupied, 1 / (1 + e^−L); 0.5 outside the grid.
  double probability(int cx, int cy) const;
  /// Free below free_probability, occupied above occupied_probability, else unknown (also outside).
  CellState state(int cx, int cy) const {
    if (!geometry_.contains(cx, cy)) return CellState::kUnknown;
    return state_of(log_odds_[geometry_.index(cx, cy)]);
  }
  /// The smallest window holding every cell whose state() changed since the last call or the construction
  /// (empty when none), and starts the next one: what a layer built from the states must redo.
  CellWindow take_state_changes() {
    const CellWindow w = changed_;
    changed_ = CellWindow{};
    return w;
  }
  /// All log-odds, row-major (see grid.h).
  const std::vector<float>& log_odds_data() const { return log_odds_; }
  /// Adds delta to a cell's log-odds and clamps it; outside the grid nothing happens.
  void add_log_odds(int cx, int cy, double delta);

 private:
  void add_clamped(std::size_t i, double delta);
  CellState state_of(float l) const {
    return l > occupied_log_odds_ ? CellState::kOccupied : l < free_log_odds_ ? CellState::kFree : CellState::kUnknown;
  }

  GridGeometry geometry_;
  OccupancyParams params_;
  float occupied_log_odds_;
  float free_log_odds_;
  std::vector<float> log_odds_;
  CellWindow changed_;
};

/// logit(p) = log(p / (1 − p)).
inline double logit(double p) { return std::log(p / (1.0 - p)); }

}  // namespace nav
