#include "sim/run/core_loop_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/loop_plan.h"

namespace sim {

// ---------------------------------------------------------------------------------------------------
// The in-process controller

CoreLoopController::CoreLoopController(const CoreLoopParams& p) : p_(p), ctrl_(p.controller) {
  if (!(p.loop_period_s > 0) || !std::isfinite(p.loop_period_s) || !(p.baud > 0) || !std::isfinite(p.baud))
    throw std::invalid_argument("CoreLoopController: loop_period_s and baud must be finite and > 0");
  if (!(p.loop_phase_s >= 0) || !(p.loop_phase_s < p.loop_period_s))
    throw std::invalid_argument("CoreLoopController: loop_phase_s must be in [0, loop_period_s)");
  next_loop_s_ = p.loop_phase_s;
  byte_s_ = 10.0 / p.baud;
}

core::BridgeOutput CoreLoopController::bridge(int side) const { return side == 0 ? ctrl_.outputs().left : ctrl_.outputs().right; }

void CoreLoopController::advance(RoverBoard& board) {
  const BoardFrame& f = board.frame();
  const double t_end = f.t0_s + f.dt_s;
  uint8_t b = 0;
  double sent = 0;
  while (board.take_downlink(t_end, &b, &sent)) {
    const double arrive = std::max(sent, rx_line_free_s_) + byte_s_;
    rx_line_free_s_ = arrive;
    rx_.push_back({arrive, b});
  }
  for (double t : f.geiger_pulses_s) pulses_.push_back(t);
  while (next_loop_s_ < t_end - 1e-12) {
    loop_once(board, next_loop_s_);
    next_loop_s_ = p_.loop_phase_s + static_cast<double>(loops_) * p_.loop_period_s;
  }
  while (!tx_.empty() && tx_.front().first <= t_end + 1e-12) {
    board.uplink(tx_.front().second, tx_.front().first);
    tx_.pop_front();
  }
}

void CoreLoopController::read_imu(const BoardFrame& f) {
  in_.imu_valid = f.imu_valid;
  if (!f.imu_valid) return;
  for (int i = 0; i < 3; ++i) in_.accel_mps2[i] = board::mpu_accel_mps2(board::mpu_accel_raw(f.accel_mps2[i]));
  in_.gyro_z_radps = board::mpu_gyro_radps(board::mpu_gyro_raw(f.gyro_radps[2]));
}

void CoreLoopController::read_temperature(const BoardFrame& f) {
  in_.temperature_valid = f.temperature_valid;
  if (f.temperature_valid) in_.temperature_c = board::lm75_celsius(board::lm75_register(f.temperature_c));
}

void CoreLoopController::loop_once(RoverBoard& board, double t) {
  const BoardFrame& f = board.frame();
  while (!tx_.empty() && tx_.front().first <= t + 1e-12) {
    board.uplink(tx_.front().second, tx_.front().first);
    tx_.pop_front();
  }
  core::ControllerInputs& in = in_;
  in.now_us = static_cast<uint32_t>(static_cast<uint64_t>(std::llround(t * 1e6)));
  for (int s = 0; s < 2; ++s) in.encoder_counts[s] = static_cast<int32_t>(board::decoded_count(f.encoder_at(s, t), p_.encoder_x4));
  uint16_t pulses = 0;
  while (!pulses_.empty() && pulses_.front() <= t + 1e-12) {
    ++pulses;
    pulses_.pop_front();
  }
  in.geiger_pulses = pulses;
  in.index_pulse = index_pending_;
  index_pending_ = false;
  // Set-up (firmware/rover.cpp rover_setup): every ADC channel, the IMU and the LM75 are read once before
  // the first loop.
  if (loops_ == 0) {
    for (int ch = 0; ch < 4; ++ch) adc_[ch] = board::adc_counts(f.adc_mv[ch]);
    adc_sample_ = board::adc_counts(f.adc_mv[0]);
    adc_channel_ = 0;
    read_imu(f);
    read_temperature(f);
    plan_.temperature_read_ms = static_cast<uint16_t>(in.now_us / 1000u);
  }
  // The loop's plan, as the firmware makes it (core/loop_plan.h).
  const uint16_t now_ms = static_cast<uint16_t>(in.now_us / 1000u);
  const core::LoopPlan plan = core::plan_loop(plan_, ctrl_.control_tick_due(in.now_us), now_ms);
  // ADC step: the conversion started in the previous loop is taken and the next channel started
  // (firmware/adc_scan.cpp).
  if (plan.adc() && loops_ > 0) {
    adc_[adc_channel_] = adc_sample_;
    adc_channel_ = (adc_channel_ + 1) % 4;
    adc_sample_ = board::adc_counts(f.adc_mv[adc_channel_]);
  }
  in.throttle_adc = adc_[0];
  in.steer_adc = adc_[1];
  in.gas_adc[0] = adc_[2];
  in.gas_adc[1] = adc_[3];
  if (plan.imu_read()) read_imu(f);
  if (plan.temperature_read()) read_temperature(f);
  // VL53L0X range read (firmware/vl53l0x.cpp poll): the result once the shot is done; abandoned 100 ms
  // after its start (config.h kRangeAbandonMs).
  in.range_new = false;
  if (plan.range_read()) {
    if (range_.valid && t + 1e-12 >= range_done_s_) {
      in.range_new = true;
      in.range_mm = range_.range_mm;
      in.range_status = board::firmware_range_status(range_.status, range_.range_mm);
      plan_.range_in_flight = false;
    } else if (t - range_start_s_ >= 0.1 - 1e-9) {
      plan_.range_in_flight = false;
    }
  }
  while (!rx_.empty() && rx_.front().first <= t + 1e-12) {
    ctrl_.feed_byte(rx_.front().second);
    rx_.pop_front();
  }
  const core::ControllerOutputs& out = ctrl_.step(in);
  if (out.step_pulse) {
    index_pending_ = board.step_pulse(t, out.step_dir_cw) || index_pending_;
    core::loop_plan_step_made(plan_, plan);  // part 1 of the start prepares the device only
  }
  if (plan.range_start_part() == 2) {  // the shot begins (part 1 only prepares the device)
    range_ = board.measure_range(t);
    range_start_s_ = t;
    range_done_s_ = t + board.range_budget_s();
  }
  const size_t room = p_.tx_buffer_bytes > tx_.size() ? p_.tx_buffer_bytes - tx_.size() : 0;
  if (room > 0 && plan.transmit()) {
    uint8_t buf[256];
    const size_t n = ctrl_.take_tx(buf, std::min(room, static_cast<size_t>(core::kLoopTransmitMaxBytes)));
    for (size_t i = 0; i < n; ++i) {
      const double done = std::max(t, tx_line_free_s_) + byte_s_;
      tx_line_free_s_ = done;
      tx_.push_back({done, buf[i]});
    }
  }
  ++loops_;
}

std::vector<std::string> controller_param_errors(const Scenario& sc, bool encoder_x4) {
  std::vector<std::string> e;
  const int64_t edges = sc.sensors.encoder.counts_per_rev;
  const int64_t per_count = encoder_x4 ? 1 : 2;
  if (edges % per_count != 0 || edges / per_count > 65535) {
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "sensors.encoder.counts_per_rev: %lld quadrature edges per wheel turn cannot be decoded by the "
                  "controller (%s: it needs %s ≤ %lld)",
                  static_cast<long long>(edges), encoder_x4 ? "x4" : "x2, both edges of A",
                  encoder_x4 ? "a count" : "an even count", 65535LL * per_count);
    e.emplace_back(buf);
  }
  return e;
}

core::ControllerParams controller_params_for(const Scenario& sc, bool encoder_x4) {
  const std::vector<std::string> errors = controller_param_errors(sc, encoder_x4);
  if (!errors.empty()) throw std::invalid_argument(errors.front());
  core::ControllerParams p;
  p.geometry = core::DriveGeometry{sc.vehicle.robot.wheel_radius_m, sc.vehicle.robot.track_m};
  p.encoder_counts_per_rev = static_cast<uint16_t>(sc.sensors.encoder.counts_per_rev / (encoder_x4 ? 1 : 2));
  const StepperParams& st = sc.sensors.scanner.stepper;
  p.scan.angle_step_rad = static_cast<core::real>(2.0 * M_PI / (static_cast<double>(st.full_steps_per_rev) * st.microsteps));
  const core::MotorParams& m = sc.vehicle.drivetrain.motor;
  p.motor_resistance_ohm = m.resistance_ohm;
  p.motor_back_emf_v_per_radps = static_cast<core::real>(double(m.back_emf_vs_per_rad) * double(m.gear_ratio));
  p.motors_per_bridge = 2;
  return p;
}

CoreLoopParams core_loop_params(const Scenario& sc) {
  CoreLoopParams cp;
  cp.controller = controller_params_for(sc, cp.encoder_x4);
  cp.loop_period_s = sc.controller.loop_period_s;
  cp.baud = sc.controller.baud;
  return cp;
}

companion::RobotConfig robot_config(const Scenario& sc) {
  companion::RobotConfig c{};
  c.wheel_radius_m = sc.vehicle.robot.wheel_radius_m;
  c.track_m = sc.vehicle.robot.track_m;
  c.encoder_counts_per_rev = static_cast<uint32_t>(std::max<int64_t>(1, sc.sensors.encoder.counts_per_rev / 2));
  c.adc_reference_v = board::kAdcRefMv * 1e-3;
  c.adc_counts_per_reference = board::kAdcCountsAtRef;
  return c;
}

}  // namespace sim
