#pragma once
/// \file core_loop_controller.h
/// The in-process core::Controller at the firmware's loop rate (CoreLoopController), and the robot's
/// parameters as the scenario owns them (controller_params_for, core_loop_params, robot_config).
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "companion/robot_link.h"
#include "core/controller.h"
#include "core/loop_plan.h"
#include "sim/run/board.h"
#include "sim/scenario/scenario.h"
#include "sim/sensors/sensor_range.h"

namespace sim {

/// Settings of the in-process controller.
struct CoreLoopParams {
  core::ControllerParams controller;  ///< the firmware's defaults; core_loop_params() gives a scenario's robot
  double loop_period_s = 0.0025;      ///< one Controller::step per period (s), > 0 (firmware/config.h)
  double baud = 115200.0;             ///< serial bit rate (bit/s), 10 bits per byte
  size_t tx_buffer_bytes = 63;        ///< HardwareSerial's availableForWrite() when empty (64-byte ring)
  bool encoder_x4 = false;            ///< the firmware's encoder decoding (board::decoded_count)
  /// Time of the first loop (s), [0, loop_period_s): the loop's phase against the simulation's steps (the
  /// flashed firmware's phase follows from its set-up time).
  double loop_phase_s = 0.0;
};

/// core::Controller run in process at the firmware's loop rate with the firmware's board layer mirrored
/// (firmware/rover.cpp): per loop, in.now_us = the scheduled loop time; encoder counts decoded as the
/// ISRs do; Geiger pulses and the index flag since the previous loop; the received bytes (arriving at the
/// baud rate) fed before step(); on step_pulse a STEP pulse. Which loop reads the IMU (converted from its
/// 16-bit registers exactly as firmware/mpu6050.cpp does), the LM75 (0.5 °C), polls the VL53L0X shot (its
/// result once done, status as firmware/vl53l0x.h; abandoned after 100 ms), starts a shot, steps the ADC
/// (one channel, round-robin A0..A3) and calls take_tx() (up to the free room of a 64-byte TX ring that
/// drains at the baud rate) is core::plan_loop's plan, the firmware's own (core/loop_plan.h).
class CoreLoopController : public RobotController {
 public:
  /// Throws std::invalid_argument for a non-positive period or baud.
  explicit CoreLoopController(const CoreLoopParams& params = CoreLoopParams{});
  void advance(RoverBoard& board) override;
  core::BridgeOutput bridge(int side) const override;
  const core::Controller& controller() const { return ctrl_; }
  uint64_t loops() const { return loops_; }
  const CoreLoopParams& params() const { return p_; }

 private:
  void loop_once(RoverBoard& board, double t_s);
  void read_imu(const BoardFrame& f);
  void read_temperature(const BoardFrame& f);
  CoreLoopParams p_;
  core::Controller ctrl_;
  core::ControllerInputs in_;
  double next_loop_s_ = 0;
  uint64_t loops_ = 0;
  double byte_s_;
  // Downlink bytes on the wire: arrival time, byte.
  std::deque<std::pair<double, uint8_t>> rx_;
  double rx_line_free_s_ = 0;
  // Uplink: bytes in the TX ring with the time each finishes on the wire.
  std::deque<std::pair<double, uint8_t>> tx_;
  double tx_line_free_s_ = 0;
  // Board-layer state.
  std::deque<double> pulses_;  // Geiger falling edges not yet counted (s)
  uint16_t adc_[4] = {512, 512, 512, 512};
  uint16_t adc_sample_ = 512;  // the conversion in flight
  int adc_channel_ = 0;        // its channel
  core::LoopPlanState plan_;
  double range_start_s_ = 0, range_done_s_ = 0;
  RangeReading range_;
  bool index_pending_ = false;
};

/// The robot's parameters, owned by the scenario: its robot and drivetrain, encoder and scanner give the
/// in-process controller's geometry and conversions (core_loop_params), the companion's link constants
/// (robot_config), and for HIL what the flashed parameters must equal (hil/flashed_params.h).
///
/// The core::ControllerParams of the scenario's robot: the firmware's defaults with geometry = (robot.
/// wheel_radius_m, robot.track_m); encoder_counts_per_rev = the encoder's quadrature edges per wheel turn
/// after the firmware's decoding (x2: half of sensors.encoder.counts_per_rev; x4: all); scan.angle_step_rad
/// from the scanner's steps per revolution; the bridge current limit's motor constants from the drivetrain
/// (R, Ke·G at the wheel, two motors per bridge). Throws std::invalid_argument with
/// controller_param_errors()' first line when the scenario's robot cannot be expressed.
core::ControllerParams controller_params_for(const Scenario& scenario, bool encoder_x4 = false);

/// Why the scenario's robot cannot be given to the controller, one sentence each naming the key and its
/// value (empty when it can): an encoder whose edges per turn the firmware's x2 decoding cannot divide
/// (odd) or whose counts do not fit the controller's 16-bit count per turn.
std::vector<std::string> controller_param_errors(const Scenario& scenario, bool encoder_x4 = false);

/// The in-process controller's settings for a scenario: controller_params_for() and the scenario's
/// [controller] loop period and baud rate. Throws as controller_params_for.
CoreLoopParams core_loop_params(const Scenario& scenario);

/// The companion link's constants for a scenario's robot: its wheel radius and track, the controller's
/// encoder counts per wheel turn (as controller_params_for, x2), and the Uno's ADC (board::kAdcRefMv,
/// simavr's 1023 counts at the reference).
companion::RobotConfig robot_config(const Scenario& scenario);

}  // namespace sim
