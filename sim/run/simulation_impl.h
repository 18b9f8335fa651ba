#pragma once
/// \file simulation_impl.h
/// Internal to sim/run/: the state of one Simulation and its stages, each in its own file —
/// runner.cpp (construction, the drive schedule, the run's end), stage_step.cpp (one physics step: command,
/// actuate, integrate; the controller in the loop and the board it sees), stage_contacts.cpp (chassis
/// against obstacles), stage_sense.cpp (every sensor from the world's truth), stage_record.cpp (the log's
/// columns and rows).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/kinematics.h"
#include "core/loop_plan.h"
#include "sim/run/runner.h"

namespace sim {

// Sensor ids: distinct per sensor so every stream has its own seed.
enum SensorId : uint64_t {
  kIdLink = 5, kIdEncoder0 = 10, kIdImu = 20, kIdScanner = 30, kIdMethane = 40, kIdCo = 41, kIdH2s = 42, kIdGeiger = 50,
  kIdTemperature = 60,
};

// Where the sensors sit on the body (m): the scanner on the top plate ahead of the centre, the gas
// sensors and probes on the mast.
// (The range sensor's mount is the scenario's sensors.range.mount_*.)
constexpr double kMastZ_m = 0.30;

struct Simulation::Impl : public RoverBoard {
  const Scenario& sc;
  Vehicle vehicle;
  SpeedLoop loop;
  std::array<WheelEncoder, 4> encoders;
  Imu imu;
  RangeScanner scanner;
  MqGasSensor methane, co, h2s;
  GeigerCounter geiger;
  TemperatureProbe temperature;
  VibrationMonitor vibration;
  SeismicDetector seismic;
  // Encoder counts and times of the last kSeismicSpeedSamples + 1 IMU samples, for the gate's wheel speed.
  static constexpr int kSeismicSpeedSamples = 10;
  std::deque<std::pair<double, std::array<int64_t, 4>>> seismic_counts;
  RunSummary sum;
  FieldSample field;            // truth at the mast, refreshed at 100 Hz
  std::array<BridgeDriver, 2> drivers;  // left (FL + RL), right (FR + RR)
  double next_field_s = 0;
  double prev_roll = 0, prev_pitch = 0;
  bool in_contact = false;
  bool prev_tipped = false;
  DriveSchedule schedule;  // the [[drive]] segment in force
  double setpoint_left = 0, setpoint_right = 0;
  bool hold = false;
  uint64_t log_every = 1, steps_since_log = 0;
  uint64_t geiger_total = 0;
  double prev_x = 0, prev_y = 0;
  // The chassis path for the summary's steady-turn fit: every path_period_s (doubled, and the samples thinned,
  // whenever kMaxPathSamples are held, so a run of any length keeps a bounded, evenly spaced path).
  static constexpr size_t kMaxPathSamples = 100000;
  double path_period_s = 0.02, next_path_s = 0;
  std::vector<double> path_t, path_x, path_y, path_yaw;
  FaultFlags prev_faults[9] = {};

  // --- controller in the loop (null / unused in the scripted mode)
  RobotController* ctl = nullptr;
  std::unique_ptr<CoreLoopController> own_ctl;
  companion::Companion* comp = nullptr;         // the companion in the loop (own_companion or from outside)
  std::unique_ptr<ScriptedCompanion> own_companion;
  std::unique_ptr<companion::RobotLink> monitor;  // decodes the uplink for the controller's events
  BoardFrame frame_;
  std::deque<std::pair<double, uint8_t>> downlink;  // send time, byte
  SensorRandom link_noise{0};  // the serial line's bit errors (seeded in the constructor) ([controller] byte_error_rate)
  uint64_t link_bytes_corrupted = 0;
  std::vector<uint8_t> tx_scratch;
  Stepper ctl_stepper;   // the scanner the controller steps (the autonomous RangeScanner is idle)
  Vl53l0x ctl_ranger;
  RangeCone cone;        // what the ranger's cone of view sees in the world
  struct PendingScan {
    ScanRecord rec;
  };
  std::deque<PendingScan> pending_scans;  // measurements not yet completed
  bool last_index = false;
  int64_t enc_prev[2] = {0, 0}, enc_now[2] = {0, 0};
  std::vector<double> geiger_last;  // pulse times of the last step
  uint8_t last_mode = 0xFF;
  uint16_t last_latched = 0;
  bool open_side[2] = {false, false};  // the bridge inputs of the step ask for coast (left, right)
  // The sensor board on its own serial channel to the companion (controller in the loop only).
  std::unique_ptr<SimSensorBoard> sboard;
  std::unique_ptr<companion::BoardLink> board_monitor;  // decodes the board's bytes for the summary
  std::vector<uint8_t> board_tx_scratch;

  Eigen::Vector3d mast_position(const VehicleState& v) const { return Eigen::Vector3d(v.x_m, v.y_m, v.z_m + kMastZ_m); }

  // --- controller in the loop

  // RoverBoard
  const BoardFrame& frame() const override { return frame_; }

  double range_budget_s() const override { return sc.sensors.scanner.ranger.timing_budget_s; }

  // One byte through the serial line: with byte_error_rate one of its bits flips.
  uint8_t through_line(uint8_t b);
  Impl(const Scenario& s, uint64_t seed, RobotController* external, companion::Companion* external_companion);
  // The ranger's position in the horizontal plane, and the distance its cone sees along body yaw
  // beam_B (m; +inf for no return).
  Vec2 ranger_origin_2d(const VehicleState& v) const;
  double cone_distance_m(const VehicleState& v, double beam_B);
  // The drivers' ambient at the start: the temperature field at the start pose.
  static double ambient_c(const Scenario& s);
  void start_segment(double t, SimObserver* obs);
  void handle_contacts(SimObserver* obs);
  void fault_event(int k, const char* name, FaultFlags now, double t, SimObserver* obs);
  // The seismic detector's gate inputs: the largest |wheel speed| the encoders measured since the last IMU
  // sample (rad/s; NaN while an encoder has no reading), and the commanded side speeds (NaN for an
  // open-loop joystick segment, which has none).
  double seismic_measured_radps(double t);
  bool seismic_command_known() const;
  void sense(SimObserver* obs);
  // The sensor board samples the same truth as the Uno's sensors (its accelerometer sits on the chassis
  // too); what it sent by t reaches the companion.
  void sense_board(double t, const ImuTruth& it);
  void record(SimObserver* obs);
  // Every sample column with its value, in order (stage_record.cpp); m == nullptr lists the names only.
  template <class Put>
  static void sample_columns_of(const Impl* m, Put&& put);
  // Motor voltages for the bridge outputs: PWM average of the duties at the bus voltage (core::
  // bridge_voltage_v); a coasting (open) bridge gets each motor's own back-EMF, so that its current decays
  // to zero through L/R instead of the motor being shorted (sim::VehicleInput has no open-circuit input).
  // The side's driver (step()) then limits the current or opens the outputs.
  VehicleInput bridge_input(const core::BridgeOutput& left, const core::BridgeOutput& right, const VehicleState& v);
  void build_frame(const VehicleState& v, const DriveSegment* seg);
  VehicleInput controller_input(const VehicleState& v0, const DriveSegment* seg, SimObserver* obs);
  // Mode changes and newly latched faults the robot reports, as events.
  void report_controller(double t, SimObserver* obs);
  void emit_scans(double t, SimObserver* obs);
  bool step_pulse(double, bool) override;
  RangeReading measure_range(double t_s) override;
  bool take_downlink(double until_s, uint8_t* byte, double* sent_s) override;
  void uplink(uint8_t byte, double t_s) override;
  void step(SimObserver* obs);
  void finish();
};

}  // namespace sim
