#pragma once
/// \file controller_params.h
/// core::ControllerParams — the constant configuration of core::Controller (and of its parts, e.g.
/// core/hold_policy.h) — and its validation, at run time and at compile time.
#include "core/joystick.h"
#include "core/kinematics.h"
#include "core/pid.h"
#include "core/protocol.h"
#include "core/scan.h"

namespace core {

/// Sensors fitted (ControllerParams::sensors): only fitted sensors raise faults.
enum SensorBit : uint8_t {
  kSensorImu = 1u << 0,
  kSensorGas = 1u << 1,
  kSensorTemperature = 1u << 2,
};

/// Constant configuration. Defaults: Table 1 geometry, the §4.4 PID gains, a 12 V supply and the
/// assumptions noted per field.
/// The robot's own description comes first, in a layout that is the same on the host and the AVR (floats
/// from offset 0, then the encoder count; asserted below): the HIL reads these fields from the .elf's flash.
struct ControllerParams {
  DriveGeometry geometry = DriveGeometry{0.075f, 0.24f};  ///< wheel radius R and track C (m), Table 1
  ScanConfig scan = ScanConfig{kTwoPi / 200.0f, 2.0f};  ///< 1.8° stepper, the sketch's maxdist 2 m
  /// Counts the firmware sees per wheel revolution (-), ≥ 1. The firmware decodes x2 (both edges of channel
  /// A, firmware/encoders.h), so this is half the encoder's quadrature edges per wheel turn. Default: the
  /// simulator's assumed encoder, 12 edges per motor turn behind 30:1 = 360 edges → 180 counts.
  uint16_t encoder_counts_per_rev = 180;
  real supply_voltage_v = 12.0f;  ///< motor supply (V), > 0: PID volts → duty = V·255/supply
  /// Wheel-speed PID (output in V, error in rad/s): §4.4 gains, limits ±supply, derivative filter 20 ms.
  PidConfig pid = PidConfig{PidGains{0.5f, 0.1f, 0.05f}, -12.0f, 12.0f, 0.02f};
  real speed_filter_tau_s = 0.02f;       ///< first-order low-pass on the encoder speed (s), ≥ 0 (0 = raw)
  real max_wheel_speed_radps = 30.0f;    ///< setpoint limit (rad/s), > 0; (v, ω) keep their ratio when limited
  uint16_t control_period_us = 5000;     ///< PID rate: one update per period (µs), 1000..50000 (200 Hz)
  uint16_t slew_duty_per_s = 1020;       ///< command slew limit (duty units per s), 0 = none (255 in 0.25 s)
  uint8_t deadband_duty = 0;             ///< bridge deadband compensation (duty), 0 = the paper's sketch
  int16_t joystick_dead_zone = kPaperDeadZone;  ///< the paper's |s| < 20 → 0
  /// MANUAL: false = open-loop duty from joystick_mix like the paper (zero: see manual_centred_brakes); true = the
  /// mixed commands ±255 scale setpoints ±manual_max_speed_radps under PID (zero = brake).
  bool manual_closed_loop = false;
  /// Open-loop MANUAL: a centred stick brakes (motor shorted) once the command has slewed to zero, so the
  /// rover stops and holds on a slope. false = the paper's sketch: centred coasts (both inputs LOW: the
  /// rover rolls on for seconds; figures in the README's MANUAL test).
  bool manual_centred_brakes = true;
  real manual_max_speed_radps = 20.0f;   ///< full stick in closed-loop MANUAL (rad/s), > 0
  /// Leave BOOT for MANUAL by itself once the joystick reads centred (for a robot without a companion,
  /// e.g. the paper's Serial Monitor set-up). false: BOOT waits for SetMode.
  bool boot_to_manual = false;
  uint16_t command_timeout_ms = 500;     ///< AUTO link timeout (ms), ≥ 1
  /// AUTO without a valid command for this long (ms) starts slowing down before the timeout: both setpoints
  /// shrink by one factor (the path's curvature holds) so that the faster side decelerates at
  /// link_slowdown_radps2; at zero the bridges brake; any valid command restores the commanded setpoints.
  /// With the defaults a rover at ≤ 0.6 m/s is at rest when HOLD comes. 0 = off; else < command_timeout_ms.
  uint16_t link_slowdown_ms = 250;
  real link_slowdown_radps2 = 40.0f;     ///< its wheel deceleration (rad/s²), > 0 (3 m/s² at R = 0.075 m)
  /// Active braking when HOLD is entered from another mode (command timeout, SetMode HOLD) while the
  /// robot moves: each side is driven against its motion (no slew limit, see hold_brake_current_a) until its
  /// ground speed half a control tick ahead has fallen to hold_release_mps, then shorted (dynamic braking)
  /// like the rest of HOLD. Shorting alone brakes with a torque ∝ speed, so the last cm/s take longest. The
  /// side's ground speed is the ground-speed observer's body speed (speed_observer_tick: the IMU's forward
  /// specific force less its slow part, integrated, corrected toward the encoders except while braking),
  /// minus/plus half the track times the gyro's yaw rate — not the encoders, which under hard braking read
  /// slipping wheels. Without a valid IMU the encoder speed is used (release at hold_release_radps, i.e. also
  /// when the side's wheels turn backwards). Reverse driving ends after hold_reverse_max_ms in any case. No
  /// active braking after a tilt fault (the motors go off at once) or for a stalled side (it coasts).
  uint8_t hold_reverse_duty = 255;       ///< reverse |duty| of the active braking (duty), 0 = shorting only
  /// With the IMU's speed estimate the braking command follows the back-EMF of the side's ground speed:
  /// E(v) ∓ I·R/n for this bridge current I (the same motor constants as the current limit), at most
  /// hold_reverse_duty against the motion. The wheels' torque then falls as they slip, so the unloaded
  /// rear wheels are not wound up backwards; and the release needs no encoder reversal test (whose timing
  /// against the control tick rests on one encoder count). Per bridge, all its motors (A), ≥ 0; 0 = a
  /// fixed hold_reverse_duty.
  real hold_brake_current_a = 7.0f;
  real hold_brake_min_radps = 2.0f;      ///< a side slower than this at HOLD is only shorted (rad/s), ≥ 0
  real hold_release_mps = 0.02f;         ///< IMU estimate: a side slower than this is shorted (m/s), > 0
  real hold_release_radps = 0.5f;        ///< encoders (no IMU): a side slower than this is shorted (rad/s), > 0
  uint16_t hold_reverse_max_ms = 300;    ///< active braking ends after this long at the latest (ms), ≥ 1
  /// Hill hold in HOLD (entered from any mode, not after a tilt fault): each side holds the encoder count
  /// at which it came to rest with duty = kp·(count error) − kd·ω + ff·a_x (a_x the IMU's forward specific
  /// force when HOLD began, see hold_position_ff_duty_per_mps2), limited to ±hold_position_duty_max. A
  /// side holds its count from the first tick when HOLD comes from BOOT (parked: nothing to settle), else
  /// from hold_position_capture_ms after its braking ended (or HOLD began, for a side not braked). Shorted motors alone do not hold on a
  /// slope (the rover creeps down it). 0 = off (shorted only).
  uint8_t hold_position_duty_max = 160;
  uint8_t hold_position_kp_duty_per_count = 24;  ///< duty per encoder count of position error (duty)
  /// A braked side holds the count this long after its active braking ended: the shorted motors settle
  /// first, so that the hold never drives back over slip during the stop (ms).
  uint8_t hold_position_capture_ms = 40;
  real hold_position_kd_duty_per_radps = 8.0f;   ///< damping: duty per rad/s of wheel speed (duty·s/rad), ≥ 0
  /// Slope feedforward of the hill hold: duty per m/s² of the IMU's forward specific force (duty·s²/m), ≥ 0;
  /// 0 = off. Holding mass m on the slope takes m·a·R/(4·Kt·G) per motor, i.e. a·m·R·R_a/(4·Kt·G)·255/supply
  /// of duty: 14.9 duty·s²/m for the 15 kg rover with the default gearmotor; the default stays below it, so
  /// that a lighter rover is not driven uphill by it.
  real hold_position_ff_duty_per_mps2 = 14.0f;
  /// Bridge current limit: each side's command is kept within the back-EMF estimate E = k·ω (ω the
  /// filtered wheel speed) ± I·R/n, so that the current (V − E)/R of its n parallel motors stays under
  /// bridge_current_limit_a — in every mode but BOOT, braking included: a shorted motor turning fast draws
  /// E/R, so a stop from speed brakes with a reduced forward voltage instead of a short or full reverse.
  /// Motor defaults: the simulator's default 12 V 50:1 gearmotor (R 1.5 Ω, Ke·G = 0.6 V·s/rad at the wheel),
  /// two per TA6586. 8 A by default: above HOLD's 7 A back-EMF braking (hold_brake_current_a), so the stops
  /// keep their figures, while a start from rest (4 A per motor with the ideal bridge, more with a heavier
  /// payload) and a braking by full reverse (21 A) are bounded (README: the HOLD figures with and without it).
  real bridge_current_limit_a = 8.0f;        ///< current limit of one bridge, all its motors together (A), ≥ 0; 0 = off
  real motor_resistance_ohm = 1.5f;          ///< armature resistance of one motor (Ω), > 0
  real motor_back_emf_v_per_radps = 0.6f;    ///< back-EMF per rad/s of WHEEL speed, Ke·G (V·s/rad), ≥ 0
  uint8_t motors_per_bridge = 2;             ///< motors in parallel on one bridge (-), ≥ 1
  real tilt_limit_rad = 0.5235988f;      ///< inclination that stops the robot (rad), (0, π/2); 30°
  real tilt_hysteresis_rad = 0.0872665f; ///< the tilt condition clears below limit − this (rad), ≥ 0; 5°
  uint16_t tilt_persist_ms = 100;        ///< the inclination must exceed the limit this long (ms) (bumps)
  uint8_t stall_duty = 150;              ///< |duty| at or above which a motor must turn (duty), ≥ 1
  uint16_t stall_time_ms = 500;          ///< how long it may not turn (ms), ≥ 1
  uint8_t stall_min_counts = 2;          ///< counts it must move within stall_time_ms (-)
  real encoder_max_radps = 200.0f;       ///< faster apparent wheel speeds are encoder glitches (rad/s), > 0
  uint16_t imu_stuck_ms = 1000;          ///< bit-identical IMU readings this long = stuck (ms), 0 = no check
  uint16_t range_timeout_ms = 200;       ///< range reading expected this soon after a step (ms), ≥ 1
  uint16_t gas_adc_min = 5;              ///< gas ADC readings below are a sensor fault (open/short) (counts)
  uint16_t gas_adc_max = 1018;           ///< gas ADC readings above are a sensor fault (counts)
  uint8_t sensors = kSensorImu | kSensorGas | kSensorTemperature;  ///< SensorBit: which sensors are fitted
  uint32_t loop_overrun_us = 50000;      ///< a longer gap between steps is a loop fault (µs), ≥ control period
  uint16_t telemetry_period_ms = 50;     ///< Telemetry period (ms), ≥ 1 (20 Hz)
  uint16_t scan_step_period_ms = 20;     ///< default time between stepper steps (ms), 1..10000
  uint16_t scan_batch_max_age_ms = 200;  ///< a ScanBatch is sent when full or when its first point is this old
  bool scan_dir_cw = true;               ///< stepper DIR level (the sketch: HIGH = clockwise)
  /// Console mode from power-up: the scan starts at once and each valid point is printed as the sketch's
  /// "angle,range," line (\r\n) for the Arduino Serial Monitor; no binary frames are sent. The same as
  /// Controller::set_console(true) before the first step.
  bool console_mode = false;
};

// The leading fields' offsets, equal on the host and the AVR (hil/flashed_params.cpp reads them from flash).
static_assert(offsetof(ControllerParams, geometry) == 0 && offsetof(DriveGeometry, wheel_radius_m) == 0 &&
                  offsetof(DriveGeometry, track_m) == 4 && offsetof(ControllerParams, scan) == 8 &&
                  offsetof(ScanConfig, angle_step_rad) == 0 && offsetof(ControllerParams, encoder_counts_per_rev) == 16,
              "ControllerParams: the robot's description must lead, floats first");

/// Which ControllerParams field failed validation.
enum class ControllerParamError : uint8_t {
  kOk = 0,
  kGeometry,
  kEncoderCounts,
  kSupplyVoltage,
  kPid,
  kSpeedFilter,
  kMaxWheelSpeed,
  kControlPeriod,
  kManualMaxSpeed,
  kCommandTimeout,
  kHoldBrake,
  kCurrentLimit,
  kTilt,
  kStall,
  kEncoderMax,
  kRangeTimeout,
  kGasAdcRange,
  kLoopOverrun,
  kTelemetryPeriod,
  kScan,
};

/// Checks every ControllerParams field against the range in its comment; returns the first failure.
ControllerParamError validate(const ControllerParams& p);

/// Longest stepper step period (ScanControl, ControllerParams::scan_step_period_ms) (ms): the wire's.
using proto::kMaxScanStepPeriodMs;

namespace detail {
/// Float range checks by comparison only, so that they run at compile time.
struct ConstexprChecks {
  static constexpr bool finite(real x) { return x == x && x >= -3.40282347e38f && x <= 3.40282347e38f; }
  static constexpr bool positive(real x) { return finite(x) && x > 0; }
  static constexpr bool nonnegative(real x) { return finite(x) && x >= 0; }
};

// C++14 relaxed constexpr (the firmware's gnu++14); the Arduino IDE's gnu++11 gets plain functions, and the
// firmware then validates at run time.
#if __cplusplus >= 201402L
#define GEOROVER_CONSTEXPR14 constexpr
#else
#define GEOROVER_CONSTEXPR14
#endif

/// The checks of validate(), with C's finite / positive / nonnegative predicates.
template <class C>
GEOROVER_CONSTEXPR14 ControllerParamError validate_with(const ControllerParams& p) {
  using E = ControllerParamError;
  if (!C::positive(p.geometry.wheel_radius_m) || !C::positive(p.geometry.track_m)) return E::kGeometry;
  if (p.encoder_counts_per_rev < 1) return E::kEncoderCounts;
  if (!C::positive(p.supply_voltage_v)) return E::kSupplyVoltage;
  const PidConfig& c = p.pid;
  if (!C::finite(c.gains.kp) || !C::finite(c.gains.ki) || !C::finite(c.gains.kd) || !C::finite(c.output_min) ||
      !C::finite(c.output_max) || !(c.output_min < c.output_max) || !C::nonnegative(c.derivative_filter_tau_s))
    return E::kPid;
  if (!C::nonnegative(p.speed_filter_tau_s)) return E::kSpeedFilter;
  if (!C::positive(p.max_wheel_speed_radps)) return E::kMaxWheelSpeed;
  if (p.control_period_us < 1000 || p.control_period_us > 50000) return E::kControlPeriod;
  if (!C::positive(p.manual_max_speed_radps)) return E::kManualMaxSpeed;
  if (p.command_timeout_ms < 1 || p.link_slowdown_ms >= p.command_timeout_ms ||
      !C::positive(p.link_slowdown_radps2))
    return E::kCommandTimeout;
  if (!C::positive(p.hold_release_mps) || !C::positive(p.hold_release_radps) ||
      !C::nonnegative(p.hold_brake_min_radps) || !C::nonnegative(p.hold_position_kd_duty_per_radps) ||
      !C::nonnegative(p.hold_position_ff_duty_per_mps2) || !C::nonnegative(p.hold_brake_current_a) ||
      p.hold_reverse_max_ms < 1)
    return E::kHoldBrake;
  if (!C::nonnegative(p.bridge_current_limit_a) || !C::positive(p.motor_resistance_ohm) ||
      !C::nonnegative(p.motor_back_emf_v_per_radps) || p.motors_per_bridge < 1)
    return E::kCurrentLimit;
  if (!C::positive(p.tilt_limit_rad) || p.tilt_limit_rad >= 0.5f * kPi ||
      !C::nonnegative(p.tilt_hysteresis_rad) || p.tilt_hysteresis_rad >= p.tilt_limit_rad)
    return E::kTilt;
  if (p.stall_duty < 1 || p.stall_time_ms < 1) return E::kStall;
  if (!C::positive(p.encoder_max_radps)) return E::kEncoderMax;
  if (p.range_timeout_ms < 1) return E::kRangeTimeout;
  if (p.gas_adc_min > p.gas_adc_max) return E::kGasAdcRange;
  if (p.loop_overrun_us < p.control_period_us) return E::kLoopOverrun;
  if (p.telemetry_period_ms < 1) return E::kTelemetryPeriod;
  // scan_config_ok(p.scan), spelt out for the compile-time check.
  if (!C::positive(p.scan.angle_step_rad) || !(p.scan.angle_step_rad <= kTwoPi) || !C::positive(p.scan.max_range_m) ||
      !(p.scan.max_range_m <= 65.534f) || p.scan_step_period_ms < 1 || p.scan_step_period_ms > kMaxScanStepPeriodMs ||
      p.scan_batch_max_age_ms < 1)
    return E::kScan;
  return E::kOk;
}
}  // namespace detail

/// validate() at compile time (C++14): the firmware asserts its flashed parameters with it and then
/// constructs the controller with CompileTimeValidated, so that the run-time checks are not linked. Same
/// result as validate() for every input (tests/core checks it on random parameters).
GEOROVER_CONSTEXPR14 ControllerParamError validate_constexpr(const ControllerParams& p) {
  return detail::validate_with<detail::ConstexprChecks>(p);
}

/// Tag of the constructor for parameters already checked by validate_constexpr.
struct CompileTimeValidated {};

}  // namespace core
