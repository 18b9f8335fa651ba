// The record stage: the log's sample columns and scan columns, each defined once — its name and where its
// value comes from side by side — so that the header (sample_columns, scan_columns) and the rows cannot
// drift apart.
#include "sim/run/simulation_impl.h"

#include <stdexcept>

namespace sim {

namespace {

const char* const kWheelNames[4] = {"fl", "rl", "fr", "rr"};  // VehicleState's wheel order
const char* const kSideNames[2] = {"left", "right"};

}  // namespace

// Every sample column in order: put(pattern, part, value) with the name pattern (one %s for `part` when
// part is not null) and a callable giving the value. m == nullptr lists the columns only: no value is
// asked for.
template <class Put>
void Simulation::Impl::sample_columns_of(const Impl* m, Put&& put) {
  const VehicleState* v = m ? &m->vehicle.state() : nullptr;
  put("t_s", nullptr, [&] { return v->time_s; });
  put("x_m", nullptr, [&] { return v->x_m; });
  put("y_m", nullptr, [&] { return v->y_m; });
  put("z_m", nullptr, [&] { return v->z_m; });
  put("yaw_rad", nullptr, [&] { return v->yaw_rad; });
  put("roll_rad", nullptr, [&] { return roll_rad(*v); });
  put("pitch_rad", nullptr, [&] { return pitch_rad(*v); });
  put("vx_mps", nullptr, [&] { return v->vx_mps; });
  put("vy_mps", nullptr, [&] { return v->vy_mps; });
  put("omega_radps", nullptr, [&] { return v->omega_radps; });
  for (int i = 0; i < 4; ++i) put("wheel_speed_%s_radps", kWheelNames[i], [&, i] { return v->wheel_speed_radps[i]; });
  for (int i = 0; i < 4; ++i) put("motor_current_%s_a", kWheelNames[i], [&, i] { return v->motor_current_a[i]; });
  for (int i = 0; i < 4; ++i) put("motor_voltage_%s_v", kWheelNames[i], [&, i] { return v->motor_voltage_v[i]; });
  for (int i = 0; i < 4; ++i) put("normal_load_%s_n", kWheelNames[i], [&, i] { return v->normal_n[i]; });
  for (int i = 0; i < 4; ++i) put("slip_x_%s_mps", kWheelNames[i], [&, i] { return v->slip_x_mps[i]; });
  for (int i = 0; i < 4; ++i) put("slip_y_%s_mps", kWheelNames[i], [&, i] { return v->slip_y_mps[i]; });
  put("setpoint_left_radps", nullptr, [&] { return m->setpoint_left; });
  put("setpoint_right_radps", nullptr, [&] { return m->setpoint_right; });
  put("soc", nullptr, [&] { return v->soc; });
  put("bus_voltage_v", nullptr, [&] { return v->bus_voltage_v; });
  put("bus_current_a", nullptr, [&] { return v->bus_current_a; });
  put("stability_margin_nm", nullptr, [&] { return v->stability_margin_nm; });
  put("tipped_over", nullptr, [&] { return v->tipped_over ? 1.0 : 0.0; });
  put("collisions", nullptr, [&] { return double(m->sum.collisions); });
  put("truth_methane_ppm", nullptr, [&] { return m->field.methane_ppm; });
  put("truth_co_ppm", nullptr, [&] { return m->field.co_ppm; });
  put("truth_h2s_ppm", nullptr, [&] { return m->field.h2s_ppm; });
  put("truth_oxygen_vol_pct", nullptr, [&] { return m->field.oxygen_vol_pct; });
  put("truth_dose_rate_usv_h", nullptr, [&] { return m->field.dose_rate_usv_h; });
  put("truth_temperature_c", nullptr, [&] { return m->field.temperature_c; });
  for (int i = 0; i < 4; ++i)
    put("encoder_%s_count", kWheelNames[i], [&, i] {
      const EncoderReading& e = m->encoders[i].reading();
      return e.valid ? double(e.count) : NAN;
    });
  const ImuReading* imu = m ? &m->imu.reading() : nullptr;
  put("gyro_z_radps", nullptr, [&] { return imu->gyro_valid ? imu->gyro_radps.z() : NAN; });
  put("accel_x_mps2", nullptr, [&] { return imu->accel_valid ? imu->accel_mps2[0] : NAN; });
  put("accel_y_mps2", nullptr, [&] { return imu->accel_valid ? imu->accel_mps2[1] : NAN; });
  put("accel_z_mps2", nullptr, [&] { return imu->accel_valid ? imu->accel_mps2[2] : NAN; });
  put("imu_valid", nullptr, [&] { return imu->gyro_valid && imu->accel_valid ? 1.0 : 0.0; });
  put("methane_sensor_v", nullptr, [&] { return m->methane.reading().valid ? m->methane.reading().voltage_v : NAN; });
  put("co_sensor_v", nullptr, [&] { return m->co.reading().valid ? m->co.reading().voltage_v : NAN; });
  put("h2s_sensor_v", nullptr, [&] { return m->h2s.reading().valid ? m->h2s.reading().voltage_v : NAN; });
  put("methane_estimate_ppm", nullptr, [&] {
    return m->methane.reading().valid ? mq_concentration_from_voltage(m->sc.sensors.methane, m->methane.reading().voltage_v)
                                      : NAN;
  });
  put("geiger_pulses_total", nullptr, [&] { return double(m->geiger_total); });
  put("temperature_c", nullptr, [&] {
    return m->temperature.reading().valid ? m->temperature.reading().temperature_c : NAN;
  });
  put("temperature_valid", nullptr, [&] { return m->temperature.reading().valid ? 1.0 : 0.0; });
  put("vibration_rms_mps2", nullptr, [&] { return m->vibration.rms_mps2(); });
  put("seismic_trigger", nullptr, [&] { return m->seismic.triggered() ? 1.0 : 0.0; });
  for (int d = 0; d < 2; ++d) put("driver_current_%s_a", kSideNames[d], [&, d] { return m->drivers[d].output_current_a(*v); });
  for (int d = 0; d < 2; ++d) put("driver_junction_%s_c", kSideNames[d], [&, d] { return m->drivers[d].junction_c(); });
}

const std::vector<std::string>& sample_columns() {
  static const std::vector<std::string> cols = [] {
    std::vector<std::string> c;
    Simulation::Impl::sample_columns_of(nullptr, [&](const char* pattern, const char* part, auto&&) {
      char buf[64];
      if (part) std::snprintf(buf, sizeof buf, pattern, part);
      c.emplace_back(part ? buf : pattern);
    });
    if (c.size() > sizeof(SimSample::values) / sizeof(double))
      throw std::logic_error("sample_columns: more columns than SimSample holds");
    return c;
  }();
  return cols;
}

void Simulation::Impl::record(SimObserver* obs) {
  SimSample s{};
  int n = 0;
  sample_columns_of(this, [&](const char*, const char*, auto&& value) { s.values[n++] = double(value()); });
  s.count = n;
  if (obs) obs->on_sample(s);
}

const std::vector<LogColumn>& scan_columns() {
  static const std::vector<LogColumn> cols = {{"t_s", "REAL"},      {"beam_yaw_b_rad", "REAL"}, {"range_m", "REAL"},
                                              {"status", "INTEGER"}, {"valid", "INTEGER"},      {"hit_x_m", "REAL"},
                                              {"hit_y_m", "REAL"},   {"index_pass", "INTEGER"}};
  return cols;
}

size_t scan_values(const ScanRecord& r, double* out) {
  const double v[kScanColumnCount] = {r.t_s,      r.beam_yaw_B_rad, r.range_m, double(r.status), r.valid ? 1.0 : 0.0,
                                      r.hit_x_m, r.hit_y_m,       r.index ? 1.0 : 0.0};
  std::copy(v, v + kScanColumnCount, out);
  return kScanColumnCount;
}

}  // namespace sim
