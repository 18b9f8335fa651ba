#pragma once
/// \file sensor_range.h
/// The paper's scanning range sensor (§4.13): a VL53L0X time-of-flight ranger swept by a stepper motor
/// whose index magnet (a hall sensor on D8) marks angle 0 once per revolution. Each loop of the sketch
/// makes one step, then one blocking range measurement. See docs/sensors.md.
#include <cstdint>

#include "sim/sensors/sensor_common.h"

namespace sim {

// ---------------------------------------------------------------------------------------------------
// VL53L0X
// ---------------------------------------------------------------------------------------------------

/// RangeStatus values of ST's VL53L0X API (VL53L0X_GetRangeStatusString).
enum class RangeStatus : uint8_t {
  kValid = 0,         ///< range valid
  kSigmaFail = 1,     ///< not produced by this model
  kSignalFail = 2,    ///< not produced by this model
  kMinRangeFail = 3,  ///< target closer than the minimum range; range_mm is then the minimum range
  kPhaseFail = 4,     ///< out of range / no target ("phase fail"): the sketch skips these
  kHardwareFail = 5,  ///< what a NaN fault reports
};

/// VL53L0X parameters. Defaults: the "default" profile of ST's API (33 ms budget, ~2 m in the dark on a
/// white target); noise is an assumption (see vl53l0x_sigma_m and docs/sensors.md).
struct Vl53l0xParams {
  double max_range_m = 2.0;  ///< targets beyond give status 4 (m), > min_range_m
  double min_range_m = 0.03; ///< targets closer give status 3 and range_mm = round(min · 1000) (m), ≥ 0
  /// Measurement timing budget (s), > 0: one measurement takes this long, so the sample rate is at most
  /// 1 / timing_budget_s (30 Hz at the default 33 ms).
  double timing_budget_s = 0.033;
  /// Requested rate in continuous mode (Hz), > 0; the actual rate is min(rate_hz, 1/timing_budget_s).
  double rate_hz = 50.0;
  double sigma_at_zero_m = 0.003;   ///< range noise std at zero distance (m), ≥ 0
  double sigma_fraction_at_max = 0.05;  ///< noise std at max range as a fraction of max range (-), ≥ 0
  double sigma_exponent = 2.0;      ///< how σ grows between the two, (d/max)^exponent (-), > 0
  double bias_m = 0.0;              ///< constant range offset (m), e.g. a cover-glass offset
  /// Full field of view (rad), in [0, 1.2]: the cone the world is seen through (sim/sensors/range_cone.h).
  /// 25° is ST's figure; 0 is a thin ray (one ray along the axis).
  double fov_rad = 0.4363;
  int cone_rays = 64;            ///< rays sampling the cone, equal solid angle each (-), in [1, 4096]
  /// Share of the cone's signal the nearest surfaces averaged into the distance must carry (-), (0, 1].
  double return_share = 0.25;
  /// Hits farther apart in distance than this belong to different surfaces (m), > 0.
  double surface_gap_m = 0.1;
  /// Faults on the measured distance (m). spike: ±magnitude m; nan: status 5 (hardware fail);
  /// dropout: no new reading (valid false, status/range held); stuck: whole reading frozen.
  FaultConfig faults;
};

/// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const Vl53l0xParams& p);

/// Range noise std at distance d (m): σ(d) = σ0 + (f·max − σ0)·(d/max)^p for 0 ≤ d ≤ max, with
/// σ0 = sigma_at_zero_m, f = sigma_fraction_at_max, p = sigma_exponent; clamped to that range of d.
double vl53l0x_sigma_m(const Vl53l0xParams& p, double distance_m);

/// The RangeMilliMeter the chip reports with status 4 (what the Adafruit driver shows out of range).
constexpr uint16_t kVl53l0xOutOfRangeMm = 8190;

/// One ranging result.
struct RangeReading {
  double t_s = 0.0;  ///< time the measurement completed (s)
  /// The distance the sensor measured (m) before conversion: noisy distance, +inf with no target or
  /// beyond range, NaN under a NaN fault. Not a register; for logs and for consumers in metres.
  double distance_m = 0.0;
  uint16_t range_mm = 0;                          ///< RangeMilliMeter (mm)
  RangeStatus status = RangeStatus::kPhaseFail;   ///< RangeStatus
  bool valid = false;                             ///< false before the first result and on dropout
};

/// Builds a reading from a measured distance (m): status and range_mm by the rules above. Pure.
RangeReading vl53l0x_result(const Vl53l0xParams& p, double measured_m);

/// The ranger in continuous mode. step(t, d) with d = the distance its cone sees before noise
/// (sim/sensors/range_cone.h; m; +inf or NaN when there is no target); true when a new measurement completed (every
/// max(1/rate_hz, timing_budget_s)). The truth at the step that completes the measurement is used.
class Vl53l0x {
 public:
  /// Validates p (throws std::invalid_argument).
  Vl53l0x(const Vl53l0xParams& p, uint64_t scenario_seed, uint64_t sensor_id);
  bool step(double t_s, double true_distance_m);
  /// One measurement now, whatever the clock (a single-shot rangingTest): completes at
  /// t_start_s + timing_budget_s, which it stores in the reading. Used by RangeScanner.
  const RangeReading& measure(double t_start_s, double true_distance_m);
  const RangeReading& reading() const { return reading_; }
  FaultFlags active_faults() const { return faults_active_; }  ///< for logs
  double period_s() const { return clock_.period_s(); }        ///< continuous-mode sample period (s)
  const Vl53l0xParams& params() const { return p_; }

 private:
  void sample(double t_done_s, double true_distance_m);
  Vl53l0xParams p_;
  SampleClock clock_;
  SensorRandom noise_;
  FaultInjector faults_;
  FaultFlags faults_active_ = kFaultNone;
  RangeReading reading_;
};

// ---------------------------------------------------------------------------------------------------
// Stepper with index magnet
// ---------------------------------------------------------------------------------------------------

/// Stepper and index-sensor parameters. Angles are rotor angles in the direction the motor turns,
/// measured from the scanner's zero direction (which the index magnet is meant to mark).
struct StepperParams {
  int full_steps_per_rev = 200;  ///< full steps per revolution (-), ≥ 1 (1.8° motor)
  int microsteps = 1;            ///< microsteps per full step (-), ≥ 1 (A4988: 1, 2, 4, 8, 16)
  /// delayMicroseconds(Value) of the sketch (s), ≥ 0: STEP is held high this long, then low this long,
  /// so one step takes 2 × this. Value is not in the paper; 1000 µs is an assumption.
  double step_half_period_s = 0.001;
  double initial_angle_rad = 0.0;  ///< rotor angle at power-up (rad)
  /// Where the index magnet really is (rad); 0 = exactly at the zero direction. A non-zero value is a
  /// misplaced magnet: the firmware then calls this rotor angle 0.
  double index_offset_rad = 0.0;
  /// Beam direction in the body frame: yaw_B = mount_yaw_rad + direction · rotor angle. direction −1 =
  /// clockwise seen from above (the sketch's "dirPin HIGH … spin CW", assuming the motor shaft points
  /// up), +1 = counter-clockwise.
  int direction = -1;
  double mount_yaw_rad = 0.0;            ///< body-frame yaw of rotor angle 0 (rad)
  double missed_index_probability = 0.0; ///< chance a magnet pass is not detected (-), in [0, 1]
  double missed_step_probability = 0.0;  ///< chance a step pulse does not move the rotor (-), in [0, 1]
};

/// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const StepperParams& p);

/// The stepper: an integer microstep position and the index sensor.
class Stepper {
 public:
  /// Validates p (throws std::invalid_argument).
  Stepper(const StepperParams& p, uint64_t seed);
  /// One STEP pulse (the rotor moves one microstep unless the step is missed). Returns true when the
  /// index sensor fired: the rotor reached or passed the magnet during this step and the pass was not
  /// missed. Fires at most once per revolution (one magnet).
  bool step_pulse();
  int64_t position_usteps() const { return position_; }  ///< microsteps actually moved since power-up
  int usteps_per_rev() const { return usteps_per_rev_; }  ///< full steps × microsteps
  double step_angle_rad() const;                          ///< 2π / usteps_per_rev (rad)
  double rotor_angle_rad() const;                         ///< true rotor angle, wrapped to [0, 2π) (rad)
  /// Beam yaw in the body frame, mount_yaw + direction · rotor angle, wrapped to [−π, π) (rad).
  double beam_yaw_B_rad() const;
  bool last_step_missed() const { return last_step_missed_; }    ///< for logs
  bool last_index_missed() const { return last_index_missed_; }  ///< for logs: a pass was not detected
  const StepperParams& params() const { return p_; }

 private:
  StepperParams p_;
  SensorRandom rng_;
  int usteps_per_rev_;
  int64_t position_ = 0;
  bool last_step_missed_ = false;
  bool last_index_missed_ = false;
};

// ---------------------------------------------------------------------------------------------------
// The scanning loop of §4.13
// ---------------------------------------------------------------------------------------------------

/// Scanner parameters: the stepper, the ranger, and the rest of the loop.
struct ScannerParams {
  StepperParams stepper;
  Vl53l0xParams ranger;
  double loop_overhead_s = 0.0;   ///< other work per loop (Serial, code) (s), ≥ 0
  uint16_t maxdist_mm = 2000;     ///< the sketch's `maxdist`: valid ranges are clipped to this (mm)
};

/// One completed loop of the scanner.
struct ScanSample {
  double t_s = 0.0;             ///< when the range measurement completed (s)
  RangeReading range;           ///< the VL53L0X result
  uint16_t sketch_range_mm = 0; ///< the range the sketch prints: min(range_mm, maxdist) (mm)
  bool sketch_prints = false;   ///< the sketch prints a line (status != 4 and the reading is valid)
  /// The sketch's `angle` for this measurement (rad): reset to 0 at the start of the loop after the
  /// index fired, then + one step angle per loop (see docs/sensors.md for the printed sketch's quirk).
  double sketch_angle_rad = 0.0;
  double rotor_angle_rad = 0.0; ///< true rotor angle during the measurement (rad), [0, 2π)
  double beam_yaw_B_rad = 0.0;  ///< true beam yaw in the body frame during the measurement (rad)
  bool index_fired = false;     ///< the index sensor fired on this loop's step
  uint64_t loop = 0;            ///< loop number, from 0
};

/// The §4.13 loop: [if the index flag is set: angle = 0] → one step (2 × half period) → one
/// single-shot measurement (timing budget) → overhead → next loop. Loop period = 2·half period +
/// budget + overhead (35 ms with the defaults; 200 loops ≈ 7 s per revolution).
///
/// Per physics step the runner reads beam_yaw_B_rad(), casts the ranger's cone along it in the world
/// (sim/sensors/range_cone.h) when completes_by(t), and calls step(t, distance). The rotor does not move during a measurement, so that
/// distance belongs to the measurement in progress. Physics steps should be shorter than a loop; if
/// several loops complete in one call they all use the same distance and only the last is in sample().
class RangeScanner {
 public:
  /// Validates p (throws std::invalid_argument). Seeds: ranger (scenario_seed, sensor_id), stepper
  /// sensor_seed(scenario_seed, sensor_id, kAux).
  RangeScanner(const ScannerParams& p, uint64_t scenario_seed, uint64_t sensor_id);
  /// Advances to t_s (non-decreasing; throws otherwise). True when a loop completed.
  bool step(double t_s, double true_distance_m);
  /// True when step(t_s, ·) would complete a measurement, i.e. would use its distance: a caller may
  /// skip computing the distance otherwise. Does not change the state.
  bool completes_by(double t_s) const;
  double beam_yaw_B_rad() const { return stepper_.beam_yaw_B_rad(); }  ///< where the beam points now
  double loop_period_s() const;                                     ///< duration of one loop (s)
  const ScanSample& sample() const { return sample_; }              ///< last completed loop
  uint64_t loops_completed() const { return loops_; }
  const Stepper& stepper() const { return stepper_; }
  const Vl53l0x& ranger() const { return ranger_; }

 private:
  void start_loop(double t_s);
  ScannerParams p_;
  Stepper stepper_;
  Vl53l0x ranger_;
  bool started_ = false;
  double last_t_s_ = 0.0;
  double loop_start_s_ = 0.0;
  double measurement_done_s_ = 0.0;
  double next_loop_s_ = 0.0;
  bool measuring_ = false;
  bool index_flag_ = false;      // the ISR's loop_starts
  bool index_this_loop_ = false;
  double sketch_angle_rad_ = 0.0;
  uint64_t loops_ = 0;
  ScanSample sample_;
};

}  // namespace sim
