#pragma once
/// \file seismic_trigger.h
/// The sensor board's seismic trigger: sim::SeismicDetector's algorithm (sim/sensors/sensor_vibration.h — band-pass
/// of each accelerometer axis, floored STA/LTA on the vertical and the horizontal energy, the gate that
/// disarms on the rover's own motion, confirmation) in float with fixed storage, so that it runs on an
/// ATmega328P at 100 Hz. The windows are kept as block sums (STA blocks of block_s, LTA blocks of ten STA
/// blocks) instead of one value per sample: a 10 s LTA at 100 Hz takes 20 floats instead of 1000. The STA
/// always includes the current partial block, so an onset raises it at the sample it arrives.
#include "core/types.h"

namespace core {

/// Trigger parameters; every default is sim::SeismicDetectorParams' (see there for each rule's reason).
struct SeismicTriggerParams {
  real sample_rate_hz = 100.0f;   ///< accelerometer rate (Hz), 20..1000
  real band_low_hz = 5.0f;        ///< high-pass (4th order) corner (Hz), > 0
  real band_high_hz = 40.0f;      ///< low-pass (2nd order) corner (Hz), band_low_hz < it < rate/2
  real sta_window_s = 0.5f;       ///< STA window (s)
  real lta_window_s = 10.0f;      ///< LTA window (s), before the STA
  real block_s = 0.05f;           ///< STA block (s); the LTA's block is ten of them
  real on_ratio = 4.0f;           ///< trigger on at STA/LTA ≥ this while standing (-)
  real driving_on_ratio = 5.0f;   ///< trigger on at this while driving steadily (-)
  real off_ratio = 1.5f;          ///< trigger off below this (-), < on ratios
  real accel_noise_std_mps2 = static_cast<real>(400e-6 * kStandardGravity_mps2 * 6.633);  ///< per axis (m/s²)
  real standing_speed_radps = 0.5f;       ///< still at or below this command and measured speed (rad/s)
  real command_tolerance_radps = 0.05f;   ///< a command change beyond this is a new manoeuvre (rad/s)
  real speed_step_tolerance_radps = 1.0f; ///< measured-speed change per sample still steady (rad/s)
  real own_motion_mps2 = 1.0f;    ///< own-acceleration veto (m/s²), > 0
  real confirm_s = 0.25f;         ///< STA/LTA on, armed, this long before a trigger (s)
  real settle_s = 1.5f;           ///< arms this long after a manoeuvre began (s)
};

/// Largest window lengths in blocks (storage): STA ≤ 12 blocks, LTA ≤ 24 blocks.
constexpr uint8_t kMaxStaBlocks = 12;
constexpr uint8_t kMaxLtaBlocks = 24;

/// True when p is usable: finite, in the ranges above, windows fit the storage.
bool seismic_trigger_params_valid(const SeismicTriggerParams& p);

/// A sliding window of energy kept as sums of `block_samples` samples (at most Cap blocks) plus the
/// current partial block.
template <uint8_t Cap>
struct BlockWindow {
  real blocks[Cap];
  uint8_t n_blocks = 1;        ///< blocks in a full window
  uint16_t block_samples = 1;  ///< samples per block
  uint8_t count = 0, head = 0;  // full blocks held, index of the oldest
  real blocks_sum = 0, partial_sum = 0;
  uint16_t partial_n = 0;
  void clear() { count = head = 0; blocks_sum = partial_sum = 0; partial_n = 0; }
  /// Adds `n` samples of total energy `sum`; when a block completes and the window is full, the oldest
  /// block is pushed out: returns true with its sum in *evicted.
  bool push(real sum, uint16_t n, real* evicted);
  uint32_t samples() const { return static_cast<uint32_t>(count) * block_samples + partial_n; }
  real mean() const { const uint32_t s = samples(); return s ? (blocks_sum + partial_sum) / static_cast<real>(s) : 0.0f; }
  bool full() const { return count == n_blocks; }
};

/// One channel's floored STA/LTA with hysteresis (as sim::StaLtaTrigger with a floor > 0).
class BlockStaLta {
 public:
  void configure(uint8_t sta_blocks, uint16_t block_samples, uint8_t lta_blocks, real floor, real off_ratio);
  /// Adds one energy sample; on_ratio > off_ratio (+inf: cannot switch on). Returns whether it is on.
  bool push(real e, real on_ratio);
  void reset();
  real ratio() const { return ratio_; }
  bool on() const { return on_; }
  real floor() const { return floor_; }

 private:
  BlockWindow<kMaxStaBlocks> sta_;
  BlockWindow<kMaxLtaBlocks> lta_;
  real floor_ = 0, off_ratio_ = 1.5f, ratio_ = 0;
  bool on_ = false;
};

/// A 2nd-order IIR section (transposed direct form II), float.
struct BiquadF {
  real b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0, z1 = 0, z2 = 0;
  real step(real x) {
    const real y = b0 * x + z1;
    z1 = b1 * x - a1 * y + z2;
    z2 = b2 * x - a2 * y;
    return y;
  }
  void settle_to(real x) {
    const real y = x * (b0 + b1 + b2) / (1.0f + a1 + a2);
    z1 = y - b0 * x;
    z2 = b2 * x - a2 * y;
  }
};
/// A section's state alone, for filters that share one set of coefficients (the three axes).
struct BiquadState {
  real z1 = 0, z2 = 0;
  real step(const BiquadF& c, real x) {
    const real y = c.b0 * x + z1;
    z1 = c.b1 * x - c.a1 * y + z2;
    z2 = c.b2 * x - c.a2 * y;
    return y;
  }
  void settle_to(const BiquadF& c, real x) {
    const real y = x * (c.b0 + c.b1 + c.b2) / (1.0f + c.a1 + c.a2);
    z1 = y - c.b0 * x;
    z2 = c.b2 * x - c.a2 * y;
  }
};

/// Butterworth 2nd-order low/high-pass at cutoff_hz for rate_hz (bilinear, pre-warped); precondition
/// 0 < cutoff < rate/2.
BiquadF butterworth_f(real cutoff_hz, real rate_hz, bool high_pass);

/// The trigger. Call init() (false for invalid parameters: it then never triggers), then push() once per
/// accelerometer sample.
class SeismicTrigger {
 public:
  bool init(const SeismicTriggerParams& p);
  /// One sample: specific force in the body frame (m/s²), commanded side speeds and the largest measured
  /// |wheel speed| (rad/s; NaN = unknown, which disarms) and whether a motor is powered. Returns whether a
  /// confirmed trigger is on. A non-finite sample is skipped (the gate still advances).
  bool push(real fx, real fy, real fz, real cmd_left, real cmd_right, real measured, bool powered);
  bool triggered() const { return on_; }
  bool rising_edge() const { return rising_; }  ///< the last push switched it on
  uint16_t events() const { return events_; }
  bool armed() const { return armed_; }
  bool standing() const { return standing_; }
  real ratio() const { return max_of(vertical_.ratio(), horizontal_.ratio()); }
  /// The band-passed noise energy of one axis ((m/s²)²): the vertical LTA floor.
  real noise_floor_per_axis() const { return vertical_.floor(); }
  const SeismicTriggerParams& params() const { return p_; }

 private:
  SeismicTriggerParams p_;
  bool ok_ = false;
  real dt_ = 0.01f;
  BiquadF hp_c_, lp_c_, fast_c_, slow_c_;  // coefficients: high-pass (both sections), low-pass, own-motion pair
  BiquadState hp_[3], hp2_[3], lp_[3], own_fast_[3], own_slow_[3];
  BlockStaLta vertical_, horizontal_;
  real settled_s_ = 0, horizontal_settled_s_ = 0, pending_s_ = 0;
  real prev_left_ = 0, prev_right_ = 0, prev_measured_ = 0;
  bool standing_ = false, still_ = false, powered_ = false, armed_ = false, horizontal_armed_ = false;
  bool rising_ = false, started_ = false, on_ = false;
  uint16_t events_ = 0;
};

}  // namespace core
