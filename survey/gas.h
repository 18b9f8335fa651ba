#pragma once
/// \file gas.h
/// Companion-side gas readings: an MQ-type metal-oxide sensor's ADC voltage → sensing resistance Rs →
/// concentration by the datasheet's log–log curve, the R0 calibration in clean air, and the compensation of
/// the sensor's slow first-order response (an inverse first-order filter on a smoothed signal, in the manner
/// of Monroy et al. 2012), so that a peak is placed where the rover met it and not a time constant later.
///
/// The circuit is the usual breakout board: Vc across Rs in series with a load resistor RL, the ADC reads the
/// voltage over RL: V = Vc·RL/(RL + Rs), so Rs = RL·(Vc − V)/V. The datasheet curve is a straight line on
/// log–log axes, Rs/R0 = A·C^(−b) (C in ppm), and Rs never rises above its clean-air value
/// (Rs/R0 = clean_air_ratio): a concentration whose ratio would be above it cannot be told from clean air.
#include <cstdint>
#include <string>

namespace survey {

/// The sensor, its board and its datasheet curve.
struct MqCurve {
  std::string gas = "CH4";       ///< target gas (for reports)
  double curve_a = 12.0;         ///< A of Rs/R0 = A·C^(−b) (-), > 0
  double curve_b = 0.36;         ///< b of Rs/R0 = A·C^(−b) (-), > 0
  double clean_air_ratio = 4.4;  ///< Rs/R0 in clean air (datasheet) (-), > 0
  double load_ohm = 10000.0;     ///< RL (Ω), > 0
  double supply_v = 5.0;         ///< Vc (V), > 0
  double tau_rise_s = 20.0;      ///< response time constant while the reading rises (s), ≥ 0
  double tau_fall_s = 30.0;      ///< while it falls (s), ≥ 0
};

/// MQ-4 (methane): R0 = Rs at 1000 ppm CH4, b = 0.36, A = 1000^b, clean air 4.4 (datasheet's log–log plot).
MqCurve mq4_methane_curve();
/// MQ-7 (carbon monoxide): R0 = Rs at 100 ppm CO, b = 0.66, A = 100^b, clean air 27.
MqCurve mq7_co_curve();

/// Empty when every field is in range, else "field: must be … (got …)".
std::string check(const MqCurve& c);

/// Rs (Ω) for an output voltage V: RL·(Vc − V)/V; +inf for V ≤ 0, 0 for V ≥ Vc, NaN for NaN.
double mq_rs_ohm(const MqCurve& c, double voltage_v);
/// Concentration (ppm) for a resistance ratio Rs/R0: (ratio/A)^(−1/b); 0 at or above the clean-air ratio
/// (the sensor cannot tell lower concentrations from clean air); +inf for a ratio ≤ 0; NaN for NaN.
double mq_ppm_from_ratio(const MqCurve& c, double rs_over_r0);
/// The smallest concentration the curve can tell from clean air (ppm): (clean_air_ratio/A)^(−1/b).
double mq_detection_floor_ppm(const MqCurve& c);

/// R0 from readings in clean air: the mean Rs of the samples divided by the clean-air ratio (the datasheet's
/// procedure). Feed it the output voltages of a still period in clean air after the heater's warm-up.
class MqR0Calibration {
 public:
  explicit MqR0Calibration(const MqCurve& curve) : curve_(curve) {}
  /// Adds one reading; voltages that give no finite, positive Rs are counted as rejected.
  void add(double voltage_v);
  int samples() const { return n_; }
  int rejected() const { return rejected_; }
  /// R0 (Ω); NaN without samples.
  double r0_ohm() const;
  /// Relative standard error of R0 (-): the Rs samples' standard deviation / √n / mean; NaN with < 2 samples.
  double r0_relative_error() const;

 private:
  MqCurve curve_;
  int n_ = 0;
  int rejected_ = 0;
  double sum_ = 0.0;
  double sum_sq_ = 0.0;
};

/// The inverse of the sensor's first-order response. The measured concentration y follows the true c as
/// τ·dy/dt = c − y (τ = tau_rise_s while rising, tau_fall_s while falling), so c = y + τ·dy/dt. Differencing
/// a noisy reading amplifies its noise by τ/dt, so y is first smoothed by a first-order low-pass of time
/// constant T = smoothing_s (y_s, with dy_s/dt = (y − y_s)/T exactly), the inverse is applied to it
/// (y_s + τ·dy_s/dt), and the result is smoothed once more by the same low-pass. For a step-free response
/// the estimate is then the truth through two first-order lags of T instead of one of τ: it lags by about
/// delay_s() = 2T, and the caller places the value at the pose of t − delay_s(). White noise on y is scaled
/// by about (τ/T)·√(dt/2T) at sample period dt. The estimate is clamped at 0 (a concentration).
class LagCompensator {
 public:
  /// smoothing_s > 0 (s); tau_rise_s, tau_fall_s ≥ 0 (s). Throws std::invalid_argument otherwise.
  LagCompensator(double tau_rise_s, double tau_fall_s, double smoothing_s);
  /// Adds a reading y at time t (s, increasing; an older or equal time is ignored and returns the last value).
  /// Returns the compensated value. The first call initialises the filter at y (no slope).
  double add(double t_s, double y);
  double value() const { return estimate_; }
  double smoothed() const { return smoothed_; }
  /// The estimate's delay behind the truth (s): 2·smoothing_s.
  double delay_s() const { return 2.0 * smoothing_s_; }
  bool started() const { return started_; }
  void reset() { started_ = false; }
  /// Multiplies the filter's state by f (its input changed scale by f, e.g. a corrected calibration).
  void scale(double f) {
    smoothed_ *= f;
    estimate_ *= f;
  }

 private:
  double tau_rise_s_, tau_fall_s_, smoothing_s_;
  bool started_ = false;
  double last_t_s_ = 0.0;
  double smoothed_ = 0.0;
  double estimate_ = 0.0;
};

/// One MQ channel from ADC voltage to a compensated concentration: Rs, ratio with the calibrated R0, ppm,
/// lag compensation.
class MqChannel {
 public:
  /// r0_ohm > 0 (from MqR0Calibration or the board's label); smoothing_s as LagCompensator.
  MqChannel(const MqCurve& curve, double r0_ohm, double smoothing_s);
  /// Adds the output voltage at t; returns the compensated concentration (ppm). A voltage that gives no
  /// finite concentration (NaN, a rail) is not used and counted in invalid_samples().
  double add(double t_s, double voltage_v);
  double raw_ppm() const { return raw_ppm_; }           ///< the last uncompensated concentration (ppm)
  double compensated_ppm() const { return lag_.value(); }
  int invalid_samples() const { return invalid_; }
  const MqCurve& curve() const { return curve_; }
  double r0_ohm() const { return r0_ohm_; }
  /// Corrects R0 (Ω, > 0): the filter's state is rescaled as the concentrations are, by
  /// (r0_ohm / old R0)^(1/b). Returns that factor.
  double set_r0_ohm(double r0_ohm);

 private:
  MqCurve curve_;
  double r0_ohm_;
  LagCompensator lag_;
  double raw_ppm_ = 0.0;
  int invalid_ = 0;
};

}  // namespace survey
