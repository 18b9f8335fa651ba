#include "sim/run/simulation_impl.h"

namespace sim {

void Simulation::Impl::sense(SimObserver* obs) {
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
void Simulation::Impl::sense_board(double t, const ImuTruth& it) {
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

// The seismic detector's gate inputs: the largest |wheel speed| the encoders measured since the last IMU
// sample (rad/s; NaN while an encoder has no reading), and the commanded side speeds (NaN for an
// open-loop joystick segment, which has none).
double Simulation::Impl::seismic_measured_radps(double t) {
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

bool Simulation::Impl::seismic_command_known() const {
  const DriveSegment* seg = schedule.segment();
  return ctl || !seg || seg->kind != DriveSegment::Kind::kJoystick;
}

void Simulation::Impl::fault_event(int k, const char* name, FaultFlags now, double t, SimObserver* obs) {
  if (now != prev_faults[k] && now != kFaultNone && obs)
    obs->on_event({t, "fault", std::string(name) + ": " + fault_flags_string(now)});
  prev_faults[k] = now;
}

// The ranger's position in the horizontal plane, and the distance its cone sees along body yaw
// beam_B (m; +inf for no return).
Vec2 Simulation::Impl::ranger_origin_2d(const VehicleState& v) const {
  const double x = sc.sensors.range_mount.x_m;
  return Vec2(v.x_m + x * v.cos_yaw, v.y_m + x * v.sin_yaw);
}

double Simulation::Impl::cone_distance_m(const VehicleState& v, double beam_B) {
  const RangerMount& m = sc.sensors.range_mount;
  const Eigen::Matrix3d R_WB = rotation_WB(v);
  const Eigen::Vector3d origin = Eigen::Vector3d(v.x_m, v.y_m, v.z_m) + R_WB * Eigen::Vector3d(m.x_m, 0.0, m.height_m);
  return cone.cast(origin, RangeCone::sensor_frame(R_WB, beam_B, m), sc.sensors.scanner.ranger.max_range_m * 1.5).distance_m;
}

}  // namespace sim
