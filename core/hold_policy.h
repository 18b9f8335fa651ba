#pragma once
/// \file hold_policy.h
/// HOLD's braking and hill hold, and the ground-speed observer that feeds them — one part of
/// core::Controller, as plain-struct state and free functions so that each rule can be tested alone
/// (tests/core/test_hold_policy.cpp). The Controller owns one HoldState, calls these per control tick and
/// applies the commands they return; nothing here reads a clock, a pin or the controller.
///
/// What a tick does, in the Controller's order:
///  1. ground_speed_observer_tick: the body's forward speed and the slow part of the IMU's forward
///     specific force (the slope's g·sin θ), corrected toward the encoders except while braking.
///  2. hold_braking_tick (while a side brakes): on the first tick in HOLD it decides per side — a side still
///     turning is braked against its motion, a side at rest holds its position (at once when HOLD came from
///     BOOT, after hold_position_capture_ms otherwise); a braked side is released to the hill hold once its
///     ground speed half a tick ahead is below the release speed (or its wheels turn backwards, or time is up).
///  3. hold_capture_due / hold_capture: a pending side takes its encoder count as the position to hold.
///  4. hold_position_duty: the hill hold's duty for a side that holds its count.
///  5. bridge_current_limited: any command kept within the back-EMF ± I·R/n of the bridge current limit.
/// The fields' meanings and ranges are ControllerParams' (core/controller_params.h).
#include "core/controller_params.h"

namespace core {

/// HoldState::active_brake: the braking decision is due at the next control tick.
constexpr uint8_t kHoldBrakeStarting = 0x80;

/// Everything HOLD's policy remembers between ticks. Plain data: all zero = not holding, observer unset.
struct HoldState {
  uint8_t active_brake;     ///< bit s: side s is braked against its motion; kHoldBrakeStarting: decide next tick
  uint8_t brake_negative;   ///< bit s: side s moved backwards when the braking began
  uint8_t hold_position;    ///< bit s: side s holds hold_counts[s] (hill hold)
  uint8_t hold_pending;     ///< bit s: side s captures its count hold_position_capture_ms after hold_pending_ms
  uint8_t current_limited;  ///< bit s: side s's command was cut by the current limit at the last tick
  bool hold_from_boot;      ///< HOLD was entered from BOOT (parked: nothing to settle)
  bool brake_imu;           ///< the braking follows the IMU's speed estimate (else the encoders)
  bool observer_ok;         ///< brake_v_mps and accel_bias_mps2 follow the IMU
  uint16_t hold_pending_ms;
  uint16_t brake_since_ms;
  int32_t hold_counts[2];
  real brake_v_mps;         ///< the body's forward speed estimate (m/s)
  real accel_bias_mps2;     ///< the slow part of the IMU's forward specific force (m/s²)
  real brake_ax0_mps2;      ///< accel_bias_mps2 when HOLD began (the slope's pull), else the reading then
};

/// Constants derived once from ControllerParams (no divisions per tick).
struct HoldConstants {
  real duty_per_volt;            ///< 255 / supply
  real emf_duty_per_radps;       ///< back-EMF per wheel rad/s, in duty units
  int16_t current_margin_duty;   ///< |V − E| allowed by the bridge current limit (duty), 0 = no limit
  real emf_duty_per_mps;         ///< back-EMF per m/s of ground speed under a side, in duty units
  int16_t brake_margin_duty;     ///< I·R/n of hold_brake_current_a (duty)
};

/// HoldConstants of valid parameters.
HoldConstants hold_constants(const ControllerParams& p);

/// What one control tick of the policy reads. Index 0 = left, 1 = right.
struct HoldTick {
  const int32_t* encoder_counts;  ///< cumulative counts (2)
  const real* speed_radps;        ///< filtered wheel speeds (2) (rad/s)
  real accel_x_mps2;              ///< IMU forward specific force (m/s²)
  real gyro_z_radps;              ///< IMU yaw rate (rad/s)
  uint8_t stalled;                ///< bit s: side s has a latched stall fault
  uint16_t now_ms;                ///< the controller's 16-bit millisecond clock
  real dt_s;                      ///< time since the previous tick (s)
};

/// Entering HOLD from another mode: brake (a decision at the next tick) unless `brake` is false (a tilt
/// fault, or braking and hill hold both off). accel_x_mps2 is the IMU's reading now, the slope's pull when
/// the observer does not run.
void hold_enter(HoldState& h, bool brake, bool from_boot, real accel_x_mps2, uint16_t now_ms);

/// The ground-speed observer's tick (a second-order observer, damping 0.7, time constant 0.1 s): the
/// forward speed follows the specific force minus its slow part and both are pulled toward the encoders'
/// mean speed, except while a side is braked (its wheels slip). Without a usable IMU it stops, and the
/// braking falls back to the encoders.
void ground_speed_observer_tick(HoldState& h, real wheel_radius_m, const real speed_radps[2], real accel_x_mps2,
                                bool imu_usable, real dt_s);

/// The speed the braking watches for side s: the side's ground speed from the observer (m/s: the body
/// speed ∓ half the track times the yaw rate, REP 103) when braking on the IMU, else its wheel speed (rad/s).
real hold_side_speed(const HoldState& h, real track_m, uint8_t s, real speed_radps, real gyro_z_radps);

/// A side starts to wait for its position capture (nothing when the hill hold is off).
void hold_start_position(HoldState& h, const ControllerParams& p, uint8_t s, uint16_t now_ms);

/// Side s holds `counts` from now on.
void hold_capture(HoldState& h, uint8_t s, int32_t counts);

/// True when side s's pending capture is due at now_ms (the motors have settled after the stop).
bool hold_capture_due(const HoldState& h, const ControllerParams& p, uint8_t s, uint16_t now_ms);

/// The braking tick, while h.active_brake ≠ 0: decides per side on the first tick, then drives each braked
/// side against its motion (cmd[s] set) until it is released to the hill hold (cmd[s] = 0).
void hold_braking_tick(HoldState& h, const ControllerParams& p, const HoldConstants& k, const HoldTick& in,
                       int16_t cmd[2]);

/// The hill hold's duty for side s at its count: kp·(count error) − kd·ω + ff·(the slope's pull at HOLD),
/// within ±hold_position_duty_max.
int16_t hold_position_duty(const HoldState& h, const ControllerParams& p, uint8_t s, int32_t counts, real speed_radps);

/// The hold's command for side s (not stalled) at this tick: true with cmd set while the side brakes
/// (hold_braking_tick set it: cmd unchanged) or holds its count (the hill hold's duty; a pending capture is
/// taken when due); false when the side is the mode's to drive.
bool hold_side_command(HoldState& h, const ControllerParams& p, uint8_t s, int32_t counts, real speed_radps,
                       uint16_t now_ms, int16_t& cmd);

/// The bridge current limit on both sides' commands (sides in `stalled` are left alone: they are switched
/// off): each kept within the back-EMF ± the limit's margin, the back-EMF from the wheel speed or, for a
/// side braking on the IMU, from its ground speed (the filtered encoder speed lags the stop). Sets
/// h.current_limited's bit for every side it cut.
void bridge_current_limit_tick(HoldState& h, const ControllerParams& p, const HoldConstants& k, const real speed_radps[2],
                               real gyro_z_radps, uint8_t stalled, int16_t cmd[2]);

/// cmd kept within the back-EMF of wheels turning at wheel_radps ± the bridge current limit's margin, and
/// within ±255.
int16_t bridge_current_limited(const HoldConstants& k, int16_t cmd, real wheel_radps);

}  // namespace core
