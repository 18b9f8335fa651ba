#include "sim/sensors/sensor_range.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sim {
namespace {
constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kPi = 3.141592653589793238463;
constexpr double kInf = std::numeric_limits<double>::infinity();

double wrap_two_pi(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  return a >= kTwoPi ? 0.0 : a;
}
double wrap_pi(double a) { return wrap_two_pi(a + kPi) - kPi; }
}  // namespace

// --- VL53L0X --------------------------------------------------------------------------------------

void validate(const Vl53l0xParams& p) {
  const char* who = "Vl53l0xParams";
  require_positive(p.max_range_m, who, "max_range_m");
  require_non_negative(p.min_range_m, who, "min_range_m");
  if (!(p.min_range_m < p.max_range_m)) throw std::invalid_argument("Vl53l0xParams: min_range_m must be < max_range_m");
  if (p.max_range_m > 8.0) throw std::invalid_argument("Vl53l0xParams: max_range_m must be <= 8 m (8190 mm is the out-of-range code)");
  require_positive(p.timing_budget_s, who, "timing_budget_s");
  require_positive(p.rate_hz, who, "rate_hz");
  require_non_negative(p.sigma_at_zero_m, who, "sigma_at_zero_m");
  require_non_negative(p.sigma_fraction_at_max, who, "sigma_fraction_at_max");
  require_positive(p.sigma_exponent, who, "sigma_exponent");
  require_finite(p.bias_m, who, "bias_m");
  if (!(p.fov_rad >= 0.0 && p.fov_rad <= 1.2)) throw std::invalid_argument("Vl53l0xParams: fov_rad must be in [0, 1.2]");
  if (p.cone_rays < 1 || p.cone_rays > 4096) throw std::invalid_argument("Vl53l0xParams: cone_rays must be in [1, 4096]");
  if (!(p.return_share > 0.0 && p.return_share <= 1.0)) throw std::invalid_argument("Vl53l0xParams: return_share must be in (0, 1]");
  require_positive(p.surface_gap_m, who, "surface_gap_m");
  validate(p.faults, who);
}

double vl53l0x_sigma_m(const Vl53l0xParams& p, double distance_m) {
  double d = distance_m;
  if (!(d > 0.0)) d = 0.0;  // also NaN
  if (d > p.max_range_m) d = p.max_range_m;
  const double s_max = p.sigma_fraction_at_max * p.max_range_m;
  return p.sigma_at_zero_m + (s_max - p.sigma_at_zero_m) * std::pow(d / p.max_range_m, p.sigma_exponent);
}

RangeReading vl53l0x_result(const Vl53l0xParams& p, double measured_m) {
  RangeReading r;
  r.distance_m = measured_m;
  r.valid = true;
  if (std::isnan(measured_m)) {
    r.status = RangeStatus::kHardwareFail;
    r.range_mm = 0;
  } else if (measured_m > p.max_range_m) {
    // Also +inf (no target). Noise near max range may push a real target out: the chip then fails too.
    r.status = RangeStatus::kPhaseFail;
    r.range_mm = kVl53l0xOutOfRangeMm;
  } else if (measured_m < p.min_range_m) {
    r.status = RangeStatus::kMinRangeFail;
    r.range_mm = static_cast<uint16_t>(std::lround(p.min_range_m * 1000.0));
  } else {
    r.status = RangeStatus::kValid;
    r.range_mm = static_cast<uint16_t>(std::lround(measured_m * 1000.0));
  }
  return r;
}

Vl53l0x::Vl53l0x(const Vl53l0xParams& p, uint64_t scenario_seed, uint64_t sensor_id)
    : p_((validate(p), p)),
      clock_(std::fmin(p.rate_hz, 1.0 / p.timing_budget_s)),
      noise_(sensor_seed(scenario_seed, sensor_id, RngStream::kNoise)),
      faults_(p.faults, sensor_seed(scenario_seed, sensor_id, RngStream::kFaults), 1, "Vl53l0xParams") {}

void Vl53l0x::sample(double t_done_s, double true_distance_m) {
  // One draw per measurement whatever the target, so the noise stream does not depend on the scene.
  const double n = noise_.normal();
  double m = kInf;
  if (std::isfinite(true_distance_m) && true_distance_m >= 0.0 && true_distance_m <= p_.max_range_m) {
    m = true_distance_m + p_.bias_m + n * vl53l0x_sigma_m(p_, true_distance_m);
  }
  bool ok = false;
  faults_active_ = faults_.process(t_done_s, &m, &ok);
  if (!ok) {  // no new result: keep the previous one, flag it
    reading_.valid = false;
    return;
  }
  reading_ = vl53l0x_result(p_, m);
  reading_.t_s = t_done_s;
}

bool Vl53l0x::step(double t_s, double true_distance_m) {
  if (!clock_.step(t_s)) return false;
  sample(t_s, true_distance_m);
  return true;
}

const RangeReading& Vl53l0x::measure(double t_start_s, double true_distance_m) {
  require_finite(t_start_s, "Vl53l0x::measure", "t_start_s");
  sample(t_start_s + p_.timing_budget_s, true_distance_m);
  return reading_;
}

// --- Stepper --------------------------------------------------------------------------------------

void validate(const StepperParams& p) {
  const char* who = "StepperParams";
  if (p.full_steps_per_rev < 1) throw std::invalid_argument("StepperParams: full_steps_per_rev must be >= 1");
  if (p.microsteps < 1 || p.microsteps > 256) throw std::invalid_argument("StepperParams: microsteps must be in [1, 256]");
  if (static_cast<int64_t>(p.full_steps_per_rev) * p.microsteps > 1000000) {
    throw std::invalid_argument("StepperParams: full_steps_per_rev * microsteps must be <= 1e6");
  }
  require_non_negative(p.step_half_period_s, who, "step_half_period_s");
  require_finite(p.initial_angle_rad, who, "initial_angle_rad");
  require_finite(p.index_offset_rad, who, "index_offset_rad");
  if (p.direction != 1 && p.direction != -1) throw std::invalid_argument("StepperParams: direction must be +1 or -1");
  require_finite(p.mount_yaw_rad, who, "mount_yaw_rad");
  require_probability(p.missed_index_probability, who, "missed_index_probability");
  require_probability(p.missed_step_probability, who, "missed_step_probability");
}

Stepper::Stepper(const StepperParams& p, uint64_t seed)
    : p_((validate(p), p)), rng_(seed), usteps_per_rev_(p.full_steps_per_rev * p.microsteps) {}

double Stepper::step_angle_rad() const { return kTwoPi / usteps_per_rev_; }

double Stepper::rotor_angle_rad() const {
  const int64_t in_rev = ((position_ % usteps_per_rev_) + usteps_per_rev_) % usteps_per_rev_;
  return wrap_two_pi(p_.initial_angle_rad + static_cast<double>(in_rev) * step_angle_rad());
}

double Stepper::beam_yaw_B_rad() const { return wrap_pi(p_.mount_yaw_rad + p_.direction * rotor_angle_rad()); }

bool Stepper::step_pulse() {
  // Two draws per pulse, always, so the stream does not depend on the configuration.
  const bool miss_step = rng_.bernoulli(p_.missed_step_probability);
  const bool miss_index = rng_.bernoulli(p_.missed_index_probability);
  last_step_missed_ = miss_step;
  last_index_missed_ = false;
  if (miss_step) return false;
  // Angle travelled past the magnet before and after the step, in microsteps (magnet at m): the index
  // fires when floor((k − m)/N) increases, i.e. the rotor reaches m + j·N for some integer j.
  const double m = (p_.index_offset_rad - p_.initial_angle_rad) / step_angle_rad();
  const double n = static_cast<double>(usteps_per_rev_);
  const double before = std::floor((static_cast<double>(position_) - m) / n + 1e-9);
  ++position_;
  const double after = std::floor((static_cast<double>(position_) - m) / n + 1e-9);
  if (after > before) {
    if (miss_index) {
      last_index_missed_ = true;
      return false;
    }
    return true;
  }
  return false;
}

// --- RangeScanner ---------------------------------------------------------------------------------

RangeScanner::RangeScanner(const ScannerParams& p, uint64_t scenario_seed, uint64_t sensor_id)
    : p_(p),
      stepper_(p.stepper, sensor_seed(scenario_seed, sensor_id, RngStream::kAux)),
      ranger_(p.ranger, scenario_seed, sensor_id) {
  require_non_negative(p.loop_overhead_s, "ScannerParams", "loop_overhead_s");
}

double RangeScanner::loop_period_s() const {
  return 2.0 * p_.stepper.step_half_period_s + p_.ranger.timing_budget_s + p_.loop_overhead_s;
}

void RangeScanner::start_loop(double t_s) {
  loop_start_s_ = t_s;
  if (index_flag_) {  // if (loop_starts) { angle = 0; loop_starts = false; }
    sketch_angle_rad_ = 0.0;
    index_flag_ = false;
  }
  index_this_loop_ = stepper_.step_pulse();  // the pin-change ISR sets loop_starts during the step
  if (index_this_loop_) index_flag_ = true;
  measurement_done_s_ = t_s + 2.0 * p_.stepper.step_half_period_s + p_.ranger.timing_budget_s;
  measuring_ = true;
}

bool RangeScanner::completes_by(double t_s) const {
  if (!std::isfinite(t_s)) return false;
  const double tol = 1e-9 * loop_period_s();
  const double start = !started_ ? t_s : next_loop_s_;
  if (measuring_) return t_s + tol >= measurement_done_s_;
  if (t_s + tol < start) return false;
  return t_s + tol >= start + 2.0 * p_.stepper.step_half_period_s + p_.ranger.timing_budget_s;
}

bool RangeScanner::step(double t_s, double true_distance_m) {
  if (!std::isfinite(t_s)) throw std::invalid_argument("RangeScanner: t_s must be finite");
  if (started_ && t_s < last_t_s_) throw std::invalid_argument("RangeScanner: t_s must not decrease");
  last_t_s_ = t_s;
  if (!started_) {
    started_ = true;
    next_loop_s_ = t_s;
  }
  const double tol = 1e-9 * loop_period_s();
  bool completed = false;
  for (;;) {
    if (!measuring_) {
      if (t_s + tol < next_loop_s_) break;
      start_loop(next_loop_s_);
    }
    if (t_s + tol < measurement_done_s_) break;
    // The measurement (one single-shot rangingTest after the step) has finished.
    const double t_meas_start = loop_start_s_ + 2.0 * p_.stepper.step_half_period_s;
    const RangeReading& r = ranger_.measure(t_meas_start, true_distance_m);
    sample_.t_s = measurement_done_s_;
    sample_.range = r;
    sample_.sketch_prints = r.valid && r.status != RangeStatus::kPhaseFail;
    sample_.sketch_range_mm = r.range_mm > p_.maxdist_mm ? p_.maxdist_mm : r.range_mm;
    sample_.sketch_angle_rad = sketch_angle_rad_;
    sample_.rotor_angle_rad = stepper_.rotor_angle_rad();
    sample_.beam_yaw_B_rad = stepper_.beam_yaw_B_rad();
    sample_.index_fired = index_this_loop_;
    sample_.loop = loops_++;
    sketch_angle_rad_ += stepper_.step_angle_rad();  // angle = angle + angle_step
    completed = true;
    measuring_ = false;
    next_loop_s_ = measurement_done_s_ + p_.loop_overhead_s;
  }
  return completed;
}

}  // namespace sim
