#pragma once
/// \file sensor_gas.h
/// Gas sensors: MQ-type metal-oxide sensors (MQ-4 methane, MQ-7 carbon monoxide, MQ-136 hydrogen
/// sulphide, or a generic curve) read through a load resistor and a 10-bit ADC, and an electrochemical
/// oxygen cell. Truth is the gas concentration at the sensor inlet. See docs/sensors.md for the
/// assumptions behind every default.
#include <cstdint>
#include <string>

#include "sim/sensors/sensor_common.h"

namespace sim {

// ---------------------------------------------------------------------------------------------------
// MQ metal-oxide sensors
// ---------------------------------------------------------------------------------------------------

/// MQ sensor parameters. The datasheet curve Rs/R0 versus concentration is a straight line on log–log
/// axes: Rs/R0 = curve_a · C^(−curve_b) with C in ppm, capped at the clean-air ratio (Rs cannot rise
/// above its clean-air value). Defaults: MQ-4 (methane), see mq4_methane_params().
struct MqParams {
  std::string gas = "CH4";        ///< target gas, for logs
  double curve_a = 12.0;          ///< A of Rs/R0 = A·C^(−b) (-), > 0
  double curve_b = 0.36;          ///< b of Rs/R0 = A·C^(−b) (-), > 0
  double clean_air_ratio = 4.4;   ///< Rs/R0 in clean air: the upper cap of the ratio (-), > 0
  double r0_ohm = 20000.0;        ///< R0: Rs at the curve's reference concentration (Ω), > 0
  double load_ohm = 10000.0;      ///< load resistor RL between AOUT and ground (Ω), > 0
  double supply_v = 5.0;          ///< circuit voltage Vc across Rs + RL (V), > 0
  double adc_ref_v = 5.0;         ///< ADC reference (V), > 0 (Arduino Uno: AVcc = 5 V)
  int adc_bits = 10;              ///< ADC resolution (bits), 1..16 (ATmega328P: 10)
  double tau_rise_s = 20.0;       ///< time constant of the lag when the concentration rises (s), ≥ 0
  double tau_fall_s = 30.0;       ///< time constant when it falls (s), ≥ 0 (desorption is slower)
  double warmup_s = 60.0;         ///< after power-on, readings are invalid this long (s), ≥ 0
  double power_on_s = 0.0;        ///< when the heater was switched on (s)
  double noise_std_v = 0.005;     ///< white noise on the output voltage (V), ≥ 0
  double rate_hz = 10.0;          ///< how often the firmware samples the ADC (Hz), > 0
  /// Faults on the output voltage (V). A NaN voltage converts to ADC count 0.
  FaultConfig faults;
};

/// MQ-4, methane: R0 = Rs at 1000 ppm CH4, b ≈ 0.36 (slope of the datasheet's CH4 line between 200 and
/// 10,000 ppm), A = 1000^b so that Rs/R0 = 1 at 1000 ppm, clean air ≈ 4.4. Read off the datasheet's
/// log–log plot; an assumption good to maybe ±20 %.
MqParams mq4_methane_params();
/// MQ-7, carbon monoxide: R0 = Rs at 100 ppm CO, b ≈ 0.66, A = 100^b, clean air ≈ 27 (heater cycling
/// of the real MQ-7 not modelled).
MqParams mq7_co_params();
/// MQ-136, hydrogen sulphide: R0 = Rs at 10 ppm H2S, b ≈ 0.28, A = 10^b, clean air ≈ 3.6.
MqParams mq136_h2s_params();

/// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const MqParams& p);

/// Rs/R0 at concentration C (ppm): min(A·C^(−b), clean_air_ratio); C ≤ 0 gives the clean-air ratio.
/// NaN gives NaN.
double mq_resistance_ratio(const MqParams& p, double concentration_ppm);
/// Output voltage of the divider for a ratio: Vc · RL / (RL + R0·ratio) (V).
double mq_voltage_from_ratio(const MqParams& p, double rs_over_r0);
/// Output voltage at concentration C (ppm), without noise or lag (V).
double mq_voltage(const MqParams& p, double concentration_ppm);
/// What firmware does: voltage → Rs = RL (Vc − V)/V → ratio → C = (ratio/A)^(−1/b) (ppm). A voltage
/// at or below the clean-air voltage (including V ≤ 0) gives 0; V ≥ Vc gives +inf; NaN gives NaN.
double mq_concentration_from_voltage(const MqParams& p, double voltage_v);

/// ADC count of a voltage: floor(V / Vref · 2^bits) clamped to [0, 2^bits − 1] (the ATmega328P's
/// transfer function). NaN gives 0. bits in 1..16.
uint16_t adc_count(double voltage_v, double ref_v, int bits);

/// Truth for a gas sensor.
struct GasTruth {
  double concentration_ppm = 0.0;  ///< concentration of the target gas at the sensor (ppm), ≥ 0
};

/// An MQ sensor's output.
struct MqReading {
  double t_s = 0.0;        ///< sample time (s)
  double voltage_v = 0.0;  ///< AOUT (V)
  uint16_t adc = 0;        ///< ADC count of AOUT (-)
  bool valid = false;      ///< false before the first sample, during warm-up and on dropout
};

/// An MQ sensor. The runner calls step(t, truth) every physics step (the lag integrates over every
/// call, exactly for inputs held between calls); true when a new ADC sample is available.
class MqGasSensor {
 public:
  /// Validates p (throws std::invalid_argument).
  MqGasSensor(const MqParams& p, uint64_t scenario_seed, uint64_t sensor_id);
  /// Advances to t_s (non-decreasing; throws otherwise). A negative or NaN concentration counts as 0.
  bool step(double t_s, const GasTruth& truth);
  const MqReading& reading() const { return reading_; }
  FaultFlags active_faults() const { return faults_active_; }  ///< for logs
  /// The lagged concentration the sensing layer responds to (ppm) (truth, for logs and tests).
  double lagged_ppm() const { return lagged_ppm_; }
  bool warmed_up(double t_s) const { return t_s >= p_.power_on_s + p_.warmup_s; }
  const MqParams& params() const { return p_; }

 private:
  MqParams p_;
  SampleClock clock_;
  SensorRandom noise_;
  FaultInjector faults_;
  FaultFlags faults_active_ = kFaultNone;
  MqReading reading_;
  double lagged_ppm_ = 0.0;
  double last_t_s_ = 0.0;
  bool started_ = false;
};

// ---------------------------------------------------------------------------------------------------
// Electrochemical oxygen sensor
// ---------------------------------------------------------------------------------------------------

/// O2 cell parameters (defaults: a typical galvanic cell, T90 ≤ 15 s → τ ≈ 15/ln 10 ≈ 6.5 s).
struct O2Params {
  double tau_s = 6.5;            ///< first-order time constant (s), ≥ 0
  double noise_std_pct = 0.05;   ///< white noise (% vol), ≥ 0
  double bias_pct = 0.0;         ///< offset, e.g. calibration error (% vol)
  double max_pct = 30.0;         ///< measuring range upper end: outputs clipped to [0, max] (% vol), > 0
  double resolution_pct = 0.01;  ///< output resolution (% vol), ≥ 0 (0 = none)
  double rate_hz = 1.0;          ///< sample rate (Hz), > 0
  FaultConfig faults;            ///< faults on the output (% vol)
};

/// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const O2Params& p);

/// Truth for the O2 cell.
struct O2Truth {
  double oxygen_vol_pct = 20.9;  ///< oxygen volume fraction (% vol)
};

/// The O2 cell's output.
struct O2Reading {
  double t_s = 0.0;     ///< sample time (s)
  double oxygen_vol_pct = 0.0;  ///< oxygen (% vol)
  bool valid = false;   ///< false before the first sample and on dropout
};

/// The O2 cell: lag (integrated at every call), noise, bias, clip, quantisation; starts equilibrated at
/// the first truth it sees.
class O2Sensor {
 public:
  /// Validates p (throws std::invalid_argument).
  O2Sensor(const O2Params& p, uint64_t scenario_seed, uint64_t sensor_id);
  /// Advances to t_s (non-decreasing; throws otherwise); true on a new sample. A non-finite truth reads
  /// NaN and leaves the lag state as it was.
  bool step(double t_s, const O2Truth& truth);
  const O2Reading& reading() const { return reading_; }
  FaultFlags active_faults() const { return faults_active_; }  ///< for logs
  double lagged_pct() const { return lagged_pct_; }            ///< lag state (% vol)
  const O2Params& params() const { return p_; }

 private:
  O2Params p_;
  SampleClock clock_;
  SensorRandom noise_;
  FaultInjector faults_;
  FaultFlags faults_active_ = kFaultNone;
  O2Reading reading_;
  double lagged_pct_ = 0.0;
  double last_t_s_ = 0.0;
  bool started_ = false;
};

}  // namespace sim
