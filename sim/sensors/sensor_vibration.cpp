#include "sim/sensors/sensor_vibration.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/sensors/sensor_common.h"

namespace sim {

RingBuffer::RingBuffer(std::size_t capacity) {
  if (capacity == 0) throw std::invalid_argument("RingBuffer: capacity must be >= 1");
  data_.assign(capacity, 0.0);
}

double RingBuffer::push(double x, bool* evicted) {
  const std::size_t cap = data_.size();
  double out = 0.0;
  bool ev = false;
  if (size_ < cap) {
    data_[(head_ + size_) % cap] = x;
    ++size_;
  } else {
    out = data_[head_];
    ev = true;
    data_[head_] = x;
    head_ = (head_ + 1) % cap;
  }
  if (evicted != nullptr) *evicted = ev;
  return out;
}

double RingBuffer::at(std::size_t i) const {
  if (i >= size_) throw std::out_of_range("RingBuffer::at: index " + std::to_string(i) + " >= size");
  return data_[(head_ + i) % data_.size()];
}

WindowSum::WindowSum(std::size_t samples) : buf_(samples) {}

double WindowSum::push(double x, bool* evicted_out) {
  bool evicted = false;
  const double old = buf_.push(x, &evicted);
  sum_ += x - (evicted ? old : 0.0);
  if (evicted_out != nullptr) *evicted_out = evicted;
  // Recompute exactly once per window length: O(1) amortised, and rounding never accumulates.
  if (++pushes_since_recompute_ >= buf_.capacity()) {
    double s = 0.0;
    for (std::size_t i = 0; i < buf_.size(); ++i) s += buf_.at(i);
    sum_ = s;
    pushes_since_recompute_ = 0;
  }
  return old;
}

double vibration_signal_mps2(const Eigen::Vector3d& f, double g) { return f.norm() - g; }

VibrationMonitor::VibrationMonitor(const VibrationParams& p)
    : p_(p), e2_(p.window_samples == 0 ? 1 : p.window_samples), abs_e_(p.window_samples == 0 ? 1 : p.window_samples) {
  if (p.window_samples == 0) throw std::invalid_argument("VibrationParams: window_samples must be >= 1");
  require_finite(p.gravity_mps2, "VibrationParams", "gravity_mps2");
}

bool VibrationMonitor::push(const Eigen::Vector3d& f) {
  if (!f.allFinite()) return false;
  const double e = vibration_signal_mps2(f, p_.gravity_mps2);
  e2_.push(e * e);
  abs_e_.push(std::fabs(e));
  return true;
}

double VibrationMonitor::rms_mps2() const {
  // Summed afresh (O(window)): the square root would magnify the rounding residue a running sum leaves
  // after a burst, and RMS is queried far less often than samples arrive.
  const RingBuffer& b = e2_.buffer();
  if (b.size() == 0) return 0.0;
  double s = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) s += b.at(i);
  return std::sqrt(s / static_cast<double>(b.size()));
}

double VibrationMonitor::peak_mps2() const {
  double p = 0.0;
  for (std::size_t i = 0; i < abs_e_.size(); ++i) p = std::fmax(p, abs_e_.at(i));
  return p;
}

namespace {
std::size_t window_samples(double window_s, double rate_hz, const char* field) {
  const double n = std::round(window_s * rate_hz);
  if (!(n >= 1.0) || n > 1e7) {
    throw std::invalid_argument(std::string("StaLtaParams: ") + field + " must be between 1 and 1e7 samples long");
  }
  return static_cast<std::size_t>(n);
}
StaLtaParams checked(const StaLtaParams& p) {
  const char* who = "StaLtaParams";
  require_positive(p.sample_rate_hz, who, "sample_rate_hz");
  require_positive(p.sta_window_s, who, "sta_window_s");
  require_positive(p.lta_window_s, who, "lta_window_s");
  if (!(p.lta_window_s > p.sta_window_s)) throw std::invalid_argument("StaLtaParams: lta_window_s must be > sta_window_s");
  require_positive(p.off_ratio, who, "off_ratio");
  require_positive(p.on_ratio, who, "on_ratio");
  if (!(p.on_ratio > p.off_ratio)) throw std::invalid_argument("StaLtaParams: on_ratio must be > off_ratio");
  require_non_negative(p.lta_floor, who, "lta_floor");
  return p;
}
}  // namespace

StaLtaTrigger::StaLtaTrigger(const StaLtaParams& p)
    : p_(checked(p)),
      sta_(window_samples(p.sta_window_s, p.sample_rate_hz, "sta_window_s")),
      lta_(window_samples(p.lta_window_s, p.sample_rate_hz, "lta_window_s")) {}

bool StaLtaTrigger::push_energy(double e) { return push_energy(e, p_.on_ratio); }

bool StaLtaTrigger::push_energy(double e, double on_ratio) {
  rising_ = false;
  if (!std::isfinite(e)) return on_;
  // The STA's oldest sample moves on into the LTA: the two windows do not overlap.
  bool evicted = false;
  const double old = sta_.push(e, &evicted);
  if (evicted) lta_.push(old);
  // With a floor the LTA may be partial, but it must hold at least one STA length: else the first
  // comparison after a reset is STA/floor alone, and a rover that vibrates by itself triggers at once.
  const bool live = sta_.buffer().full() &&
                    (p_.lta_floor > 0.0 ? lta_.buffer().size() >= sta_.buffer().size() : lta_.buffer().full());
  if (!live) {
    ratio_ = 0.0;
    return on_;
  }
  const double sta = sta_.mean();
  const double lta = std::fmax(lta_.buffer().size() ? lta_.mean() : 0.0, p_.lta_floor);
  if (lta > 0.0) {
    ratio_ = sta / lta;
  } else {
    ratio_ = sta > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  }
  if (!on_ && ratio_ >= on_ratio) {
    on_ = true;
    rising_ = true;
    ++events_;
  } else if (on_ && ratio_ < p_.off_ratio) {
    on_ = false;
  }
  return on_;
}

void StaLtaTrigger::reset() {
  sta_.clear();
  lta_.clear();
  ratio_ = 0.0;
  on_ = false;
  rising_ = false;
}

// --- Band-pass and seismic detector --------------------------------------------------------------------

namespace {
constexpr double kPi = 3.14159265358979323846;
void require_cutoff(double cutoff_hz, double rate_hz, const char* who) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || !(cutoff_hz > 0.0) || !(cutoff_hz < 0.5 * rate_hz)) {
    throw std::invalid_argument(std::string(who) + ": need 0 < cutoff_hz < rate_hz/2");
  }
}
// K = tan(π fc/fs) pre-warps the analogue cutoff; both filters share the denominator of
// s² + √2 s + 1 under s = (1/K)(z − 1)/(z + 1).
Biquad butterworth(double k, bool high) {
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  Biquad q;
  if (high) {
    q.b0 = norm, q.b1 = -2.0 * norm, q.b2 = norm;
  } else {
    q.b0 = k * k * norm, q.b1 = 2.0 * q.b0, q.b2 = q.b0;
  }
  q.a1 = 2.0 * (k * k - 1.0) * norm;
  q.a2 = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
  return q;
}
SeismicDetectorParams checked(const SeismicDetectorParams& p) {
  const char* who = "SeismicDetectorParams";
  require_positive(p.sample_rate_hz, who, "sample_rate_hz");
  if (!(p.band_low_hz > 0.0) || !(p.band_low_hz < p.band_high_hz) || !(p.band_high_hz < 0.5 * p.sample_rate_hz)) {
    throw std::invalid_argument("SeismicDetectorParams: need 0 < band_low_hz < band_high_hz < sample_rate_hz/2");
  }
  require_non_negative(p.accel_noise_std_mps2, who, "accel_noise_std_mps2");
  require_non_negative(p.standing_speed_radps, who, "standing_speed_radps");
  require_non_negative(p.settle_s, who, "settle_s");
  require_non_negative(p.command_tolerance_radps, who, "command_tolerance_radps");
  require_non_negative(p.speed_step_tolerance_radps, who, "speed_step_tolerance_radps");
  require_positive(p.own_motion_mps2, who, "own_motion_mps2");
  require_non_negative(p.confirm_s, who, "confirm_s");
  if (!(p.driving_on_ratio > p.off_ratio)) throw std::invalid_argument("SeismicDetectorParams: driving_on_ratio must be > off_ratio");
  return p;
}
// The STA/LTA of a channel of `axes` band-passed axes: its floor is their modelled noise energy.
StaLtaParams sta_lta_params(const SeismicDetectorParams& p, int axes) {
  StaLtaParams s;
  s.sample_rate_hz = p.sample_rate_hz;
  s.sta_window_s = p.sta_window_s;
  s.lta_window_s = p.lta_window_s;
  s.on_ratio = p.on_ratio;
  s.off_ratio = p.off_ratio;
  s.lta_floor = axes * p.accel_noise_std_mps2 * p.accel_noise_std_mps2 * seismic_band_noise_gain(p);
  return s;
}
}  // namespace

Biquad butterworth_lowpass(double cutoff_hz, double rate_hz) {
  require_cutoff(cutoff_hz, rate_hz, "butterworth_lowpass");
  return butterworth(std::tan(kPi * cutoff_hz / rate_hz), false);
}

Biquad butterworth_highpass(double cutoff_hz, double rate_hz) {
  require_cutoff(cutoff_hz, rate_hz, "butterworth_highpass");
  return butterworth(std::tan(kPi * cutoff_hz / rate_hz), true);
}

double seismic_band_noise_gain(const SeismicDetectorParams& p0) {
  const SeismicDetectorParams p = checked(p0);
  Biquad hp = butterworth_highpass(p.band_low_hz, p.sample_rate_hz), hp2 = hp;
  Biquad lp = butterworth_lowpass(p.band_high_hz, p.sample_rate_hz);
  // The impulse response decays as exp(−2π·0.7·f_low·t): 20 time constants of the slowest pole.
  const long n = std::lround(20.0 * p.sample_rate_hz / (2.0 * kPi * 0.7 * p.band_low_hz)) + 64;
  double gain = 0.0;
  for (long k = 0; k < n; ++k) {
    const double h = lp.step(hp2.step(hp.step(k == 0 ? 1.0 : 0.0)));
    gain += h * h;
  }
  return gain;
}

SeismicDetectorParams seismic_detector_params(const ImuParams& imu) {
  SeismicDetectorParams p;
  p.sample_rate_hz = imu.rate_hz;
  p.accel_noise_std_mps2 = imu.accel_noise_std_mps2;
  // A slow IMU cannot carry the default band: keep the band below 0.4 of its rate (5–40 Hz at 100 Hz).
  p.band_high_hz = std::fmin(p.band_high_hz, 0.4 * imu.rate_hz);
  if (p.band_low_hz >= p.band_high_hz) p.band_low_hz = 0.125 * p.band_high_hz;
  return p;
}

SeismicDetector::SeismicDetector(const SeismicDetectorParams& p)
    : p_(checked(p)), vertical_(sta_lta_params(p_, 1)), horizontal_(sta_lta_params(p_, 2)) {
  for (int i = 0; i < 3; ++i) {
    hp_[i] = hp2_[i] = butterworth_highpass(p_.band_low_hz, p_.sample_rate_hz);
    lp_[i] = butterworth_lowpass(p_.band_high_hz, p_.sample_rate_hz);
    own_fast_[i] = butterworth_lowpass(0.5 * p_.band_low_hz, p_.sample_rate_hz);
    own_slow_[i] = butterworth_lowpass(0.1 * p_.band_low_hz, p_.sample_rate_hz);
  }
}

bool SeismicDetector::push(double fx, double fy, double fz, double cmd_left, double cmd_right, double measured,
                           bool powered) {
  const double dt = 1.0 / p_.sample_rate_hz;
  rising_ = false;
  // The gate. A new manoeuvre — the rover starts or stops moving, or a command changes — disarms at once
  // (a command counts before the wheels move: the first acceleration is what used to trigger); settle_s
  // of the same manoeuvre arms again. The filters keep running so that they have forgotten the change.
  const bool known = std::isfinite(cmd_left) && std::isfinite(cmd_right) && std::isfinite(measured);
  const bool still = known && std::fabs(cmd_left) <= p_.standing_speed_radps &&
                     std::fabs(cmd_right) <= p_.standing_speed_radps && measured <= p_.standing_speed_radps;
  const bool standing = still && !powered;
  const bool steady = std::fabs(measured - prev_measured_) <= p_.speed_step_tolerance_radps;
  prev_measured_ = measured;
  bool own_motion = false;
  if (std::isfinite(fx) && std::isfinite(fy) && std::isfinite(fz)) {
    const double f[3] = {fx, fy, fz};
    if (!started_) {  // start from rest on the first sample: no step of gravity through the filters
      for (Biquad* q : {hp_, hp2_, lp_, own_fast_, own_slow_})
        for (int i = 0; i < 3; ++i) q[i].settle_to(q == hp2_ || q == lp_ ? 0.0 : f[i]);
      started_ = true;
    }
    double d2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double d = own_fast_[i].step(f[i]) - own_slow_[i].step(f[i]);
      d2 += d * d;
    }
    own_motion = d2 > p_.own_motion_mps2 * p_.own_motion_mps2;
  }
  const bool same = known && steady && !own_motion && still == still_ &&
                    std::fabs(cmd_left - prev_left_) <= p_.command_tolerance_radps &&
                    std::fabs(cmd_right - prev_right_) <= p_.command_tolerance_radps;
  // Motor torque acts in the plane of the wheels, and how hard the drive shakes the chassis changes with
  // speed, slope and the speed loop: the horizontal channel detects only while the rover is still, and a
  // motor switched on or off (a hold controller's correction) is a new manoeuvre for it alone.
  const bool same_horizontal = same && still && powered == powered_;
  standing_ = standing;
  still_ = still;
  powered_ = powered;
  prev_left_ = cmd_left, prev_right_ = cmd_right;
  if (!same) {
    // Both channels start afresh: their LTA must not hold the change.
    settled_s_ = 0.0;
    vertical_.reset();
    armed_ = false;
  } else {
    settled_s_ += dt;
    armed_ = armed_ || settled_s_ >= p_.settle_s - 1e-9;
  }
  if (!same_horizontal) {
    horizontal_settled_s_ = 0.0;
    horizontal_.reset();
    horizontal_armed_ = false;
  } else {
    horizontal_settled_s_ += dt;
    horizontal_armed_ = horizontal_armed_ || horizontal_settled_s_ >= p_.settle_s - 1e-9;
  }
  if (!std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(fz)) return on_;
  const double f[3] = {fx, fy, fz};
  double y[3];
  for (int i = 0; i < 3; ++i) y[i] = lp_[i].step(hp2_[i].step(hp_[i].step(f[i])));
  // While settling the windows fill but cannot switch on (an infinite on-ratio): when a channel arms, its
  // ratio is live against the LTA of the settle time, not blind for another 2 STA lengths.
  const double on_ratio = standing_ ? p_.on_ratio : p_.driving_on_ratio;
  constexpr double kNever = std::numeric_limits<double>::infinity();
  if (same) vertical_.push_energy(y[2] * y[2], armed_ ? on_ratio : kNever);
  if (same_horizontal) horizontal_.push_energy(y[0] * y[0] + y[1] * y[1], horizontal_armed_ ? on_ratio : kNever);
  if (!armed_ || !(vertical_.triggered() || horizontal_.triggered())) {
    on_ = false;
    pending_s_ = 0.0;
    return false;
  }
  pending_s_ += dt;
  if (!on_ && pending_s_ >= p_.confirm_s - 1e-9) {
    on_ = true;
    rising_ = true;
    ++events_;
  }
  return on_;
}

}  // namespace sim
