#pragma once
/// \file sensor_encoder.h
/// Incremental quadrature wheel encoder: the count the microcontroller's edge counter would hold for a
/// true wheel angle, with optional missed edges and fault windows, and the A/B channel levels for the
/// hardware-in-the-loop bridge. See docs/sensors.md.
#include <cstdint>

#include "sim/sensors/sensor_common.h"

namespace sim {

/// Wheel-side counts per wheel revolution from a motor-side encoder: round(motor_cpr · gear_ratio).
/// `motor_cpr` counts every edge of both channels (e.g. 12 for a common hall encoder: 3 pulses per
/// channel × 2 channels × 2 edges). Both must be finite and > 0 (throws std::invalid_argument); the
/// result is ≥ 1.
int64_t wheel_counts_per_rev(double motor_cpr, double gear_ratio);

/// The count for a wheel angle: floor(angle · cpr / 2π). Negative angles give negative counts
/// (floor, so −1e-9 rad is count −1). Throws std::invalid_argument if the angle is not finite, cpr < 1
/// or the count would not fit in 62 bits.
int64_t encoder_count_from_angle(double angle_rad, int64_t counts_per_rev);

/// Logic levels of the two encoder channels.
struct QuadratureLevels {
  bool a = false;  ///< channel A level
  bool b = false;  ///< channel B level
};

/// Levels for a count: the Gray sequence (A, B) = (0,0), (1,0), (1,1), (0,1) for count mod 4 = 0..3
/// (negative counts continue it downwards: −1 is (0,1)). Counting up, A leads B by a quarter cycle.
/// Exactly one level changes per count.
QuadratureLevels quadrature_levels(int64_t count);

/// Decodes one transition: +1 for one count up, −1 for one count down, 0 for no change, and
/// kQuadratureError (2) when both levels changed (a skipped state: direction unknown).
int quadrature_decode(QuadratureLevels previous, QuadratureLevels current);
constexpr int kQuadratureError = 2;

/// Encoder parameters.
struct EncoderParams {
  /// Counts per wheel revolution, all edges of both channels (-), ≥ 1. Default: an assumption, a 12 CPR
  /// motor encoder behind a 30:1 gearbox (the paper gives no encoder); see wheel_counts_per_rev().
  int64_t counts_per_rev = 360;
  double rate_hz = 1000.0;  ///< how often the firmware reads the counter (Hz), > 0
  /// Chance that any one edge is not counted (noise, too fast for the interrupt) (-), in [0, 1].
  /// A missed edge is lost for good: the reported count falls behind the true count.
  double missed_count_probability = 0.0;
  /// Faults. dropout: reading invalid and edges during it are not counted; stuck: the count freezes and
  /// edges during it are lost; spike: ±round(spike_magnitude) spurious counts added for good (EMI
  /// glitches); nan and bias drift do not apply to a counter and are ignored.
  FaultConfig faults;
};

/// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const EncoderParams& p);

/// What the encoder reports at its last sample.
struct EncoderReading {
  double t_s = 0.0;    ///< sample time (s)
  int64_t count = 0;   ///< the counter (-): starts at the count of the first sample's angle
  bool valid = false;  ///< false before the first sample and during dropout
};

/// The true wheel angle the encoder sees.
struct EncoderTruth {
  double wheel_angle_rad = 0.0;  ///< unwrapped wheel angle (rad), positive forward
};

/// One wheel encoder. The runner calls step(t, truth) every physics step; it returns true when a new
/// reading is available (every 1/rate_hz), reading() holds it until the next one.
class WheelEncoder {
 public:
  /// Validates p (throws std::invalid_argument). Generators: sensor_seed(scenario_seed, sensor_id, ...).
  WheelEncoder(const EncoderParams& p, uint64_t scenario_seed, uint64_t sensor_id);
  /// Advances to t_s (non-decreasing; throws otherwise) with the true angle; true on a new sample.
  /// Throws std::invalid_argument if the angle is not finite.
  bool step(double t_s, const EncoderTruth& truth);
  const EncoderReading& reading() const { return reading_; }  ///< last reading, held between samples
  FaultFlags active_faults() const { return faults_active_; }  ///< faults of the last sample (for logs)
  int64_t true_count() const { return true_count_; }             ///< floor(angle·cpr/2π) at the last sample
  int64_t lost_counts() const { return lost_; }                  ///< true − reported, accumulated (-)
  QuadratureLevels levels() const { return quadrature_levels(reading_.count); }  ///< A/B of the count
  const EncoderParams& params() const { return p_; }

 private:
  EncoderParams p_;
  SampleClock clock_;
  SensorRandom noise_;
  FaultInjector faults_;
  FaultFlags faults_active_ = kFaultNone;
  EncoderReading reading_;
  int64_t true_count_ = 0;
  int64_t lost_ = 0;
  bool started_ = false;
};

}  // namespace sim
