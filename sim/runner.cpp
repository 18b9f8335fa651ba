#include "sim/runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/kinematics.h"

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
                          "temperature_c", "temperature_valid", "vibration_rms_mps2", "seismic_trigger"})
      c.emplace_back(s);
    return c;
  }();
  return cols;
}

namespace {

// Sensor ids: distinct per sensor so every stream has its own seed.
enum SensorId : uint64_t {
  kIdEncoder0 = 10, kIdImu = 20, kIdScanner = 30, kIdMethane = 40, kIdCo = 41, kIdH2s = 42, kIdGeiger = 50,
  kIdTemperature = 60,
};

// Where the sensors sit on the body (m): the scanner on the top plate ahead of the centre, the gas
// sensors and probes on the mast.
constexpr double kScannerX_m = 0.10, kScannerZ_m = 0.20, kMastZ_m = 0.30;

}  // namespace

struct Simulation::Impl {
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
  StaLtaTrigger seismic;
  RunSummary sum;
  FieldSample field;            // truth at the mast, refreshed at 100 Hz
  double next_field_s = 0;
  double prev_roll = 0, prev_pitch = 0;
  bool in_contact = false;
  bool prev_tipped = false;
  size_t segment = 0;
  double segment_end_s = 0;
  double setpoint_left = 0, setpoint_right = 0;
  bool hold = false;
  uint64_t log_every = 1, steps_since_log = 0;
  uint64_t geiger_total = 0;
  double prev_x = 0, prev_y = 0;
  FaultFlags prev_faults[9] = {};

  Impl(const Scenario& s, uint64_t seed)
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
        seismic(StaLtaParams{s.sensors.imu.rate_hz, 0.5, 10.0, 4.0, 1.5}) {
    log_every = std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1.0 / (s.log_rate_hz * s.step_s))));
    prev_x = s.start_x_m;
    prev_y = s.start_y_m;
    start_segment(0.0, nullptr);
    const VehicleState& v = vehicle.state();
    field = sc.fields->sample(mast_position(v), 0.0);
    sum.min_stability_margin_nm = v.stability_margin_nm;
  }

  Eigen::Vector3d mast_position(const VehicleState& v) const { return Eigen::Vector3d(v.x_m, v.y_m, v.z_m + kMastZ_m); }

  void start_segment(double t, SimObserver* obs) {
    hold = true;
    setpoint_left = setpoint_right = 0;
    if (segment >= sc.drive.size()) {
      segment_end_s = 1e300;
      return;
    }
    const DriveSegment& d = sc.drive[segment];
    segment_end_s = t + d.duration_s;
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
        seismic.push(vibration_signal_mps2(r.accel_mps2));
        if (seismic.rising_edge()) {
          ++sum.seismic_triggers;
          if (obs) obs->on_event({t, "seismic", "STA/LTA trigger on the accelerometer"});
        }
      }
    }
    fault_event(0, "imu_gyro", imu.gyro_faults(), t, obs);
    if (sc.sensors.scanner_enabled) {
      const double beam = v.yaw_rad + scanner.beam_yaw_B_rad();
      const Vec2 origin(v.x_m + kScannerX_m * v.cos_yaw, v.y_m + kScannerX_m * v.sin_yaw);
      const double max_m = sc.sensors.scanner.ranger.max_range_m * 1.5;
      const RayHit hit = sc.obstacles->ray_cast(origin, beam, max_m);
      const double d = hit.hit ? hit.distance_m : INFINITY;
      (void)kScannerZ_m;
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
    fault_event(5, "geiger", geiger.active_faults(), t, obs);
    temperature.step(t, TemperatureTruth{field.temperature_c});
    fault_event(6, "temperature", temperature.active_faults(), t, obs);
    fault_event(7, "encoder", encoders[0].active_faults(), t, obs);
    fault_event(8, "imu_accel", imu.accel_faults(), t, obs);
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
    s.count = n;
    if (obs) obs->on_sample(s);
  }

  void step(SimObserver* obs) {
    const VehicleState& v0 = vehicle.state();
    if (v0.time_s + 1e-12 >= segment_end_s) {
      ++segment;
      start_segment(v0.time_s, obs);
    }
    VehicleInput in;
    if (hold) {
      in.hold = {true, true, true, true};
      loop.reset();
    } else {
      in = loop.update(side_setpoints(setpoint_left, setpoint_right), v0, sc.step_s);
    }
    vehicle.step(in, sc.step_s);
    handle_contacts(obs);
    const VehicleState& v = vehicle.state();
    sense(obs);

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
  }
};

Simulation::Simulation(const Scenario& scenario, uint64_t seed) : impl_(std::make_unique<Impl>(scenario, seed)) {}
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
    if (o.progress && (k + 1) % tick == 0) o.progress(impl_->vehicle.state().time_s, duration);
  }
  impl_->finish();
  impl_->sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return impl_->sum;
}

const Vehicle& Simulation::vehicle() const { return impl_->vehicle; }
const RunSummary& Simulation::summary() const { return impl_->sum; }

RunSummary run_scenario(const Scenario& scenario, const RunOptions& options, SimObserver* observer) {
  Simulation sim(scenario, options.override_seed ? options.seed : scenario.seed);
  return sim.run(options, observer);
}

}  // namespace sim
