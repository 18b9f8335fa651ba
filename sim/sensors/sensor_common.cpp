#include "sim/sensors/sensor_common.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace sim {
namespace {

constexpr double kTwoPi = 6.283185307179586476925;

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective mix with good avalanche.
uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

[[noreturn]] void fail(const char* who, const char* field, const char* what, double v) {
  std::ostringstream os;
  os << who << ": " << field << " " << what << ", got " << v;
  throw std::invalid_argument(os.str());
}

}  // namespace

uint64_t sensor_seed(uint64_t scenario_seed, uint64_t sensor_id, RngStream stream) {
  uint64_t h = mix64(scenario_seed);
  h = mix64(h ^ sensor_id);
  h = mix64(h ^ static_cast<uint64_t>(stream));
  return h;
}

double SensorRandom::uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }

double SensorRandom::normal() {
  // 1 − u is in (0, 1], so the log is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

double SensorRandom::exponential(double rate) {
  const double u = 1.0 - uniform();  // (0, 1]
  if (!(rate > 0.0) || !std::isfinite(rate)) return std::numeric_limits<double>::infinity();
  return -std::log(u) / rate;
}

void require_positive(double v, const char* who, const char* field) {
  if (!(std::isfinite(v) && v > 0.0)) fail(who, field, "must be finite and > 0", v);
}
void require_non_negative(double v, const char* who, const char* field) {
  if (!(std::isfinite(v) && v >= 0.0)) fail(who, field, "must be finite and >= 0", v);
}
void require_finite(double v, const char* who, const char* field) {
  if (!std::isfinite(v)) fail(who, field, "must be finite", v);
}
void require_probability(double p, const char* who, const char* field) {
  if (!(p >= 0.0 && p <= 1.0)) fail(who, field, "must be a probability in [0, 1]", p);
}

// --- SampleClock ----------------------------------------------------------------------------------

SampleClock::SampleClock(double rate_hz, double phase_s)
    : last_call_s_(-std::numeric_limits<double>::infinity()),
      last_sample_s_(std::numeric_limits<double>::quiet_NaN()) {
  require_positive(rate_hz, "SampleClock", "rate_hz");
  require_non_negative(phase_s, "SampleClock", "phase_s");
  period_s_ = 1.0 / rate_hz;
  phase_s_ = phase_s;
}

bool SampleClock::step(double t_s) {
  if (!std::isfinite(t_s)) fail("SampleClock", "t_s", "must be finite", t_s);
  if (t_s < last_call_s_) fail("SampleClock", "t_s", "must not decrease", t_s);
  last_call_s_ = t_s;
  const double tol = 1e-9;
  const double due_s = phase_s_ + static_cast<double>(next_k_) * period_s_;
  if (t_s < due_s - tol * period_s_) return false;
  // Next grid index strictly after t (with the same tolerance, so t a hair below a grid point counts).
  const double k_now = std::floor((t_s - phase_s_) / period_s_ + tol);
  next_k_ = static_cast<uint64_t>(k_now < 0.0 ? 0.0 : k_now) + 1;
  last_interval_s_ = samples_ == 0 ? 0.0 : t_s - last_sample_s_;
  last_sample_s_ = t_s;
  ++samples_;
  return true;
}

// --- Faults ---------------------------------------------------------------------------------------

bool any_contains(const std::vector<TimeWindow>& windows, double t_s) {
  for (const TimeWindow& w : windows) {
    if (w.contains(t_s)) return true;
  }
  return false;
}

namespace {
void validate_windows(const std::vector<TimeWindow>& ws, const char* who, const char* field) {
  for (const TimeWindow& w : ws) {
    if (!std::isfinite(w.start_s)) fail(who, field, "window start must be finite", w.start_s);
    if (std::isnan(w.end_s) || w.end_s < w.start_s) fail(who, field, "window end must be >= its start", w.end_s);
  }
}
}  // namespace

void validate(const FaultConfig& f, const char* who) {
  validate_windows(f.dropout, who, "faults.dropout");
  validate_windows(f.stuck, who, "faults.stuck");
  validate_windows(f.nan, who, "faults.nan");
  require_probability(f.dropout_probability, who, "faults.dropout_probability");
  require_probability(f.spike_probability, who, "faults.spike_probability");
  require_non_negative(f.spike_magnitude, who, "faults.spike_magnitude");
  require_finite(f.bias_drift_per_s, who, "faults.bias_drift_per_s");
  require_finite(f.bias_drift_start_s, who, "faults.bias_drift_start_s");
}

std::string fault_flags_string(FaultFlags flags) {
  if (flags == kFaultNone) return "none";
  static const std::pair<FaultBit, const char*> kNames[] = {
      {kFaultDropout, "dropout"}, {kFaultStuck, "stuck"}, {kFaultNan, "nan"},
      {kFaultSpike, "spike"},     {kFaultDrift, "drift"}, {kFaultMissedCount, "missed_count"}};
  std::string s;
  for (const auto& [bit, name] : kNames) {
    if (flags & bit) {
      if (!s.empty()) s += '|';
      s += name;
    }
  }
  return s;
}

FaultInjector::FaultInjector(FaultConfig config, uint64_t seed, std::size_t channels, const char* who)
    : config_(std::move(config)), rng_(seed) {
  validate(config_, who);
  if (channels == 0) throw std::invalid_argument(std::string(who) + ": a fault injector needs >= 1 channel");
  signs_.assign(channels, 1.0);
  last_output_.assign(channels, std::numeric_limits<double>::quiet_NaN());
  frozen_.assign(channels, 0.0);
}

FaultFlags FaultInjector::decide(double t_s) {
  t_s_ = t_s;
  // Fixed number of draws per sample, so the stream does not depend on which faults are configured.
  const double u_drop = rng_.uniform();
  const double u_spike = rng_.uniform();
  for (double& s : signs_) s = rng_.uniform() < 0.5 ? -1.0 : 1.0;

  FaultFlags f = kFaultNone;
  if (any_contains(config_.dropout, t_s) || u_drop < config_.dropout_probability) f |= kFaultDropout;
  if (any_contains(config_.stuck, t_s)) f |= kFaultStuck;
  if (any_contains(config_.nan, t_s)) f |= kFaultNan;
  if (u_spike < config_.spike_probability) f |= kFaultSpike;
  if (config_.bias_drift_per_s != 0.0 && t_s >= config_.bias_drift_start_s) f |= kFaultDrift;
  active_ = f;
  return f;
}

bool FaultInjector::apply(double* values) {
  const std::size_t n = signs_.size();
  if (active_ & kFaultDrift) {
    const double bias = config_.bias_drift_per_s * (t_s_ - config_.bias_drift_start_s);
    for (std::size_t i = 0; i < n; ++i) values[i] += bias;
  }
  if (active_ & kFaultSpike) {
    for (std::size_t i = 0; i < n; ++i) values[i] += signs_[i] * config_.spike_magnitude;
  }
  if (active_ & kFaultStuck) {
    if (!frozen_set_) {
      for (std::size_t i = 0; i < n; ++i) frozen_[i] = have_last_ ? last_output_[i] : values[i];
      frozen_set_ = true;
    }
    for (std::size_t i = 0; i < n; ++i) values[i] = frozen_[i];
  } else {
    frozen_set_ = false;
  }
  if (active_ & kFaultNan) {
    for (std::size_t i = 0; i < n; ++i) values[i] = std::numeric_limits<double>::quiet_NaN();
  }
  if (active_ & kFaultDropout) {
    for (std::size_t i = 0; i < n; ++i) values[i] = last_output_[i];
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) last_output_[i] = values[i];
  have_last_ = true;
  return true;
}

FaultFlags FaultInjector::process(double t_s, double* values, bool* valid) {
  const FaultFlags f = decide(t_s);
  const bool ok = apply(values);
  if (valid != nullptr) *valid = ok;
  return f;
}

double first_order_lag_step(double y, double u, double dt_s, double tau_s) {
  if (!(dt_s > 0.0)) return y;
  if (!(tau_s > 0.0)) return u;
  return y + (-std::expm1(-dt_s / tau_s)) * (u - y);
}

}  // namespace sim
