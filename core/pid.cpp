#include "core/pid.h"

namespace core {

Pid::Pid(const PidConfig& config) : config_(config) {
  if (!(config_.output_min < config_.output_max)) {
    config_.output_min = -1;
    config_.output_max = 1;
  }
  if (config_.derivative_filter_tau_s < 0) config_.derivative_filter_tau_s = 0;
  reset();
}

void Pid::set_output_limits(real output_min, real output_max) {
  if (!(output_min < output_max)) return;
  config_.output_min = output_min;
  config_.output_max = output_max;
  integral_ = clamp(integral_, output_min, output_max);
  output_ = clamp(output_, output_min, output_max);
}

void Pid::set_mode(Mode mode, real manual_output, real measurement) {
  if (mode == Mode::kAuto && mode_ == Mode::kManual) {
    integral_ = clamp(manual_output, config_.output_min, config_.output_max);
    output_ = integral_;
    last_measurement_ = measurement;
    derivative_ = 0;
    primed_ = true;
  } else if (mode == Mode::kManual) {
    output_ = clamp(manual_output, config_.output_min, config_.output_max);
  }
  mode_ = mode;
}

real Pid::update(real setpoint, real measurement, real dt_s) {
  if (mode_ == Mode::kManual) return output_;
  if (!is_finite(setpoint) || !is_finite(measurement) || !is_finite(dt_s) || dt_s <= 0) return output_;
  if (!primed_) {
    last_measurement_ = measurement;
    primed_ = true;
  }
  const real error = setpoint - measurement;
  integral_ = clamp(integral_ + config_.gains.ki * error * dt_s, config_.output_min, config_.output_max);
  // Derivative of −measurement equals de/dt while the setpoint holds, without the kick when it steps.
  const real raw_derivative = -(measurement - last_measurement_) / dt_s;
  const real tau = config_.derivative_filter_tau_s;
  const real alpha = tau > 0 ? dt_s / (tau + dt_s) : 1.0f;
  derivative_ += alpha * (raw_derivative - derivative_);
  last_measurement_ = measurement;
  output_ = clamp(config_.gains.kp * error + integral_ + config_.gains.kd * derivative_, config_.output_min,
                  config_.output_max);
  return output_;
}

void Pid::reset() {
  integral_ = 0;
  derivative_ = 0;
  last_measurement_ = 0;
  output_ = clamp(0.0f, config_.output_min, config_.output_max);
  primed_ = false;
}

}  // namespace core
