#pragma once
/// \file sensor_common.h
/// What every simulated sensor shares: seeded random streams, the sample clock (a new sample every
/// 1/rate_hz of sim time, values held in between) and the reusable fault injector (dropout, stuck value,
/// NaN, spikes, bias drift). Host only, double precision. See docs/sensors.md.
///
/// Every sensor takes TRUTH values (what the world really is at time t) and turns them into what the
/// hardware would report. Every sensor owns its generators, seeded from (scenario seed, sensor id,
/// stream), so a run is reproducible for a given scenario seed whatever order sensors are stepped in.
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace sim {

// ---------------------------------------------------------------------------------------------------
// Seeds and random numbers
// ---------------------------------------------------------------------------------------------------

/// Random streams of one sensor. Measurement noise and fault decisions use separate generators, so that
/// switching a fault on does not change the noise sequence of the same seed.
enum class RngStream : uint64_t {
  kNoise = 0,   ///< measurement noise, bias random walk, Poisson arrivals
  kFaults = 1,  ///< fault decisions (per-sample dropout, spikes)
  kAux = 2,     ///< a second mechanism inside one sensor (e.g. the stepper of the range scanner)
};

/// Derives a generator seed from the scenario seed, a sensor id and a stream: SplitMix64 mixing of
/// each part in turn. Equal inputs give equal seeds; any change gives an unrelated seed. Never fails.
uint64_t sensor_seed(uint64_t scenario_seed, uint64_t sensor_id, RngStream stream = RngStream::kNoise);

/// A seeded generator (std::mt19937_64) with the few distributions sensors need, written out here rather
/// than taken from <random>'s distributions so that a seed gives the same numbers with any standard
/// library (mt19937_64 itself is fully specified by the standard).
class SensorRandom {
 public:
  explicit SensorRandom(uint64_t seed) : gen_(seed) {}
  /// Uniform on [0, 1) with 53 random bits. One generator draw.
  double uniform();
  /// Standard normal N(0, 1) by Box–Muller. Two generator draws, nothing cached.
  double normal();
  /// N(0, std²); std ≥ 0 (a negative std flips the sign, harmlessly). Two draws.
  double gaussian(double std) { return std * normal(); }
  /// Exponential with rate λ > 0 (mean 1/λ). One draw. λ ≤ 0 or non-finite gives +inf.
  double exponential(double rate);
  /// True with probability p (p ≤ 0 never, p ≥ 1 always). Always one draw.
  bool bernoulli(double p) { return uniform() < p; }
  /// The underlying generator (for tests).
  std::mt19937_64& engine() { return gen_; }

 private:
  std::mt19937_64 gen_;
};

// ---------------------------------------------------------------------------------------------------
// Input checking (sim/ is host code: bad user input throws std::invalid_argument with a clear message)
// ---------------------------------------------------------------------------------------------------

/// Throws std::invalid_argument("<who>: <field> must be finite and > 0, got <v>") unless v is finite and > 0.
void require_positive(double v, const char* who, const char* field);
/// Throws unless v is finite and ≥ 0.
void require_non_negative(double v, const char* who, const char* field);
/// Throws unless v is finite.
void require_finite(double v, const char* who, const char* field);
/// Throws unless 0 ≤ p ≤ 1.
void require_probability(double p, const char* who, const char* field);

// ---------------------------------------------------------------------------------------------------
// Sample clock
// ---------------------------------------------------------------------------------------------------

/// Decides when a sensor produces a new sample: on the grid t = phase_s + k / rate_hz (k = 0, 1, ...).
/// step(t) is called with the simulation time (non-decreasing) and returns true when at least one grid
/// point not yet taken is ≤ t (within 1e-9 of a period, so that 100 steps of 0.01 s do hit t = 1).
/// Grid points skipped by a long step produce one sample, not several; the grid does not shift.
class SampleClock {
 public:
  /// rate_hz finite and > 0, phase_s finite and ≥ 0; else throws std::invalid_argument.
  explicit SampleClock(double rate_hz, double phase_s = 0.0);
  /// True when a new sample is due at t_s (s). Throws std::invalid_argument if t_s is not finite or is
  /// earlier than the previous call.
  bool step(double t_s);
  double period_s() const { return period_s_; }    ///< 1 / rate_hz (s)
  double rate_hz() const { return 1.0 / period_s_; }  ///< samples per second (Hz)
  /// Time of the last call that returned true (s); NaN before the first sample.
  double last_sample_s() const { return last_sample_s_; }
  /// Time since the previous sample at the last sample (s); 0 for the first sample.
  double last_interval_s() const { return last_interval_s_; }
  uint64_t samples() const { return samples_; }  ///< how many samples so far

 private:
  double period_s_;
  double phase_s_;
  uint64_t next_k_ = 0;
  uint64_t samples_ = 0;
  double last_call_s_;
  double last_sample_s_;
  double last_interval_s_ = 0.0;
};

// ---------------------------------------------------------------------------------------------------
// Fault injection
// ---------------------------------------------------------------------------------------------------

/// A closed time interval [start_s, end_s] of sim time (s). end_s may be +inf (until the end of the run).
struct TimeWindow {
  double start_s = 0.0;  ///< first instant of the window (s)
  double end_s = 0.0;    ///< last instant of the window (s), ≥ start_s
  /// True when start_s ≤ t_s ≤ end_s.
  bool contains(double t_s) const { return t_s >= start_s && t_s <= end_s; }
};

/// True when any window contains t_s.
bool any_contains(const std::vector<TimeWindow>& windows, double t_s);

/// The faults one sensor (or one channel group) suffers; all off by default. Filled from the scenario
/// file. Magnitudes are in the units of the channels the config is attached to (the sensor's header
/// says which). Sensors for which a fault makes no physical sense say how they map or ignore it.
struct FaultConfig {
  /// The reading is invalid (the consumer sees "no reading"; values hold the previous output) for
  /// every sample whose time lies in one of these windows.
  std::vector<TimeWindow> dropout;
  double dropout_probability = 0.0;  ///< chance that any one sample is dropped (-), in [0, 1]
  /// The output freezes at the last output before the window (or, with none, at the first sample in it).
  std::vector<TimeWindow> stuck;
  std::vector<TimeWindow> nan;       ///< every channel reads NaN during these windows
  double spike_probability = 0.0;    ///< chance that a sample carries an outlier (-), in [0, 1]
  /// Size of an outlier: each channel gets ±spike_magnitude (random sign per channel) (channel units), ≥ 0.
  double spike_magnitude = 0.0;
  /// Bias ramp: from bias_drift_start_s on, every channel gets bias_drift_per_s · (t − start) added
  /// (channel units per second; 0 = off).
  double bias_drift_per_s = 0.0;
  double bias_drift_start_s = 0.0;   ///< when the drift starts (s)
};

/// Throws std::invalid_argument naming `who` and the field if a window is not ordered (start ≤ end,
/// start finite), a probability is outside [0, 1] or a magnitude is negative or non-finite.
void validate(const FaultConfig& f, const char* who);

/// Bits of FaultFlags: which faults were active for a sample. For the simulator's log only; the
/// consumer of a reading never sees them (it sees values and the valid flag).
enum FaultBit : uint8_t {
  kFaultNone = 0,
  kFaultDropout = 1u << 0,
  kFaultStuck = 1u << 1,
  kFaultNan = 1u << 2,
  kFaultSpike = 1u << 3,
  kFaultDrift = 1u << 4,
  kFaultMissedCount = 1u << 5,  ///< encoder edges or stepper index pulses lost (sensor-specific)
};
/// A set of FaultBit values.
using FaultFlags = uint8_t;

/// "none", or the active faults joined by '|', e.g. "stuck|spike" (for logs).
std::string fault_flags_string(FaultFlags flags);

/// Applies a FaultConfig to the samples of an n-channel sensor. Per sample, call decide(t) once
/// (it draws the random numbers — always the same number of draws, whatever the config — and checks the
/// windows), then apply(values) to alter the sample in place. Order inside apply: drift, spike, stuck,
/// NaN, dropout (the last one wins on a value). Sensors whose output is not a plain value (counters,
/// pulses) call decide() only and interpret the flags themselves.
class FaultInjector {
 public:
  /// Validates config (throws std::invalid_argument naming `who`); `channels` ≥ 1.
  FaultInjector(FaultConfig config, uint64_t seed, std::size_t channels, const char* who = "FaultInjector");
  /// Decides the faults of the sample at t_s (s). Returns and remembers the flags.
  FaultFlags decide(double t_s);
  /// Alters `values` (exactly `channels` entries, channel units) by the faults decided last. Returns
  /// false on dropout (values then hold the previous valid output, or NaN if there was none).
  bool apply(double* values);
  /// decide(t_s) then apply(values); stores the validity in *valid (may be null).
  FaultFlags process(double t_s, double* values, bool* valid);
  FaultFlags active() const { return active_; }  ///< flags of the last decided sample
  /// The sign (+1 or −1) drawn for channel i at the last decide() (used by the spike).
  double spike_sign(std::size_t i) const { return signs_.at(i); }
  const FaultConfig& config() const { return config_; }
  std::size_t channels() const { return signs_.size(); }

 private:
  FaultConfig config_;
  SensorRandom rng_;
  FaultFlags active_ = kFaultNone;
  double t_s_ = 0.0;
  std::vector<double> signs_;
  std::vector<double> last_output_;
  bool have_last_ = false;
  std::vector<double> frozen_;
  bool frozen_set_ = false;
};

// ---------------------------------------------------------------------------------------------------
// Small shared models
// ---------------------------------------------------------------------------------------------------

/// One exact step of a first-order lag y' = (u − y)/τ with u held over dt: y + (1 − e^(−dt/τ))(u − y).
/// τ ≤ 0 gives u (no lag); dt ≤ 0 gives y.
double first_order_lag_step(double y, double u, double dt_s, double tau_s);

}  // namespace sim
