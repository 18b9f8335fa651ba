#include "sim/sensors/sensor_gas.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sim {

// --- MQ -------------------------------------------------------------------------------------------

MqParams mq4_methane_params() {
  MqParams p;
  p.gas = "CH4";
  p.curve_b = 0.36;
  p.curve_a = std::pow(1000.0, p.curve_b);
  p.clean_air_ratio = 4.4;
  return p;
}

MqParams mq7_co_params() {
  MqParams p;
  p.gas = "CO";
  p.curve_b = 0.66;
  p.curve_a = std::pow(100.0, p.curve_b);
  p.clean_air_ratio = 27.0;
  return p;
}

MqParams mq136_h2s_params() {
  MqParams p;
  p.gas = "H2S";
  p.curve_b = 0.28;
  p.curve_a = std::pow(10.0, p.curve_b);
  p.clean_air_ratio = 3.6;
  return p;
}

void validate(const MqParams& p) {
  const char* who = "MqParams";
  require_positive(p.curve_a, who, "curve_a");
  require_positive(p.curve_b, who, "curve_b");
  require_positive(p.clean_air_ratio, who, "clean_air_ratio");
  require_positive(p.r0_ohm, who, "r0_ohm");
  require_positive(p.load_ohm, who, "load_ohm");
  require_positive(p.supply_v, who, "supply_v");
  require_positive(p.adc_ref_v, who, "adc_ref_v");
  if (p.adc_bits < 1 || p.adc_bits > 16) throw std::invalid_argument("MqParams: adc_bits must be in [1, 16]");
  require_non_negative(p.tau_rise_s, who, "tau_rise_s");
  require_non_negative(p.tau_fall_s, who, "tau_fall_s");
  require_non_negative(p.warmup_s, who, "warmup_s");
  require_finite(p.power_on_s, who, "power_on_s");
  require_non_negative(p.noise_std_v, who, "noise_std_v");
  require_positive(p.rate_hz, who, "rate_hz");
  validate(p.faults, who);
}

double mq_resistance_ratio(const MqParams& p, double c_ppm) {
  if (std::isnan(c_ppm)) return c_ppm;
  if (!(c_ppm > 0.0)) return p.clean_air_ratio;
  const double r = p.curve_a * std::pow(c_ppm, -p.curve_b);
  return r < p.clean_air_ratio ? r : p.clean_air_ratio;
}

double mq_voltage_from_ratio(const MqParams& p, double ratio) {
  return p.supply_v * p.load_ohm / (p.load_ohm + p.r0_ohm * ratio);
}

double mq_voltage(const MqParams& p, double c_ppm) { return mq_voltage_from_ratio(p, mq_resistance_ratio(p, c_ppm)); }

double mq_concentration_from_voltage(const MqParams& p, double v) {
  if (std::isnan(v)) return v;
  if (v <= 0.0) return 0.0;
  if (v >= p.supply_v) return std::numeric_limits<double>::infinity();
  const double rs = p.load_ohm * (p.supply_v - v) / v;
  const double ratio = rs / p.r0_ohm;
  if (ratio >= p.clean_air_ratio) return 0.0;
  return std::pow(ratio / p.curve_a, -1.0 / p.curve_b);
}

uint16_t adc_count(double v, double ref_v, int bits) {
  if (bits < 1 || bits > 16 || !(ref_v > 0.0)) throw std::invalid_argument("adc_count: bits in [1, 16] and ref_v > 0");
  const double full = std::ldexp(1.0, bits);  // 2^bits
  if (std::isnan(v)) return 0;
  const double c = std::floor(v / ref_v * full);
  if (c <= 0.0) return 0;
  if (c >= full - 1.0) return static_cast<uint16_t>(full - 1.0);
  return static_cast<uint16_t>(c);
}

MqGasSensor::MqGasSensor(const MqParams& p, uint64_t scenario_seed, uint64_t sensor_id)
    : p_((validate(p), p)),
      clock_(p.rate_hz),
      noise_(sensor_seed(scenario_seed, sensor_id, RngStream::kNoise)),
      faults_(p.faults, sensor_seed(scenario_seed, sensor_id, RngStream::kFaults), 1, "MqParams") {}

bool MqGasSensor::step(double t_s, const GasTruth& truth) {
  const bool due = clock_.step(t_s);  // throws on bad time before any state changes
  const double c = truth.concentration_ppm > 0.0 ? truth.concentration_ppm : 0.0;  // NaN → 0
  if (started_) {
    const double tau = c >= lagged_ppm_ ? p_.tau_rise_s : p_.tau_fall_s;
    lagged_ppm_ = first_order_lag_step(lagged_ppm_, c, t_s - last_t_s_, tau);
  }
  started_ = true;
  last_t_s_ = t_s;
  if (!due) return false;
  double v = mq_voltage(p_, lagged_ppm_) + noise_.gaussian(p_.noise_std_v);
  v = v < 0.0 ? 0.0 : (v > p_.supply_v ? p_.supply_v : v);
  bool ok = false;
  faults_active_ = faults_.process(t_s, &v, &ok);
  if (ok) {
    reading_.voltage_v = v;
    reading_.adc = adc_count(v, p_.adc_ref_v, p_.adc_bits);
    reading_.t_s = t_s;
  }
  reading_.valid = ok && warmed_up(t_s);
  return true;
}

// --- O2 -------------------------------------------------------------------------------------------

void validate(const O2Params& p) {
  const char* who = "O2Params";
  require_non_negative(p.tau_s, who, "tau_s");
  require_non_negative(p.noise_std_pct, who, "noise_std_pct");
  require_finite(p.bias_pct, who, "bias_pct");
  require_positive(p.max_pct, who, "max_pct");
  require_non_negative(p.resolution_pct, who, "resolution_pct");
  require_positive(p.rate_hz, who, "rate_hz");
  validate(p.faults, who);
}

O2Sensor::O2Sensor(const O2Params& p, uint64_t scenario_seed, uint64_t sensor_id)
    : p_((validate(p), p)),
      clock_(p.rate_hz),
      noise_(sensor_seed(scenario_seed, sensor_id, RngStream::kNoise)),
      faults_(p.faults, sensor_seed(scenario_seed, sensor_id, RngStream::kFaults), 1, "O2Params") {}

bool O2Sensor::step(double t_s, const O2Truth& truth) {
  const bool due = clock_.step(t_s);
  // A non-finite truth leaves the lag state alone (it would stay NaN for ever) and reads NaN.
  const bool truth_ok = std::isfinite(truth.oxygen_vol_pct);
  if (truth_ok) {
    if (!started_) {
      lagged_pct_ = truth.oxygen_vol_pct;
      started_ = true;
    } else {
      lagged_pct_ = first_order_lag_step(lagged_pct_, truth.oxygen_vol_pct, t_s - last_t_s_, p_.tau_s);
    }
  }
  last_t_s_ = t_s;
  if (!due) return false;
  const double n = noise_.gaussian(p_.noise_std_pct);
  double v = truth_ok ? lagged_pct_ + p_.bias_pct + n : std::numeric_limits<double>::quiet_NaN();
  if (!std::isnan(v)) {
    v = v < 0.0 ? 0.0 : (v > p_.max_pct ? p_.max_pct : v);
    if (p_.resolution_pct > 0.0) v = std::round(v / p_.resolution_pct) * p_.resolution_pct;
  }
  bool ok = false;
  faults_active_ = faults_.process(t_s, &v, &ok);
  if (ok) {
    reading_.oxygen_vol_pct = v;
    reading_.t_s = t_s;
  }
  reading_.valid = ok;
  return true;
}

}  // namespace sim
