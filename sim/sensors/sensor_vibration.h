#pragma once
/// \file sensor_vibration.h
/// Vibration and seismic-event detection from the accelerometer stream: RMS and peak of |f| − g (the
/// specific-force magnitude minus gravity) over a sliding window; an STA/LTA trigger (short-term over
/// long-term average of a signal's energy); and the seismic detector, which band-passes the specific
/// force, runs floored STA/LTA triggers on its vertical and horizontal energy and gates out the rover's own
/// motion. All are fed one accelerometer sample at a time, at the IMU's rate. Storage is allocated once at
/// construction. See docs/sensors.md.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sim/sensors/sensor_imu.h"

namespace sim {

/// A fixed-capacity FIFO of doubles: push() overwrites the oldest once full. No allocation after
/// construction.
class RingBuffer {
 public:
  /// capacity ≥ 1 (throws std::invalid_argument otherwise).
  explicit RingBuffer(std::size_t capacity);
  /// Appends x; returns the value pushed out when full, else 0 with *evicted = false (evicted may be null).
  double push(double x, bool* evicted = nullptr);
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return data_.size(); }
  bool full() const { return size_ == data_.size(); }
  /// i-th element from the oldest (0) to the newest (size − 1). Precondition i < size (checked: throws
  /// std::out_of_range).
  double at(std::size_t i) const;
  void clear() { size_ = 0; head_ = 0; }

 private:
  std::vector<double> data_;
  std::size_t head_ = 0;  // index of the oldest element
  std::size_t size_ = 0;
};

/// Sliding-window sum with exact periodic recomputation (so the running sum never drifts).
class WindowSum {
 public:
  explicit WindowSum(std::size_t samples);  ///< samples ≥ 1
  /// Appends x; returns the value pushed out when full, else 0 with *evicted = false (evicted may be null).
  double push(double x, bool* evicted = nullptr);
  void clear() { buf_.clear(); sum_ = 0.0; pushes_since_recompute_ = 0; }
  double sum() const { return sum_; }
  double mean() const { return buf_.size() ? sum_ / static_cast<double>(buf_.size()) : 0.0; }
  const RingBuffer& buffer() const { return buf_; }

 private:
  RingBuffer buf_;
  double sum_ = 0.0;
  std::size_t pushes_since_recompute_ = 0;
};

/// Vibration monitor parameters.
struct VibrationParams {
  std::size_t window_samples = 100;          ///< window length (samples), ≥ 1 (1 s at 100 Hz)
  double gravity_mps2 = kStandardGravity_mps2;           ///< g subtracted from |f| (m/s²)
};

/// RMS and peak of e = |f_B| − g over the last window_samples accelerometer samples.
class VibrationMonitor {
 public:
  /// Throws std::invalid_argument if window_samples is 0 or gravity not finite.
  explicit VibrationMonitor(const VibrationParams& p = VibrationParams{});
  /// Adds one accelerometer sample (specific force in B, m/s²). A non-finite sample is skipped
  /// (returns false) so that one NaN does not poison the window.
  bool push(const Eigen::Vector3d& f_B_mps2);
  double rms_mps2() const;   ///< √(mean e²) over the window (m/s²); 0 when empty. O(window).
  double peak_mps2() const;  ///< max |e| over the window (m/s²); 0 when empty. O(window).
  std::size_t samples() const { return e2_.buffer().size(); }
  bool window_full() const { return e2_.buffer().full(); }

 private:
  VibrationParams p_;
  WindowSum e2_;
  RingBuffer abs_e_;
};

/// STA/LTA parameters. The long window ends where the short one begins (a "delayed" LTA): the onset of
/// an event raises the STA without raising the LTA it is compared with.
struct StaLtaParams {
  double sample_rate_hz = 100.0;  ///< rate of the pushed samples (Hz), > 0
  double sta_window_s = 0.5;      ///< short-term window (s), ≥ one sample
  double lta_window_s = 10.0;     ///< long-term window (s), > sta_window_s
  double on_ratio = 4.0;          ///< trigger when STA/LTA rises to this (-), > off_ratio
  double off_ratio = 1.5;         ///< release when it falls below this (-), > 0
  /// Lower bound of the LTA (energy, units² of the input), ≥ 0: the sensor's own noise energy, so that
  /// a quieter-than-modelled stretch does not turn noise into a trigger. With a floor > 0 the ratio is
  /// live once the LTA holds one STA length (it then averages what it has, at least the floor); with 0
  /// it waits until both windows are full.
  double lta_floor = 0.0;
};

/// STA/LTA on the energy of the input, with trigger-on/off hysteresis. Quiet (ratio 0, never triggered)
/// until the windows are filled (see StaLtaParams::lta_floor).
class StaLtaTrigger {
 public:
  /// Throws std::invalid_argument naming the field if a parameter is out of range or the windows
  /// round to fewer than 1 (STA) or more than 10^7 samples.
  explicit StaLtaTrigger(const StaLtaParams& p = StaLtaParams{});
  /// Adds one sample x (its energy x²); returns whether the trigger is on after it. A non-finite sample
  /// is skipped.
  bool push(double x) { return push_energy(x * x); }
  /// Adds one energy sample e ≥ 0 (e.g. the squared norm of a filtered vector); as push().
  bool push_energy(double e);
  /// As push_energy(e) with another trigger-on ratio for this sample (> off_ratio, not checked).
  bool push_energy(double e, double on_ratio);
  /// Empties both windows and switches the trigger off (events() is kept).
  void reset();
  /// STA / max(LTA, floor) after the last push (-); 0 while not live; +inf if the denominator is 0 and
  /// STA > 0.
  double ratio() const { return ratio_; }
  bool triggered() const { return on_; }
  /// True if the last push switched the trigger on.
  bool rising_edge() const { return rising_; }
  uint64_t events() const { return events_; }      ///< how many times it switched on
  std::size_t sta_samples() const { return sta_.buffer().capacity(); }
  std::size_t lta_samples() const { return lta_.buffer().capacity(); }
  const StaLtaParams& params() const { return p_; }

 private:
  StaLtaParams p_;
  WindowSum sta_;
  WindowSum lta_;  // fed with the samples the STA evicts
  double ratio_ = 0.0;
  bool on_ = false;
  bool rising_ = false;
  uint64_t events_ = 0;
};

/// A second-order IIR section, transposed direct form II: y = b0 x + z1, z1 = b1 x − a1 y + z2,
/// z2 = b2 x − a2 y.
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;  ///< coefficients (a0 = 1)
  double z1 = 0.0, z2 = 0.0;                                 ///< state
  double step(double x) {
    const double y = b0 * x + z1;
    z1 = b1 * x - a1 * y + z2;
    z2 = b2 * x - a2 * y;
    return y;
  }
  void reset() { z1 = z2 = 0.0; }
  /// Sets the state to the steady state of a constant input x (as if x had always been applied).
  void settle_to(double x) {
    const double y = x * (b0 + b1 + b2) / (1.0 + a1 + a2);
    z1 = y - b0 * x;
    z2 = b2 * x - a2 * y;
  }
};
/// Second-order Butterworth low-pass / high-pass at cutoff_hz for samples at rate_hz, by the bilinear
/// transform with the cutoff pre-warped (exact −3 dB at cutoff_hz). Throws std::invalid_argument unless
/// 0 < cutoff_hz < rate_hz/2.
Biquad butterworth_lowpass(double cutoff_hz, double rate_hz);
Biquad butterworth_highpass(double cutoff_hz, double rate_hz);

/// Seismic detector parameters. Defaults: a 100 Hz accelerometer, the MPU-6050's default noise.
/// Every field is a plain number so that the companion can run the same detector on telemetry.
struct SeismicDetectorParams {
  double sample_rate_hz = 100.0;  ///< accelerometer rate (Hz), > 0
  /// Pass band (Hz): two 2nd-order Butterworth high-pass sections at band_low_hz (4th order, −6 dB at
  /// band_low_hz, −80 dB/decade below) then a 2nd-order Butterworth low-pass at band_high_hz on each axis;
  /// 0 < band_low_hz < band_high_hz < sample_rate_hz/2.
  double band_low_hz = 5.0;
  double band_high_hz = 40.0;
  double sta_window_s = 0.5;      ///< STA window (s)
  double lta_window_s = 10.0;     ///< LTA window (s), before the STA window
  double on_ratio = 4.0;          ///< trigger on at STA/LTA ≥ this while standing (-), > off_ratio
  double driving_on_ratio = 5.0;  ///< trigger on at STA/LTA ≥ this while driving steadily (-), > off_ratio
  double off_ratio = 1.5;         ///< trigger off below this (-), > 0
  /// White-noise std of each accelerometer axis (m/s²), ≥ 0: sets the LTA floors to the energy this noise
  /// has after the band-pass (σ² × the filter's noise gain per axis: 1 axis vertical, 2 horizontal).
  double accel_noise_std_mps2 = 400e-6 * kStandardGravity_mps2 * 6.633;
  /// The rover is still when both commanded and every measured wheel speed are at most this (rad/s), ≥ 0;
  /// it stands (on_ratio) when still with no motor powered. The horizontal channel detects only while the
  /// rover is still. A hold controller that pushes against a slope shakes the chassis in the plane of the
  /// wheels: a motor switched on or off re-arms the horizontal channel only, and a still rover with powered
  /// motors uses driving_on_ratio.
  double standing_speed_radps = 0.5;
  /// A change of a commanded side speed by more than this (rad/s), ≥ 0, starts a new manoeuvre.
  double command_tolerance_radps = 0.05;
  /// Driving counts as steady while the largest measured wheel speed changes by at most this (rad/s), ≥ 0,
  /// from one sample to the next: a wheel that stalls or spins up (a slide, a bump, a ramping
  /// controller) shakes the chassis by itself.
  double speed_step_tolerance_radps = 1.0;
  /// The rover's own accelerations are slow: when the specific force low-passed at band_low_hz/2 leaves
  /// its 0.1 × band_low_hz low-pass by more than this (m/s²), > 0, the rover is taken to be accelerating
  /// by itself (a start, a slide, a knock) and the detector disarms. A 10 Hz event passes the first
  /// low-pass at −24 dB: it vetoes itself only above about 16 × this.
  double own_motion_mps2 = 1.0;
  /// A trigger is reported only after STA/LTA has stayed on, armed, for this long (s), ≥ 0: the own-motion
  /// veto needs about 0.1 s to see a knock that the band-pass sees at once.
  double confirm_s = 0.25;
  /// The detector arms this long (s), ≥ 0, after the rover stopped or the commands last changed: the
  /// rover's own acceleration transient is over and the filter has forgotten it. The STA/LTA fill from
  /// the change on: the ratio is live once the LTA holds one STA length, 2 × sta_window_s after the
  /// change, so with settle_s at least that it is live when the detector arms.
  double settle_s = 1.5;
};

/// Detects ground motion on the rover's accelerometer: band-pass each axis of the specific force to the
/// band of seismic events (which also removes gravity and slow tilts) and run two floored STA/LTA
/// triggers, one on the vertical energy y_z² and one on the horizontal energy y_x² + y_y² (body axes): the
/// rover's drive shakes the chassis in the plane of its wheels (surge, skid, yaw stick-slip), and a
/// shaking horizontal channel must not mask a wave that arrives vertically. Either channel triggers. The
/// rover's own accelerations are excluded by gating, not by modelling them: when the rover starts, stops
/// or the commands change, both STA/LTA are emptied and the trigger is off; they fill again at once, and
/// the detector arms settle_s later (the ratio is then live, against what the LTA saw since the change),
/// standing (on_ratio) or driving at constant commands (driving_on_ratio, higher: the terrain shakes a
/// driving rover). The horizontal channel detects only while the rover is still (its own shaking while
/// moving is neither small nor steady), and a motor switched on or off empties and re-arms it alone. See
/// docs/sensors.md for the design and figures.
class SeismicDetector {
 public:
  /// Throws std::invalid_argument naming the field for an out-of-range parameter.
  explicit SeismicDetector(const SeismicDetectorParams& p = SeismicDetectorParams{});
  /// Adds one accelerometer sample (specific force in B, m/s²) with the commanded side speeds, the
  /// largest measured |wheel speed| at that time (rad/s) and whether any motor is powered. Returns whether
  /// the trigger is on. A non-finite accelerometer sample is skipped (the gate still advances); a
  /// non-finite command or speed (no command known, no measurement) disarms.
  bool push(double fx_mps2, double fy_mps2, double fz_mps2, double command_left_radps, double command_right_radps,
            double measured_max_abs_radps, bool motors_powered);
  bool triggered() const { return on_; }             ///< a confirmed trigger is on
  bool rising_edge() const { return rising_; }       ///< the last push switched it on
  uint64_t events() const { return events_; }        ///< how many times it switched on
  bool armed() const { return armed_; }              ///< settled long enough to detect (the vertical channel)
  /// The horizontal channel is armed too: the rover still (see standing_speed_radps) for settle_s, with no
  /// motor switched on or off.
  bool horizontal_armed() const { return horizontal_armed_; }
  bool standing() const { return standing_; }        ///< the last push saw the rover standing
  double ratio_vertical() const { return vertical_.ratio(); }      ///< STA/LTA of the z channel (-); 0 while not live
  double ratio_horizontal() const { return horizontal_.ratio(); }  ///< STA/LTA of the x–y channel (-); 0 while not live
  double ratio() const { return std::fmax(ratio_vertical(), ratio_horizontal()); }  ///< the larger of the two (-)
  /// The band-passed energy of the modelled noise on one axis (m/s²)²: the vertical channel's LTA floor
  /// (the horizontal one has twice this).
  double noise_energy_per_axis_mps2_sq() const { return vertical_.params().lta_floor; }
  const SeismicDetectorParams& params() const { return p_; }

 private:
  SeismicDetectorParams p_;
  Biquad hp_[3], hp2_[3], lp_[3], own_fast_[3], own_slow_[3];
  StaLtaTrigger vertical_, horizontal_;
  double settled_s_ = 0.0, horizontal_settled_s_ = 0.0;
  double prev_left_ = 0.0, prev_right_ = 0.0, prev_measured_ = 0.0;
  bool standing_ = false;
  bool still_ = false;    // commands and wheels at rest, motors powered or not
  bool powered_ = false;
  bool armed_ = false, horizontal_armed_ = false;
  bool rising_ = false;
  bool started_ = false;    // the filters have been set to the first sample
  bool on_ = false;         // confirmed trigger
  double pending_s_ = 0.0;  // how long a channel's STA/LTA has been on, armed
  uint64_t events_ = 0;
};

/// The detector for an IMU: its rate and accelerometer noise, the other fields at their defaults, except
/// that an IMU slower than 100 Hz gets band_high_hz = 0.4 × its rate (and band_low_hz = band_high_hz/8 if
/// 5 Hz is not below that): the band must stay below the Nyquist frequency.
SeismicDetectorParams seismic_detector_params(const ImuParams& imu);

/// Noise gain Σ h[k]² of the band-pass of `p` (-): the variance of its output for unit white input.
double seismic_band_noise_gain(const SeismicDetectorParams& p);

/// Convenience: e = |f| − g for one sample (m/s²).
double vibration_signal_mps2(const Eigen::Vector3d& f_B_mps2, double gravity_mps2 = kStandardGravity_mps2);

}  // namespace sim
