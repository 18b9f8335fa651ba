#pragma once
/// \file sensor_geiger.h
/// Geiger–Müller counter: pulses from a Poisson process of rate λ = sensitivity · dose rate +
/// background, thinned by a non-paralysable dead time. Emits the pulse count of each step and the pulse
/// times inside it (for the hardware-in-the-loop bridge, which turns them into pin edges).
/// See docs/sensors.md.
#include <cstdint>
#include <vector>

#include "sim/sensors/sensor_common.h"

namespace sim {

/// Counter parameters. Defaults: a J305-type tube as on the common "RadiationD" boards (≈ 123 CPM per
/// µSv/h, i.e. 2.05 cps per µSv/h), an assumption.
struct GeigerParams {
  double sensitivity_cps_per_usv_h = 2.05;  ///< count rate per dose rate (cps per µSv/h), ≥ 0
  /// Counts not caused by the dose-rate field: the tube's own background (cps), ≥ 0. The world's
  /// natural background belongs in the field (≈ 0.1 µSv/h); this is what remains with no field.
  double background_cps = 0.2;
  /// Non-paralysable dead time (s), ≥ 0: after a recorded pulse, events within this time are lost.
  double dead_time_s = 100e-6;
  /// Faults, per step() call. dropout and stuck: the pulses of that step are lost (a broken or stuck
  /// line gives no edges); spike: round(spike_magnitude) spurious pulses at random times in the step
  /// (an EMI burst); nan and drift do not apply and are ignored.
  FaultConfig faults;
};

/// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const GeigerParams& p);

/// Event rate before dead time for a dose rate (µSv/h): sensitivity · max(dose, 0) + background (cps).
double geiger_event_rate_cps(const GeigerParams& p, double dose_rate_usv_h);
/// Expected recorded rate with non-paralysable dead time τ: n / (1 + n τ) (cps).
double geiger_recorded_rate_cps(double event_rate_cps, double dead_time_s);
/// Inverse (the usual dead-time correction): m / (1 − m τ) (cps); +inf if m τ ≥ 1.
double geiger_dead_time_correct_cps(double recorded_rate_cps, double dead_time_s);

/// Truth for the counter.
struct RadiationTruth {
  double dose_rate_usv_h = 0.0;  ///< ambient dose-equivalent rate at the tube (µSv/h)
};

/// The counter. The runner calls step(t, truth) every physics step with the dose rate over that step
/// (held constant from the previous call to t). Returns the pulses recorded in (t_prev, t]; their times
/// are in pulse_times_s() until the next call. The first call only sets the start time.
class GeigerCounter {
 public:
  /// Validates p (throws std::invalid_argument).
  GeigerCounter(const GeigerParams& p, uint64_t scenario_seed, uint64_t sensor_id);
  /// Advances to t_s (non-decreasing and finite; throws std::invalid_argument otherwise). A negative or
  /// NaN dose rate counts as 0. Throws if more than 1e7 pulses are expected in one step.
  int step(double t_s, const RadiationTruth& truth);
  /// Times of the pulses of the last step (s), ascending, all in (t_prev, t].
  const std::vector<double>& pulse_times_s() const { return pulses_; }
  uint64_t total_pulses() const { return total_; }  ///< pulses recorded since the start
  FaultFlags active_faults() const { return faults_active_; }  ///< faults of the last step (for logs)
  const GeigerParams& params() const { return p_; }

 private:
  GeigerParams p_;
  SensorRandom noise_;
  FaultInjector faults_;
  SensorRandom spike_rng_;
  FaultFlags faults_active_ = kFaultNone;
  std::vector<double> pulses_;
  uint64_t total_ = 0;
  double last_t_s_ = 0.0;
  double last_pulse_s_;
  bool started_ = false;
};

}  // namespace sim
