#pragma once
/// \file sensor_vibration.h
/// Vibration and seismic-event detection from the accelerometer stream: RMS and peak of
/// |f| − g (the specific-force magnitude minus gravity) over a sliding window, and a classic STA/LTA
/// trigger (short-term over long-term average of the signal's energy). Both are fed one accelerometer
/// sample at a time, at the IMU's rate. Storage is allocated once at construction. See docs/sensors.md.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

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
  void push(double x);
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
  double gravity_mps2 = 9.80665;             ///< g subtracted from |f| (m/s²)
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

/// STA/LTA parameters. Windows end at the newest sample (the "classic" STA/LTA).
struct StaLtaParams {
  double sample_rate_hz = 100.0;  ///< rate of the pushed samples (Hz), > 0
  double sta_window_s = 0.5;      ///< short-term window (s), ≥ one sample
  double lta_window_s = 10.0;     ///< long-term window (s), > sta_window_s
  double on_ratio = 4.0;          ///< trigger when STA/LTA rises to this (-), > off_ratio
  double off_ratio = 1.5;         ///< release when it falls below this (-), > 0
};

/// Classic STA/LTA on the energy x² of the input (the input is e = |f| − g, or any detrended signal).
/// Quiet (ratio 0, never triggered) until the long window is full.
class StaLtaTrigger {
 public:
  /// Throws std::invalid_argument naming the field if a parameter is out of range or the windows
  /// round to fewer than 1 (STA) or more than 10^7 samples.
  explicit StaLtaTrigger(const StaLtaParams& p = StaLtaParams{});
  /// Adds one sample; returns whether the trigger is on after it. A non-finite sample is skipped.
  bool push(double x);
  /// STA/LTA after the last push (-); 0 until the long window is full; +inf if LTA is 0 and STA > 0.
  double ratio() const { return ratio_; }
  bool triggered() const { return on_; }
  /// True if the last push switched the trigger on.
  bool rising_edge() const { return rising_; }
  uint64_t events() const { return events_; }      ///< how many times it switched on
  std::size_t sta_samples() const { return sta_.buffer().capacity(); }
  std::size_t lta_samples() const { return lta_.buffer().capacity(); }

 private:
  StaLtaParams p_;
  WindowSum sta_;
  WindowSum lta_;
  double ratio_ = 0.0;
  bool on_ = false;
  bool rising_ = false;
  uint64_t events_ = 0;
};

/// Convenience: e = |f| − g for one sample (m/s²).
double vibration_signal_mps2(const Eigen::Vector3d& f_B_mps2, double gravity_mps2 = 9.80665);

}  // namespace sim
