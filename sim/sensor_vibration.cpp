#include "sim/sensor_vibration.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/sensor_common.h"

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

void WindowSum::push(double x) {
  bool evicted = false;
  const double old = buf_.push(x, &evicted);
  sum_ += x - (evicted ? old : 0.0);
  // Recompute exactly once per window length: O(1) amortised, and rounding never accumulates.
  if (++pushes_since_recompute_ >= buf_.capacity()) {
    double s = 0.0;
    for (std::size_t i = 0; i < buf_.size(); ++i) s += buf_.at(i);
    sum_ = s;
    pushes_since_recompute_ = 0;
  }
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
  return p;
}
}  // namespace

StaLtaTrigger::StaLtaTrigger(const StaLtaParams& p)
    : p_(checked(p)),
      sta_(window_samples(p.sta_window_s, p.sample_rate_hz, "sta_window_s")),
      lta_(window_samples(p.lta_window_s, p.sample_rate_hz, "lta_window_s")) {}

bool StaLtaTrigger::push(double x) {
  rising_ = false;
  if (!std::isfinite(x)) return on_;
  const double e = x * x;
  sta_.push(e);
  lta_.push(e);
  if (!lta_.buffer().full()) {
    ratio_ = 0.0;
    return on_;
  }
  const double sta = sta_.mean();
  const double lta = lta_.mean();
  if (lta > 0.0) {
    ratio_ = sta / lta;
  } else {
    ratio_ = sta > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  }
  if (!on_ && ratio_ >= p_.on_ratio) {
    on_ = true;
    rising_ = true;
    ++events_;
  } else if (on_ && ratio_ < p_.off_ratio) {
    on_ = false;
  }
  return on_;
}

}  // namespace sim
