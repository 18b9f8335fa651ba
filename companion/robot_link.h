#pragma once
/// \file robot_link.h
/// companion::RobotLink — the companion computer's end of the serial link to the robot: bytes in → frames →
/// a RobotState in SI units, and RobotCommands in SI units → frames → bytes. It knows the robot only
/// through the wire contract (core/protocol.h) and the RobotConfig it is given, never through the
/// simulator or the HIL bridge, so the same code talks to the in-process controller, the .elf inside
/// simavr and a real Uno on a serial port.
///
/// Time comes from the caller (the time each byte was fully received, the time of "now" for an age);
/// nothing here reads a clock. Not thread-safe.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/protocol.h"

namespace companion {

/// The robot's constants the conversions need. No defaults: they come from the robot being driven (a
/// scenario's robot and sensors, or the parameters flashed on the board).
struct RobotConfig {
  double wheel_radius_m;              ///< effective wheel radius R (m), > 0
  double track_m;                     ///< left-right wheel distance C (m), > 0
  uint32_t encoder_counts_per_rev;    ///< encoder counts the robot reports per wheel revolution (-), ≥ 1
  double adc_reference_v;             ///< ADC reference voltage (V), > 0
  /// ADC count of an input at the reference (-), ≥ 1: V = counts · adc_reference_v / this. 1024 is the
  /// ATmega328P datasheet's transfer function, 1023 simavr 1.6's.
  uint32_t adc_counts_per_reference;
};

/// Throws std::invalid_argument naming the first field out of range (non-finite, or outside the range
/// in its comment).
void validate(const RobotConfig& config);

/// Wheel speeds (rad/s) of the left and right side, + = forward.
struct WheelSpeedsRadps {
  double left_radps;
  double right_radps;
};

/// The wheel speeds for a body twist (v forward in m/s, yaw rate in rad/s, + = counter-clockwise) with the
/// robot's geometry — the robot's own conversion of SetTwist (core::diff_drive_inverse, single precision).
WheelSpeedsRadps wheel_speeds_for_twist(const RobotConfig& config, double speed_mps, double yaw_rate_radps);

/// One scan point in SI units.
struct ScanPoint {
  double angle_rad;      ///< scanner angle from the index, in the stepper's direction (rad), 0 … 2π
  double range_m;        ///< range (m); NaN for an invalid point
  uint8_t range_status;  ///< VL53L0X RangeStatus (15 = no reading: the sensor timed out)
  bool valid;            ///< a valid point
  bool revolution_start; ///< first point of a revolution
  bool aligned;          ///< the angle is referenced to the index magnet
};

/// The robot as its last Telemetry describes it, in SI units. "Not available" values (an invalid IMU, an
/// unmeasured current, an invalid temperature) are NaN. Index 0 = left side, 1 = right side.
struct RobotState {
  double received_s;                ///< caller's time at which the Telemetry's last byte arrived (s)
  double robot_time_s;              ///< the robot's uptime (s), wraps after 49.7 days
  uint8_t seq;                      ///< the frame's sequence number
  core::proto::Mode mode;           ///< operating mode
  uint8_t status;                   ///< core::proto::StatusBit flags
  uint16_t faults_active;           ///< core::proto::FaultBit conditions present now
  uint16_t faults_latched;          ///< core::proto::FaultBit faults latched since last cleared
  double wheel_speed_radps[2];      ///< measured wheel speed (rad/s), + = forward
  double wheel_setpoint_radps[2];   ///< wheel-speed setpoint in closed-loop modes (rad/s), else 0
  int16_t duty[2];                  ///< applied signed bridge command (−255 … 255)
  double motor_current_a[2];        ///< motor current (A); NaN when not measured
  int32_t encoder_counts[2];        ///< cumulative encoder counts as read (-)
  double wheel_angle_rad[2];        ///< encoder_counts · 2π / encoder_counts_per_rev (rad)
  double body_speed_mps;            ///< forward speed from the wheel speeds, R (ωL + ωR) / 2 (m/s)
  double body_yaw_rate_radps;       ///< yaw rate from the wheel speeds, R (ωR − ωL) / C (rad/s)
  double odom_dx_m;                 ///< pose increment since the previous Telemetry, x in the previous body frame (m)
  double odom_dy_m;                 ///< the same, y (m)
  double odom_dyaw_rad;             ///< yaw increment (rad), + = counter-clockwise
  bool imu_valid;                   ///< the IMU values below are valid
  double gyro_z_radps;              ///< IMU yaw rate (rad/s); NaN when invalid
  double accel_mps2[3];             ///< IMU specific force, body x, y, z (m/s²); NaN when invalid
  double tilt_rad;                  ///< inclination from vertical (rad); NaN when unknown
  uint16_t gas_adc[2];              ///< gas sensor ADC counts (e.g. MQ-4 methane, MQ-7 CO) (-)
  double gas_v[2];                  ///< the same as a voltage at the ADC pin (V)
  uint32_t geiger_counts;           ///< cumulative Geiger pulses (-), wrapping
  double temperature_c;             ///< temperature (°C); NaN when invalid
  double loop_period_max_s;         ///< longest interval between controller steps since the previous Telemetry (s)
  double loop_exec_max_s;           ///< longest loop body the robot measured since the previous Telemetry (s)
  core::proto::DecoderCounters robot_rx;  ///< the robot's command-decoder counters (wrapping)
  uint16_t tx_dropped;              ///< messages or scan points the robot could not send (wrapping)
  uint8_t reset_flags;              ///< core::proto::ResetFlag bits: why the robot's MCU last started
};

/// The state of the link as this end sees it. Counters never wrap.
struct LinkHealth {
  uint64_t bytes_received = 0;
  uint64_t frames_ok = 0;            ///< good frames of any type
  /// Frames rejected by the decoder (truncated, CRC, oversized, unknown type, bad version, bad length),
  /// each dropped; sequence gaps are not errors and are counted in seq_gaps.
  uint64_t frame_errors = 0;
  uint64_t seq_gaps = 0;             ///< good frames whose seq was not the previous good frame's + 1
  uint64_t telemetry_frames = 0;
};

/// A companion-side command in SI units; build one with the named constructors.
struct RobotCommand {
  enum class Kind : uint8_t { kSetMode, kWheelSpeeds, kTwist, kHold, kHeartbeat, kPidGains, kScan, kClearFaults };
  Kind kind = Kind::kHeartbeat;
  core::proto::Mode mode = core::proto::Mode::kHold;  ///< kSetMode: kManual, kAuto or kHold
  double left_radps = 0, right_radps = 0;            ///< kWheelSpeeds (rad/s), + = forward
  double speed_mps = 0, yaw_rate_radps = 0;          ///< kTwist (m/s, rad/s)
  double kp = 0, ki = 0, kd = 0;                     ///< kPidGains: V/(rad/s), V/rad, V·s/rad
  bool scan_run = false;                             ///< kScan: start (true) or stop
  double scan_step_period_s = 0;                     ///< kScan: time between steps (s), 0 = keep the robot's
  uint16_t fault_mask = 0;                           ///< kClearFaults: core::proto::FaultBit bits

  static RobotCommand set_mode(core::proto::Mode mode);
  static RobotCommand wheel_speeds(double left_radps, double right_radps);
  static RobotCommand twist(double speed_mps, double yaw_rate_radps);
  /// SetMode(HOLD): the robot brakes and holds its position.
  static RobotCommand hold();
  static RobotCommand heartbeat();
  static RobotCommand pid_gains(double kp, double ki, double kd);
  static RobotCommand scan(bool run, double step_period_s = 0);
  static RobotCommand clear_faults(uint16_t mask);
};

/// The wire message for a command (seq 0). Speeds are rounded to the wire's unit (0.01 rad/s, mm/s,
/// mrad/s) and saturate at its ±32767; gains round to mV units and saturate to 0 … 65.535. Throws
/// std::invalid_argument for a non-finite value, a mode that cannot be requested (BOOT or unknown), or a
/// scan period that is neither 0 nor in 0.001 … 10 s.
core::proto::Message to_message(const RobotCommand& command);

/// "BOOT", "MANUAL", "AUTO", "HOLD" ("?" for any other value).
const char* mode_name(core::proto::Mode mode);

/// The robot's Telemetry in SI units (received_s = t_s).
RobotState to_state(const core::proto::Telemetry& telemetry, const RobotConfig& config, uint8_t seq, double t_s);

/// A scan point in SI units.
ScanPoint to_scan_point(const core::proto::ScanPointWire& point);

/// What one received byte completed.
enum class LinkEvent : uint8_t {
  kNone,        ///< no frame ended
  kTelemetry,   ///< state() is new
  kScanBatch,   ///< last_scan() holds the batch's points
  kFaultEvent,  ///< last_fault_event() is new
  kAck,         ///< last_ack() is new
  kOther,       ///< another good frame (e.g. a command echoed on a loopback)
  kFrameError,  ///< a malformed frame was dropped (counted in health().frame_errors)
};

/// Both directions of the link.
class RobotLink {
 public:
  /// Throws std::invalid_argument for an invalid config (see validate).
  explicit RobotLink(const RobotConfig& config);
  RobotLink(const RobotLink&) = delete;
  RobotLink& operator=(const RobotLink&) = delete;

  const RobotConfig& config() const { return config_; }

  // --- down: commands → bytes
  /// Encodes command as one frame with the next sequence number and appends its bytes to out (see
  /// to_message for the rounding and what throws; nothing is appended then). Returns the frame's seq.
  uint8_t encode(const RobotCommand& command, std::vector<uint8_t>& out);
  uint64_t bytes_sent() const { return bytes_sent_; }

  // --- up: bytes → state
  /// One byte from the robot, fully received at t_s (s, the caller's clock).
  LinkEvent receive(uint8_t byte, double t_s);

  /// True once a Telemetry has been received; state() and telemetry() are valid from then on.
  bool has_state() const { return health_.telemetry_frames > 0; }
  const RobotState& state() const { return state_; }
  /// The last Telemetry as it came over the wire.
  const core::proto::Telemetry& telemetry() const { return telemetry_; }
  /// Time since the last Telemetry arrived, now_s − state().received_s (s); +∞ before the first.
  double telemetry_age_s(double now_s) const;
  const LinkHealth& health() const { return health_; }
  /// The decoder's counters by class (wrapping uint16).
  const core::proto::DecoderCounters& decoder_counters() const { return decoder_.counters(); }

  /// The points of the last ScanBatch (valid after kScanBatch).
  const std::vector<ScanPoint>& last_scan() const { return scan_; }
  uint64_t scan_points() const { return scan_points_; }
  const core::proto::FaultEvent& last_fault_event() const { return fault_event_; }
  uint64_t fault_events() const { return fault_events_; }
  const core::proto::Ack& last_ack() const { return ack_; }
  uint64_t acks() const { return acks_; }

 private:
  RobotConfig config_;
  core::proto::HostDecoder decoder_;
  uint8_t seq_ = 0;
  uint64_t bytes_sent_ = 0;
  uint16_t last_seq_gaps_ = 0;
  LinkHealth health_;
  RobotState state_{};
  core::proto::Telemetry telemetry_{};
  std::vector<ScanPoint> scan_;
  uint64_t scan_points_ = 0;
  core::proto::FaultEvent fault_event_{};
  uint64_t fault_events_ = 0;
  core::proto::Ack ack_{};
  uint64_t acks_ = 0;
};

}  // namespace companion
