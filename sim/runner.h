#pragma once
/// \file runner.h
/// Runs a scenario: the fixed pipeline of one physics step — command (scripted drive → wheel-speed loop)
/// → actuate and integrate (vehicle) → contacts with obstacles → sense (every sensor, from the world's
/// truth) — and hands log records to an observer at the scenario's log rate.
#include <array>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "companion/board_link.h"
#include "companion/companion.h"
#include "companion/robot_link.h"
#include "core/controller.h"
#include "core/loop_plan.h"
#include "core/protocol.h"
#include "sim/scenario.h"
#include "sim/scripted_companion.h"
#include "sim/sensor_board.h"
#include "sim/sensor_vibration.h"

namespace sim {

/// One row of the simulation log: truth and sensor readings at one instant. Column names and order
/// are sample_columns(); units are in the names.
struct SimSample {
  double values[96];
  int count;
};

/// Names of the log columns, in order (units in the names).
const std::vector<std::string>& sample_columns();

/// One completed scanner loop: the §4.13 sketch's reading and where it lands in the world.
struct ScanRecord {
  double t_s;
  double beam_yaw_B_rad;  ///< where the beam pointed, in the body frame (rad)
  double range_m;         ///< reported distance (m); max range for status 4
  int status;             ///< VL53L0X RangeStatus (0 valid, 4 phase fail / out of range)
  bool valid;             ///< a target was measured
  double hit_x_m, hit_y_m;  ///< world position of the return (m) (beam end for no return)
  bool index;             ///< the index magnet passed during this loop
};

/// Something that happened: a collision started, the robot tipped over, a sensor fault began.
struct EventRecord {
  double t_s;
  std::string kind;    ///< "collision", "tip_over", "slide", "fault", "segment"
  std::string detail;  ///< human-readable
};

/// Receives the run's records. Default implementations ignore them.
class SimObserver {
 public:
  virtual ~SimObserver() = default;
  virtual void on_sample(const SimSample& /*sample*/) {}
  virtual void on_scan(const ScanRecord& /*scan*/) {}
  virtual void on_event(const EventRecord& /*event*/) {}
};

/// What a run reports at the end.
struct RunSummary {
  double sim_time_s = 0, wall_s = 0;
  uint64_t steps = 0;
  double final_x_m = 0, final_y_m = 0, final_yaw_rad = 0;
  double distance_m = 0;          ///< path length of the chassis centre (m)
  double max_tilt_deg = 0;        ///< largest tilt of the body from vertical (deg)
  double min_stability_margin_nm = 0;
  bool tipped_over = false;
  double tip_over_time_s = -1;
  int collisions = 0;             ///< contacts with obstacles that started
  double max_methane_ppm = 0, max_co_ppm = 0, max_h2s_ppm = 0, min_oxygen_vol_pct = 100;
  double max_dose_rate_usv_h = 0, max_temperature_c = -300;
  uint64_t geiger_pulses = 0;
  uint64_t scan_points = 0;
  uint64_t seismic_triggers = 0;
  double final_soc = 1, energy_wh = 0;
  /// The H-bridge drivers (sim/bridge_driver.h): largest |output current| of the left (0) and right (1)
  /// driver at the end of a step (A), hottest junction (°C), thermal shutdowns (both drivers), and the
  /// time (s, summed over both drivers) spent shut down and limiting the current.
  std::array<double, 2> driver_peak_current_a{{0.0, 0.0}};
  double driver_peak_junction_c = -300;
  uint64_t driver_thermal_shutdowns = 0;
  double driver_shutdown_s = 0, driver_current_limit_s = 0;
  /// The sensor board's link as the companion's end decoded it (controller-in-the-loop runs with
  /// [sensor_board] enabled; all 0 otherwise): telemetry frames, probe results, acks, malformed frames
  /// dropped (every class), sequence gaps, and the board's confirmed seismic triggers.
  uint64_t board_telemetry = 0, board_probe_results = 0, board_acks = 0, board_frame_errors = 0, board_seq_gaps = 0;
  uint64_t board_seismic_triggers = 0;
  /// Bytes the serial line corrupted (both ways; [controller] byte_error_rate).
  uint64_t link_bytes_corrupted = 0;
  /// The run ended before its duration because RunOptions::stop_requested returned true; the other
  /// fields cover the steps that ran.
  bool stopped_early = false;
};

/// Options of one run.
struct RunOptions {
  double duration_s = -1;  ///< < 0: the scenario's duration
  bool override_seed = false;
  uint64_t seed = 0;
  /// Called about every 1 % of the run with (sim time, duration) — for a progress bar.
  std::function<void(double, double)> progress;
  /// Called after every physics step (e.g. to watch a controller-in-the-loop's telemetry).
  std::function<void()> on_step;
  /// Asked after every physics step: true ends the run at that step boundary (RunSummary::stopped_early),
  /// e.g. when the user pressed Ctrl-C. Empty: the run always goes to its duration.
  std::function<bool()> stop_requested;
};

// ---------------------------------------------------------------------------------------------------
// Controller in the loop: the wiring of the Uno, the companion, and the in-process core::Controller.
//
// In a controller-in-the-loop run each physics step [t0, t0 + dt) goes: the companion (a
// companion::Companion) is advanced to t0 and its bytes go on the line at t0; the controller runs over the
// step against the board (its loops read the sensors' pins and buses and the received bytes; what it sends
// reaches the companion with the times the bytes were received); the bridge outputs at t0 + dt become
// motor voltages, the vehicle steps, the sensors sample at t0 + dt. Event streams sampled at t0 (encoder
// edges, Geiger pulses) are the ones of
// the previous step replayed over this one: a fixed one-step (1 ms) delay, the same for every controller.
// ---------------------------------------------------------------------------------------------------

/// Board-level conversions shared by the in-process controller and the simavr bridge, so both see the
/// same numbers.
namespace board {
constexpr uint32_t kAdcRefMv = 5000;  ///< AVCC = AREF of the Uno (mV)
/// The ADC count of an input at the reference in simavr 1.6's transfer function (the datasheet's is 1024).
constexpr uint32_t kAdcCountsAtRef = 1023;
/// ADC count for an input of mv millivolts: mv·1023/5000, truncated, at most 1023 — the transfer function of
/// simavr 1.6's ADC, which the HIL firmware sees (the real ATmega328P's is mv·1024/5000, 0.1 % apart).
uint16_t adc_counts(uint32_t mv);
/// The smallest millivolt value whose adc_counts() is `counts` (counts ≤ 1023).
uint32_t adc_mv_for_counts(uint16_t counts);
/// Stick position −1..1 → the ADC count the paper's joystick gives: round(511.5 + 511.5·x) clipped to
/// 0..1023 (0 → 512 = centred, 1 → 1023, −1 → 0). NaN gives 512.
uint16_t joystick_counts(double position);
/// Analog voltage (V) → millivolts on a pin: rounded, clipped to 0..5000; NaN gives 0.
uint32_t volts_to_mv(double v);
/// Time (s) of edge k (1..n) of n encoder edges replayed evenly over the step [t0, t0 + dt):
/// t0 + dt·(k − ½)/n.
double edge_time(double t0_s, double dt_s, int64_t n, int64_t k);
/// The LM75 temperature register for t (°C): floor(2t) (clipped to −110..250, i.e. −55..125 °C) << 7,
/// MSB = whole degrees; NaN gives 0.
uint16_t lm75_register(double temperature_c);
/// What firmware/lm75.h decodes from it (°C, float as on the Uno): (int16)reg / 256.
float lm75_celsius(uint16_t reg);
/// The MPU-6050 register for a specific force (m/s²) at ±2 g, and back as firmware/mpu6050.cpp converts it
/// (float, g / 16384 m/s² per LSB).
int16_t mpu_accel_raw(double accel_mps2);
float mpu_accel_mps2(int16_t raw);
/// The register for a rate (rad/s) at ±250 °/s, and back as the firmware converts it (π/180/131 per LSB).
int16_t mpu_gyro_raw(double rate_radps);
float mpu_gyro_radps(int16_t raw);
/// The count the firmware's encoder ISR holds for a quadrature position q (sim::WheelEncoder counts, all
/// edges of both channels; levels sim::quadrature_levels(q)). firmware/encoders.h decodes x2: it counts
/// both edges of A only, i.e. floor((q + 1) / 2). x4 = true: every edge, q.
int64_t decoded_count(int64_t quadrature_count, bool x4 = false);
/// The core RangeStatus the firmware derives (firmware/vl53l0x.h vl53l0x_range_status): 0 when the sensor
/// model's status is valid and the range is below the no-target code 8190 mm, else 4.
uint8_t firmware_range_status(RangeStatus status, uint16_t range_mm);
}  // namespace board

/// What the Uno's pins and buses present during one physics step [t0_s, t0_s + dt_s).
struct BoardFrame {
  double t0_s = 0.0;
  double dt_s = 0.0;
  /// Quadrature position of the left (0) and right (1) encoder at t0 − dt and at t0: during the step the
  /// position moves from `from` to `to` with its edges at board::edge_time(). A side's encoder is the
  /// mean of its two wheels' sim::WheelEncoder counts (floor), as the host speed loop measures a side.
  int64_t encoder_from[2] = {0, 0};
  int64_t encoder_to[2] = {0, 0};
  /// The IMU's latest sample (body frame): specific force (m/s²), rate (rad/s), die temperature (°C).
  std::array<double, 3> accel_mps2{{0.0, 0.0, core::kStandardGravity_mps2}};
  std::array<double, 3> gyro_radps{{0.0, 0.0, 0.0}};
  double imu_temperature_c = 25.0;
  bool imu_valid = false;  ///< false: the IMU does not answer (dropout)
  double temperature_c = 20.0;  ///< the temperature probe's reading (°C), which the LM75 converts
  bool temperature_valid = false;
  /// Pin voltages (mV) of A0 throttle, A1 steer, A2 MQ-4 methane, A3 MQ-7 CO.
  uint32_t adc_mv[4] = {0, 0, 0, 0};
  /// Geiger pulse times (s) in [t0, t0 + dt): the previous step's pulses, one step later.
  std::vector<double> geiger_pulses_s;
  double bus_voltage_v = 12.0;  ///< the motor supply (V)

  /// The quadrature position of side (0/1) at time t (s): `from` plus the edges with edge_time ≤ t.
  int64_t encoder_at(int side, double t_s) const;
};

/// The rover hardware a controller drives during a step, besides the pins of the frame: the scanner
/// (stepper + VL53L0X) and the serial line to the companion. Implemented by the Simulation.
class RoverBoard {
 public:
  virtual ~RoverBoard() = default;
  /// The pins and buses of the current step.
  virtual const BoardFrame& frame() const = 0;
  /// One STEP pulse at t_s (DIR level dir_cw: HIGH = clockwise). True when the index magnet passes (the
  /// Hall switch pulls D8 low).
  virtual bool step_pulse(double t_s, bool dir_cw) = 0;
  /// One VL53L0X single-shot measurement started at t_s along the beam; completes at t_s + budget.
  /// result.valid = false: no result ever comes (sensor dropout).
  virtual RangeReading measure_range(double t_s) = 0;
  virtual double range_budget_s() const = 0;
  /// The next byte the companion has put on the line with send time ≤ until_s; false if none.
  virtual bool take_downlink(double until_s, uint8_t* byte, double* sent_s) = 0;
  /// A byte from the robot, fully received by the companion at t_s.
  virtual void uplink(uint8_t byte, double t_s) = 0;
};

/// The low-level controller in the loop: the in-process core::Controller (CoreLoopController), or the
/// firmware .elf in simavr (hil::HilController).
class RobotController {
 public:
  virtual ~RobotController() = default;
  /// Runs the controller over the board's current step [t0, t0 + dt).
  virtual void advance(RoverBoard& board) = 0;
  /// The bridge inputs (pin duties) at the end of the step: side 0 = left, 1 = right.
  virtual core::BridgeOutput bridge(int side) const = 0;
};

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

/// The simulation of one scenario. Owns the vehicle, sensors and controller state.
class Simulation {
 public:
  /// Builds everything from the scenario (which must outlive the simulation). With scenario.controller.loop
  /// = kCore the wheels are driven by an in-process CoreLoopController (core_loop_params) commanded by a
  /// ScriptedCompanion of the scenario's [[drive]]. Throws std::invalid_argument for parameters a model
  /// rejects.
  Simulation(const Scenario& scenario, uint64_t seed);
  /// As above, but the wheels are driven by `controller` (not owned; it must outlive the simulation),
  /// whatever scenario.controller.loop says, and commanded by `companion` (not owned, must outlive the
  /// simulation; null: a ScriptedCompanion of the scenario's [[drive]]). Each physics step at t the
  /// companion is advanced to t and its bytes go on the line at t; the robot's bytes reach it with the
  /// times they were received. The log's setpoint columns and the seismic gate's commands are those of the
  /// scenario's [[drive]] whichever companion drives. A companion without a controller in the loop (null
  /// controller and a speed-loop scenario) throws std::invalid_argument.
  Simulation(const Scenario& scenario, uint64_t seed, RobotController* controller,
             companion::Companion* companion = nullptr);
  ~Simulation();

  /// One physics step of scenario.step_s (the drive holds after its last segment).
  void step(SimObserver* observer);
  /// Runs to `duration_s` (or the scenario's), reporting to `observer` (may be null).
  RunSummary run(const RunOptions& options, SimObserver* observer);

  const Vehicle& vehicle() const;
  const RunSummary& summary() const;
  /// The scripted companion of a controller-in-the-loop run (null in the scripted mode, or when the
  /// companion came from outside).
  ScriptedCompanion* companion();
  /// The controller in the loop (null in the scripted mode).
  RobotController* controller();
  /// The simulated sensor board (null unless a controller is in the loop and [sensor_board] is enabled).
  const SimSensorBoard* sensor_board() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Convenience: build and run.
RunSummary run_scenario(const Scenario& scenario, const RunOptions& options, SimObserver* observer);

}  // namespace sim
