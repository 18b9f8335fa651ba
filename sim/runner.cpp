#include "sim/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/kinematics.h"
#include "core/loop_plan.h"

namespace sim {

const std::vector<std::string>& sample_columns() {
  static const std::vector<std::string> cols = [] {
    std::vector<std::string> c = {"t_s", "x_m", "y_m", "z_m", "yaw_rad", "roll_rad", "pitch_rad", "vx_mps", "vy_mps",
                                  "omega_radps"};
    const char* w[4] = {"fl", "rl", "fr", "rr"};
    for (const char* q : {"wheel_speed_%s_radps", "motor_current_%s_a", "motor_voltage_%s_v", "normal_load_%s_n",
                          "slip_x_%s_mps", "slip_y_%s_mps"})
      for (const char* wi : w) {
        char buf[64];
        std::snprintf(buf, sizeof buf, q, wi);
        c.emplace_back(buf);
      }
    for (const char* s : {"setpoint_left_radps", "setpoint_right_radps", "soc", "bus_voltage_v", "bus_current_a",
                          "stability_margin_nm", "tipped_over", "collisions", "truth_methane_ppm", "truth_co_ppm",
                          "truth_h2s_ppm", "truth_oxygen_vol_pct", "truth_dose_rate_usv_h", "truth_temperature_c",
                          "encoder_fl_count", "encoder_rl_count", "encoder_fr_count", "encoder_rr_count", "gyro_z_radps",
                          "accel_x_mps2", "accel_y_mps2", "accel_z_mps2", "imu_valid", "methane_sensor_v",
                          "co_sensor_v", "h2s_sensor_v", "methane_estimate_ppm", "geiger_pulses_total",
                          "temperature_c", "temperature_valid", "vibration_rms_mps2", "seismic_trigger",
                          "driver_current_left_a", "driver_current_right_a", "driver_junction_left_c",
                          "driver_junction_right_c"})
      c.emplace_back(s);
    return c;
  }();
  return cols;
}

namespace {

// Sensor ids: distinct per sensor so every stream has its own seed.
enum SensorId : uint64_t {
  kIdLink = 5, kIdEncoder0 = 10, kIdImu = 20, kIdScanner = 30, kIdMethane = 40, kIdCo = 41, kIdH2s = 42, kIdGeiger = 50,
  kIdTemperature = 60,
};

// Where the sensors sit on the body (m): the scanner on the top plate ahead of the centre, the gas
// sensors and probes on the mast.
// (The range sensor's mount is the scenario's sensors.range.mount_*.)
constexpr double kMastZ_m = 0.30;

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Board conversions

namespace board {

uint16_t adc_counts(uint32_t mv) {
  const uint32_t c = static_cast<uint32_t>((static_cast<uint64_t>(mv) * 1023u) / kAdcRefMv);
  return static_cast<uint16_t>(c > 1023u ? 1023u : c);
}

uint32_t adc_mv_for_counts(uint16_t counts) {
  if (counts > 1023) counts = 1023;
  return (static_cast<uint32_t>(counts) * kAdcRefMv + 1022u) / 1023u;  // ceil(counts · 5000 / 1023)
}

uint16_t joystick_counts(double x) {
  if (std::isnan(x)) return 512;
  const double c = std::round(511.5 + 511.5 * x);
  return static_cast<uint16_t>(c < 0 ? 0 : (c > 1023 ? 1023 : c));
}

uint32_t volts_to_mv(double v) {
  if (!(v > 0)) return 0;
  const double mv = std::round(v * 1000.0);
  return mv > kAdcRefMv ? kAdcRefMv : static_cast<uint32_t>(mv);
}

double edge_time(double t0_s, double dt_s, int64_t n, int64_t k) {
  return t0_s + dt_s * (static_cast<double>(k) - 0.5) / static_cast<double>(n);
}

int64_t decoded_count(int64_t q, bool x4) {
  if (x4) return q;
  const int64_t a = q + 1;  // A changes on odd positions: floor((q + 1) / 2)
  return a >= 0 ? a / 2 : -((-a + 1) / 2);
}

uint8_t firmware_range_status(RangeStatus status, uint16_t range_mm) {
  return status == RangeStatus::kValid && range_mm < kVl53l0xOutOfRangeMm ? 0 : 4;
}

uint16_t lm75_register(double t) {
  if (std::isnan(t)) return 0;
  double half = std::floor(2.0 * t);
  half = half < -110.0 ? -110.0 : (half > 250.0 ? 250.0 : half);
  return static_cast<uint16_t>(static_cast<int16_t>(half) * 128);
}

float lm75_celsius(uint16_t reg) { return static_cast<float>(static_cast<int16_t>(reg & 0xFF80)) * (1.0f / 256.0f); }

int16_t mpu_accel_raw(double a) { return imu_to_raw(a, 2.0 * kStandardGravity_mps2); }
float mpu_accel_mps2(int16_t raw) { return static_cast<float>(raw) * (core::kGravity_mps2 / 16384.0f); }
int16_t mpu_gyro_raw(double w) { return imu_to_raw(w, 250.0 * kDegToRad); }
float mpu_gyro_radps(int16_t raw) { return static_cast<float>(raw) * (3.14159265358979f / 180.0f / 131.0f); }

}  // namespace board

int64_t BoardFrame::encoder_at(int side, double t_s) const {
  const int s = side ? 1 : 0;
  const int64_t d = encoder_to[s] - encoder_from[s];
  if (d == 0 || t_s < t0_s) return encoder_from[s];
  const int64_t n = d < 0 ? -d : d;
  // Edges k = 1..n at t0 + dt (k − ½)/n: those with edge_time ≤ t.
  int64_t k = static_cast<int64_t>(std::floor((t_s - t0_s) / dt_s * static_cast<double>(n) + 0.5));
  k = k < 0 ? 0 : (k > n ? n : k);
  while (k < n && board::edge_time(t0_s, dt_s, n, k + 1) <= t_s) ++k;
  while (k > 0 && board::edge_time(t0_s, dt_s, n, k) > t_s) --k;
  return encoder_from[s] + (d < 0 ? -k : k);
}

// ---------------------------------------------------------------------------------------------------
// The in-process controller

CoreLoopController::CoreLoopController(const CoreLoopParams& p) : p_(p), ctrl_(p.controller) {
  if (!(p.loop_period_s > 0) || !std::isfinite(p.loop_period_s) || !(p.baud > 0) || !std::isfinite(p.baud))
    throw std::invalid_argument("CoreLoopController: loop_period_s and baud must be finite and > 0");
  if (!(p.loop_phase_s >= 0) || !(p.loop_phase_s < p.loop_period_s))
    throw std::invalid_argument("CoreLoopController: loop_phase_s must be in [0, loop_period_s)");
  next_loop_s_ = p.loop_phase_s;
  byte_s_ = 10.0 / p.baud;
}

core::BridgeOutput CoreLoopController::bridge(int side) const { return side == 0 ? ctrl_.outputs().left : ctrl_.outputs().right; }

void CoreLoopController::advance(RoverBoard& board) {
  const BoardFrame& f = board.frame();
  const double t_end = f.t0_s + f.dt_s;
  uint8_t b = 0;
  double sent = 0;
  while (board.take_downlink(t_end, &b, &sent)) {
    const double arrive = std::max(sent, rx_line_free_s_) + byte_s_;
    rx_line_free_s_ = arrive;
    rx_.push_back({arrive, b});
  }
  for (double t : f.geiger_pulses_s) pulses_.push_back(t);
  while (next_loop_s_ < t_end - 1e-12) {
    loop_once(board, next_loop_s_);
    next_loop_s_ = p_.loop_phase_s + static_cast<double>(loops_) * p_.loop_period_s;
  }
  while (!tx_.empty() && tx_.front().first <= t_end + 1e-12) {
    board.uplink(tx_.front().second, tx_.front().first);
    tx_.pop_front();
  }
}

void CoreLoopController::read_imu(const BoardFrame& f) {
  in_.imu_valid = f.imu_valid;
  if (!f.imu_valid) return;
  for (int i = 0; i < 3; ++i) in_.accel_mps2[i] = board::mpu_accel_mps2(board::mpu_accel_raw(f.accel_mps2[i]));
  in_.gyro_z_radps = board::mpu_gyro_radps(board::mpu_gyro_raw(f.gyro_radps[2]));
}

void CoreLoopController::read_temperature(const BoardFrame& f) {
  in_.temperature_valid = f.temperature_valid;
  if (f.temperature_valid) in_.temperature_c = board::lm75_celsius(board::lm75_register(f.temperature_c));
}

void CoreLoopController::loop_once(RoverBoard& board, double t) {
  const BoardFrame& f = board.frame();
  while (!tx_.empty() && tx_.front().first <= t + 1e-12) {
    board.uplink(tx_.front().second, tx_.front().first);
    tx_.pop_front();
  }
  core::ControllerInputs& in = in_;
  in.now_us = static_cast<uint32_t>(static_cast<uint64_t>(std::llround(t * 1e6)));
  for (int s = 0; s < 2; ++s) in.encoder_counts[s] = static_cast<int32_t>(board::decoded_count(f.encoder_at(s, t), p_.encoder_x4));
  uint16_t pulses = 0;
  while (!pulses_.empty() && pulses_.front() <= t + 1e-12) {
    ++pulses;
    pulses_.pop_front();
  }
  in.geiger_pulses = pulses;
  in.index_pulse = index_pending_;
  index_pending_ = false;
  // Set-up (firmware/rover.cpp rover_setup): every ADC channel, the IMU and the LM75 are read once before
  // the first loop.
  if (loops_ == 0) {
    for (int ch = 0; ch < 4; ++ch) adc_[ch] = board::adc_counts(f.adc_mv[ch]);
    adc_sample_ = board::adc_counts(f.adc_mv[0]);
    adc_channel_ = 0;
    read_imu(f);
    read_temperature(f);
    plan_.temperature_read_ms = static_cast<uint16_t>(in.now_us / 1000u);
  }
  // The loop's plan, as the firmware makes it (core/loop_plan.h).
  const uint16_t now_ms = static_cast<uint16_t>(in.now_us / 1000u);
  const core::LoopPlan plan = core::plan_loop(plan_, ctrl_.control_tick_due(in.now_us), now_ms);
  // ADC step: the conversion started in the previous loop is taken and the next channel started
  // (firmware/adc_scan.cpp).
  if (plan.adc() && loops_ > 0) {
    adc_[adc_channel_] = adc_sample_;
    adc_channel_ = (adc_channel_ + 1) % 4;
    adc_sample_ = board::adc_counts(f.adc_mv[adc_channel_]);
  }
  in.throttle_adc = adc_[0];
  in.steer_adc = adc_[1];
  in.gas_adc[0] = adc_[2];
  in.gas_adc[1] = adc_[3];
  if (plan.imu_read()) read_imu(f);
  if (plan.temperature_read()) read_temperature(f);
  // VL53L0X range read (firmware/vl53l0x.cpp poll): the result once the shot is done; abandoned 100 ms
  // after its start (config.h kRangeAbandonMs).
  in.range_new = false;
  if (plan.range_read()) {
    if (range_.valid && t + 1e-12 >= range_done_s_) {
      in.range_new = true;
      in.range_mm = range_.range_mm;
      in.range_status = board::firmware_range_status(range_.status, range_.range_mm);
      plan_.range_in_flight = false;
    } else if (t - range_start_s_ >= 0.1 - 1e-9) {
      plan_.range_in_flight = false;
    }
  }
  while (!rx_.empty() && rx_.front().first <= t + 1e-12) {
    ctrl_.feed_byte(rx_.front().second);
    rx_.pop_front();
  }
  const core::ControllerOutputs& out = ctrl_.step(in);
  if (out.step_pulse) {
    index_pending_ = board.step_pulse(t, out.step_dir_cw) || index_pending_;
    core::loop_plan_step_made(plan_, plan);  // part 1 of the start prepares the device only
  }
  if (plan.range_start_part() == 2) {  // the shot begins (part 1 only prepares the device)
    range_ = board.measure_range(t);
    range_start_s_ = t;
    range_done_s_ = t + board.range_budget_s();
  }
  const size_t room = p_.tx_buffer_bytes > tx_.size() ? p_.tx_buffer_bytes - tx_.size() : 0;
  if (room > 0 && plan.transmit()) {
    uint8_t buf[256];
    const size_t n = ctrl_.take_tx(buf, std::min(room, static_cast<size_t>(core::kLoopTransmitMaxBytes)));
    for (size_t i = 0; i < n; ++i) {
      const double done = std::max(t, tx_line_free_s_) + byte_s_;
      tx_line_free_s_ = done;
      tx_.push_back({done, buf[i]});
    }
  }
  ++loops_;
}

std::vector<std::string> controller_param_errors(const Scenario& sc, bool encoder_x4) {
  std::vector<std::string> e;
  const int64_t edges = sc.sensors.encoder.counts_per_rev;
  const int64_t per_count = encoder_x4 ? 1 : 2;
  if (edges % per_count != 0 || edges / per_count > 65535) {
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "sensors.encoder.counts_per_rev: %lld quadrature edges per wheel turn cannot be decoded by the "
                  "controller (%s: it needs %s ≤ %lld)",
                  static_cast<long long>(edges), encoder_x4 ? "x4" : "x2, both edges of A",
                  encoder_x4 ? "a count" : "an even count", 65535LL * per_count);
    e.emplace_back(buf);
  }
  return e;
}

core::ControllerParams controller_params_for(const Scenario& sc, bool encoder_x4) {
  const std::vector<std::string> errors = controller_param_errors(sc, encoder_x4);
  if (!errors.empty()) throw std::invalid_argument(errors.front());
  core::ControllerParams p;
  p.geometry = core::DriveGeometry{sc.vehicle.robot.wheel_radius_m, sc.vehicle.robot.track_m};
  p.encoder_counts_per_rev = static_cast<uint16_t>(sc.sensors.encoder.counts_per_rev / (encoder_x4 ? 1 : 2));
  const StepperParams& st = sc.sensors.scanner.stepper;
  p.scan.angle_step_rad = static_cast<core::real>(2.0 * M_PI / (static_cast<double>(st.full_steps_per_rev) * st.microsteps));
  const core::MotorParams& m = sc.vehicle.drivetrain.motor;
  p.motor_resistance_ohm = m.resistance_ohm;
  p.motor_back_emf_v_per_radps = static_cast<core::real>(double(m.back_emf_vs_per_rad) * double(m.gear_ratio));
  p.motors_per_bridge = 2;
  return p;
}

CoreLoopParams core_loop_params(const Scenario& sc) {
  CoreLoopParams cp;
  cp.controller = controller_params_for(sc, cp.encoder_x4);
  cp.loop_period_s = sc.controller.loop_period_s;
  cp.baud = sc.controller.baud;
  return cp;
}

companion::RobotConfig robot_config(const Scenario& sc) {
  companion::RobotConfig c{};
  c.wheel_radius_m = sc.vehicle.robot.wheel_radius_m;
  c.track_m = sc.vehicle.robot.track_m;
  c.encoder_counts_per_rev = static_cast<uint32_t>(std::max<int64_t>(1, sc.sensors.encoder.counts_per_rev / 2));
  c.adc_reference_v = board::kAdcRefMv * 1e-3;
  c.adc_counts_per_reference = board::kAdcCountsAtRef;
  return c;
}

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
  // One byte through the serial line: with byte_error_rate one of its bits flips.
  uint8_t through_line(uint8_t b) {
    if (sc.controller.byte_error_rate > 0 && link_noise.bernoulli(sc.controller.byte_error_rate)) {
      ++link_bytes_corrupted;
      return uint8_t(b ^ (1u << unsigned(link_noise.uniform() * 8.0)));
    }
    return b;
  }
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

  Impl(const Scenario& s, uint64_t seed, RobotController* external, companion::Companion* external_companion)
      : sc(s),
        vehicle(s.vehicle, *s.ground, s.start_x_m, s.start_y_m, s.start_yaw_rad, s.start_soc),
        loop(s.speed_loop),
        encoders{WheelEncoder(s.sensors.encoder, seed, kIdEncoder0), WheelEncoder(s.sensors.encoder, seed, kIdEncoder0 + 1),
                 WheelEncoder(s.sensors.encoder, seed, kIdEncoder0 + 2), WheelEncoder(s.sensors.encoder, seed, kIdEncoder0 + 3)},
        imu(s.sensors.imu, seed, kIdImu),
        scanner(s.sensors.scanner, seed, kIdScanner),
        methane(s.sensors.methane, seed, kIdMethane),
        co(s.sensors.co, seed, kIdCo),
        h2s(s.sensors.h2s, seed, kIdH2s),
        geiger(s.sensors.geiger, seed, kIdGeiger),
        temperature(s.sensors.temperature, seed, kIdTemperature),
        seismic(seismic_detector_params(s.sensors.imu)),
        drivers{BridgeDriver(s.driver, s.vehicle, 0, 1, ambient_c(s), s.step_s),
                BridgeDriver(s.driver, s.vehicle, 2, 3, ambient_c(s), s.step_s)},
        schedule(&s.drive),
        ctl_stepper(s.sensors.scanner.stepper, sensor_seed(seed, kIdScanner, RngStream::kAux)),
        ctl_ranger(s.sensors.scanner.ranger, seed, kIdScanner),
        cone(s.sensors.scanner.ranger, s.obstacles.get(), s.ground.get()) {
    link_noise = SensorRandom(sensor_seed(seed, kIdLink));
    validate(s.sensors.range_mount);
    if (external) {
      ctl = external;
    } else if (s.controller.loop == ControllerLoop::kCore) {
      own_ctl = std::make_unique<CoreLoopController>(core_loop_params(s));
      ctl = own_ctl.get();
    }
    if (external_companion && !ctl)
      throw std::invalid_argument("Simulation: a companion needs a controller in the loop (give one, or controller.type = core)");
    if (ctl) {
      monitor = std::make_unique<companion::RobotLink>(robot_config(s));
      if (external_companion) {
        comp = external_companion;
      } else {
        ScriptedCompanion::Params cp;
        cp.command_period_s = s.controller.command_period_s;
        cp.scan = s.sensors.scanner_enabled;
        cp.send_gains = s.controller.send_gains;
        cp.kp = s.speed_loop.pid.gains.kp;
        cp.ki = s.speed_loop.pid.gains.ki;
        cp.kd = s.speed_loop.pid.gains.kd;
        own_companion = std::make_unique<ScriptedCompanion>(cp, robot_config(s), s.drive);
        comp = own_companion.get();
      }
    }
    log_every = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / (s.log_rate_hz * s.step_s))));
    prev_x = s.start_x_m;
    prev_y = s.start_y_m;
    start_segment(0.0, nullptr);
    const VehicleState& v = vehicle.state();
    field = sc.fields->sample(mast_position(v), 0.0);
    sum.min_stability_margin_nm = v.stability_margin_nm;
    if (ctl && s.sensor_board.enabled) {
      SimSensorBoardParams bp;
      const double ms = std::round(s.sensor_board.telemetry_period_s * 1000.0);
      bp.board.telemetry_period_ms = static_cast<uint16_t>(ms);
      bp.baud = s.sensor_board.baud;
      sboard = std::make_unique<SimSensorBoard>(bp, s.fields.get(), seed);
      board_monitor = std::make_unique<companion::BoardLink>();
    }
    // A controller reads its sensors from its first loop at t = 0: take the t = 0 samples now (the
    // scripted mode's first samples come after the first step).
    if (ctl) sense(nullptr);
  }

  // The ranger's position in the horizontal plane, and the distance its cone sees along body yaw
  // beam_B (m; +inf for no return).
  Vec2 ranger_origin_2d(const VehicleState& v) const {
    const double x = sc.sensors.range_mount.x_m;
    return Vec2(v.x_m + x * v.cos_yaw, v.y_m + x * v.sin_yaw);
  }
  double cone_distance_m(const VehicleState& v, double beam_B) {
    const RangerMount& m = sc.sensors.range_mount;
    const Eigen::Matrix3d R_WB = rotation_WB(v);
    const Eigen::Vector3d origin = Eigen::Vector3d(v.x_m, v.y_m, v.z_m) + R_WB * Eigen::Vector3d(m.x_m, 0.0, m.height_m);
    return cone.cast(origin, RangeCone::sensor_frame(R_WB, beam_B, m), sc.sensors.scanner.ranger.max_range_m * 1.5).distance_m;
  }

  Eigen::Vector3d mast_position(const VehicleState& v) const { return Eigen::Vector3d(v.x_m, v.y_m, v.z_m + kMastZ_m); }

  // The drivers' ambient at the start: the temperature field at the start pose.
  static double ambient_c(const Scenario& s) {
    return s.fields->sample(Eigen::Vector3d(s.start_x_m, s.start_y_m, kMastZ_m), 0.0).temperature_c;
  }

  void start_segment(double t, SimObserver* obs) {
    hold = true;
    setpoint_left = setpoint_right = 0;
    const DriveSegment* seg = schedule.segment();
    if (!seg) return;
    const DriveSegment& d = *seg;
    const size_t segment = schedule.index();
    hold = d.kind == DriveSegment::Kind::kHold;
    if (d.kind == DriveSegment::Kind::kWheelSpeeds) {
      setpoint_left = d.omega_left_radps, setpoint_right = d.omega_right_radps;
    } else if (d.kind == DriveSegment::Kind::kTwist) {
      const core::DriveGeometry g{sc.vehicle.robot.wheel_radius_m, sc.vehicle.robot.track_m};
      const core::WheelSpeeds w = core::diff_drive_inverse(g, static_cast<core::real>(d.speed_mps),
                                                           static_cast<core::real>(d.yaw_rate_radps));
      setpoint_left = w.left_radps, setpoint_right = w.right_radps;
    }
    if (obs) {
      char buf[160];
      if (d.kind == DriveSegment::Kind::kJoystick)
        std::snprintf(buf, sizeof buf, "drive segment %zu (line %d): joystick throttle %.3g, steer %.3g for %.3g s", segment,
                      d.line, d.joystick_throttle, d.joystick_steer, d.duration_s);
      else
        std::snprintf(buf, sizeof buf, "drive segment %zu (line %d): %s, setpoints %.3g / %.3g rad/s for %.3g s", segment,
                      d.line, hold ? "hold" : "drive", setpoint_left, setpoint_right, d.duration_s);
      obs->on_event({t, "segment", buf});
    }
  }

  void handle_contacts(SimObserver* obs) {
    VehicleState& v = vehicle.mutable_state();
    OrientedRect rect;
    rect.center_W = Vec2(v.x_m, v.y_m);
    rect.yaw_rad = v.yaw_rad;
    rect.length_m = sc.vehicle.robot.length_m;
    rect.width_m = sc.vehicle.robot.width_m;
    const Contact c = sc.obstacles->penetration(rect);
    if (c.colliding) {
      // Push the chassis out and remove the velocity into the obstacle (a plastic impact); the wheels
      // keep turning and slip, as a stalled robot's do.
      v.x_m += c.normal_W.x() * c.depth_m;
      v.y_m += c.normal_W.y() * c.depth_m;
      Vec2 vw(v.cos_yaw * v.vx_mps - v.sin_yaw * v.vy_mps, v.sin_yaw * v.vx_mps + v.cos_yaw * v.vy_mps);
      const double vn = vw.dot(c.normal_W);
      if (vn < 0) vw -= vn * c.normal_W;
      v.vx_mps = v.cos_yaw * vw.x() + v.sin_yaw * vw.y();
      v.vy_mps = -v.sin_yaw * vw.x() + v.cos_yaw * vw.y();
      if (!in_contact) {
        ++sum.collisions;
        if (obs) {
          char buf[128];
          std::snprintf(buf, sizeof buf, "chassis hit obstacle %d at (%.2f, %.2f), depth %.3f m", c.obstacle_id,
                        c.point_W.x(), c.point_W.y(), c.depth_m);
          obs->on_event({v.time_s, "collision", buf});
        }
      }
    }
    // A contact episode ends only once the chassis is 1 cm clear, so resting against a wall (pushed
    // out to the surface every step) counts as one collision, not one per step.
    if (c.colliding) {
      in_contact = true;
    } else if (in_contact) {
      OrientedRect grown = rect;
      grown.length_m += 0.02;
      grown.width_m += 0.02;
      in_contact = sc.obstacles->penetration(grown).colliding;
    }
  }

  void fault_event(int k, const char* name, FaultFlags now, double t, SimObserver* obs) {
    if (now != prev_faults[k] && now != kFaultNone && obs)
      obs->on_event({t, "fault", std::string(name) + ": " + fault_flags_string(now)});
    prev_faults[k] = now;
  }

  // The seismic detector's gate inputs: the largest |wheel speed| the encoders measured since the last IMU
  // sample (rad/s; NaN while an encoder has no reading), and the commanded side speeds (NaN for an
  // open-loop joystick segment, which has none).
  double seismic_measured_radps(double t) {
    std::array<int64_t, 4> now{};
    bool valid = true;
    for (int k = 0; k < 4; ++k) {
      now[k] = encoders[k].reading().count;
      valid = valid && encoders[k].reading().valid;
    }
    seismic_counts.emplace_back(t, now);
    if (seismic_counts.size() > kSeismicSpeedSamples + 1) seismic_counts.pop_front();
    if (!valid) return NAN;
    // Over ten IMU periods (0.1 s at 100 Hz) one count is 0.17 rad/s at 360 counts/rev, not 1.7.
    const auto& old = seismic_counts.front();
    const double dt = t - old.first;
    if (!(dt > 0.0)) return 0.0;
    double w = 0.0;
    for (int k = 0; k < 4; ++k)
      w = std::fmax(w, std::fabs(double(now[k] - old.second[k])) * 2.0 * M_PI / double(sc.sensors.encoder.counts_per_rev) / dt);
    return w;
  }
  bool seismic_command_known() const {
    const DriveSegment* seg = schedule.segment();
    return ctl || !seg || seg->kind != DriveSegment::Kind::kJoystick;
  }

  void sense(SimObserver* obs) {
    const VehicleState& v = vehicle.state();
    const double t = v.time_s;
    const double dt = sc.step_s;
    for (int k = 0; k < 4; ++k) encoders[k].step(t, EncoderTruth{v.wheel_angle_rad[k]});
    if (t >= next_field_s) {
      field = sc.fields->sample(mast_position(v), t);
      next_field_s = t + 0.01;
    }
    const double roll = roll_rad(v), pitch = pitch_rad(v);
    ImuTruth it;
    it.omega_B_radps = Eigen::Vector3d((roll - prev_roll) / dt, (pitch - prev_pitch) / dt, v.omega_radps);
    prev_roll = roll, prev_pitch = pitch;
    // Ground shaking (seismic, machinery) adds to the specific force; rotate W → B by yaw only.
    const Eigen::Vector3d& g = field.ground_accel_mps2;
    it.specific_force_B_mps2 =
        Eigen::Vector3d(v.specific_force_B_mps2[0] + v.cos_yaw * g.x() + v.sin_yaw * g.y(),
                        v.specific_force_B_mps2[1] - v.sin_yaw * g.x() + v.cos_yaw * g.y(), v.specific_force_B_mps2[2] + g.z());
    if (imu.step(t, it)) {
      const ImuReading& r = imu.reading();
      if (r.accel_valid) {
        vibration.push(r.accel_mps2);
        const double cmd_l = seismic_command_known() ? setpoint_left : NAN;
        const double cmd_r = seismic_command_known() ? setpoint_right : NAN;
        const double gs = seismic_measured_radps(t);
        bool powered = false;  // a terminal voltage above 0.5 V: a bridge drives the motor
        for (double u : v.motor_voltage_v) powered = powered || std::fabs(u) > 0.5;
        seismic.push(r.accel_mps2.x(), r.accel_mps2.y(), r.accel_mps2.z(), cmd_l, cmd_r, gs, powered);
        if (seismic.rising_edge()) {
          ++sum.seismic_triggers;
          if (obs) obs->on_event({t, "seismic", "STA/LTA trigger on the accelerometer"});
        }
      }
    }
    if (sboard) sense_board(t, it);
    fault_event(0, "imu_gyro", imu.gyro_faults(), t, obs);
    if (sc.sensors.scanner_enabled && !ctl) {
      const Vec2 origin = ranger_origin_2d(v);
      // The cone is cast only for the step that completes a measurement (the only one that uses it).
      const double d = scanner.completes_by(t) ? cone_distance_m(v, scanner.beam_yaw_B_rad()) : INFINITY;
      if (scanner.step(t, d)) {
        const ScanSample& s = scanner.sample();
        ++sum.scan_points;
        if (obs) {
          ScanRecord rec{};
          rec.t_s = t;
          rec.beam_yaw_B_rad = s.beam_yaw_B_rad;
          rec.status = static_cast<int>(s.range.status);
          rec.valid = s.range.valid && s.range.status == RangeStatus::kValid;
          rec.range_m = rec.valid ? s.range.distance_m : sc.sensors.scanner.ranger.max_range_m;
          rec.hit_x_m = origin.x() + rec.range_m * std::cos(v.yaw_rad + s.beam_yaw_B_rad);
          rec.hit_y_m = origin.y() + rec.range_m * std::sin(v.yaw_rad + s.beam_yaw_B_rad);
          rec.index = s.index_fired;
          obs->on_scan(rec);
        }
      }
      fault_event(1, "range", scanner.ranger().active_faults(), t, obs);
    }
    methane.step(t, GasTruth{field.methane_ppm});
    co.step(t, GasTruth{field.co_ppm});
    h2s.step(t, GasTruth{field.h2s_ppm});
    fault_event(2, "methane", methane.active_faults(), t, obs);
    fault_event(3, "co", co.active_faults(), t, obs);
    fault_event(4, "h2s", h2s.active_faults(), t, obs);
    geiger_total += static_cast<uint64_t>(geiger.step(t, RadiationTruth{field.dose_rate_usv_h}));
    if (ctl) {
      geiger_last = geiger.pulse_times_s();
      // The side's encoder as the controller sees it: the mean of its two wheels' encoders (the host
      // speed loop's per-side measurement too). Floor of the mean: monotonic when either count moves.
      for (int side = 0; side < 2; ++side) {
        const int64_t sum = encoders[side == 0 ? 0 : 2].reading().count + encoders[side == 0 ? 1 : 3].reading().count;
        enc_prev[side] = enc_now[side];
        enc_now[side] = sum >= 0 ? sum / 2 : -((-sum + 1) / 2);
      }
    }
    fault_event(5, "geiger", geiger.active_faults(), t, obs);
    temperature.step(t, TemperatureTruth{field.temperature_c});
    fault_event(6, "temperature", temperature.active_faults(), t, obs);
    fault_event(7, "encoder", encoders[0].active_faults(), t, obs);
    fault_event(8, "imu_accel", imu.accel_faults(), t, obs);
  }

  // The sensor board samples the same truth as the Uno's sensors (its accelerometer sits on the chassis
  // too); what it sent by t reaches the companion.
  void sense_board(double t, const ImuTruth& it) {
    const VehicleState& v = vehicle.state();
    SensorBoardTruth bt;
    bt.position_W_m = Eigen::Vector3d(v.x_m, v.y_m, v.z_m);
    bt.specific_force_B_mps2 = it.specific_force_B_mps2;
    bt.omega_B_radps = it.omega_B_radps;
    bt.oxygen_vol_pct = field.oxygen_vol_pct;
    bt.h2s_ppm = field.h2s_ppm;
    bt.temperature_c = field.temperature_c;
    bt.bus_voltage_v = v.bus_voltage_v;
    bt.bus_current_a = v.bus_current_a;
    sboard->step(t, bt);
    uint8_t b = 0;
    double tr = 0;
    while (sboard->take_uplink(t, &b, &tr)) {
      board_monitor->receive(b, tr);
      comp->receive_board(b, tr);
    }
  }

  void record(SimObserver* obs) {
    const VehicleState& v = vehicle.state();
    SimSample s{};
    int n = 0;
    auto put = [&](double x) { s.values[n++] = x; };
    put(v.time_s), put(v.x_m), put(v.y_m), put(v.z_m), put(v.yaw_rad), put(roll_rad(v)), put(pitch_rad(v));
    put(v.vx_mps), put(v.vy_mps), put(v.omega_radps);
    for (const auto* a : {&v.wheel_speed_radps, &v.motor_current_a, &v.motor_voltage_v, &v.normal_n, &v.slip_x_mps, &v.slip_y_mps})
      for (double x : *a) put(x);
    put(setpoint_left), put(setpoint_right), put(v.soc), put(v.bus_voltage_v), put(v.bus_current_a);
    put(v.stability_margin_nm), put(v.tipped_over ? 1 : 0), put(sum.collisions);
    put(field.methane_ppm), put(field.co_ppm), put(field.h2s_ppm), put(field.oxygen_vol_pct), put(field.dose_rate_usv_h),
        put(field.temperature_c);
    for (const auto& e : encoders) put(e.reading().valid ? double(e.reading().count) : NAN);
    const ImuReading& r = imu.reading();
    put(r.gyro_valid ? r.gyro_radps.z() : NAN);
    for (int k = 0; k < 3; ++k) put(r.accel_valid ? r.accel_mps2[k] : NAN);
    put(r.gyro_valid && r.accel_valid ? 1 : 0);
    put(methane.reading().valid ? methane.reading().voltage_v : NAN);
    put(co.reading().valid ? co.reading().voltage_v : NAN);
    put(h2s.reading().valid ? h2s.reading().voltage_v : NAN);
    put(methane.reading().valid ? mq_concentration_from_voltage(sc.sensors.methane, methane.reading().voltage_v) : NAN);
    put(double(geiger_total));
    put(temperature.reading().valid ? temperature.reading().temperature_c : NAN);
    put(temperature.reading().valid ? 1 : 0);
    put(vibration.rms_mps2());
    put(seismic.triggered() ? 1 : 0);
    for (const BridgeDriver& d : drivers) put(d.output_current_a(v));
    for (const BridgeDriver& d : drivers) put(d.junction_c());
    s.count = n;
    if (obs) obs->on_sample(s);
  }

  // --- controller in the loop

  // Motor voltages for the bridge outputs: PWM average of the duties at the bus voltage (core::
  // bridge_voltage_v); a coasting (open) bridge gets each motor's own back-EMF, so that its current decays
  // to zero through L/R instead of the motor being shorted (sim::VehicleInput has no open-circuit input).
  // The side's driver (step()) then limits the current or opens the outputs.
  VehicleInput bridge_input(const core::BridgeOutput& left, const core::BridgeOutput& right, const VehicleState& v) {
    VehicleInput in;
    const double supply = v.bus_voltage_v > 0 ? v.bus_voltage_v : 0.0;
    for (int i = 0; i < 4; ++i) {
      const core::BridgeOutput& b = i < 2 ? left : right;
      in.voltage_v[i] = core::bridge_is_open_circuit(b) ? open_circuit_voltage_v(sc.vehicle.drivetrain, v.wheel_speed_radps[i])
                                                        : double(core::bridge_voltage_v(b, static_cast<core::real>(supply)));
    }
    open_side[0] = core::bridge_is_open_circuit(left);
    open_side[1] = core::bridge_is_open_circuit(right);
    return in;
  }

  void build_frame(const VehicleState& v, const DriveSegment* seg) {
    BoardFrame& f = frame_;
    f.t0_s = v.time_s;
    f.dt_s = sc.step_s;
    for (int s = 0; s < 2; ++s) {
      f.encoder_from[s] = enc_prev[s];
      f.encoder_to[s] = enc_now[s];
    }
    const ImuReading& r = imu.reading();
    for (int k = 0; k < 3; ++k) {
      f.accel_mps2[k] = r.accel_mps2[k];
      f.gyro_radps[k] = r.gyro_radps[k];
    }
    f.imu_valid = r.gyro_valid && r.accel_valid;
    f.imu_temperature_c = field.temperature_c;
    f.temperature_c = temperature.reading().temperature_c;
    f.temperature_valid = temperature.reading().valid;
    const bool stick = seg && seg->kind == DriveSegment::Kind::kJoystick;
    f.adc_mv[0] = board::adc_mv_for_counts(stick ? board::joystick_counts(seg->joystick_throttle) : 512);
    f.adc_mv[1] = board::adc_mv_for_counts(stick ? board::joystick_counts(seg->joystick_steer) : 512);
    f.adc_mv[2] = board::volts_to_mv(methane.reading().voltage_v);
    f.adc_mv[3] = board::volts_to_mv(co.reading().voltage_v);
    f.geiger_pulses_s.clear();
    for (double t : geiger_last) f.geiger_pulses_s.push_back(t + sc.step_s);
    f.bus_voltage_v = v.bus_voltage_v;
  }

  VehicleInput controller_input(const VehicleState& v0, const DriveSegment* seg, SimObserver* obs) {
    const double t = v0.time_s;
    tx_scratch.clear();
    comp->advance(t);
    comp->take_tx(tx_scratch);
    for (uint8_t b : tx_scratch) downlink.push_back({t, through_line(b)});
    if (sboard) {
      board_tx_scratch.clear();
      comp->take_board_tx(board_tx_scratch);
      for (uint8_t b : board_tx_scratch) sboard->downlink(b, t);
    }
    build_frame(v0, seg);
    ctl->advance(*this);
    report_controller(t + sc.step_s, obs);
    return bridge_input(ctl->bridge(0), ctl->bridge(1), v0);
  }

  // Mode changes and newly latched faults the robot reports, as events.
  void report_controller(double t, SimObserver* obs) {
    if (!obs || !monitor->has_state()) return;
    const core::proto::Telemetry& tm = monitor->telemetry();
    static const char* const kModes[4] = {"BOOT", "MANUAL", "AUTO", "HOLD"};
    if (tm.mode != last_mode) {
      last_mode = tm.mode;
      obs->on_event({t, "controller", std::string("mode ") + (tm.mode < 4 ? kModes[tm.mode] : "?")});
    }
    const uint16_t fresh = static_cast<uint16_t>(tm.faults_latched & ~last_latched);
    last_latched = tm.faults_latched;
    if (fresh) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "controller faults latched 0x%04x (active 0x%04x)", fresh, tm.faults_active);
      obs->on_event({t, "fault", buf});
    }
  }

  void emit_scans(double t, SimObserver* obs) {
    while (!pending_scans.empty() && pending_scans.front().rec.t_s <= t + 1e-12) {
      ++sum.scan_points;
      if (obs) obs->on_scan(pending_scans.front().rec);
      pending_scans.pop_front();
    }
  }

  // RoverBoard
  const BoardFrame& frame() const override { return frame_; }

  bool step_pulse(double, bool) override {
    last_index = ctl_stepper.step_pulse();
    return last_index;
  }

  RangeReading measure_range(double t_s) override {
    const VehicleState& v = vehicle.state();
    const double beam_B = ctl_stepper.beam_yaw_B_rad();
    const double beam = v.yaw_rad + beam_B;
    const Vec2 origin = ranger_origin_2d(v);
    const RangeReading r = ctl_ranger.measure(t_s, cone_distance_m(v, beam_B));
    if (r.valid) {
      ScanRecord rec{};
      rec.t_s = t_s + sc.sensors.scanner.ranger.timing_budget_s;
      rec.beam_yaw_B_rad = beam_B;
      rec.status = static_cast<int>(r.status);
      rec.valid = r.status == RangeStatus::kValid;
      rec.range_m = rec.valid ? r.distance_m : sc.sensors.scanner.ranger.max_range_m;
      rec.hit_x_m = origin.x() + rec.range_m * std::cos(beam);
      rec.hit_y_m = origin.y() + rec.range_m * std::sin(beam);
      rec.index = last_index;
      pending_scans.push_back({rec});
    }
    return r;
  }

  double range_budget_s() const override { return sc.sensors.scanner.ranger.timing_budget_s; }

  bool take_downlink(double until_s, uint8_t* byte, double* sent_s) override {
    if (downlink.empty() || downlink.front().first > until_s + 1e-12) return false;
    *byte = downlink.front().second;
    *sent_s = downlink.front().first;
    downlink.pop_front();
    return true;
  }

  void uplink(uint8_t byte, double t_s) override {
    monitor->receive(byte, t_s);  // what the robot sent (the simulator's events)
    comp->receive(through_line(byte), t_s);
  }

  void step(SimObserver* obs) {
    const VehicleState& v0 = vehicle.state();
    if (schedule.advance(v0.time_s)) start_segment(v0.time_s, obs);
    VehicleInput in;
    open_side[0] = open_side[1] = false;
    const DriveSegment* seg = schedule.segment();
    if (ctl) {
      in = controller_input(v0, seg, obs);
    } else if (seg && seg->kind == DriveSegment::Kind::kJoystick) {
      // The paper's sketch without a controller: joystick → mixed commands → bridge duties, open loop.
      const core::SideCommands c = core::joystick_mix(board::joystick_counts(seg->joystick_throttle),
                                                      board::joystick_counts(seg->joystick_steer));
      in = bridge_input(core::bridge_encode(c.left), core::bridge_encode(c.right), v0);
      loop.reset();
    } else if (hold) {
      in.hold = {true, true, true, true};
      loop.reset();
    } else {
      in = loop.update(side_setpoints(setpoint_left, setpoint_right), v0, sc.step_s);
    }
    // The drivers act on what the bridges' pin duties give (controller in the loop, joystick); the host
    // speed loop commands motor voltages directly (an ideal source): there only their current is watched.
    const bool bridged = ctl || (seg && seg->kind == DriveSegment::Kind::kJoystick);
    double driver_i0[2];
    for (int d = 0; d < 2; ++d) {
      driver_i0[d] = drivers[d].output_current_a(v0);
      if (bridged) drivers[d].actuate(in, open_side[d], v0);
    }
    vehicle.step(in, sc.step_s);
    handle_contacts(obs);
    const VehicleState& v = vehicle.state();
    for (int d = 0; d < 2; ++d) {
      BridgeDriver& drv = drivers[d];
      const uint64_t trips = drv.shutdowns();
      const double i1 = drv.output_current_a(v);
      // (In a host-loop step the bridge idles: it cools, and a tripped one can recover.)
      drv.heat(bridged ? driver_i0[d] : 0.0, bridged ? i1 : 0.0, field.temperature_c);
      sum.driver_peak_current_a[d] = std::fmax(sum.driver_peak_current_a[d], std::fabs(i1));
      sum.driver_peak_junction_c = std::fmax(sum.driver_peak_junction_c, drv.junction_c());
      if (bridged && drv.limiting()) sum.driver_current_limit_s += sc.step_s;
      if (bridged && drv.shutdown()) sum.driver_shutdown_s += sc.step_s;
      if (drv.shutdowns() != trips) {
        ++sum.driver_thermal_shutdowns;
        if (obs) {
          char buf[128];
          std::snprintf(buf, sizeof buf, "%s driver: thermal shutdown at %.1f C junction, outputs open",
                        d == 0 ? "left" : "right", drv.junction_c());
          obs->on_event({v.time_s, "driver", buf});
        }
      }
    }
    sense(obs);
    if (ctl) emit_scans(v.time_s, obs);

    ++sum.steps;
    sum.distance_m += std::hypot(v.x_m - prev_x, v.y_m - prev_y);
    prev_x = v.x_m, prev_y = v.y_m;
    const double tilt = std::acos(std::fmin(1.0, std::cos(roll_rad(v)) * std::cos(pitch_rad(v)))) * 180.0 / M_PI;
    sum.max_tilt_deg = std::fmax(sum.max_tilt_deg, tilt);
    sum.min_stability_margin_nm = std::fmin(sum.min_stability_margin_nm, v.stability_margin_nm);
    sum.max_methane_ppm = std::fmax(sum.max_methane_ppm, field.methane_ppm);
    sum.max_co_ppm = std::fmax(sum.max_co_ppm, field.co_ppm);
    sum.max_h2s_ppm = std::fmax(sum.max_h2s_ppm, field.h2s_ppm);
    sum.min_oxygen_vol_pct = std::fmin(sum.min_oxygen_vol_pct, field.oxygen_vol_pct);
    sum.max_dose_rate_usv_h = std::fmax(sum.max_dose_rate_usv_h, field.dose_rate_usv_h);
    sum.max_temperature_c = std::fmax(sum.max_temperature_c, field.temperature_c);
    sum.energy_wh += v.bus_voltage_v * v.bus_current_a * sc.step_s / 3600.0;
    if (v.tipped_over && !prev_tipped) {
      sum.tipped_over = true;
      sum.tip_over_time_s = v.time_s;
      if (obs) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "tipped over at (%.2f, %.2f): roll %.1f deg, pitch %.1f deg", v.x_m, v.y_m,
                      roll_rad(v) * 180 / M_PI, pitch_rad(v) * 180 / M_PI);
        obs->on_event({v.time_s, "tip_over", buf});
      }
    }
    prev_tipped = v.tipped_over;
    if (++steps_since_log >= log_every) {
      steps_since_log = 0;
      record(obs);
    }
  }

  void finish() {
    const VehicleState& v = vehicle.state();
    sum.sim_time_s = v.time_s;
    sum.final_x_m = v.x_m, sum.final_y_m = v.y_m, sum.final_yaw_rad = v.yaw_rad;
    sum.final_soc = v.soc;
    sum.geiger_pulses = geiger_total;
    sum.link_bytes_corrupted = link_bytes_corrupted;
    if (board_monitor) {
      const companion::BoardLinkHealth& h = board_monitor->health();
      sum.board_telemetry = h.telemetry;
      sum.board_probe_results = h.probe_results;
      sum.board_acks = h.acks;
      sum.board_frame_errors = h.rx.truncated + h.rx.crc_errors + h.rx.oversized + h.rx.unknown_type + h.rx.bad_version +
                               h.rx.bad_length;
      sum.board_seq_gaps = h.rx.seq_gaps;
      sum.board_seismic_triggers = h.triggers_seen;
    }
  }
};

Simulation::Simulation(const Scenario& scenario, uint64_t seed)
    : impl_(std::make_unique<Impl>(scenario, seed, nullptr, nullptr)) {}
Simulation::Simulation(const Scenario& scenario, uint64_t seed, RobotController* controller, companion::Companion* companion)
    : impl_(std::make_unique<Impl>(scenario, seed, controller, companion)) {}
Simulation::~Simulation() = default;

void Simulation::step(SimObserver* observer) { impl_->step(observer); }

RunSummary Simulation::run(const RunOptions& o, SimObserver* observer) {
  const double duration = o.duration_s >= 0 ? o.duration_s : impl_->sc.duration_s;
  const uint64_t n = static_cast<uint64_t>(std::llround(duration / impl_->sc.step_s));
  const uint64_t tick = std::max<uint64_t>(1, n / 100);
  const auto t0 = std::chrono::steady_clock::now();
  impl_->record(observer);  // the initial state
  for (uint64_t k = 0; k < n; ++k) {
    impl_->step(observer);
    if (o.on_step) o.on_step();
    if (o.progress && (k + 1) % tick == 0) o.progress(impl_->vehicle.state().time_s, duration);
    if (o.stop_requested && o.stop_requested()) {
      impl_->sum.stopped_early = true;
      break;
    }
  }
  impl_->finish();
  impl_->sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return impl_->sum;
}

const Vehicle& Simulation::vehicle() const { return impl_->vehicle; }
const RunSummary& Simulation::summary() const { return impl_->sum; }
ScriptedCompanion* Simulation::companion() { return impl_->own_companion.get(); }
RobotController* Simulation::controller() { return impl_->ctl; }
const SimSensorBoard* Simulation::sensor_board() const { return impl_->sboard.get(); }

RunSummary run_scenario(const Scenario& scenario, const RunOptions& options, SimObserver* observer) {
  Simulation sim(scenario, options.override_seed ? options.seed : scenario.seed);
  return sim.run(options, observer);
}

}  // namespace sim
