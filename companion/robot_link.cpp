#include "companion/robot_link.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/kinematics.h"

namespace companion {

namespace {

constexpr double kPi = 3.14159265358979323846;

using core::proto::kNotAvailableI16;

// An int16 wire value times scale, NaN for the "not available" sentinel.
double scaled_or_nan(int16_t v, double scale) { return v == kNotAvailableI16 ? std::nan("") : v * scale; }

void require_finite(double x, const char* what) {
  if (!std::isfinite(x)) throw std::invalid_argument(std::string("companion::RobotCommand: ") + what + " is not finite");
}

// Gain (V per unit) → the wire's mV per unit, rounded, saturated to 0..65535.
uint16_t millivolts(double g, const char* what) {
  require_finite(g, what);
  const double v = std::round(g * 1000.0);
  return static_cast<uint16_t>(v < 0 ? 0 : (v > 65535 ? 65535 : v));
}

int16_t fixed(double x, float scale, const char* what) {
  require_finite(x, what);
  return core::proto::to_fixed_i16(static_cast<core::real>(x), scale);
}

}  // namespace

void validate(const RobotConfig& c) {
  auto bad = [](const char* field, const char* range) {
    throw std::invalid_argument(std::string("companion::RobotConfig: ") + field + " must be " + range);
  };
  if (!(std::isfinite(c.wheel_radius_m) && c.wheel_radius_m > 0)) bad("wheel_radius_m", "finite and > 0 m");
  if (!(std::isfinite(c.track_m) && c.track_m > 0)) bad("track_m", "finite and > 0 m");
  if (c.encoder_counts_per_rev < 1) bad("encoder_counts_per_rev", ">= 1");
  if (!(std::isfinite(c.adc_reference_v) && c.adc_reference_v > 0)) bad("adc_reference_v", "finite and > 0 V");
  if (c.adc_counts_per_reference < 1) bad("adc_counts_per_reference", ">= 1");
}

WheelSpeedsRadps wheel_speeds_for_twist(const RobotConfig& c, double speed_mps, double yaw_rate_radps) {
  const core::DriveGeometry g{static_cast<core::real>(c.wheel_radius_m), static_cast<core::real>(c.track_m)};
  const core::WheelSpeeds w =
      core::diff_drive_inverse(g, static_cast<core::real>(speed_mps), static_cast<core::real>(yaw_rate_radps));
  return WheelSpeedsRadps{w.left_radps, w.right_radps};
}

// --- commands

RobotCommand RobotCommand::set_mode(core::proto::Mode mode) {
  RobotCommand c;
  c.kind = Kind::kSetMode;
  c.mode = mode;
  return c;
}
RobotCommand RobotCommand::wheel_speeds(double left_radps, double right_radps) {
  RobotCommand c;
  c.kind = Kind::kWheelSpeeds;
  c.left_radps = left_radps;
  c.right_radps = right_radps;
  return c;
}
RobotCommand RobotCommand::twist(double speed_mps, double yaw_rate_radps) {
  RobotCommand c;
  c.kind = Kind::kTwist;
  c.speed_mps = speed_mps;
  c.yaw_rate_radps = yaw_rate_radps;
  return c;
}
RobotCommand RobotCommand::hold() {
  RobotCommand c;
  c.kind = Kind::kHold;
  c.mode = core::proto::Mode::kHold;
  return c;
}
RobotCommand RobotCommand::heartbeat() { return RobotCommand{}; }
RobotCommand RobotCommand::pid_gains(double kp, double ki, double kd) {
  RobotCommand c;
  c.kind = Kind::kPidGains;
  c.kp = kp;
  c.ki = ki;
  c.kd = kd;
  return c;
}
RobotCommand RobotCommand::scan(bool run, double step_period_s) {
  RobotCommand c;
  c.kind = Kind::kScan;
  c.scan_run = run;
  c.scan_step_period_s = step_period_s;
  return c;
}
RobotCommand RobotCommand::clear_faults(uint16_t mask) {
  RobotCommand c;
  c.kind = Kind::kClearFaults;
  c.fault_mask = mask;
  return c;
}

core::proto::Message to_message(const RobotCommand& c) {
  using core::proto::Mode;
  using core::proto::MsgType;
  using K = RobotCommand::Kind;
  core::proto::Message m{};
  m.seq = 0;
  switch (c.kind) {
    case K::kSetMode:
    case K::kHold:
      if (c.mode != Mode::kManual && c.mode != Mode::kAuto && c.mode != Mode::kHold)
        throw std::invalid_argument("companion::RobotCommand: mode must be MANUAL, AUTO or HOLD");
      m.type = MsgType::kSetMode;
      m.set_mode.mode = static_cast<uint8_t>(c.kind == K::kHold ? Mode::kHold : c.mode);
      break;
    case K::kWheelSpeeds:
      m.type = MsgType::kSetWheelSpeeds;
      m.set_wheel_speeds.left_crad_s = fixed(c.left_radps, 100.0f, "left_radps");
      m.set_wheel_speeds.right_crad_s = fixed(c.right_radps, 100.0f, "right_radps");
      break;
    case K::kTwist:
      m.type = MsgType::kSetTwist;
      m.set_twist.v_mm_s = fixed(c.speed_mps, 1000.0f, "speed_mps");
      m.set_twist.omega_mrad_s = fixed(c.yaw_rate_radps, 1000.0f, "yaw_rate_radps");
      break;
    case K::kHeartbeat: m.type = MsgType::kHeartbeat; break;
    case K::kPidGains:
      m.type = MsgType::kSetPidGains;
      m.set_pid_gains = core::proto::SetPidGains{millivolts(c.kp, "kp"), millivolts(c.ki, "ki"), millivolts(c.kd, "kd")};
      break;
    case K::kScan: {
      require_finite(c.scan_step_period_s, "scan_step_period_s");
      const double ms = std::round(c.scan_step_period_s * 1000.0);
      if (c.scan_step_period_s != 0 && !(ms >= 1 && ms <= core::proto::kMaxScanStepPeriodMs))
        throw std::invalid_argument("companion::RobotCommand: scan_step_period_s must be 0 (keep) or in 0.001 ... 10 s");
      m.type = MsgType::kScanControl;
      m.scan_control = core::proto::ScanControl{static_cast<uint16_t>(ms), static_cast<uint8_t>(c.scan_run ? 1 : 0)};
      break;
    }
    case K::kClearFaults:
      m.type = MsgType::kClearFaults;
      m.clear_faults.mask = c.fault_mask;
      break;
  }
  return m;
}

// --- telemetry

const char* mode_name(core::proto::Mode mode) {
  switch (mode) {
    case core::proto::Mode::kBoot: return "BOOT";
    case core::proto::Mode::kManual: return "MANUAL";
    case core::proto::Mode::kAuto: return "AUTO";
    case core::proto::Mode::kHold: return "HOLD";
  }
  return "?";
}

RobotState to_state(const core::proto::Telemetry& t, const RobotConfig& c, uint8_t seq, double t_s) {
  RobotState s{};
  s.received_s = t_s;
  s.robot_time_s = t.time_ms * 1e-3;
  s.seq = seq;
  s.mode = static_cast<core::proto::Mode>(t.mode);
  s.status = t.status;
  s.faults_active = t.faults_active;
  s.faults_latched = t.faults_latched;
  for (int i = 0; i < 2; ++i) {
    s.wheel_speed_radps[i] = t.wheel_speed_crad_s[i] * 0.01;
    s.wheel_setpoint_radps[i] = t.wheel_setpoint_crad_s[i] * 0.01;
    s.duty[i] = t.duty[i];
    s.motor_current_a[i] = scaled_or_nan(t.current_ma[i], 1e-3);
    s.encoder_counts[i] = t.encoder_counts[i];
    s.wheel_angle_rad[i] = t.encoder_counts[i] * (2.0 * kPi / c.encoder_counts_per_rev);
    s.gas_adc[i] = t.gas_adc[i];
    s.gas_v[i] = t.gas_adc[i] * c.adc_reference_v / c.adc_counts_per_reference;
  }
  s.body_speed_mps = c.wheel_radius_m * (s.wheel_speed_radps[0] + s.wheel_speed_radps[1]) / 2.0;
  s.body_yaw_rate_radps = c.wheel_radius_m * (s.wheel_speed_radps[1] - s.wheel_speed_radps[0]) / c.track_m;
  s.odom_dx_m = t.odom_dx_mm * 1e-3;
  s.odom_dy_m = t.odom_dy_mm * 1e-3;
  s.odom_dyaw_rad = t.odom_dyaw_mrad * 1e-3;
  s.gyro_z_radps = scaled_or_nan(t.gyro_z_mrad_s, 1e-3);
  bool imu = t.gyro_z_mrad_s != kNotAvailableI16;
  for (int k = 0; k < 3; ++k) {
    s.accel_mps2[k] = scaled_or_nan(t.accel_mm_s2[k], 1e-3);
    imu = imu && t.accel_mm_s2[k] != kNotAvailableI16;
  }
  s.imu_valid = imu;
  s.tilt_rad = t.tilt_mrad == 0xFFFF ? std::nan("") : t.tilt_mrad * 1e-3;
  s.geiger_counts = t.geiger_counts;
  s.temperature_c = scaled_or_nan(t.temperature_cdeg_c, 0.01);
  s.loop_period_max_s = t.loop_period_us_max * 1e-6;
  s.loop_exec_max_s = t.loop_exec_us_max * 1e-6;
  s.robot_rx = t.rx;
  s.tx_dropped = t.tx_dropped;
  s.reset_flags = t.reset_flags;
  return s;
}

ScanPoint to_scan_point(const core::proto::ScanPointWire& p) {
  ScanPoint s{};
  s.angle_rad = p.angle_cdeg * (kPi / 18000.0);
  s.valid = (p.status_flags & core::proto::kScanFlagValid) != 0;
  s.range_m = p.range_mm == 0xFFFF ? std::nan("") : p.range_mm * 1e-3;
  s.range_status = p.status_flags & core::proto::kScanStatusMask;
  s.revolution_start = (p.status_flags & core::proto::kScanFlagRevStart) != 0;
  s.aligned = (p.status_flags & core::proto::kScanFlagAligned) != 0;
  return s;
}

// --- the link

RobotLink::RobotLink(const RobotConfig& config) : config_(config) { validate(config); }

uint8_t RobotLink::encode(const RobotCommand& command, std::vector<uint8_t>& out) {
  core::proto::Message m = to_message(command);  // throws before the seq is used
  m.seq = seq_++;
  uint8_t buf[core::proto::kMaxWireBytes];
  const size_t n = core::proto::encode_frame(m, buf, sizeof buf);
  out.insert(out.end(), buf, buf + n);
  bytes_sent_ += n;
  return m.seq;
}

LinkEvent RobotLink::receive(uint8_t byte, double t_s) {
  using core::proto::DecodeStatus;
  using core::proto::MsgType;
  ++health_.bytes_received;
  core::proto::Message m;
  const DecodeStatus st = decoder_.feed(byte, m);
  const uint16_t gaps = decoder_.counters().seq_gaps;
  health_.seq_gaps += static_cast<uint16_t>(gaps - last_seq_gaps_);
  last_seq_gaps_ = gaps;
  if (st == DecodeStatus::kNone) return LinkEvent::kNone;
  if (st != DecodeStatus::kMessage) {
    ++health_.frame_errors;
    return LinkEvent::kFrameError;
  }
  ++health_.frames_ok;
  switch (m.type) {
    case MsgType::kTelemetry:
      telemetry_ = m.telemetry;
      state_ = to_state(m.telemetry, config_, m.seq, t_s);
      ++health_.telemetry_frames;
      return LinkEvent::kTelemetry;
    case MsgType::kScanBatch:
      scan_.clear();
      for (uint8_t i = 0; i < m.scan_batch.count && i < core::proto::kMaxScanBatchPoints; ++i)
        scan_.push_back(to_scan_point(m.scan_batch.points[i]));
      scan_points_ += m.scan_batch.count;
      return LinkEvent::kScanBatch;
    case MsgType::kFaultEvent:
      fault_event_ = m.fault_event;
      ++fault_events_;
      return LinkEvent::kFaultEvent;
    case MsgType::kAck:
      ack_ = m.ack;
      ++acks_;
      return LinkEvent::kAck;
    default: return LinkEvent::kOther;
  }
}

double RobotLink::telemetry_age_s(double now_s) const {
  return has_state() ? now_s - state_.received_s : std::numeric_limits<double>::infinity();
}

}  // namespace companion
