#pragma once
/// \file scenario.h
/// A scenario: everything one simulated run needs — robot and drivetrain, terrain, obstacles,
/// environmental fields, sensors and their faults, the scripted drive, duration and seed — loaded from
/// one TOML file. Every key is declared once in scenario_keys() (sim/scenario/scenario_schema.h) with its unit,
/// default and range; a malformed file fails with ScenarioError "file:line: key: what is wrong".
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mission/spec.h"
#include "sim/vehicle/bridge_driver.h"
#include "sim/world/fields.h"
#include "sim/world/geometry.h"
#include "sim/sensors/range_cone.h"
#include "sim/world/ground.h"
#include "sim/scenario/scenario_schema.h"
#include "sim/sensors/sensor_encoder.h"
#include "sim/sensors/sensor_gas.h"
#include "sim/sensors/sensor_geiger.h"
#include "sim/sensors/sensor_imu.h"
#include "sim/sensors/sensor_range.h"
#include "sim/sensors/sensor_temperature.h"
#include "sim/run/speed_loop.h"
#include "sim/world/terrain.h"
#include "sim/vehicle/vehicle.h"

namespace sim {

/// One piece of a scripted drive, held for duration_s.
struct DriveSegment {
  /// kJoystick: the paper's MANUAL drive, the stick held at (joystick_throttle, joystick_steer).
  enum class Kind { kWheelSpeeds, kTwist, kHold, kJoystick } kind = Kind::kWheelSpeeds;
  double duration_s = 1.0;        ///< how long the segment lasts (s)
  double omega_left_radps = 0.0;  ///< kWheelSpeeds: left side wheel speed (rad/s)
  double omega_right_radps = 0.0; ///< kWheelSpeeds: right side wheel speed (rad/s)
  double speed_mps = 0.0;         ///< kTwist: forward speed (m/s)
  double yaw_rate_radps = 0.0;    ///< kTwist: yaw rate (rad/s)
  double joystick_throttle = 0.0; ///< kJoystick: throttle stick, −1 (back) … 0 (centre) … 1 (forward) (-)
  double joystick_steer = 0.0;    ///< kJoystick: steer stick, −1 (left) … 1 (right) (-)
  int line = 0;                   ///< source line (for messages)
};

/// The sensors of the rover and their parameters.
struct SensorSuite {
  EncoderParams encoder;          ///< the four wheel encoders (alike)
  ImuParams imu;
  ScannerParams scanner;          ///< the VL53L0X swept by the stepper (§4.13)
  bool scanner_enabled = true;
  RangerMount range_mount;        ///< where the VL53L0X sits on the body and its tilt
  MqParams methane;               ///< MQ-4
  MqParams co;                    ///< MQ-7
  MqParams h2s;                   ///< MQ-136
  GeigerParams geiger;
  TemperatureParams temperature;
};

/// What drives the wheels in a run.
enum class ControllerLoop {
  kSpeedLoop,  ///< the host wheel-speed loop follows the [[drive]] setpoints directly (sim/run/speed_loop.h)
  kCore,       ///< core::Controller in the loop, commanded over the serial protocol by a scripted companion
};

/// Settings of a controller-in-the-loop run (in-process core::Controller, or the firmware under simavr).
struct ControllerLoopSettings {
  ControllerLoop loop = ControllerLoop::kSpeedLoop;
  double loop_period_s = 0.0025;     ///< the firmware's main-loop period (s) (firmware/config.h: 400 Hz)
  double command_period_s = 0.1;     ///< the companion resends setpoints / a heartbeat this often (s)
  double baud = 115200.0;            ///< serial link bit rate (bit/s), 8N1
  /// Chance per byte, each way, that the serial line flips one of its bits (line noise) (-).
  double byte_error_rate = 0.0;
  /// The companion sends the scenario's kp, ki, kd (speed_loop.pid) with SetPidGains at the start; false:
  /// the controller keeps its own defaults (the paper's §4.4 gains).
  bool send_gains = false;
};

/// The sensor board at the companion ([sensor_board]; sim/sensors/sensor_board.h): simulated in controller-in-the-loop
/// runs, its bytes given to the companion on their own channel.
struct SensorBoardSettings {
  bool enabled = true;                ///< simulate the board (core/hil runs only)
  double telemetry_period_s = 0.1;    ///< its BoardTelemetry period at start (s)
  double baud = 115200.0;             ///< its serial bit rate (bit/s), 8N1
};

/// A loaded scenario. Owns its terrain (ground), obstacles and fields.
struct Scenario {
  std::string name;
  std::string description;
  std::string source;           ///< file it came from ("<embedded>" for the built-in default)
  double duration_s = 20.0;     ///< simulated time of a run (s)
  double step_s = 1e-3;         ///< physics step (s)
  uint64_t seed = 1;            ///< seed of every random sensor stream
  double log_rate_hz = 50.0;    ///< rate of the CSV/SQLite log (Hz)
  double start_x_m = 0.0, start_y_m = 0.0, start_yaw_rad = 0.0, start_soc = 1.0;
  VehicleParams vehicle;
  BridgeDriverParams driver;    ///< [driver]: the H-bridge of each side
  SpeedLoopConfig speed_loop;
  ControllerLoopSettings controller;  ///< [controller] type and the controller-in-the-loop settings
  SensorBoardSettings sensor_board;   ///< [sensor_board]
  std::shared_ptr<const Ground> ground;  ///< Terrain or PlaneGround
  std::shared_ptr<const Terrain> terrain;  ///< the same object when the ground is a heightmap, else null
  std::shared_ptr<Obstacles> obstacles;
  std::shared_ptr<Fields> fields;
  std::vector<SampleSite> sample_sites;
  mission::MissionSpec mission;  ///< [mission]: what georover mission is asked to do
  SensorSuite sensors;
  std::vector<DriveSegment> drive;
};

/// What a load may do besides parsing text. The defaults are what a user's file gets; the fuzzer
/// narrows them so that no input can make it read files or allocate a huge terrain.
struct LoadLimits {
  /// false: a path key (terrain.image) is rejected ("this load may not read files") before any file is
  /// opened.
  bool read_files = true;
  /// Largest shapes-terrain grid, terrain.rows × terrain.cols (nodes). The default is what the key
  /// ranges (≤ 5000 × 5000) allow anyway.
  double max_grid_nodes = 25e6;
};

/// Loads a scenario file. Throws ScenarioError (file, line, key) for anything malformed: TOML syntax, an
/// unknown or misspelled key, a wrong type, a value out of range, an unreadable heightmap, an invalid
/// combination, a start pose that cannot run; a directory "is a directory". Never returns a partly
/// filled scenario.
Scenario load_scenario_file(const std::string& path);

/// Loads a scenario from TOML text; `source` names it in messages; relative paths resolve against
/// `base_dir`.
/// A start pose whose chassis footprint (robot.length_m × robot.width_m at start.x_m, y_m, yaw_rad)
/// overlaps an obstacle, or leaves a heightmap/shapes terrain's extent, is rejected at the start key.
Scenario load_scenario_text(const std::string& text, const std::string& source, const std::string& base_dir = "",
                            const LoadLimits& limits = LoadLimits{});

/// Names of the embedded scenarios (built into the binary from scenarios/*.toml).
std::vector<std::string> embedded_scenario_names();
/// TOML text of an embedded scenario, or "" if there is none of that name.
std::string embedded_scenario_text(const std::string& name);

/// Resolves a user's SCENARIO argument: an existing file path, or the name of an embedded scenario
/// (with or without ".toml"). Throws ScenarioError naming what was tried.
Scenario load_scenario(const std::string& file_or_name);

}  // namespace sim
