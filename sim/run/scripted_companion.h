#pragma once
/// \file scripted_companion.h
/// The companion of a controller-in-the-loop run scripted by the scenario's [[drive]]: one implementation
/// of companion::Companion, built on companion::RobotLink (it sees the robot only through the link's
/// bytes), and the schedule of the drive's segments it shares with the simulation.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "companion/companion.h"
#include "companion/board_link.h"
#include "companion/robot_link.h"
#include "sim/scenario/scenario.h"

namespace sim {

/// Which [[drive]] segment is in force: the first from t = 0 until its duration has passed; at each
/// advance whose time reaches the current segment's end the next one begins (at most one per advance), and
/// its end counts from that time. After the last segment: none (null).
class DriveSchedule {
 public:
  /// `drive` is not owned and must outlive the schedule.
  explicit DriveSchedule(const std::vector<DriveSegment>* drive);
  /// Advances to t_s; true when another segment (or the end of the script) began.
  bool advance(double t_s);
  /// The segment in force, null after the script.
  const DriveSegment* segment() const { return index_ < drive_->size() ? &(*drive_)[index_] : nullptr; }
  size_t index() const { return index_; }

 private:
  void begin(double t_s);
  const std::vector<DriveSegment>* drive_;
  size_t index_ = 0;
  double end_s_ = 0;
};

/// The scripted companion. For the current segment it wants a mode — AUTO for wheel speeds and twist,
/// HOLD for a hold segment and after the script, MANUAL for a joystick segment — and sends, through its
/// RobotLink: SetMode when the robot's telemetry shows another mode (at once on a change, else every
/// mode_retry_s); SetPidGains (if configured) until it is acknowledged; ScanControl(run) while the
/// scanner should run and telemetry says it does not; in AUTO the segment's SetWheelSpeeds or SetTwist at
/// each segment start and every command_period_s (they keep the link alive); otherwise a Heartbeat every
/// command_period_s.
class ScriptedCompanion : public companion::Companion {
 public:
  struct Params {
    double command_period_s = 0.1;  ///< setpoint / heartbeat period (s), > 0 (10 Hz, ≥ the 5 Hz needed)
    double mode_retry_s = 0.25;     ///< SetMode / ScanControl repeat period while not in effect (s), > 0
    bool scan = true;               ///< keep the range scan running
    uint16_t scan_step_period_ms = 20;  ///< ScanControl step period (ms), 1..10000
    /// Wheel-speed PID gains to send with SetPidGains until acknowledged (V/(rad/s), V/rad, V·s/rad);
    /// not sent when send_gains is false.
    bool send_gains = false;
    double kp = 0.5, ki = 0.1, kd = 0.05;
  };
  /// `robot` gives the link's conversions (the twist's wheel speeds); `drive` is the script advance()
  /// follows (tick() takes the segment from its caller instead). Throws std::invalid_argument for
  /// non-positive periods, a scan period outside 1..10000 ms or an invalid robot.
  ScriptedCompanion(const Params& params, const companion::RobotConfig& robot, std::vector<DriveSegment> drive = {});

  // companion::Companion: advance() runs tick() with the script's segment at t_s.
  void advance(double t_s) override;
  void take_tx(std::vector<uint8_t>& out) override;
  void receive(uint8_t byte, double t_s) override;
  /// The sensor board's bytes: decoded for its link health; the companion sends it a motion hint with every
  /// robot telemetry (the board's seismic trigger only arms while the rover stands).
  void receive_board(uint8_t byte, double t_s) override { board_.receive(byte, t_s); }
  void take_board_tx(std::vector<uint8_t>& out) override { board_.take_tx(out); }
  const companion::BoardLink& board() const { return board_; }

  /// Advances to t_s with the drive segment in force (null = after the script: hold) and appends the
  /// bytes to send now to `out`.
  void tick(double t_s, const DriveSegment* segment, std::vector<uint8_t>& out);
  /// One byte received from the robot at the time of the last tick.
  void receive(uint8_t byte) { receive(byte, now_s_); }

  /// A dead companion: while silent it sends nothing at all (not even heartbeats).
  void set_silent(bool silent) { silent_ = silent; }
  bool silent() const { return silent_; }
  /// Raw bytes (e.g. line noise) sent before anything else at the next tick.
  void inject(const std::vector<uint8_t>& bytes);

  /// The link: the robot's state in SI units and the link's health.
  const companion::RobotLink& link() const { return link_; }
  /// The last Telemetry received (valid once telemetry_frames() > 0).
  const core::proto::Telemetry& telemetry() const { return link_.telemetry(); }
  /// When it was received (s), −1 before the first.
  double telemetry_time_s() const { return link_.has_state() ? link_.state().received_s : -1.0; }
  uint64_t telemetry_frames() const { return link_.health().telemetry_frames; }
  uint64_t frames_received() const { return link_.health().frames_ok; }  ///< all good frames
  uint64_t acks_refused() const { return acks_refused_; }
  bool gains_acked() const { return gains_acked_; }  ///< the robot acknowledged SetPidGains
  uint64_t fault_events() const { return link_.fault_events(); }
  uint64_t scan_points() const { return link_.scan_points(); }
  /// Frames the link rejected (truncated, CRC, oversized, unknown type, bad version or length); not
  /// wrapping. Sequence gaps are not errors and are counted in seq_gaps().
  uint64_t frame_errors() const { return link_.health().frame_errors; }
  uint64_t seq_gaps() const { return link_.health().seq_gaps; }
  uint64_t bytes_sent() const { return bytes_sent_; }
  uint64_t bytes_received() const { return link_.health().bytes_received; }
  /// The setpoints (rad/s) the companion is commanding now (0 when it wants MANUAL or hold).
  double setpoint_radps(int side) const { return side == 0 ? setpoint_[0] : setpoint_[1]; }
  core::proto::Mode wanted_mode() const { return want_; }

 private:
  void send(const companion::RobotCommand& c, std::vector<uint8_t>& out);
  Params p_;
  companion::RobotLink link_;
  companion::BoardLink board_;
  std::vector<DriveSegment> drive_;
  DriveSchedule schedule_;
  std::vector<uint8_t> pending_;  // bytes of advance() not yet taken
  uint64_t acks_refused_ = 0, bytes_sent_ = 0;
  bool silent_ = false;
  std::vector<uint8_t> inject_;
  const DriveSegment* segment_ = nullptr;
  bool started_ = false;
  core::proto::Mode want_ = core::proto::Mode::kAuto;
  double last_mode_request_s_ = -1e300, last_scan_request_s_ = -1e300, last_command_s_ = -1e300;
  double last_gains_request_s_ = -1e300;
  bool gains_acked_ = false;
  double now_s_ = 0;
  double setpoint_[2] = {0, 0};
};

}  // namespace sim
