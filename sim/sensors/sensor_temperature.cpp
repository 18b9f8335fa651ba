#include "sim/sensors/sensor_temperature.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace sim {

double ds18b20_lsb_c(int bits) {
  if (bits < 9 || bits > 12) throw std::invalid_argument("DS18B20: resolution_bits must be in [9, 12]");
  return 0.5 / static_cast<double>(1 << (bits - 9));
}

double ds18b20_conversion_s(int bits) {
  if (bits < 9 || bits > 12) throw std::invalid_argument("DS18B20: resolution_bits must be in [9, 12]");
  return 0.09375 * static_cast<double>(1 << (bits - 9));
}

int16_t ds18b20_raw(double t_c, int bits) {
  const double lsb = ds18b20_lsb_c(bits);
  if (std::isnan(t_c)) return kDs18b20PowerOnRaw;
  const double clipped = t_c < -55.0 ? -55.0 : (t_c > 125.0 ? 125.0 : t_c);
  const double steps = std::round(clipped / lsb);  // in LSBs of this resolution
  return static_cast<int16_t>(std::lround(steps * lsb * 16.0));
}

void validate(const TemperatureParams& p) {
  const char* who = "TemperatureParams";
  if (p.resolution_bits < 9 || p.resolution_bits > 12) {
    throw std::invalid_argument("TemperatureParams: resolution_bits must be in [9, 12]");
  }
  require_non_negative(p.tau_s, who, "tau_s");
  require_non_negative(p.noise_std_c, who, "noise_std_c");
  require_finite(p.bias_c, who, "bias_c");
  require_finite(p.min_c, who, "min_c");
  require_finite(p.max_c, who, "max_c");
  if (!(p.min_c < p.max_c)) throw std::invalid_argument("TemperatureParams: min_c must be < max_c");
  if (p.min_c < -55.0 || p.max_c > 125.0) {
    throw std::invalid_argument("TemperatureParams: [min_c, max_c] must lie within the DS18B20's [-55, 125] degC");
  }
  require_positive(p.rate_hz, who, "rate_hz");
  validate(p.faults, who);
}

TemperatureProbe::TemperatureProbe(const TemperatureParams& p, uint64_t scenario_seed, uint64_t sensor_id)
    : p_((validate(p), p)),
      clock_(std::fmin(p.rate_hz, 1.0 / ds18b20_conversion_s(p.resolution_bits))),
      noise_(sensor_seed(scenario_seed, sensor_id, RngStream::kNoise)),
      faults_(p.faults, sensor_seed(scenario_seed, sensor_id, RngStream::kFaults), 1, "TemperatureParams") {}

bool TemperatureProbe::step(double t_s, const TemperatureTruth& truth) {
  const bool due = clock_.step(t_s);
  const bool truth_ok = std::isfinite(truth.temperature_c);
  if (truth_ok) {
    if (!started_) {
      lagged_c_ = truth.temperature_c;
      started_ = true;
    } else {
      lagged_c_ = first_order_lag_step(lagged_c_, truth.temperature_c, t_s - last_t_s_, p_.tau_s);
    }
  }
  last_t_s_ = t_s;
  if (!due) return false;
  const double n = noise_.gaussian(p_.noise_std_c);
  double v = truth_ok ? lagged_c_ + p_.bias_c + n : std::numeric_limits<double>::quiet_NaN();
  if (!std::isnan(v)) v = v < p_.min_c ? p_.min_c : (v > p_.max_c ? p_.max_c : v);
  bool ok = false;
  faults_active_ = faults_.process(t_s, &v, &ok);
  if (ok) {
    reading_.raw = ds18b20_raw(v, p_.resolution_bits);
    // Report what the register says (quantised, and clipped to the chip's range), or NaN.
    reading_.temperature_c = std::isnan(v) ? v : ds18b20_celsius(reading_.raw);
    reading_.t_s = t_s;
  }
  reading_.valid = ok;
  return true;
}

}  // namespace sim
