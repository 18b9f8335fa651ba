#include "sim/sensors/sensor_board.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sim {

namespace {
// Sensor ids of the board's parts (the runner's are below 100).
constexpr uint64_t kIdBoardAccel = 110, kIdBoardO2 = 111, kIdBoardH2s = 112, kIdBoardNoise = 113;

void require(bool ok, const char* field, const char* range) {
  if (!ok) throw std::invalid_argument(std::string("SimSensorBoardParams: ") + field + " must be " + range);
}

// First-order approach of x to target over dt with time constant tau.
double approach(double x, double target, double dt, double tau) { return target + (x - target) * std::exp(-dt / tau); }

int16_t ads1115_counts(double mv, double mv_per_count) {
  const double c = std::floor(mv / mv_per_count);
  return static_cast<int16_t>(c > 32767 ? 32767 : (c < -32768 ? -32768 : c));
}
}  // namespace

O2Params SimSensorBoardParams::h2s_cell_params() {
  O2Params p;
  p.tau_s = 13.0;
  p.noise_std_pct = 0.1;  // ppm
  p.max_pct = 100.0;      // ppm
  p.resolution_pct = 0.1; // ppm
  p.rate_hz = 1.0;
  return p;
}

void validate(const SimSensorBoardParams& p) {
  require(core::sensor_board_params_valid(p.board), "board", "valid (core::sensor_board_params_valid)");
  require(std::isfinite(p.baud) && p.baud > 0, "baud", "> 0");
  validate(p.accel);
  validate(p.o2);
  validate(p.h2s);
  require(std::fabs(p.accel.rate_hz - p.board.seismic.sample_rate_hz) < 1e-6, "accel.rate_hz",
          "equal to board.seismic.sample_rate_hz");
  for (double v : {p.gas_adc_noise_mv, p.ina219_current_noise_a, p.probe_reach_m, p.ph_noise, p.moisture_noise_pct,
                   p.ec_noise_rel, p.probe_temperature_noise_c})
    require(std::isfinite(v) && v >= 0, "noise/reach", ">= 0 and finite");
  for (double v : {p.board_temperature_resolution_c, p.servo_travel_s, p.ph_tau_s, p.temperature_tau_s, p.moisture_tau_s,
                   p.ec_tau_s})
    require(std::isfinite(v) && v > 0, "resolution/time constant", "> 0 and finite");
}

SimSensorBoard::SimSensorBoard(const SimSensorBoardParams& p, const Fields* fields, uint64_t seed)
    : p_((validate(p), p)),
      fields_(fields),
      board_(p.board),
      accel_(p.accel, seed, kIdBoardAccel),
      o2_(p.o2, seed, kIdBoardO2),
      h2s_(p.h2s, seed, kIdBoardH2s),
      noise_(sensor_seed(seed, kIdBoardNoise)),
      byte_s_(10.0 / p.baud) {}

void SimSensorBoard::downlink(uint8_t byte, double sent_s) {
  const double arrive = std::fmax(sent_s, rx_line_free_s_) + byte_s_;
  rx_line_free_s_ = arrive;
  rx_.push_back({arrive, byte});
}

bool SimSensorBoard::take_uplink(double until_s, uint8_t* byte, double* received_s) {
  if (tx_.empty() || tx_.front().first > until_s + 1e-12) return false;
  *byte = tx_.front().second;
  *received_s = tx_.front().first;
  tx_.pop_front();
  return true;
}

void SimSensorBoard::step(double t_s, const SensorBoardTruth& truth) {
  if (t_s < last_t_s_) throw std::invalid_argument("SimSensorBoard::step: time went backwards");
  const double dt = t_s - last_t_s_;
  last_t_s_ = t_s;
  // Gas cells integrate their lag at every call.
  if (o2_.step(t_s, O2Truth{truth.oxygen_vol_pct})) gas_new_ = true;
  if (h2s_.step(t_s, O2Truth{truth.h2s_ppm})) gas_new_ = true;
  // Probe mechanics and its sensing elements.
  const double travel = dt / p_.servo_travel_s;
  probe_pos_ = board_.probe_down() ? std::fmin(1.0, probe_pos_ + travel) : std::fmax(0.0, probe_pos_ - travel);
  const SampleSite* site =
      fields_ ? fields_->site_within_reach(truth.position_W_m.x(), truth.position_W_m.y(), p_.probe_reach_m) : nullptr;
  in_sample_ = probe_pos_ >= 1.0 && site != nullptr;
  double ph_t = 7.0, moist_t = 0.0, ec_t = 0.0, temp_t = truth.temperature_c;
  if (in_sample_) {
    temp_t = site->temperature_c;
    ph_t = site->ph;
    moist_t = site->kind == SiteKind::kWater ? 100.0 : site->moisture_pct;
    // The cell measures at the sample's temperature: EC(T) = EC25 (1 + α (T − 25)).
    ec_t = site->conductivity_us_cm * (1.0 + p_.board.ec_temp_coeff_per_c * (ptemp_ - 25.0));
  }
  if (!probe_started_) {
    ptemp_ = truth.temperature_c;
    probe_started_ = true;
  }
  if (dt > 0) {
    ph_ = approach(ph_, ph_t, dt, p_.ph_tau_s);
    moisture_ = approach(moisture_, moist_t, dt, p_.moisture_tau_s);
    ec_ = approach(ec_, ec_t, dt, p_.ec_tau_s);
    ptemp_ = approach(ptemp_, temp_t, dt, p_.temperature_tau_s);
  }
  ImuTruth it;
  it.specific_force_B_mps2 = truth.specific_force_B_mps2;
  it.omega_B_radps = truth.omega_B_radps;
  it.temperature_c = truth.temperature_c;
  if (accel_.step(t_s, it)) run_loop(t_s, truth);
  // Whatever the board queued goes on the line.
  uint8_t buf[core::kBoardTxBytes];
  const size_t n = board_.take_tx(buf, sizeof buf);
  for (size_t i = 0; i < n; ++i) {
    const double arrive = std::fmax(t_s, tx_line_free_s_) + byte_s_;
    tx_line_free_s_ = arrive;
    tx_.push_back({arrive, buf[i]});
  }
}

void SimSensorBoard::run_loop(double t_s, const SensorBoardTruth& truth) {
  while (!rx_.empty() && rx_.front().first <= t_s + 1e-12) {
    board_.receive(rx_.front().second);
    rx_.pop_front();
  }
  const core::SensorBoardParams& bp = p_.board;
  core::SensorBoardInputs in;
  in.now_ms = static_cast<uint32_t>(static_cast<uint64_t>(std::llround(t_s * 1000.0)));
  const ImuReading& r = accel_.reading();
  in.accel_new = true;
  in.accel_ok = r.accel_valid;
  for (int k = 0; k < 3; ++k) in.accel_mps2[k] = static_cast<core::real>(r.accel_mps2[k]);
  if (gas_new_) {
    gas_new_ = false;
    in.gas_new = true;
    const O2Reading& o = o2_.reading();
    const O2Reading& h = h2s_.reading();
    in.o2_ok = o.valid && std::isfinite(o.oxygen_vol_pct);
    in.h2s_ok = h.valid && std::isfinite(h.oxygen_vol_pct);
    const double o2_mv = bp.o2_zero_mv + bp.o2_mv_per_pct * o.oxygen_vol_pct + noise_.gaussian(p_.gas_adc_noise_mv);
    const double h2s_mv = bp.h2s_zero_mv + bp.h2s_mv_per_ppm * h.oxygen_vol_pct + noise_.gaussian(p_.gas_adc_noise_mv);
    in.o2_counts = in.o2_ok ? ads1115_counts(o2_mv, bp.adc_mv_per_count) : 0;
    in.h2s_counts = in.h2s_ok ? ads1115_counts(h2s_mv, bp.adc_mv_per_count) : 0;
  }
  // INA219: bus voltage in 4 mV steps, current in 1 mA steps (10 mΩ shunt, ±32 A).
  in.power_ok = std::isfinite(truth.bus_voltage_v) && std::isfinite(truth.bus_current_a);
  if (in.power_ok) {
    const double mv = std::floor(std::fmax(0.0, truth.bus_voltage_v) * 1000.0 / 4.0) * 4.0;
    in.battery_mv = static_cast<uint16_t>(std::fmin(mv, 26000.0));
    const double ma = std::round((truth.bus_current_a + noise_.gaussian(p_.ina219_current_noise_a)) * 1000.0);
    in.battery_ma = static_cast<int16_t>(std::fmax(-32000.0, std::fmin(32000.0, ma)));
  }
  in.temperature_ok = std::isfinite(truth.temperature_c);
  in.board_temperature_c = static_cast<core::real>(
      std::floor(truth.temperature_c / p_.board_temperature_resolution_c) * p_.board_temperature_resolution_c);
  // The probe's sensors, as the board reads them.
  in.probe_ok = true;
  const double moist = moisture_ + noise_.gaussian(p_.moisture_noise_pct);
  const double counts = bp.moisture_dry_counts + (bp.moisture_wet_counts - bp.moisture_dry_counts) * moist / 100.0;
  in.moisture_counts = static_cast<uint16_t>(std::fmax(0.0, std::fmin(1023.0, std::round(counts))));
  const double ph = ph_ + noise_.gaussian(p_.ph_noise);
  const double slope = bp.ph_mv_per_ph_25c * (ptemp_ + 273.15) / 298.15;
  in.ph_mv = static_cast<core::real>(bp.ph7_mv - slope * (ph - 7.0));
  in.ec_mv = static_cast<core::real>(std::fmax(0.0, ec_ * (1.0 + noise_.gaussian(p_.ec_noise_rel))) / bp.ec_us_cm_per_mv);
  in.probe_temperature_c = static_cast<core::real>(
      std::round((ptemp_ + noise_.gaussian(p_.probe_temperature_noise_c)) * 16.0) / 16.0);  // DS18B20: 1/16 °C
  board_.step(in);
}

}  // namespace sim
