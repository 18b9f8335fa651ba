#pragma once
/// \file sensor_temperature.h
/// Temperature probe modelled on the DS18B20 (1-Wire digital thermometer in a steel sleeve): thermal lag,
/// noise, calibration offset, 9–12-bit resolution (0.0625 °C at 12 bits), conversion time that limits the
/// rate (750 ms at 12 bits), range −55…+125 °C. See docs/sensors.md.
#include <cstdint>

#include "sim/sensors/sensor_common.h"

namespace sim {

/// Probe parameters. Defaults: DS18B20 at 12 bits; lag and noise are assumptions for a sleeved probe
/// in moving air.
struct TemperatureParams {
  int resolution_bits = 12;      ///< 9..12: LSB = 0.5 °C / 2^(bits − 9)
  double tau_s = 20.0;           ///< first-order thermal time constant of the probe (s), ≥ 0
  double noise_std_c = 0.02;     ///< white noise before quantisation (°C), ≥ 0
  double bias_c = 0.0;           ///< calibration offset (°C); the datasheet allows ±0.5 °C
  double min_c = -55.0;          ///< lower end of the range: readings clip here (°C), ≥ −55
  double max_c = 125.0;          ///< upper end of the range: readings clip here (°C), > min_c, ≤ 125
  /// Requested rate (Hz), > 0; the actual rate is min(rate_hz, 1 / conversion time).
  double rate_hz = 1.0;
  /// Faults on the temperature (°C). Under a NaN fault temperature_c is NaN and raw is 0x0550 (85 °C),
  /// the DS18B20's power-on value, which is what a failed conversion really reads.
  FaultConfig faults;
};

/// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const TemperatureParams& p);

/// LSB at a resolution (°C): 0.5 / 2^(bits − 9). bits in 9..12 (throws std::invalid_argument otherwise).
double ds18b20_lsb_c(int resolution_bits);
/// Conversion time at a resolution (s): 93.75 ms · 2^(bits − 9) (750 ms at 12 bits).
double ds18b20_conversion_s(int resolution_bits);
/// Temperature → scratchpad value (1/16 °C units, two's complement): rounded to the resolution's LSB
/// (the low bits are 0 below 12 bits) and clipped to [min, max] of the DS18B20 (−55, +125 °C).
/// NaN gives 0x0550 (85 °C, the power-on reset value).
int16_t ds18b20_raw(double temperature_c, int resolution_bits);
/// Scratchpad value → °C: raw / 16.
inline double ds18b20_celsius(int16_t raw) { return raw / 16.0; }
constexpr int16_t kDs18b20PowerOnRaw = 0x0550;  ///< 85 °C

/// Truth for the probe.
struct TemperatureTruth {
  double temperature_c = 20.0;  ///< temperature of the medium around the probe (°C)
};

/// The probe's output.
struct TemperatureReading {
  double t_s = 0.0;            ///< sample time (s)
  double temperature_c = 0.0;  ///< reported temperature (°C), a multiple of the LSB unless NaN
  int16_t raw = 0;             ///< scratchpad value (1/16 °C)
  bool valid = false;          ///< false before the first sample and on dropout
};

/// The probe: lag integrated at every call (starts equilibrated at the first truth), sampled at
/// min(rate_hz, 1/conversion time).
class TemperatureProbe {
 public:
  /// Validates p (throws std::invalid_argument).
  TemperatureProbe(const TemperatureParams& p, uint64_t scenario_seed, uint64_t sensor_id);
  /// Advances to t_s (non-decreasing; throws otherwise); true on a new sample. A non-finite truth
  /// reads NaN and leaves the lag state as it was.
  bool step(double t_s, const TemperatureTruth& truth);
  const TemperatureReading& reading() const { return reading_; }
  FaultFlags active_faults() const { return faults_active_; }  ///< for logs
  double lagged_c() const { return lagged_c_; }                ///< probe (lag) temperature (°C)
  double period_s() const { return clock_.period_s(); }        ///< actual sample period (s)
  const TemperatureParams& params() const { return p_; }

 private:
  TemperatureParams p_;
  SampleClock clock_;
  SensorRandom noise_;
  FaultInjector faults_;
  FaultFlags faults_active_ = kFaultNone;
  TemperatureReading reading_;
  double lagged_c_ = 0.0;
  double last_t_s_ = 0.0;
  bool started_ = false;
};

}  // namespace sim
