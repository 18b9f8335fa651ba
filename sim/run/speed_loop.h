#pragma once
/// \file speed_loop.h
/// Host-side wheel-speed controller for scripted drives, until the firmware's core::Controller runs in the
/// loop: one core::Pid per wheel (or per side) turns wheel-speed setpoints (rad/s) into motor voltages,
/// with the output limits following the bus voltage so that the anti-windup clamps at what the battery
/// can actually give.
#include <array>

#include "core/pid.h"
#include "sim/vehicle/vehicle.h"

namespace sim {

/// Whether each wheel has its own loop, or both wheels of a side share one (mean speed in, same voltage out).
enum class SpeedLoopMode { kPerWheel, kPerSide };

/// Configuration. Default gains suit the default gearmotor: a PI loop (Kp in V per rad/s, Ki in V per rad,
/// its zero at Ki/Kp) on a plant wheel speed/voltage of static gain 1/(Ke G) and a first-order lag set by
/// the robot's mass on the wheel; tests/sim/test_speed_loop.cpp asserts its step response (rise, settling,
/// no overshoot). The launch itself is traction-limited: the stall torque exceeds μ N R, so the wheels spin
/// up ahead of the body.
struct SpeedLoopConfig {
  core::PidConfig pid{core::PidGains{2.0f, 10.0f, 0.0f}, -12.0f, 12.0f, 0.0f};
  SpeedLoopMode mode = SpeedLoopMode::kPerSide;
  /// When true the output limits follow ±(bus voltage) at every update; otherwise pid's limits hold.
  bool limit_to_bus = true;
};

/// Setpoints for the four wheels (rad/s) in core::WheelIndex order.
using WheelSpeedSetpoints = std::array<double, 4>;

/// Setpoints for a left/right pair: FL = RL = left, FR = RR = right (rad/s).
WheelSpeedSetpoints side_setpoints(double left_radps, double right_radps);

/// The controller. No allocation; deterministic.
class SpeedLoop {
 public:
  explicit SpeedLoop(const SpeedLoopConfig& config = SpeedLoopConfig{});

  /// One update after dt_s (s, > 0): measured wheel speeds (rad/s) and the bus voltage (V) in, voltages
  /// (V) out. A non-finite setpoint or measurement leaves that loop's output unchanged (core::Pid).
  std::array<double, 4> update(const WheelSpeedSetpoints& setpoint_radps, const std::array<double, 4>& measured_radps,
                               double bus_voltage_v, double dt_s);

  /// Convenience: update from a vehicle's state and return its input (no wheel held).
  VehicleInput update(const WheelSpeedSetpoints& setpoint_radps, const VehicleState& state, double dt_s);

  /// Clears every PID (integral, derivative memory, output).
  void reset();

  const SpeedLoopConfig& config() const { return config_; }
  /// The PID of loop k (wheel k in kPerWheel; 0 = left, 1 = right in kPerSide).
  const core::Pid& pid(int k) const { return pid_[k]; }

 private:
  SpeedLoopConfig config_;
  core::Pid pid_[4];
};

}  // namespace sim
