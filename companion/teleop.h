#pragma once
/// \file teleop.h
/// companion::TeleopCompanion — a person drives the robot from a keyboard over the serial link
/// (`georover teleop --port …`). The firmware's own MANUAL mode is its joystick on A0/A1; from the serial
/// line the robot is driven in AUTO with a twist sent every command_period_s, so the firmware's command
/// timeout (500 ms without a command → HOLD) is the dead man's switch: if this program, the laptop or the
/// cable dies, the robot stops by itself.
///
/// Keys (companion::KeyDecoder): ↑/w faster, ↓/x slower (or backwards), ←/a turn left (counter-clockwise,
/// REP 103), →/d turn right, s stop (zero twist, stays in AUTO), space or e EMERGENCY STOP (SetMode HOLD, no
/// twist is sent until r), r resume (AUTO, from a zero twist), c clear latched faults, q or Ctrl-C quit
/// (HOLD first).
#include <cstdint>
#include <vector>

#include "companion/companion.h"
#include "companion/robot_link.h"

namespace companion {

enum class TeleopKey : uint8_t { kNone, kFaster, kSlower, kLeft, kRight, kStop, kEStop, kResume, kClearFaults, kQuit };

const char* to_string(TeleopKey k);

/// Terminal bytes → keys: letters as themselves, the arrow keys as their ANSI sequences (ESC [ A … D, or
/// ESC O A … D in application mode), Ctrl-C (0x03, raw mode) as quit. Unknown bytes and sequences are kNone.
class KeyDecoder {
 public:
  TeleopKey feed(uint8_t byte);

 private:
  uint8_t state_ = 0;  // 0 plain, 1 after ESC, 2 after ESC [ or ESC O
};

struct TeleopParams {
  double speed_step_mps = 0.05;       ///< per ↑/↓ (m/s), in (0, max_speed_mps]
  double yaw_rate_step_radps = 0.2;   ///< per ←/→ (rad/s), in (0, max_yaw_rate_radps]
  double max_speed_mps = 0.3;         ///< |twist speed| limit (m/s), in (0, 2]
  double max_yaw_rate_radps = 1.0;    ///< |twist yaw rate| limit (rad/s), in (0, 5]
  double command_period_s = 0.1;      ///< between commands (s), in [0.02, 0.4] (under the firmware's 0.5 s timeout)
  bool send_gains = true;             ///< send the wheel-speed gains below once the robot is heard
  double kp = 2.0, ki = 10.0, kd = 0.0;
};

/// Throws std::invalid_argument naming the field when a parameter is out of range.
void validate(const TeleopParams& p);

class TeleopCompanion : public Companion {
 public:
  TeleopCompanion(const TeleopParams& params, const RobotConfig& robot);

  /// A key pressed at t_s (the run's clock).
  void key(TeleopKey k, double t_s);

  void advance(double t_s) override;
  void take_tx(std::vector<uint8_t>& out) override;
  void receive(uint8_t byte, double t_s) override;

  const RobotLink& link() const { return link_; }
  double speed_mps() const { return speed_mps_; }
  double yaw_rate_radps() const { return yaw_rate_radps_; }
  bool estopped() const { return estop_; }
  bool quitting() const { return quitting_; }
  /// Quit was pressed and the robot has been seen in HOLD (or 1 s has passed since).
  bool finished() const { return finished_; }

  /// One emergency stop: when its key was pressed, the robot's measured speed then (the mean of the last
  /// 1 s of Telemetry), and when a Telemetry first said HOLD (−1: not yet).
  struct EStop {
    double key_s;
    double speed_at_key_mps;
    double hold_seen_s;
  };
  const std::vector<EStop>& estops() const { return estops_; }
  double max_measured_speed_mps() const { return max_speed_seen_mps_; }
  uint64_t keys() const { return keys_; }

 private:
  void send(const RobotCommand& c);

  TeleopParams p_;
  RobotLink link_;
  std::vector<uint8_t> tx_;
  double speed_mps_ = 0, yaw_rate_radps_ = 0;
  bool estop_ = false, quitting_ = false, finished_ = false, gains_sent_ = false, clear_pending_ = false;
  double quit_s_ = -1, next_cmd_s_ = 0;
  std::vector<EStop> estops_;
  double max_speed_seen_mps_ = 0;
  std::vector<std::pair<double, double>> recent_speeds_;  // (t, body speed) of the last 1 s of Telemetry
  uint64_t keys_ = 0;
};

}  // namespace companion
