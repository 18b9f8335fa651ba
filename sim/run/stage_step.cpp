#include "sim/run/simulation_impl.h"

namespace sim {

void Simulation::Impl::step(SimObserver* obs) {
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
  if (v.time_s >= next_path_s) {
    if (path_t.size() >= kMaxPathSamples) {
      for (std::vector<double>* p : {&path_t, &path_x, &path_y, &path_yaw}) {
        for (size_t i = 0; 2 * i < p->size(); ++i) (*p)[i] = (*p)[2 * i];
        p->resize((p->size() + 1) / 2);
      }
      path_period_s *= 2;
    }
    path_t.push_back(v.time_s), path_x.push_back(v.x_m), path_y.push_back(v.y_m), path_yaw.push_back(v.yaw_rad);
    next_path_s = v.time_s + path_period_s - 0.5 * sc.step_s;
  }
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

VehicleInput Simulation::Impl::controller_input(const VehicleState& v0, const DriveSegment* seg, SimObserver* obs) {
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

// Motor voltages for the bridge outputs: PWM average of the duties at the bus voltage (core::
// bridge_voltage_v); a coasting (open) bridge gets each motor's own back-EMF, so that its current decays
// to zero through L/R instead of the motor being shorted (sim::VehicleInput has no open-circuit input).
// The side's driver (step()) then limits the current or opens the outputs.
VehicleInput Simulation::Impl::bridge_input(const core::BridgeOutput& left, const core::BridgeOutput& right, const VehicleState& v) {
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

void Simulation::Impl::build_frame(const VehicleState& v, const DriveSegment* seg) {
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

// Mode changes and newly latched faults the robot reports, as events.
void Simulation::Impl::report_controller(double t, SimObserver* obs) {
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

void Simulation::Impl::emit_scans(double t, SimObserver* obs) {
  while (!pending_scans.empty() && pending_scans.front().rec.t_s <= t + 1e-12) {
    ++sum.scan_points;
    if (obs) obs->on_scan(pending_scans.front().rec);
    pending_scans.pop_front();
  }
}

bool Simulation::Impl::step_pulse(double, bool) {
  last_index = ctl_stepper.step_pulse();
  return last_index;
}

RangeReading Simulation::Impl::measure_range(double t_s) {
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

bool Simulation::Impl::take_downlink(double until_s, uint8_t* byte, double* sent_s) {
  if (downlink.empty() || downlink.front().first > until_s + 1e-12) return false;
  *byte = downlink.front().second;
  *sent_s = downlink.front().first;
  downlink.pop_front();
  return true;
}

void Simulation::Impl::uplink(uint8_t byte, double t_s) {
  monitor->receive(byte, t_s);  // what the robot sent (the simulator's events)
  comp->receive(through_line(byte), t_s);
}

// One byte through the serial line: with byte_error_rate one of its bits flips.
uint8_t Simulation::Impl::through_line(uint8_t b) {
  if (sc.controller.byte_error_rate > 0 && link_noise.bernoulli(sc.controller.byte_error_rate)) {
    ++link_bytes_corrupted;
    return uint8_t(b ^ (1u << unsigned(link_noise.uniform() * 8.0)));
  }
  return b;
}

}  // namespace sim
