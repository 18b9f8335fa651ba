#include "sim/run/speed_loop.h"

namespace sim {

WheelSpeedSetpoints side_setpoints(double left_radps, double right_radps) {
  return WheelSpeedSetpoints{{left_radps, left_radps, right_radps, right_radps}};
}

SpeedLoop::SpeedLoop(const SpeedLoopConfig& config)
    : config_(config),
      pid_{core::Pid(config.pid), core::Pid(config.pid), core::Pid(config.pid), core::Pid(config.pid)} {}

void SpeedLoop::reset() {
  for (core::Pid& p : pid_) p.reset();
}

std::array<double, 4> SpeedLoop::update(const WheelSpeedSetpoints& sp, const std::array<double, 4>& meas,
                                        double bus_voltage_v, double dt_s) {
  if (config_.limit_to_bus && bus_voltage_v > 0.0) {
    const auto lim = static_cast<core::real>(bus_voltage_v);
    for (core::Pid& p : pid_) p.set_output_limits(-lim, lim);
  }
  const auto dt = static_cast<core::real>(dt_s);
  std::array<double, 4> out{};
  if (config_.mode == SpeedLoopMode::kPerWheel) {
    for (int k = 0; k < 4; ++k)
      out[k] = pid_[k].update(static_cast<core::real>(sp[k]), static_cast<core::real>(meas[k]), dt);
  } else {
    // Left = wheels 0, 1 (FL, RL); right = wheels 2, 3 (FR, RR).
    const double left = pid_[0].update(static_cast<core::real>(0.5 * (sp[0] + sp[1])),
                                       static_cast<core::real>(0.5 * (meas[0] + meas[1])), dt);
    const double right = pid_[1].update(static_cast<core::real>(0.5 * (sp[2] + sp[3])),
                                        static_cast<core::real>(0.5 * (meas[2] + meas[3])), dt);
    out = {{left, left, right, right}};
  }
  return out;
}

VehicleInput SpeedLoop::update(const WheelSpeedSetpoints& sp, const VehicleState& state, double dt_s) {
  VehicleInput in;
  // The bus voltage the next vehicle step will see is close to the last one.
  const double bus = state.bus_voltage_v;
  in.voltage_v = update(sp, state.wheel_speed_radps, bus, dt_s);
  return in;
}

}  // namespace sim
