#include "sim/run/simulation_impl.h"

#include <cmath>

#include "sim/vehicle/turn.h"

#include <chrono>

namespace sim {

Simulation::Impl::Impl(const Scenario& s, uint64_t seed, RobotController* external, companion::Companion* external_companion)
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

// The drivers' ambient at the start: the temperature field at the start pose.
double Simulation::Impl::ambient_c(const Scenario& s) {
  return s.fields->sample(Eigen::Vector3d(s.start_x_m, s.start_y_m, kMastZ_m), 0.0).temperature_c;
}

void Simulation::Impl::start_segment(double t, SimObserver* obs) {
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

void Simulation::Impl::finish() {
  const VehicleState& v = vehicle.state();
  sum.sim_time_s = v.time_s;
  sum.final_x_m = v.x_m, sum.final_y_m = v.y_m, sum.final_yaw_rad = v.yaw_rad;
  sum.final_soc = v.soc;
  sum.geiger_pulses = geiger_total;
  sum.link_bytes_corrupted = link_bytes_corrupted;
  // The steady turn of the second half (a quarter turn at least, or there is no circle to speak of).
  size_t from = 0;
  while (from < path_t.size() && path_t[from] < 0.5 * v.time_s) ++from;
  if (path_t.size() - from >= 20 && std::fabs(path_yaw.back() - path_yaw[from]) >= M_PI / 2) {
    const std::vector<double> x(path_x.begin() + long(from), path_x.end()), y(path_y.begin() + long(from), path_y.end());
    const CircleFit c = fit_circle(x, y);
    if (c.ok) {
      sum.turn_radius_m = c.radius_m;
      sum.turn_fit_rms_m = c.rms_m;
      sum.turn_yaw_rate_radps = (path_yaw.back() - path_yaw[from]) / (path_t.back() - path_t[from]);
    }
  }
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
