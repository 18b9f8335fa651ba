// The registry of every scenario key: the single source of names, units, defaults, ranges and meanings.
// The loader (scenario.cpp) reads only keys listed here; the README table is generated from this list
// (`georover scenario-keys`) and a test checks that the README matches it.
#include "sim/scenario/scenario_schema.h"

namespace sim {
namespace {

constexpr double kInf = 1e300;

KeySpec table(const char* path, const char* doc) { return KeySpec{path, KeyKind::kTable, "", "", -kInf, kInf, "", doc}; }
KeySpec tables(const char* path, const char* doc) {
  return KeySpec{path, KeyKind::kTableArray, "", "none", -kInf, kInf, "", doc};
}
KeySpec num(const char* path, const char* unit, const char* def, double lo, double hi, const char* doc) {
  return KeySpec{path, KeyKind::kNumber, unit, def, lo, hi, "", doc};
}
KeySpec integer(const char* path, const char* def, double lo, double hi, const char* doc) {
  return KeySpec{path, KeyKind::kInteger, "-", def, lo, hi, "", doc};
}
KeySpec flag(const char* path, const char* def, const char* doc) {
  return KeySpec{path, KeyKind::kBool, "", def, -kInf, kInf, "", doc};
}
KeySpec text(const char* path, const char* def, const char* doc) {
  return KeySpec{path, KeyKind::kString, "", def, -kInf, kInf, "", doc};
}
KeySpec choice(const char* path, const char* def, const char* choices, const char* doc) {
  return KeySpec{path, KeyKind::kChoice, "", def, -kInf, kInf, choices, doc};
}
KeySpec file(const char* path, const char* doc) { return KeySpec{path, KeyKind::kPath, "", "none", -kInf, kInf, "", doc}; }
KeySpec pts(const char* path, const char* def, const char* doc) {
  return KeySpec{path, KeyKind::kPoints, "m", def, -kInf, kInf, "", doc};
}

// Keys shared by every sensor's [[fault]] entry.
std::vector<KeySpec> build() {
  std::vector<KeySpec> k = {
      table("scenario", "what the run is"),
      text("scenario.name", "", "short name, used in reports and file names"),
      text("scenario.description", "none", "one line for people"),
      num("scenario.duration_s", "s", "20", 0.001, 86400, "simulated time of a run"),
      num("scenario.step_s", "s", "0.001", 1e-5, 0.01, "physics step (1 kHz default)"),
      integer("scenario.seed", "1", 0, 9.0e18, "seed of every random sensor stream (same seed, same run)"),
      num("scenario.log_rate_hz", "Hz", "50", 0.1, 1000, "rate of the CSV / SQLite log"),

      table("start", "initial pose and battery"),
      num("start.x_m", "m", "0", -1e6, 1e6, "initial X of the chassis centre (world)"),
      num("start.y_m", "m", "0", -1e6, 1e6, "initial Y of the chassis centre (world)"),
      num("start.yaw_rad", "rad", "0", -100, 100, "initial heading, counter-clockwise from world x"),
      num("start.soc", "-", "1", 0, 1, "initial battery state of charge"),

      table("robot", "geometry and mass (Table 1 of the paper, plus stated assumptions)"),
      num("robot.mass_kg", "kg", "15", 0.1, 1000, "robot mass M (Table 1)"),
      num("robot.width_m", "m", "0.25", 0.01, 10, "chassis width (Table 1)"),
      num("robot.length_m", "m", "0.35", 0.01, 10, "chassis length (Table 1)"),
      num("robot.track_m", "m", "0.24", 0.01, 10, "left-right wheel distance C (Table 1's 'wheelbase')"),
      num("robot.wheel_radius_m", "m", "0.075", 0.005, 2, "wheel radius R (Table 1)"),
      num("robot.wheel_width_m", "m", "0.05", 0.001, 1, "wheel width (Table 1)"),
      num("robot.axle_base_m", "m", "0.2", 0.01, 10, "front-rear axle distance (assumption: not in the paper)"),
      num("robot.cog_height_m", "m", "0.12", 0.001, 5, "height of the centre of gravity (assumption)"),
      num("robot.payload_kg", "kg", "0", 0, 1000, "extra mass carried"),
      num("robot.cog_offset_x_m", "m", "0", -5, 5, "CoG of robot + payload ahead of the chassis centre"),
      num("robot.cog_offset_y_m", "m", "0", -5, 5, "CoG of robot + payload left of the chassis centre"),

      table("drivetrain", "one DC gearmotor per wheel"),
      choice("drivetrain.preset", "gearmotor_12v", "gearmotor_12v|paper",
             "gearmotor_12v: 12 V 50:1 gearmotor (assumption, see docs/vehicle-model.md); paper: the section 5.1 motor at the wheel"),
      num("drivetrain.resistance_ohm", "ohm", "preset", 1e-4, 1000, "armature resistance R"),
      num("drivetrain.inductance_h", "H", "preset", 1e-7, 100, "armature inductance L"),
      num("drivetrain.back_emf_vs_per_rad", "V·s/rad", "preset", 1e-6, 100, "back-EMF constant Ke (motor shaft)"),
      num("drivetrain.torque_nm_per_a", "N·m/A", "preset", 1e-6, 100, "torque constant Kt (motor shaft)"),
      num("drivetrain.rotor_inertia_kgm2", "kg·m²", "preset", 1e-9, 100, "rotor inertia J (motor shaft)"),
      num("drivetrain.viscous_nms_per_rad", "N·m·s/rad", "preset", 0, 100, "viscous friction B (motor shaft)"),
      num("drivetrain.gear_ratio", "-", "preset", 1, 10000, "motor turns per wheel turn"),
      num("drivetrain.wheel_inertia_kgm2", "kg·m²", "preset", 0, 100, "wheel + hub inertia about the axle"),

      table("driver", "the TA6586 H-bridge of each side, feeding its two motors in parallel (docs/vehicle-model.md, Motor driver)"),
      flag("driver.enabled", "false",
           "true: the bridge limits its current and shuts down when hot; false (default until the TA6586's thresholds are known and the braking is retuned): an ideal bridge (its current and junction temperature are still reported)"),
      num("driver.current_limit_a", "A", "5", 0.01, 1000,
          "output current limit, both motors of the side together (the 5 A of TA6586 boards; the chip's threshold is not published: assumption)"),
      num("driver.on_resistance_ohm", "ohm", "0.3", 0, 100,
          "high + low side on-resistance in the current path, for the heat only (not published: assumption)"),
      num("driver.thermal_resistance_c_per_w", "°C/W", "100", 0.1, 10000, "junction to ambient (a DIP8 on a board: assumption)"),
      num("driver.thermal_capacitance_j_per_c", "J/°C", "0.1", 1e-6, 1000, "lumped heat capacity of die + package (assumption)"),
      num("driver.shutdown_c", "°C", "150", 50, 300, "junction temperature at which the outputs open (not published: assumption)"),
      num("driver.hysteresis_c", "°C", "30", 0.1, 200, "the outputs come back this far below driver.shutdown_c (assumption)"),

      table("friction", "wheel-ground contact model (mu and rolling resistance come from the terrain)"),
      num("friction.regularisation_mps", "m/s", "0.001", 1e-6, 1, "velocity scale of the smooth Coulomb sign"),
      num("friction.lateral_ratio", "-", "1", 1e-4, 10, "lateral / longitudinal friction ratio (1 = isotropic)"),
      num("friction.stiction_time_s", "s", "0", 0, 10, "static friction: time constant of the tread's presliding deflection, e.g. 0.05 (0 = off: a held rover creeps at the regularisation's creep speed)"),

      table("battery", "traction battery"),
      num("battery.capacity_ah", "A·h", "6", 0.01, 1000, "usable capacity"),
      num("battery.internal_resistance_ohm", "ohm", "0.08", 0, 10, "series resistance (bus sags with current)"),
      num("battery.quiescent_current_a", "A", "0.2", 0, 100, "electronics current"),

      table("controller", "what drives the wheels: the host wheel-speed loop, or core::Controller in the loop"),
      choice("controller.type", "speed_loop", "speed_loop|core",
             "speed_loop: the host PID follows [[drive]]; core: core::Controller (the firmware's logic) commanded by a scripted companion over the serial protocol"),
      num("controller.kp", "V/(rad/s)", "2", 0, 1e4, "wheel-speed PID proportional gain (host loop; core/hil with send_gains)"),
      num("controller.ki", "V/rad", "10", 0, 1e5, "integral gain (same)"),
      num("controller.kd", "V·s/rad", "0", 0, 1e3, "derivative gain, on measurement (same)"),
      choice("controller.mode", "per_side", "per_side|per_wheel", "one loop per side (as the firmware) or per wheel"),
      num("controller.loop_period_s", "s", "0.0025", 1e-4, 0.05, "core: the firmware's main-loop period (firmware/config.h)"),
      num("controller.command_period_s", "s", "0.1", 0.005, 0.2, "core/hil: the companion resends setpoints or a heartbeat this often"),
      num("controller.baud", "bit/s", "115200", 1200, 2e6, "core/hil: serial link bit rate (8N1)"),
      num("controller.byte_error_rate", "-", "0", 0, 0.1, "core/hil: chance per byte, each way, that line noise flips one bit"),
      flag("controller.send_gains", "false",
           "core/hil: `sim`'s scripted companion sends kp, ki, kd with SetPidGains (else the firmware keeps the paper's gains); calibrate, odometry, navigate and mission always send them"),

      table("sensor_board", "the sensor board at the companion: O2, H2S, battery, seismic trigger, soil/water probe (docs/sensors.md)"),
      flag("sensor_board.enabled", "true", "core/hil: simulate the board; its frames reach the companion on their own serial channel"),
      num("sensor_board.telemetry_period_s", "s", "0.1", 0.02, 10, "the board's telemetry period at start (SetRates changes it)"),
      num("sensor_board.baud", "bit/s", "115200", 1200, 2e6, "the board's serial bit rate (8N1)"),

      table("terrain", "ground: a plane, a heightmap image or analytic shapes, with a friction map"),
      choice("terrain.type", "plane", "plane|heightmap|shapes", "how the height is given"),
      num("terrain.friction_coeff", "-", "0.8", 0, 5, "Coulomb friction mu everywhere (patches override)"),
      num("terrain.rolling_resistance_coeff", "-", "0.02", 0, 1, "rolling resistance C_rr everywhere"),
      num("terrain.grade_x", "m/m", "0", -5, 5, "plane: height gained per metre along +x"),
      num("terrain.grade_y", "m/m", "0", -5, 5, "plane: height gained per metre along +y"),
      file("terrain.image", "heightmap: PGM file (P2/P5, 8/16-bit), relative to the scenario file"),
      num("terrain.origin_x_m", "m", "0", -1e6, 1e6, "heightmap/shapes: x of the south-west grid node"),
      num("terrain.origin_y_m", "m", "0", -1e6, 1e6, "heightmap/shapes: y of the south-west grid node"),
      num("terrain.cell_m", "m", "0.1", 0.001, 100, "heightmap/shapes: grid spacing"),
      num("terrain.height_min_m", "m", "0", -1e4, 1e4, "heightmap: height of grey level 0"),
      num("terrain.height_max_m", "m", "1", -1e4, 1e4, "heightmap: height of the maximum grey level"),
      integer("terrain.rows", "100", 2, 5000, "shapes: grid nodes along y"),
      integer("terrain.cols", "100", 2, 5000, "shapes: grid nodes along x"),
      tables("terrain.shape", "shapes: analytic terrain elements, summed"),
      choice("terrain.shape[].kind", "", "plane|ramp|hill|ridge|valley", "which element"),
      num("terrain.shape[].height_m", "m", "0", -1e4, 1e4, "plane: height at the origin; ridge: crest height"),
      num("terrain.shape[].grade_x", "m/m", "0", -5, 5, "plane: grade along x"),
      num("terrain.shape[].grade_y", "m/m", "0", -5, 5, "plane: grade along y"),
      num("terrain.shape[].x_m", "m", "0", -1e6, 1e6, "ramp: foot; hill: centre (x)"),
      num("terrain.shape[].y_m", "m", "0", -1e6, 1e6, "ramp: foot; hill: centre (y)"),
      num("terrain.shape[].yaw_rad", "rad", "0", -100, 100, "ramp: uphill heading; hill: axes rotation"),
      num("terrain.shape[].length_m", "m", "1", 1e-3, 1e6, "ramp: horizontal length of the slope"),
      num("terrain.shape[].width_m", "m", "1", 1e-3, 1e6, "ramp: width"),
      num("terrain.shape[].rise_m", "m", "0.2", -1e4, 1e4, "ramp: height gained"),
      num("terrain.shape[].plateau_length_m", "m", "0", 0, 1e6, "ramp: flat top beyond the slope"),
      num("terrain.shape[].peak_m", "m", "1", -1e4, 1e4, "hill: height at the centre (negative: a pit)"),
      num("terrain.shape[].sigma_x_m", "m", "1", 1e-3, 1e6, "hill: spread along its x axis"),
      num("terrain.shape[].sigma_y_m", "m", "1", 1e-3, 1e6, "hill: spread along its y axis"),
      num("terrain.shape[].sigma_m", "m", "1", 1e-3, 1e6, "ridge: cross-section spread"),
      num("terrain.shape[].depth_m", "m", "1", -1e4, 1e4, "valley: depth"),
      num("terrain.shape[].half_width_m", "m", "1", 1e-3, 1e6, "valley: axis to rim"),
      num("terrain.shape[].x0_m", "m", "0", -1e6, 1e6, "ridge/valley: one end of the axis (x)"),
      num("terrain.shape[].y0_m", "m", "0", -1e6, 1e6, "ridge/valley: one end of the axis (y)"),
      num("terrain.shape[].x1_m", "m", "1", -1e6, 1e6, "ridge/valley: other end (x)"),
      num("terrain.shape[].y1_m", "m", "0", -1e6, 1e6, "ridge/valley: other end (y)"),
      tables("terrain.patch", "friction patches (mud, wet rock) painted over the map (heightmap/shapes only)"),
      pts("terrain.patch[].polygon", "", "patch outline [[x, y], …] (≥ 3 points)"),
      num("terrain.patch[].friction_coeff", "-", "0.4", 0, 5, "mu inside the patch"),
      num("terrain.patch[].rolling_resistance_coeff", "-", "0.05", 0, 1, "C_rr inside the patch"),

      tables("obstacle", "walls, pillars and boulders"),
      choice("obstacle[].kind", "", "circle|polygon|wall", "circle (pillar), closed polygon (block) or polyline wall"),
      num("obstacle[].x_m", "m", "0", -1e6, 1e6, "circle: centre x"),
      num("obstacle[].y_m", "m", "0", -1e6, 1e6, "circle: centre y"),
      num("obstacle[].radius_m", "m", "0.2", 1e-3, 1e4, "circle: radius"),
      pts("obstacle[].points", "none", "polygon/wall: vertices [[x, y], …]"),
      flag("obstacle[].closed", "false", "wall: join the last point to the first"),

      table("fields", "backgrounds of the environmental fields"),
      num("fields.methane_background_ppm", "ppm", "1.9", 0, 1e6, "CH4 background"),
      num("fields.co_background_ppm", "ppm", "0.1", 0, 1e6, "CO background"),
      num("fields.h2s_background_ppm", "ppm", "0", 0, 1e6, "H2S background"),
      num("fields.oxygen_background_vol_pct", "%", "20.9", 0, 100, "O2 background (volume %)"),
      num("fields.dose_background_usv_h", "µSv/h", "0.1", 0, 1e6, "gamma dose-rate background"),
      num("fields.ambient_temperature_c", "°C", "15", -80, 200, "air temperature"),
      num("fields.geothermal_gradient_c_per_m", "°C/m", "0", -10, 10, "warming per metre of depth below z = 0"),

      tables("gas_source", "gas releases: a steady plume or an instantaneous puff"),
      choice("gas_source[].gas", "", "methane|co|h2s", "which gas"),
      choice("gas_source[].model", "plume", "plume|puff", "continuous source or one release"),
      num("gas_source[].x_m", "m", "0", -1e6, 1e6, "source x"),
      num("gas_source[].y_m", "m", "0", -1e6, 1e6, "source y"),
      num("gas_source[].z_m", "m", "0.2", -1e4, 1e4, "source height"),
      num("gas_source[].emission_m3_s", "m³/s", "1e-4", 0, 100, "plume: pure-gas volume rate"),
      num("gas_source[].released_m3", "m³", "0.01", 0, 1e6, "puff: released pure-gas volume"),
      num("gas_source[].release_time_s", "s", "0", -1e6, 1e6, "puff: release time"),
      num("gas_source[].diffusivity_m2_s", "m²/s", "0.05", 1e-6, 100, "eddy diffusivity"),
      num("gas_source[].wind_x_mps", "m/s", "0", -100, 100, "uniform air flow x"),
      num("gas_source[].wind_y_mps", "m/s", "0", -100, 100, "uniform air flow y"),
      flag("gas_source[].planar", "false", "2-D layer model (a gallery of height mixing_height_m)"),
      num("gas_source[].mixing_height_m", "m", "3", 0.01, 1e4, "planar model: layer height"),

      tables("oxygen_depletion", "regions of low oxygen"),
      num("oxygen_depletion[].x_m", "m", "0", -1e6, 1e6, "centre x"),
      num("oxygen_depletion[].y_m", "m", "0", -1e6, 1e6, "centre y"),
      num("oxygen_depletion[].drop_vol_pct", "%", "3", 0, 100, "O2 removed at the centre"),
      num("oxygen_depletion[].sigma_m", "m", "2", 1e-3, 1e6, "spread"),

      tables("radiation_source", "gamma point sources"),
      num("radiation_source[].x_m", "m", "0", -1e6, 1e6, "position x"),
      num("radiation_source[].y_m", "m", "0", -1e6, 1e6, "position y"),
      num("radiation_source[].z_m", "m", "0.2", -1e4, 1e4, "position z"),
      num("radiation_source[].dose_rate_at_1m_usv_h", "µSv/h", "10", 0, 1e9, "dose rate at 1 m"),
      num("radiation_source[].attenuation_per_m", "1/m", "0", 0, 100, "linear attenuation of the medium"),

      tables("hot_spot", "Gaussian hot (or cold) spots"),
      num("hot_spot[].x_m", "m", "0", -1e6, 1e6, "centre x"),
      num("hot_spot[].y_m", "m", "0", -1e6, 1e6, "centre y"),
      num("hot_spot[].excess_c", "°C", "20", -200, 2000, "temperature rise at the centre"),
      num("hot_spot[].sigma_m", "m", "1", 1e-3, 1e6, "spread"),

      table("mission", "what georover mission is asked to do (docs/mission.md); all in the map frame = the world frame here"),
      pts("mission.area", "none", "exploration area [[x, y], …] (≥ 3 points); none: what the walls and terrain enclose"),
      num("mission.time_budget_s", "s", "1800", 1, 86400, "exploration time before it returns home"),
      num("mission.energy_budget_wh", "Wh", "1e9", 1e-3, 1e12, "energy before it returns home"),
      num("mission.battery_return_fraction", "-", "0.3", 0, 1, "state of charge at which it returns home"),
      num("mission.quiet_s", "s", "10", 0, 3600, "quiet ground needed after a seismic trigger before it moves on"),
      num("mission.investigate_done_m", "m", "0.5", 0.01, 100, "source uncertainty that ends an investigation"),
      num("mission.investigate_budget_s", "s", "180", 1, 86400, "longest investigation of one anomaly"),
      num("mission.sample_duration_s", "s", "30", 0, 3600, "time the probe needs at a stop"),
      num("mission.methane_warn_ppm", "ppm", "10000", 0, 1e6, "methane warning level (1.0 % vol): investigate"),
      num("mission.methane_alarm_ppm", "ppm", "15000", 0, 1e6, "methane alarm level (1.5 % vol): keep out, return"),
      num("mission.co_warn_ppm", "ppm", "35", 0, 1e6, "CO warning level"),
      num("mission.co_alarm_ppm", "ppm", "200", 0, 1e6, "CO alarm level"),
      num("mission.h2s_warn_ppm", "ppm", "10", 0, 1e6, "H2S warning level"),
      num("mission.h2s_alarm_ppm", "ppm", "15", 0, 1e6, "H2S alarm level"),
      num("mission.oxygen_low_vol_pct", "%", "19.5", 0, 100, "oxygen below this: warning"),
      num("mission.oxygen_high_vol_pct", "%", "23.5", 0, 100, "oxygen above this: warning"),
      num("mission.oxygen_alarm_low_vol_pct", "%", "18", 0, 100, "oxygen below this: alarm"),
      num("mission.dose_warn_usv_h", "µSv/h", "5", 0, 1e9, "dose-rate warning level"),
      num("mission.dose_keep_out_usv_h", "µSv/h", "100", 0, 1e9, "dose-rate keep-out level (IAEA responder cordon)"),
      tables("mission.sample", "points the mission must sample with the probe"),
      text("mission.sample[].name", "", "name in reports"),
      num("mission.sample[].x_m", "m", "0", -1e6, 1e6, "x"),
      num("mission.sample[].y_m", "m", "0", -1e6, 1e6, "y"),
      tables("sample_site", "places to take soil or water samples"),
      text("sample_site[].name", "", "name in reports"),
      choice("sample_site[].kind", "soil", "soil|water", "what is sampled"),
      num("sample_site[].x_m", "m", "0", -1e6, 1e6, "centre x"),
      num("sample_site[].y_m", "m", "0", -1e6, 1e6, "centre y"),
      num("sample_site[].radius_m", "m", "0.5", 0, 1e4, "size"),
      num("sample_site[].ph", "-", "7", 0, 14, "pH"),
      num("sample_site[].moisture_pct", "%", "20", 0, 100, "volumetric moisture"),
      num("sample_site[].conductivity_us_cm", "µS/cm", "500", 0, 1e7, "electrical conductivity"),
      num("sample_site[].temperature_c", "°C", "15", -80, 200, "sample temperature"),

      tables("seismic_event", "rock bursts and earthquakes"),
      num("seismic_event[].time_s", "s", "", -1e6, 1e6, "origin time"),
      num("seismic_event[].x_m", "m", "0", -1e7, 1e7, "epicentre x"),
      num("seismic_event[].y_m", "m", "0", -1e7, 1e7, "epicentre y"),
      num("seismic_event[].depth_m", "m", "50", 0, 1e6, "hypocentre depth"),
      num("seismic_event[].magnitude", "-", "2", -2, 9.5, "local magnitude"),
      num("seismic_event[].frequency_hz", "Hz", "10", 0.01, 1000, "dominant frequency"),
      num("seismic_event[].decay_time_s", "s", "1", 1e-3, 1000, "envelope time constant"),

      tables("vibration_source", "running machines shaking the ground"),
      num("vibration_source[].x_m", "m", "0", -1e6, 1e6, "position x"),
      num("vibration_source[].y_m", "m", "0", -1e6, 1e6, "position y"),
      num("vibration_source[].accel_at_1m_mps2", "m/s²", "0.5", 0, 1e4, "amplitude at 1 m"),
      num("vibration_source[].frequency_hz", "Hz", "50", 0.01, 1e4, "frequency"),

      table("sensors", "the rover's sensors"),
      table("sensors.encoder", "wheel encoders (four, alike)"),
      integer("sensors.encoder.counts_per_rev", "360", 1, 1e7, "counts per wheel revolution (all edges)"),
      num("sensors.encoder.rate_hz", "Hz", "1000", 1, 1e5, "read rate"),
      num("sensors.encoder.missed_count_probability", "-", "0", 0, 1, "chance an edge is lost"),
      table("sensors.imu", "MPU-6050-like IMU"),
      num("sensors.imu.rate_hz", "Hz", "100", 1, 8000, "output data rate"),
      num("sensors.imu.gyro_noise_std_radps", "rad/s", "0.000576", 0, 10, "gyro white noise per sample"),
      num("sensors.imu.gyro_bias_z_radps", "rad/s", "0", -10, 10, "constant gyro z bias"),
      num("sensors.imu.accel_noise_std_mps2", "m/s²", "0.026", 0, 100, "accelerometer white noise per sample"),
      table("sensors.range", "VL53L0X time-of-flight sensor on the scanner"),
      num("sensors.range.max_range_m", "m", "2", 0.05, 10, "status 4 (out of range) beyond"),
      num("sensors.range.timing_budget_s", "s", "0.033", 0.02, 1, "time per measurement"),
      num("sensors.range.sigma_fraction_at_max", "-", "0.05", 0, 1, "noise std at max range / max range"),
      num("sensors.range.fov_rad", "rad", "0.4363", 0, 1.2,
          "full field of view of the cone (ST: 25 deg = 0.4363 rad); 0 = a thin ray along the axis"),
      integer("sensors.range.cone_rays", "64", 1, 4096, "rays of equal solid angle sampling the cone"),
      num("sensors.range.return_share", "-", "0.25", 1e-6, 1,
          "the reported distance averages the nearest surfaces carrying this share of the cone's signal (1 = every photon)"),
      num("sensors.range.mount_x_m", "m", "0.1", -1, 1, "the ranger ahead of the chassis centre along body x"),
      num("sensors.range.mount_height_m", "m", "0.2", 0.01, 2, "the ranger above the ground contact plane along body z"),
      num("sensors.range.mount_pitch_rad", "rad", "0", -1.5, 1.5, "beam tilt, turning with the scanner: positive = down (REP 103 pitch)"),
      table("sensors.scanner", "stepper that sweeps the range sensor (index magnet at angle 0)"),
      flag("sensors.scanner.enabled", "true", "run the scan"),
      integer("sensors.scanner.steps_per_rev", "200", 1, 100000, "full steps per revolution"),
      num("sensors.scanner.step_half_period_s", "s", "0.001", 1e-5, 1, "step pulse half period"),
      table("sensors.methane", "MQ-4 methane sensor"),
      num("sensors.methane.tau_rise_s", "s", "20", 0, 1000, "response lag when the gas rises"),
      num("sensors.methane.warmup_s", "s", "60", 0, 3600, "heater warm-up: readings invalid"),
      table("sensors.co", "MQ-7 carbon monoxide sensor"),
      num("sensors.co.tau_rise_s", "s", "20", 0, 1000, "response lag when the gas rises"),
      num("sensors.co.warmup_s", "s", "60", 0, 3600, "heater warm-up"),
      table("sensors.h2s", "MQ-136 hydrogen sulfide sensor"),
      num("sensors.h2s.tau_rise_s", "s", "20", 0, 1000, "response lag when the gas rises"),
      num("sensors.h2s.warmup_s", "s", "60", 0, 3600, "heater warm-up"),
      table("sensors.geiger", "Geiger-Müller counter"),
      num("sensors.geiger.sensitivity_cps_per_usv_h", "cps/(µSv/h)", "2.05", 0, 1e5, "count rate per dose rate"),
      num("sensors.geiger.background_cps", "1/s", "0.2", 0, 1e5, "tube background"),
      num("sensors.geiger.dead_time_s", "s", "0.0001", 0, 0.1, "non-paralysable dead time"),
      table("sensors.temperature", "DS18B20-like temperature probe"),
      num("sensors.temperature.tau_s", "s", "20", 0, 1000, "thermal lag"),
      num("sensors.temperature.rate_hz", "Hz", "1", 0.01, 100, "sample rate"),

      tables("fault", "injected sensor faults"),
      choice("fault[].sensor", "", "encoder|imu_gyro|imu_accel|range|methane|co|h2s|geiger|temperature", "which sensor"),
      choice("fault[].kind", "", "dropout|stuck|nan|spike|drift", "what goes wrong"),
      num("fault[].start_s", "s", "0", 0, 1e7, "dropout/stuck/nan: window start; drift: start"),
      num("fault[].end_s", "s", "1e12", 0, 1e12, "dropout/stuck/nan: window end"),
      num("fault[].probability", "-", "0", 0, 1, "dropout/spike: chance per sample (0: use the window)"),
      num("fault[].magnitude", "sensor units", "0", 0, 1e12, "spike: size; drift: units per second"),

      tables("drive", "the scripted drive: segments run in order, then the robot holds"),
      num("drive[].duration_s", "s", "", 0.001, 1e6, "how long the segment lasts"),
      num("drive[].omega_left_radps", "rad/s", "none", -1000, 1000, "left wheel speed setpoint (with omega_right_radps)"),
      num("drive[].omega_right_radps", "rad/s", "none", -1000, 1000, "right wheel speed setpoint"),
      num("drive[].speed_mps", "m/s", "none", -100, 100, "forward speed (with yaw_rate_radps; ideal kinematics)"),
      num("drive[].yaw_rate_radps", "rad/s", "none", -100, 100, "yaw rate"),
      flag("drive[].hold", "false", "stop with brakes on"),
      num("drive[].joystick_throttle", "-", "none", -1, 1, "MANUAL drive: throttle stick, 1 = full forward (with joystick_steer)"),
      num("drive[].joystick_steer", "-", "none", -1, 1, "MANUAL drive: steer stick, 1 = full right"),
  };
  return k;
}

}  // namespace

const std::vector<KeySpec>& scenario_keys() {
  static const std::vector<KeySpec> keys = build();
  return keys;
}

}  // namespace sim
