#pragma once
/// \file pid.h
/// PID speed controller (§4.4: u = Kp e + Ki ∫e + Kd de/dt) made fit for a real loop. Each behaviour
/// answers a known failure of the textbook form (after B. Beauregard's Arduino PID, with dt passed in):
///  - derivative on measurement, low-pass filtered: no derivative kick on a setpoint step, less noise;
///  - the integral is kept already multiplied by Ki, so gains can change while running without a bump;
///  - the integral is clamped to the output limits (anti-windup) and the output is clamped;
///  - MANUAL → AUTO is bumpless: the integral starts from the last manual output;
///  - time is an argument (dt_s), never read from a clock, so the same code runs on host and AVR.
#include "core/types.h"

namespace core {

/// PID gains, in output units per error unit (e.g. V per rad/s): Kp, Ki (per s), Kd (s).
struct PidGains {
  real kp;
  real ki;
  real kd;
};

/// Static configuration of a PID.
struct PidConfig {
  PidGains gains;
  real output_min;              ///< lower output limit (output units, e.g. V)
  real output_max;              ///< upper output limit; > output_min
  real derivative_filter_tau_s; ///< first-order filter on the derivative (s); 0 = unfiltered
};

/// The §4.4 gains Kp = 0.5, Ki = 0.1, Kd = 0.05 with output limits ±limit.
constexpr PidConfig paper_pid_config(real output_limit) {
  return PidConfig{PidGains{0.5f, 0.1f, 0.05f}, -output_limit, output_limit, 0.0f};
}

/// A PID controller. Not thread-safe; no allocation; valid after construction (limits with min ≥ max
/// become ±1, a filter constant that is not finite and > 0 becomes 0, and gains that are not all finite become 0).
class Pid {
 public:
  enum class Mode : uint8_t { kManual, kAuto };

  explicit Pid(const PidConfig& config = PidConfig{PidGains{0, 0, 0}, -1, 1, 0});

  /// Changes gains while running; the output does not jump (the integral keeps its value in output units).
  /// Gains that are not all finite are ignored.
  void set_gains(const PidGains& gains) {
    if (is_finite(gains.kp) && is_finite(gains.ki) && is_finite(gains.kd)) config_.gains = gains;
  }
  /// Changes the output limits and clamps the integral and the last output into them. Ignored unless min < max.
  void set_output_limits(real output_min, real output_max);
  /// Sets the derivative filter's time constant (s); a value that is not finite and > 0 means unfiltered.
  void set_derivative_filter(real tau_s) {
    config_.derivative_filter_tau_s = is_finite(tau_s) && tau_s > 0 ? tau_s : 0;
    factors_dt_s_ = 0;  // the filter's factor is recomputed at the next update
  }

  /// Switches mode. Going MANUAL → AUTO is bumpless: the integral is set to the output that was being
  /// applied (`manual_output`, clamped) and the derivative memory to the current measurement.
  void set_mode(Mode mode, real manual_output, real measurement);

  /// One control update after dt_s seconds (> 0). Returns the clamped output. In MANUAL it returns the
  /// last output unchanged. A non-finite setpoint, measurement or dt leaves the state untouched and
  /// returns the last output.
  real update(real setpoint, real measurement, real dt_s);

  /// Clears the integral, derivative memory and output (to 0 clamped into the limits).
  void reset();

  Mode mode() const { return mode_; }
  const PidConfig& config() const { return config_; }
  real integral() const { return integral_; }  ///< integral term, already in output units
  real output() const { return output_; }      ///< last output (output units)

 private:
  void accumulate_integral(real increment);

  PidConfig config_;
  Mode mode_ = Mode::kAuto;
  real integral_ = 0;          // Σ Ki e dt, in output units
  // Low-order part of the integral lost to rounding (compensated sum). Without it the float integral stops
  // moving once Ki e dt falls below half an ulp of the integral, leaving a steady error (6e-4 rad/s for
  // the §4.4 gains at 1 kHz).
  real integral_residual_ = 0;
  real last_measurement_ = 0;  // for derivative on measurement
  real derivative_ = 0;        // filtered −dmeasurement/dt
  real output_ = 0;
  // 1/dt and the derivative filter's factor dt/(τ + dt) for the dt of factors_dt_s_ (0 = none yet). A
  // fixed-rate loop passes the same dt every time: two float divisions per update saved (~60 µs on the AVR).
  real factors_dt_s_ = 0;
  real inv_dt_ = 0;
  real alpha_ = 1;
  bool primed_ = false;        // false until the first update has seen a measurement
};

}  // namespace core
