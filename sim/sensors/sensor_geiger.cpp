#include "sim/sensors/sensor_geiger.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sim {

void validate(const GeigerParams& p) {
  const char* who = "GeigerParams";
  require_non_negative(p.sensitivity_cps_per_usv_h, who, "sensitivity_cps_per_usv_h");
  require_non_negative(p.background_cps, who, "background_cps");
  require_non_negative(p.dead_time_s, who, "dead_time_s");
  validate(p.faults, who);
  if (p.faults.spike_magnitude > 1e6) throw std::invalid_argument("GeigerParams: faults.spike_magnitude must be <= 1e6 pulses");
}

double geiger_event_rate_cps(const GeigerParams& p, double dose_rate_usv_h) {
  const double d = dose_rate_usv_h > 0.0 ? dose_rate_usv_h : 0.0;  // NaN → 0
  return p.sensitivity_cps_per_usv_h * d + p.background_cps;
}

double geiger_recorded_rate_cps(double n, double tau) { return n / (1.0 + n * tau); }

double geiger_dead_time_correct_cps(double m, double tau) {
  const double x = 1.0 - m * tau;
  return x > 0.0 ? m / x : std::numeric_limits<double>::infinity();
}

GeigerCounter::GeigerCounter(const GeigerParams& p, uint64_t scenario_seed, uint64_t sensor_id)
    : p_((validate(p), p)),
      noise_(sensor_seed(scenario_seed, sensor_id, RngStream::kNoise)),
      faults_(p.faults, sensor_seed(scenario_seed, sensor_id, RngStream::kFaults), 1, "GeigerParams"),
      spike_rng_(sensor_seed(scenario_seed, sensor_id, RngStream::kAux)),
      last_pulse_s_(-std::numeric_limits<double>::infinity()) {}

int GeigerCounter::step(double t_s, const RadiationTruth& truth) {
  if (!std::isfinite(t_s)) throw std::invalid_argument("GeigerCounter: t_s must be finite");
  if (started_ && t_s < last_t_s_) throw std::invalid_argument("GeigerCounter: t_s must not decrease");
  pulses_.clear();
  if (!started_) {
    started_ = true;
    last_t_s_ = t_s;
    faults_active_ = kFaultNone;
    return 0;
  }
  const double t0 = last_t_s_;
  last_t_s_ = t_s;
  const double rate = geiger_event_rate_cps(p_, truth.dose_rate_usv_h);
  if (geiger_recorded_rate_cps(rate, p_.dead_time_s) * (t_s - t0) > 1e7) {
    throw std::invalid_argument("GeigerCounter: more than 1e7 expected pulses in one step (dose rate or step too large)");
  }
  const FaultFlags f = faults_.decide(t_s);
  const bool lost = (f & (kFaultDropout | kFaultStuck)) != 0;
  // Recorded pulses in (t0, t_s]. Events while the tube is dead are lost, and the exponential is
  // memoryless, so the next recorded pulse comes an Exp(λ) time after the later of t0 and the end of
  // the current dead time. Starting afresh at t0 each step (the overshoot thrown away) is the same
  // process and lets the rate change from step to step.
  double te = std::max(t0, last_pulse_s_ + p_.dead_time_s) + noise_.exponential(rate);
  while (te <= t_s) {
    last_pulse_s_ = te;  // the tube discharges whether or not the line carries the pulse
    if (!lost) pulses_.push_back(te);
    te += p_.dead_time_s + noise_.exponential(rate);
  }
  if (f & kFaultSpike) {
    const int n = static_cast<int>(std::lround(faults_.config().spike_magnitude));
    for (int i = 0; i < n; ++i) {
      // Uniform in (t0, t_s]: 1 − u is in (0, 1].
      pulses_.push_back(t0 + (1.0 - spike_rng_.uniform()) * (t_s - t0));
    }
    std::sort(pulses_.begin(), pulses_.end());
  }
  faults_active_ = f & (kFaultDropout | kFaultStuck | kFaultSpike);
  total_ += pulses_.size();
  return static_cast<int>(pulses_.size());
}

}  // namespace sim
