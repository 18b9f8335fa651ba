#include "core/controller.h"

#include <string.h>

#include "core/crc.h"
#include "core/real_bits.h"

namespace core {

namespace {

using proto::AckResult;
using proto::Message;
using proto::Mode;
using proto::MsgType;

constexpr real kRadToCdeg = 18000.0f / kPi;

uint16_t sat_u16(uint32_t x) { return x > 0xFFFFu ? 0xFFFFu : static_cast<uint16_t>(x); }

// Decimal digits of v at out (no terminator); returns their count (1..5).
uint8_t write_decimal(char* out, uint16_t v) {
  char rev[5];
  uint8_t n = 0;
  do {
    rev[n++] = static_cast<char>('0' + v % 10u);
    v = static_cast<uint16_t>(v / 10u);
  } while (v != 0);
  for (uint8_t i = 0; i < n; ++i) out[i] = rev[n - 1 - i];
  return n;
}

// The sketch's Serial Monitor line "angle,range," + CRLF (what core::format_console_line prints), straight
// from the wire values: the angle in degrees with one decimal, rounded half up from its centidegrees, with
// integer arithmetic only. At most "360.0,65535,\r\n" = 14 characters.
uint8_t write_console_line(char* out, uint16_t angle_cdeg, uint16_t range_mm) {
  const uint16_t tenths = static_cast<uint16_t>((static_cast<uint32_t>(angle_cdeg) + 5u) / 10u);
  uint8_t n = write_decimal(out, static_cast<uint16_t>(tenths / 10u));
  out[n++] = '.';
  out[n++] = static_cast<char>('0' + tenths % 10u);
  out[n++] = ',';
  n = static_cast<uint8_t>(n + write_decimal(out + n, range_mm));
  out[n++] = ',';
  out[n++] = '\r';
  out[n++] = '\n';
  return n;
}

}  // namespace

// The run-time checks of validate(): on the IEEE-754 bits (integer work, no float library calls).
struct BitChecks {
  static bool finite(real x) { return finite_bits(x); }
  static bool positive(real x) { return positive_finite(x); }
  static bool nonnegative(real x) { return nonnegative_finite(x); }
};

ControllerParamError validate(const ControllerParams& p) { return detail::validate_with<BitChecks>(p); }

Controller::Controller(const ControllerParams& params) : Controller(params, validate(params)) {}

Controller::Controller(const ControllerParams& params, CompileTimeValidated)
    : Controller(params, ControllerParamError::kOk) {}

Controller::Controller(const ControllerParams& params, ControllerParamError error)
    : p_(params), param_error_(error), pid_{Pid(params.pid), Pid(params.pid)}, scan_(params.scan) {
  memset(&s_, 0, sizeof(s_));  // State is plain data; a loop is far smaller on the AVR than per-field stores
  s_.mode = Mode::kBoot;
  s_.link_scale = 1;
  s_.step_period_ms = p_.scan_step_period_ms;
  s_.console = p_.console_mode;
  s_.telem_period_us = static_cast<uint32_t>(p_.telemetry_period_ms > 0 ? p_.telemetry_period_ms : 50) * 1000u;
  if (param_error_ == ControllerParamError::kOk) {
    s_.wheel = wheel_speed_constants(p_);
    s_.k = hold_constants(p_);
    s_.yaw_per_wheel_rad = p_.geometry.wheel_radius_m / p_.geometry.track_m;
    s_.tilt = tilt_thresholds(p_);
    if (s_.console) start_scan();
    s_.faults_latched = kFaultReset;
  } else {
    s_.faults_active = kFaultConfig;
    s_.faults_latched = kFaultConfig | kFaultReset;
  }
  s_.faults_unsent = s_.faults_latched;
  if (!s_.console) {
    // The first byte out is a delimiter: it ends whatever partial frame the receiver holds from before
    // the reset, so the first real frame is not lost.
    s_.frame[0] = 0;
    s_.frame_len = 1;
  }
  out_.step_dir_cw = p_.scan_dir_cw;
}

void Controller::remember_inputs(const ControllerInputs& in) {
  Sensed& d = s_.sensed;
  d.encoder_counts[0] = in.encoder_counts[0];
  d.encoder_counts[1] = in.encoder_counts[1];
  d.gyro_z_radps = in.gyro_z_radps;
  memcpy(d.accel_mps2, in.accel_mps2, sizeof(d.accel_mps2));
  d.temperature_c = in.temperature_c;
  memcpy(d.current_ma, in.current_ma, sizeof(d.current_ma));
  memcpy(d.gas_adc, in.gas_adc, sizeof(d.gas_adc));
  d.imu_valid = in.imu_valid;
  d.temperature_valid = in.temperature_valid;
}

// ---------------------------------------------------------------------------------------------
// Faults and modes

void Controller::raise_event(uint16_t bits) {
  s_.faults_unsent |= static_cast<uint16_t>(bits & ~s_.faults_latched);
  s_.faults_latched |= bits;
}

GEOROVER_OUT_OF_LINE void Controller::set_condition(uint16_t bit, bool present) {
  if (present) {
    raise_event(bit);
    s_.faults_active |= bit;
  } else {
    s_.faults_active &= static_cast<uint16_t>(~bit);
  }
}

void Controller::enter_mode(Mode m) {
  // HOLD's braking and hill hold start here (core/mode_policy.h, core/hold_policy.h): the next control
  // tick decides per side; the accelerometer's forward reading now is the slope's pull when the
  // ground-speed observer does not run.
  const bool brake = hold_brakes_on_entry(p_, s_.mode, m, s_.faults_active & kFaultTilt);
  hold_enter(s_.hold, brake, s_.mode == Mode::kBoot, s_.sensed.accel_mps2[0], ms16());
  s_.mode = m;
  s_.manual_armed = false;
  s_.setpoint_radps[0] = s_.setpoint_radps[1] = 0;
  pid_[0].reset();
  pid_[1].reset();
  if (m == Mode::kHold || m == Mode::kBoot) s_.cmd[0] = s_.cmd[1] = 0;
  s_.last_cmd_ms = ms16();
}

bool Controller::imu_usable() const {
  return (p_.sensors & kSensorImu) && s_.sensed.imu_valid && !(s_.faults_active & (kFaultImuInvalid | kFaultImuStuck));
}

bool Controller::joystick_centred(const ControllerInputs& in) const {
  return joystick_to_command(in.throttle_adc, p_.joystick_dead_zone) == 0 &&
         joystick_to_command(in.steer_adc, p_.joystick_dead_zone) == 0;
}

bool Controller::closed_loop() const {
  return s_.mode == Mode::kAuto || (s_.mode == Mode::kManual && s_.manual_armed && p_.manual_closed_loop);
}

void Controller::set_wheel_setpoints(real left_radps, real right_radps) {
  if (!finite_bits(left_radps) || !finite_bits(right_radps)) return;
  // Limit both sides by the same factor: the ratio, i.e. the turning radius, is kept.
  const real m = max_of(abs_of(left_radps), abs_of(right_radps));
  if (m > p_.max_wheel_speed_radps) {
    const real k = p_.max_wheel_speed_radps / m;
    left_radps *= k;
    right_radps *= k;
  }
  s_.setpoint_radps[0] = left_radps;
  s_.setpoint_radps[1] = right_radps;
}

// ---------------------------------------------------------------------------------------------
// Commands

void Controller::feed_byte(uint8_t byte) {
  Message m;
  if (decoder_.feed(byte, m) == proto::DecodeStatus::kMessage) handle_command(m);
}

void Controller::push_ack(const Message& m, AckResult r) {
  if (s_.console) return;
  if (s_.ack_count >= kAckQueue) {
    ++s_.tx_dropped;
    return;
  }
  s_.acks[s_.ack_count++] = proto::Ack{static_cast<uint8_t>(m.type), m.seq, static_cast<uint8_t>(r)};
}

void Controller::handle_command(const Message& m) {
  if (!proto::is_command_type(m.type)) return;  // an uplink message echoed back: not for us
  s_.last_cmd_ms = ms16();  // any valid command proves the link alive
  const bool ok_params = param_error_ == ControllerParamError::kOk;
  AckResult r = AckResult::kOk;
  bool always_ack = true;
  switch (m.type) {
    case MsgType::kSetWheelSpeeds:
      always_ack = false;
      if (s_.mode != Mode::kAuto) {
        r = AckResult::kRefused;
      } else {
        set_wheel_setpoints(static_cast<real>(m.set_wheel_speeds.left_crad_s) * 0.01f,
                            static_cast<real>(m.set_wheel_speeds.right_crad_s) * 0.01f);
      }
      break;
    case MsgType::kSetTwist:
      always_ack = false;
      if (s_.mode != Mode::kAuto) {
        r = AckResult::kRefused;
      } else {
        const WheelSpeeds w = diff_drive_inverse(p_.geometry, static_cast<real>(m.set_twist.v_mm_s) * 0.001f,
                                                 static_cast<real>(m.set_twist.omega_mrad_s) * 0.001f);
        set_wheel_setpoints(w.left_radps, w.right_radps);
      }
      break;
    case MsgType::kHeartbeat: always_ack = false; break;
    case MsgType::kSetMode: {
      r = set_mode_verdict(m.set_mode.mode, ok_params, s_.faults_latched);
      if (r == AckResult::kOk && static_cast<Mode>(m.set_mode.mode) != s_.mode) enter_mode(static_cast<Mode>(m.set_mode.mode));
      break;
    }
    case MsgType::kSetPidGains: {
      const PidGains g{static_cast<real>(m.set_pid_gains.kp_mv_per_radps) * 0.001f,
                       static_cast<real>(m.set_pid_gains.ki_mv_per_rad) * 0.001f,
                       static_cast<real>(m.set_pid_gains.kd_mv_per_radps2) * 0.001f};
      pid_[0].set_gains(g);
      pid_[1].set_gains(g);
      break;
    }
    case MsgType::kScanControl: {
      const uint8_t run = m.scan_control.run;
      const uint16_t period = m.scan_control.step_period_ms;
      if (run > 1 || period > kMaxScanStepPeriodMs) {
        r = AckResult::kBadValue;
        break;
      }
      if (!ok_params) {
        r = AckResult::kRefused;
        break;
      }
      if (period != 0) s_.step_period_ms = period;
      if (run && !s_.scanning) {
        start_scan();
      } else if (!run) {
        s_.scanning = false;
        s_.awaiting_range = false;
        set_condition(kFaultRangeTimeout, false);
      }
      break;
    }
    case MsgType::kClearFaults: {
      const uint16_t mask = m.clear_faults.mask;
      const uint16_t clearable = static_cast<uint16_t>(mask & s_.faults_latched & ~s_.faults_active);
      s_.faults_latched &= static_cast<uint16_t>(~clearable);
      s_.faults_unsent &= static_cast<uint16_t>(~clearable);
      if (clearable & kFaultStallLeft) s_.stall[0].timing = false;
      if (clearable & kFaultStallRight) s_.stall[1].timing = false;
      if (mask & s_.faults_latched & s_.faults_active) r = AckResult::kStillActive;
      break;
    }
    default: return;
  }
  if (always_ack || r != AckResult::kOk) push_ack(m, r);
}

// ---------------------------------------------------------------------------------------------
// The loop

const ControllerOutputs& Controller::step(const ControllerInputs& in) {
  out_.step_pulse = false;
  if (!s_.started) {
    s_.started = true;
    s_.last_us = in.now_us;
    s_.last_tick_us = in.now_us;
    s_.last_counts[0] = in.encoder_counts[0];
    s_.last_counts[1] = in.encoder_counts[1];
    s_.odom_counts[0] = in.encoder_counts[0];
    s_.odom_counts[1] = in.encoder_counts[1];
    remember_inputs(in);
    out_.left = bridge_encode(0);
    out_.right = bridge_encode(0);
    out_.loop_ok = param_error_ == ControllerParamError::kOk;
    return out_;
  }
  const uint32_t dt_us = in.now_us - s_.last_us;  // modulo 2^32: wrap-safe
  s_.last_us = in.now_us;
  remember_inputs(in);
  if (dt_us > s_.loop_period_max_us) s_.loop_period_max_us = dt_us;
  if (in.loop_exec_us > s_.loop_exec_max_us) s_.loop_exec_max_us = in.loop_exec_us;
  s_.ms_rem_us += dt_us;
  s_.time_ms += s_.ms_rem_us / 1000u;
  s_.ms_rem_us %= 1000u;
  s_.geiger_total += in.geiger_pulses;

  const bool ok_params = param_error_ == ControllerParamError::kOk;
  const bool overrun = dt_us > p_.loop_overrun_us;
  if (overrun) raise_event(kFaultLoopOverrun);
  out_.loop_ok = ok_params && !overrun;
  // Telemetry at a fixed rate, even with bad parameters (the companion must see kFaultConfig).
  s_.telem_accum_us += dt_us;
  if (s_.telem_accum_us >= s_.telem_period_us) {
    s_.telemetry_due = true;
    s_.telem_accum_us -= s_.telem_period_us;
    if (s_.telem_accum_us >= s_.telem_period_us) s_.telem_accum_us = 0;  // far behind: do not burst
  }
  if (!ok_params) {
    out_.left = bridge_encode(0);
    out_.right = bridge_encode(0);
    return out_;
  }

  check_sensors(in);
  // The stick matters only in BOOT and MANUAL (its test costs loop time: not on every loop).
  const bool centred = (s_.mode == Mode::kBoot || s_.mode == Mode::kManual) && joystick_centred(in);
  const ModeStep ms = mode_step(s_.mode, p_, since_ms(s_.last_cmd_ms), centred);
  if (ms.command_timeout) raise_event(kFaultCommandTimeout);
  if (ms.next != s_.mode) enter_mode(ms.next);
  if (ms.arm_manual) {
    s_.manual_armed = true;
    // The operator letting go of the stick acknowledges a stall (a robot without a companion cannot send
    // ClearFaults); the side drives again on the next push.
    s_.faults_latched &= static_cast<uint16_t>(~(kFaultStallLeft | kFaultStallRight));
  }

  // The tick is due once the accumulated time reaches the period; the time past it carries over (a reset
  // to 0 would stretch every late tick, and the rate would drift below 1/period with jittery timestamps).
  // A backlog of a whole period or more is cut to just under one: at most one catch-up tick, at the next step.
  const uint16_t period = p_.control_period_us;
  const uint16_t to_due = static_cast<uint16_t>(period - s_.ctrl_accum_us);  // ≥ 1
  if (dt_us >= to_due) {
    const uint32_t past = dt_us - to_due;
    s_.ctrl_accum_us = past < period ? static_cast<uint16_t>(past) : static_cast<uint16_t>(period - 1u);
    control_tick(in, in.now_us - s_.last_tick_us);  // ≥ dt_us ≥ 1 µs
    s_.last_tick_us = in.now_us;
  } else {
    s_.ctrl_accum_us = static_cast<uint16_t>(s_.ctrl_accum_us + dt_us);
  }

  // Pin duties, every step (a mode change shows at once, not at the next control tick).
  const bool hold = s_.mode == Mode::kHold;
  const bool brake_zero = hold || closed_loop() || (s_.mode == Mode::kManual && p_.manual_centred_brakes);
  const BridgeOutput bl = bridge_encode(s_.cmd[0], brake_zero, p_.deadband_duty);
  const BridgeOutput br = bridge_encode(s_.cmd[1], brake_zero, p_.deadband_duty);
  // A stalled side is switched off (coast), even in HOLD: a stalled motor must not be kept shorted either.
  out_.left = (s_.faults_latched & kFaultStallLeft) ? bridge_encode(0) : bl;
  out_.right = (s_.faults_latched & kFaultStallRight) ? bridge_encode(0) : br;

  if (s_.scanning) scan_step(in);
  return out_;
}

bool Controller::control_tick_due(uint32_t now_us) const {
  if (!s_.started || param_error_ != ControllerParamError::kOk) return false;
  return now_us - s_.last_us >= static_cast<uint32_t>(p_.control_period_us - s_.ctrl_accum_us);
}

void Controller::check_sensors(const ControllerInputs& in) {
  const SensorVerdict v = core::check_sensors(s_.checks, p_, s_.tilt, in, s_.faults_active, ms16());
  // The checked conditions at once (set_condition for each of their bits).
  raise_event(v.present);
  s_.faults_active = static_cast<uint16_t>((s_.faults_active & ~v.checked) | v.present);
  if (v.tilt_trip) {
    set_condition(kFaultTilt, true);
    s_.hold.active_brake = 0;  // tilted: no more reverse drive or hill hold, the motors go off
    s_.hold.hold_position = s_.hold.hold_pending = 0;
    if (s_.mode == Mode::kAuto || s_.mode == Mode::kManual) enter_mode(Mode::kHold);
  } else if (v.tilt_clear) {
    set_condition(kFaultTilt, false);
  }
}

GEOROVER_OUT_OF_LINE void Controller::control_tick(const ControllerInputs& in, uint32_t dt_us) {
  const real dt_s = static_cast<real>(dt_us) * 1e-6f;
  // The yaw rate of every tick's fresh IMU sample, summed for the Telemetry's mean (build_telemetry).
  if (in.imu_valid) {
    s_.gyro_sum_radps += in.gyro_z_radps;
    ++s_.gyro_ticks;
  }
  if (wheel_speed_tick(s_.speed_radps, s_.last_counts, in.encoder_counts, s_.wheel, dt_us) != 0)
    raise_event(kFaultEncoderJump);

  // Targets per mode.
  int16_t target[2] = {0, 0};
  if (s_.mode == Mode::kManual && s_.manual_armed) {
    const SideCommands sc = joystick_mix(in.throttle_adc, in.steer_adc, p_.joystick_dead_zone);
    if (p_.manual_closed_loop) {
      const real k = p_.manual_max_speed_radps * (1.0f / static_cast<real>(kCommandMax));
      s_.setpoint_radps[0] = static_cast<real>(sc.left) * k;
      s_.setpoint_radps[1] = static_cast<real>(sc.right) * k;
    } else {
      target[0] = sc.left;
      target[1] = sc.right;
    }
  }
  if (s_.mode != Mode::kAuto || p_.link_slowdown_ms == 0 || since_ms(s_.last_cmd_ms) < p_.link_slowdown_ms) {
    s_.link_scale = 1;
  } else {
    // Link silent: shrink both setpoints by one factor, the faster side at link_slowdown_radps2.
    s_.link_scale = link_slowdown_scale(s_.link_scale, s_.setpoint_radps, p_.link_slowdown_radps2, dt_s);
  }
  if (closed_loop()) {
    for (int s = 0; s < 2; ++s) {
      const real sp = s_.setpoint_radps[s] * s_.link_scale;
      if (sp == 0) {
        pid_[s].reset();
        continue;
      }
      const real volts = pid_[s].update(sp, s_.speed_radps[s], dt_s);
      target[s] = static_cast<int16_t>(clamp_i32(round_scaled(volts, s_.k.duty_per_volt), -kCommandMax, kCommandMax));
    }
  }
  if (s_.mode == Mode::kHold || s_.mode == Mode::kBoot) target[0] = target[1] = 0;

  // Slew step of this tick: slew_duty_per_s · dt rounded, at least 1 (0 = no limit).
  int16_t max_step = 0;
  if (p_.slew_duty_per_s != 0) {
    max_step = round_scaled(static_cast<real>(p_.slew_duty_per_s), dt_s);
    if (max_step < 1) max_step = 1;
  }
  // HOLD's braking and hill hold (core/hold_policy.h), then the drive command of every other side.
  const uint8_t stalled = static_cast<uint8_t>(((s_.faults_latched & kFaultStallLeft) ? 1u : 0u) |
                                               ((s_.faults_latched & kFaultStallRight) ? 2u : 0u));
  const uint16_t now_ms = ms16();
  HoldState& h = s_.hold;
  ground_speed_observer_tick(h, p_.geometry.wheel_radius_m, s_.speed_radps, in.accel_mps2[0], imu_usable(), dt_s);
  if (h.active_brake) {
    HoldTick t;
    t.encoder_counts = in.encoder_counts;
    t.speed_radps = s_.speed_radps;
    t.accel_x_mps2 = in.accel_mps2[0];
    t.gyro_z_radps = in.gyro_z_radps;
    t.stalled = stalled;
    t.now_ms = now_ms;
    t.dt_s = dt_s;
    hold_braking_tick(h, p_, s_.k, t, s_.cmd);
  }
  for (uint8_t s = 0; s < 2; ++s) {
    const uint8_t bit = static_cast<uint8_t>(1u << s);
    if (stalled & bit) {  // (hold_braking_tick has released a stalled side)
      h.hold_position &= static_cast<uint8_t>(~bit);
      h.hold_pending &= static_cast<uint8_t>(~bit);
      s_.cmd[s] = 0;
      pid_[s].reset();
      continue;
    }
    if (hold_side_command(h, p_, s, in.encoder_counts[s], s_.speed_radps[s], now_ms, s_.cmd[s])) continue;
    // A stop (target 0) takes a braking command off at once: a command against the wheels' motion that the
    // slew limit let fade would keep driving them on through zero (the rover backs up at the end of a stop).
    const bool braking_cmd = s_.cmd[s] < 0 ? s_.speed_radps[s] > 0 : (s_.cmd[s] > 0 && s_.speed_radps[s] < 0);
    s_.cmd[s] = (s_.mode == Mode::kHold || s_.mode == Mode::kBoot || (target[s] == 0 && braking_cmd))
                    ? 0
                    : slew_limit(s_.cmd[s], target[s], max_step);
    // Stall: a high command while the encoder moves fewer than stall_min_counts for stall_time_ms.
    if (stall_tick(s_.stall[s], p_, s_.cmd[s], in.encoder_counts[s], now_ms)) {
      raise_event(s == 0 ? kFaultStallLeft : kFaultStallRight);
      s_.cmd[s] = 0;
      pid_[s].reset();
    }
  }
  // The bridge current limit, last: it bounds whatever the mode asked for. BOOT coasts.
  h.current_limited = 0;
  if (s_.k.current_margin_duty > 0 && s_.mode != Mode::kBoot)
    bridge_current_limit_tick(h, p_, s_.k, s_.speed_radps, in.gyro_z_radps, stalled, s_.cmd);
}

Pose2 Controller::odometry_increment() const {
  // The wheel-angle increments since the last Telemetry as one arc (core/telemetry_fields.h), computed
  // only when a Telemetry is built.
  real dtheta[2];
  for (int s = 0; s < 2; ++s) {
    const uint32_t du =
        static_cast<uint32_t>(s_.sensed.encoder_counts[s]) - static_cast<uint32_t>(s_.odom_counts[s]);
    const real mag = static_cast<real>(count_distance(s_.sensed.encoder_counts[s], s_.odom_counts[s]));
    dtheta[s] = (du > 0x7FFFFFFFu ? -mag : mag) * s_.wheel.rad_per_count;
  }
  return diff_drive_arc(dtheta[0], dtheta[1], p_.geometry.wheel_radius_m, s_.yaw_per_wheel_rad);
}

// ---------------------------------------------------------------------------------------------
// Scan

void Controller::add_scan_point(uint16_t range_mm, uint8_t status) {
  const bool timeout = status == proto::kScanStatusTimeout;
  const ScanPoint pt = scan_.add_reading(range_mm, timeout ? kRangeStatusPhaseFail : status);
  if (s_.batch_count >= proto::kMaxScanBatchPoints) {
    ++s_.tx_dropped;
    return;
  }
  int32_t cdeg = static_cast<int32_t>(pt.angle_rad * kRadToCdeg + 0.5f);
  if (cdeg >= 36000) cdeg -= 36000;
  if (cdeg < 0) cdeg = 0;
  uint8_t flags = static_cast<uint8_t>(timeout ? proto::kScanStatusTimeout : (status > 14 ? 14 : status));
  if (pt.valid) flags |= proto::kScanFlagValid;
  if (scan_.current_info().steps == 1) flags |= proto::kScanFlagRevStart;
  if (scan_.current_info().index_aligned) flags |= proto::kScanFlagAligned;
  const uint16_t max_mm = scan_.max_range_mm();
  proto::ScanPointWire& w = s_.batch[s_.batch_count];
  w.angle_cdeg = static_cast<uint16_t>(cdeg);
  w.range_mm = pt.valid ? (range_mm > max_mm ? max_mm : range_mm) : kScanNoReturnMm;
  w.status_flags = flags;
  if (s_.batch_count == 0) s_.batch_first_ms = ms16();
  ++s_.batch_count;
}

void Controller::start_scan() {
  s_.scanning = true;
  s_.awaiting_range = false;
  s_.last_step_ms = static_cast<uint16_t>(ms16() - s_.step_period_ms);  // step at the next loop
}

GEOROVER_OUT_OF_LINE void Controller::scan_step(const ControllerInputs& in) {
  if (in.index_pulse) scan_.on_index();
  if (s_.awaiting_range) {
    if (in.range_new) {
      s_.awaiting_range = false;
      set_condition(kFaultRangeTimeout, false);
      add_scan_point(in.range_mm, in.range_status);
    } else if (since_ms(s_.last_step_ms) >= p_.range_timeout_ms) {
      s_.awaiting_range = false;
      set_condition(kFaultRangeTimeout, true);
      add_scan_point(0, proto::kScanStatusTimeout);
    }
  }
  if (!s_.awaiting_range && since_ms(s_.last_step_ms) >= s_.step_period_ms) {
    out_.step_pulse = true;
    s_.last_step_ms = ms16();
    s_.awaiting_range = true;
  }
}

// ---------------------------------------------------------------------------------------------
// Transmit

void Controller::set_console(bool on) {
  if (on == s_.console) return;
  s_.console = on;
  s_.frame_pos = 0;  // never mix a half frame with text
  s_.frame_len = 0;
  s_.ack_count = 0;
  decoder_.reset_frame();  // what was typed before the switch is not a frame
  if (on) {
    if (!s_.scanning && param_error_ == ControllerParamError::kOk) start_scan();
  } else {  // a delimiter first, so the receiver drops the text it has buffered as a frame
    s_.frame[0] = 0;
    s_.frame_len = 1;
  }
}

uint8_t Controller::status_bits() const {
  uint8_t s = 0;
  if (s_.mode == Mode::kManual && s_.manual_armed) s |= kStatusManualArmed;
  if (s_.scanning) s |= kStatusScanning;
  if (s_.console) s |= kStatusConsole;
  if (closed_loop()) s |= kStatusClosedLoop;
  if (out_.loop_ok) s |= kStatusLoopOk;
  if (s_.hold.active_brake) s |= kStatusActiveBraking;
  if (s_.link_scale < 1 && s_.mode == Mode::kAuto) s |= kStatusLinkSlowdown;
  if (s_.hold.current_limited) s |= kStatusCurrentLimit;
  return s;
}

bool Controller::batch_ready() const {
  if (s_.batch_count == 0) return false;
  if (s_.batch_count >= proto::kMaxScanBatchPoints || !s_.scanning) return true;
  return since_ms(s_.batch_first_ms) >= p_.scan_batch_max_age_ms;
}

void Controller::build_telemetry(Message& m) {
  m.type = MsgType::kTelemetry;
  proto::Telemetry& t = m.telemetry;
  const Sensed& in = s_.sensed;
  const bool cl = closed_loop();
  t.time_ms = s_.time_ms;
  for (int s = 0; s < 2; ++s) {
    t.wheel_speed_crad_s[s] = proto::to_fixed_i16(s_.speed_radps[s], 100.0f);
    t.wheel_setpoint_crad_s[s] = cl ? proto::to_fixed_i16(s_.setpoint_radps[s] * s_.link_scale, 100.0f) : 0;
    t.duty[s] = bridge_signed_duty(s == 0 ? out_.left : out_.right);
    t.current_ma[s] = in.current_ma[s];
    t.encoder_counts[s] = in.encoder_counts[s];
    t.gas_adc[s] = in.gas_adc[s];
  }
  const Pose2 inc = odometry_increment();
  t.odom_dx_mm = proto::to_fixed_i16(inc.x_m, 1000.0f);
  t.odom_dy_mm = proto::to_fixed_i16(inc.y_m, 1000.0f);
  t.odom_dyaw_mrad = proto::to_fixed_i16(inc.yaw_rad, 1000.0f);
  s_.odom_counts[0] = in.encoder_counts[0];
  s_.odom_counts[1] = in.encoder_counts[1];
  // The yaw rate as the mean of the ticks' samples since the previous Telemetry, over the same interval as
  // the odometry increment: one sample per frame (20 Hz) integrated by the companion missed what the rate did
  // between frames — up to half a frame's worth of a turn's start or end in heading, every time.
  const real gyro = s_.gyro_ticks ? s_.gyro_sum_radps / static_cast<real>(s_.gyro_ticks) : in.gyro_z_radps;
  s_.gyro_sum_radps = 0;
  s_.gyro_ticks = 0;
  encode_imu_fields(t, !(s_.faults_active & kFaultImuInvalid) && in.imu_valid, gyro, in.accel_mps2);
  t.geiger_counts = s_.geiger_total;
  t.temperature_cdeg_c = encode_temperature(in.temperature_valid, in.temperature_c);
  t.mode = static_cast<uint8_t>(s_.mode);
  t.status = status_bits();
  t.faults_active = s_.faults_active;
  t.faults_latched = s_.faults_latched;
  t.loop_period_us_max = sat_u16(s_.loop_period_max_us);
  t.loop_exec_us_max = s_.loop_exec_max_us;
  s_.loop_period_max_us = 0;
  s_.loop_exec_max_us = 0;
  t.rx = decoder_.counters();
  t.tx_dropped = s_.tx_dropped;
  t.reset_flags = s_.reset_flags;
}

GEOROVER_OUT_OF_LINE bool Controller::build_next_frame() {
  s_.frame_pos = 0;
  s_.frame_len = 0;
  if (s_.console) {
    // The sketch's Serial Monitor lines for valid points; nothing else is printed.
    while (s_.batch_count > 0 && s_.frame_len == 0) {
      const proto::ScanPointWire pt = s_.batch[0];
      --s_.batch_count;
      memmove(s_.batch, s_.batch + 1, s_.batch_count * sizeof(s_.batch[0]));
      if (!(pt.status_flags & proto::kScanFlagValid)) continue;
      s_.frame_len = write_console_line(reinterpret_cast<char*>(s_.frame), pt.angle_cdeg, pt.range_mm);
    }
    s_.telemetry_due = false;
    s_.faults_unsent = 0;
    return s_.frame_len > 0;
  }
  Message m;
  m.seq = s_.tx_seq;
  if (s_.faults_unsent) {
    m.type = MsgType::kFaultEvent;
    m.fault_event = proto::FaultEvent{s_.time_ms, s_.faults_unsent, s_.faults_active, s_.faults_latched};
    s_.faults_unsent = 0;
  } else if (s_.ack_count > 0) {
    m.type = MsgType::kAck;
    m.ack = s_.acks[0];
    --s_.ack_count;
    memmove(s_.acks, s_.acks + 1, s_.ack_count * sizeof(s_.acks[0]));
  } else if (batch_ready()) {
    m.type = MsgType::kScanBatch;
    m.scan_batch.count = s_.batch_count;
    memcpy(m.scan_batch.points, s_.batch, s_.batch_count * sizeof(s_.batch[0]));
    s_.batch_count = 0;
  } else if (s_.telemetry_due) {
    build_telemetry(m);
    s_.telemetry_due = false;
  } else {
    return false;
  }
  s_.frame_len = static_cast<uint8_t>(proto::encode_frame(m, s_.frame, sizeof(s_.frame)));
  ++s_.tx_seq;
  return s_.frame_len > 0;
}

size_t Controller::take_tx(uint8_t* buf, size_t n) {
  if (buf == nullptr) return 0;
  size_t done = 0;
  while (done < n) {
    if (s_.frame_pos >= s_.frame_len && !build_next_frame()) break;
    size_t k = static_cast<size_t>(s_.frame_len - s_.frame_pos);
    if (k > n - done) k = n - done;
    memcpy(buf + done, s_.frame + s_.frame_pos, k);
    s_.frame_pos = static_cast<uint8_t>(s_.frame_pos + k);
    done += k;
  }
  return done;
}

}  // namespace core
