#pragma once
/// \file operator_gate.h
/// companion::OperatorGate — a person's hand between an autonomous companion (navigate, mission) and the
/// robot, as a ground station gives it: it stands where the companion stands (a Companion to the run) and
/// passes the inner companion's bytes through, unless the operator says otherwise:
///  - kAutonomy: everything passes (the inner companion drives);
///  - kEStop: SetMode HOLD goes out at once and again every command_period_s while the robot is not in HOLD;
///    the inner companion's motion frames (SetTwist, SetWheelSpeeds, SetMode AUTO/MANUAL) are dropped; the
///    others (gains, scan control, heartbeats, fault clearing) still pass. Nothing moves until the operator
///    resumes;
///  - kManual: the operator's joystick drives: the inner companion's motion frames are dropped and the
///    operator's twist goes out every command_period_s (in the firmware's AUTO: its own MANUAL is the
///    joystick on its pins); a twist older than joystick_timeout_s becomes zero (a dead man's switch in the
///    page, as the firmware's command timeout is one on the line).
/// The robot's bytes reach both the inner companion and the gate (which follows the robot's mode). The
/// sensor board's channel passes untouched. Frames the inner companion writes are split with the robot's own
/// command decoder; the gate's frames carry their own sequence numbers (the robot counts the interleaving as
/// sequence gaps, never as errors).
#include <cstdint>
#include <string>
#include <vector>

#include "companion/companion.h"
#include "companion/robot_link.h"
#include "core/protocol.h"

namespace companion {

enum class OperatorMode : uint8_t { kAutonomy, kEStop, kManual };
const char* to_string(OperatorMode m);

struct OperatorGateParams {
  double command_period_s = 0.1;     ///< the gate's own commands (s), in [0.02, 0.4]
  double joystick_timeout_s = 0.5;   ///< a joystick twist older than this is zero (s), in [0.1, 5]
  double max_speed_mps = 0.4;        ///< |operator twist speed| limit (m/s), in (0, 2]
  double max_yaw_rate_radps = 1.5;   ///< |operator twist yaw rate| limit (rad/s), in (0, 5]
};

/// Throws std::invalid_argument naming the field when a parameter is out of range.
void validate(const OperatorGateParams& p);

class OperatorGate : public Companion {
 public:
  OperatorGate(Companion& inner, const OperatorGateParams& params, const RobotConfig& robot);

  /// The operator's requests (t_s: the run's clock). set_mode(kEStop) sends HOLD at once.
  void set_mode(OperatorMode m, double t_s);
  /// The joystick's twist (clamped to the limits); used in kManual.
  void set_twist(double speed_mps, double yaw_rate_radps, double t_s);

  OperatorMode mode() const { return mode_; }
  /// When the last e-stop was asked for and when the robot's Telemetry first said HOLD after it (−1: never).
  double estop_s() const { return estop_s_; }
  double estop_hold_seen_s() const { return hold_seen_s_; }
  const RobotLink& link() const { return link_; }
  uint64_t frames_dropped() const { return dropped_; }

  void advance(double t_s) override;
  void take_tx(std::vector<uint8_t>& out) override;
  void receive(uint8_t byte, double t_s) override;
  void receive_board(uint8_t byte, double t_s) override { inner_.receive_board(byte, t_s); }
  void take_board_tx(std::vector<uint8_t>& out) override { inner_.take_board_tx(out); }

 private:
  void send(const RobotCommand& c) { link_.encode(c, own_); }
  bool passes(const core::proto::Message& m) const;

  Companion& inner_;
  OperatorGateParams p_;
  RobotLink link_;  // the gate's view of the robot and its encoder
  core::proto::CommandDecoder split_;
  std::vector<uint8_t> inner_tx_, frame_, own_, out_;
  OperatorMode mode_ = OperatorMode::kAutonomy;
  double next_cmd_s_ = 0, twist_s_ = -1e9, estop_s_ = -1, hold_seen_s_ = -1;
  double v_mps_ = 0, w_radps_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace companion
