#include "core/pid.h"

#include "core/real_bits.h"

namespace core {

Pid::Pid(const PidConfig& config) : config_(config) {
  if (!(config_.output_min < config_.output_max)) {
    config_.output_min = -1;
    config_.output_max = 1;
  }
  set_derivative_filter(config_.derivative_filter_tau_s);
  const PidGains& g = config_.gains;
  if (!is_finite(g.kp) || !is_finite(g.ki) || !is_finite(g.kd)) config_.gains = PidGains{0, 0, 0};
  reset();
}

void Pid::set_output_limits(real output_min, real output_max) {
  if (!(output_min < output_max)) return;
  config_.output_min = output_min;
  config_.output_max = output_max;
  const real clamped = clamp(integral_, output_min, output_max);
  if (clamped != integral_) integral_residual_ = 0;
  integral_ = clamped;
  output_ = clamp(output_, output_min, output_max);
}

void Pid::accumulate_integral(real increment) {
  // 2Sum: integral_ + increment exactly equals sum + error; the error is carried to the next step.
  const real b = increment + integral_residual_;
  const real sum = integral_ + b;
  const real b_part = sum - integral_;
  const real error = (integral_ - (sum - b_part)) + (b - b_part);
  if (sum > config_.output_max || sum < config_.output_min) {
    integral_ = clamp(sum, config_.output_min, config_.output_max);
    integral_residual_ = 0;
  } else {
    integral_ = sum;
    integral_residual_ = error;
  }
}

void Pid::set_mode(Mode mode, real manual_output, real measurement) {
  if (mode == Mode::kAuto && mode_ == Mode::kManual) {
    integral_ = clamp(manual_output, config_.output_min, config_.output_max);
    integral_residual_ = 0;
    output_ = integral_;
    last_measurement_ = measurement;
    derivative_ = 0;
    primed_ = true;
  } else if (mode == Mode::kManual) {
    output_ = clamp(manual_output, config_.output_min, config_.output_max);
  }
  mode_ = mode;
}

GEOROVER_OUT_OF_LINE real Pid::update(real setpoint, real measurement, real dt_s) {
  if (mode_ == Mode::kManual) return output_;
  if (!is_finite(setpoint) || !is_finite(measurement) || !is_finite(dt_s) || dt_s <= 0) return output_;
  if (!primed_) {
    last_measurement_ = measurement;
    primed_ = true;
  }
  const real error = setpoint - measurement;
  accumulate_integral(config_.gains.ki * error * dt_s);
  // Derivative of −measurement equals de/dt while the setpoint holds, without the kick when it steps.
  if (dt_s != factors_dt_s_) {
    const real tau = config_.derivative_filter_tau_s;
    factors_dt_s_ = dt_s;
    inv_dt_ = 1.0f / dt_s;
    alpha_ = tau > 0 ? dt_s / (tau + dt_s) : 1.0f;
  }
  const real raw_derivative = -(measurement - last_measurement_) * inv_dt_;
  derivative_ += alpha_ * (raw_derivative - derivative_);
  last_measurement_ = measurement;
  output_ = clamp(config_.gains.kp * error + integral_ + config_.gains.kd * derivative_, config_.output_min,
                  config_.output_max);
  return output_;
}

void Pid::reset() {
  integral_ = 0;
  integral_residual_ = 0;
  derivative_ = 0;
  last_measurement_ = 0;
  output_ = clamp(0.0f, config_.output_min, config_.output_max);
  primed_ = false;
}

}  // namespace core
