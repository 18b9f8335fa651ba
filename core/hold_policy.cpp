#include "core/hold_policy.h"

#include "core/real_bits.h"

namespace core {

namespace {
// Time constant of the ground-speed observer (s): long against the encoders' count quantisation at the
// control tick, short against the slope's changes under the rover.
constexpr real kGroundSpeedTau_s = 0.1f;

uint16_t since(uint16_t now_ms, uint16_t t0_ms) { return static_cast<uint16_t>(now_ms - t0_ms); }

// cmd within the back-EMF e (duty units) ± the current limit's margin, and within ±255.
int16_t limited_to_emf(const HoldConstants& k, int16_t cmd, int32_t e) {
  const int32_t m = k.current_margin_duty;
  return static_cast<int16_t>(clamp_i32(clamp_i32(cmd, e - m, e + m), -kCommandMax, kCommandMax));
}
}  // namespace

HoldConstants hold_constants(const ControllerParams& p) {
  HoldConstants k;
  k.duty_per_volt = static_cast<real>(kCommandMax) / p.supply_voltage_v;
  k.emf_duty_per_radps = p.motor_back_emf_v_per_radps * k.duty_per_volt;
  // Duty per ampere of one bridge: I·R/n of its n parallel motors; at most 2·255 (any larger margin bounds
  // nothing), so that a huge current cannot overflow the rounding.
  const real duty_per_a = p.motor_resistance_ohm * k.duty_per_volt / static_cast<real>(p.motors_per_bridge);
  const real most = static_cast<real>(2 * kCommandMax);
  // At least one duty step, so that a tiny limit still lets the motors be driven.
  k.current_margin_duty = p.bridge_current_limit_a > 0
                              ? static_cast<int16_t>(clamp_i32(round_scaled(min_of(p.bridge_current_limit_a * duty_per_a, most), 1.0f), 1, 2 * kCommandMax))
                              : 0;
  // Divisions done once here, not in every braking tick (a float division costs the AVR ~30 µs).
  k.brake_margin_duty = round_scaled(min_of(p.hold_brake_current_a * duty_per_a, most), 1.0f);
  k.emf_duty_per_mps = k.emf_duty_per_radps / p.geometry.wheel_radius_m;
  return k;
}

void hold_enter(HoldState& h, bool brake, bool from_boot, real accel_x_mps2, uint16_t now_ms) {
  h.active_brake = brake ? kHoldBrakeStarting : 0;
  h.brake_imu = false;  // decided at the next tick
  h.hold_from_boot = from_boot;
  h.hold_position = h.hold_pending = 0;
  h.brake_ax0_mps2 = h.observer_ok ? h.accel_bias_mps2 : accel_x_mps2;
  h.brake_since_ms = now_ms;
}

void ground_speed_observer_tick(HoldState& h, real wheel_radius_m, const real speed_radps[2],
                                                     real accel_x_mps2, bool imu_usable, real dt_s) {
  // The body's forward speed v and the slow part b of the IMU's forward specific force (the slope's
  // g·sin θ and the sensor's bias): v follows the specific force minus b, integrated every tick, and both
  // are corrected toward the encoders' speed. Unlike the encoder speed alone it is smooth between counts,
  // so HOLD's braking and its release do not depend on where the counts fall against the tick; b at HOLD
  // is the slope's pull for the hill hold's feedforward (not the reading then, which carries the rover's
  // own deceleration). Under the braking the wheels slip: no correction then (the IMU alone, b as it was).
  if (!imu_usable) {
    h.observer_ok = false;
    h.brake_imu = false;  // the IMU failed: the encoders decide (the signs stay those at HOLD)
    return;
  }
  const real a = accel_x_mps2;
  const real v_enc = 0.5f * wheel_radius_m * (speed_radps[0] + speed_radps[1]);
  if (!h.observer_ok) {
    h.observer_ok = true;
    h.brake_v_mps = v_enc;
    h.accel_bias_mps2 = a;
    return;
  }
  h.brake_v_mps += (a - h.accel_bias_mps2) * dt_s;
  if (!(h.active_brake & 3u)) {
    const real r = v_enc - h.brake_v_mps;
    const real k = dt_s * (1.0f / kGroundSpeedTau_s);
    h.brake_v_mps += min_of(1.0f, 1.4f * k) * r;
    h.accel_bias_mps2 -= k * (1.0f / kGroundSpeedTau_s) * r;
  }
}

GEOROVER_OUT_OF_LINE real hold_side_speed(const HoldState& h, real track_m, uint8_t s, real speed_radps,
                                          real gyro_z_radps) {
  if (!h.brake_imu) return speed_radps;
  const real half_track_rate = 0.5f * track_m * gyro_z_radps;  // REP 103: + yaw = right side faster
  return s == 0 ? h.brake_v_mps - half_track_rate : h.brake_v_mps + half_track_rate;
}

void hold_start_position(HoldState& h, const ControllerParams& p, uint8_t s, uint16_t now_ms) {
  if (p.hold_position_duty_max == 0) return;
  h.hold_pending |= static_cast<uint8_t>(1u << s);
  h.hold_pending_ms = now_ms;
}

void hold_capture(HoldState& h, uint8_t s, int32_t counts) {
  h.hold_position |= static_cast<uint8_t>(1u << s);
  h.hold_counts[s] = counts;
}

bool hold_capture_due(const HoldState& h, const ControllerParams& p, uint8_t s, uint16_t now_ms) {
  return (h.hold_pending & (1u << s)) && since(now_ms, h.hold_pending_ms) >= p.hold_position_capture_ms;
}

GEOROVER_OUT_OF_LINE void hold_braking_tick(HoldState& h, const ControllerParams& p, const HoldConstants& k,
                                            const HoldTick& in, int16_t cmd[2]) {
  const real track_m = p.geometry.track_m;
  if (h.active_brake & kHoldBrakeStarting) {
    // The first tick in HOLD: which sides still turn, the body speed from the wheels, and the sign of each
    // side's ground speed (from the float's sign bit: no float compare on the AVR) to tell a reversal later.
    h.brake_imu = h.observer_ok;
    uint8_t sides = 0, negative = 0;
    for (uint8_t s = 0; s < 2; ++s) {
      if (p.hold_reverse_duty != 0 && abs_of(in.speed_radps[s]) >= p.hold_brake_min_radps) {
        sides |= static_cast<uint8_t>(1u << s);
      } else if (p.hold_position_duty_max != 0 && h.hold_from_boot) {
        // From BOOT (a rover parked at power-up): nothing to settle, so the count is held from now on (a
        // wait would let it roll down a slope with the motors only shorted).
        hold_capture(h, s, in.encoder_counts[s]);
      } else {
        hold_start_position(h, p, s, in.now_ms);  // held once the shorted motor has settled
      }
      negative |= static_cast<uint8_t>(sign_bit(hold_side_speed(h, track_m, s, in.speed_radps[s], in.gyro_z_radps)) << s);
    }
    h.active_brake = sides;
    h.brake_negative = negative;
  }
  const bool timed_out = since(in.now_ms, h.brake_since_ms) >= p.hold_reverse_max_ms;
  for (uint8_t s = 0; s < 2; ++s) {
    const uint8_t bit = static_cast<uint8_t>(1u << s);
    if (!(h.active_brake & bit)) continue;
    // Against the motion (no slew limit: this is a stop) until the side is slow, its wheels turn
    // backwards, or time is up. Wheels turning backwards have lost grip (the rear pair, unloaded by the
    // braking, spins back first) or the rover already reverses: more reverse torque would only wind them up,
    // and they would drive the rover backwards once it stops.
    const bool negative = h.brake_negative & bit;
    const real u = hold_side_speed(h, track_m, s, in.speed_radps[s], in.gyro_z_radps);
    // With the IMU: the speed half a tick ahead (the estimate plus the measured deceleration times half the
    // tick), so that the release falls on the tick nearest the stop whatever the tick's phase.
    const real ahead = h.brake_imu ? u + (in.accel_x_mps2 - h.accel_bias_mps2) * (0.5f * in.dt_s) : u;
    const bool moving = (negative ? -ahead : ahead) > (h.brake_imu ? p.hold_release_mps : p.hold_release_radps);
    const bool follow_emf = h.brake_imu && p.hold_brake_current_a > 0;
    const bool wheels_reversed =
        !follow_emf && (negative ? in.speed_radps[s] : -in.speed_radps[s]) > p.hold_release_radps;
    const bool stalled = in.stalled & bit;
    if (!moving || wheels_reversed || timed_out || stalled) {
      h.active_brake &= static_cast<uint8_t>(~bit);
      cmd[s] = 0;
      if (!stalled) hold_start_position(h, p, s, in.now_ms);
    } else if (follow_emf) {
      // E(ground speed) − I·R/n against the motion, at most hold_reverse_duty of reverse.
      const int32_t e = round_scaled(u, k.emf_duty_per_mps);
      const int32_t m = k.brake_margin_duty;
      cmd[s] = static_cast<int16_t>(negative ? clamp_i32(e + m, -kCommandMax, p.hold_reverse_duty)
                                             : clamp_i32(e - m, -p.hold_reverse_duty, kCommandMax));
    } else {
      cmd[s] = negative ? p.hold_reverse_duty : static_cast<int16_t>(-p.hold_reverse_duty);
    }
  }
}

int16_t hold_position_duty(const HoldState& h, const ControllerParams& p, uint8_t s, int32_t counts,
                                                real speed_radps) {
  // The error in counts (wrap-safe difference, clamped: a far-off count would only saturate anyway).
  const int32_t e = clamp_i32(static_cast<int32_t>(static_cast<uint32_t>(h.hold_counts[s]) - static_cast<uint32_t>(counts)),
                              -1000, 1000);
  // Feedforward of the slope's pull: the IMU's forward specific force when HOLD began, g·sin θ on a slope
  // (θ nose-up) for a rover at rest or at a steady speed; holding against it takes a duty in proportion, and
  // the P term is left with the residual. Not the reading of now: while the rover brakes or rocks it carries
  // the rover's own acceleration.
  const int32_t d = e * p.hold_position_kp_duty_per_count - round_scaled(speed_radps, p.hold_position_kd_duty_per_radps) +
                    round_scaled(h.brake_imu ? h.brake_ax0_mps2 : 0.0f, p.hold_position_ff_duty_per_mps2);
  return static_cast<int16_t>(clamp_i32(d, -p.hold_position_duty_max, p.hold_position_duty_max));
}

bool hold_side_command(HoldState& h, const ControllerParams& p, uint8_t s, int32_t counts,
                                            real speed_radps, uint16_t now_ms, int16_t& cmd) {
  const uint8_t bit = static_cast<uint8_t>(1u << s);
  if (h.active_brake & bit) return true;  // hold_braking_tick set the command
  if (hold_capture_due(h, p, s, now_ms)) {
    h.hold_pending &= static_cast<uint8_t>(~bit);
    hold_capture(h, s, counts);
  }
  if (!(h.hold_position & bit)) return false;
  cmd = hold_position_duty(h, p, s, counts, speed_radps);  // no slew: it holds
  return true;
}

void bridge_current_limit_tick(HoldState& h, const ControllerParams& p, const HoldConstants& k,
                                                    const real speed_radps[2], real gyro_z_radps, uint8_t stalled,
                                                    int16_t cmd[2]) {
  for (uint8_t s = 0; s < 2; ++s) {
    const uint8_t bit = static_cast<uint8_t>(1u << s);
    if (stalled & bit) continue;
    // Under active braking the back-EMF comes from the braking's own speed estimate (the IMU's ground speed
    // when usable): the filtered encoder speed lags the stop and reads quantised counts, so it would brake
    // with less than the limit at first and drive on backwards at the end. Full reverse thus becomes
    // E − I·R/n: a forward voltage below E while E is large, reverse once it is small.
    const int32_t e = (h.active_brake & bit) && h.brake_imu
                          ? round_scaled(hold_side_speed(h, p.geometry.track_m, s, speed_radps[s], gyro_z_radps), k.emf_duty_per_mps)
                          : round_scaled(speed_radps[s], k.emf_duty_per_radps);
    const int16_t c = limited_to_emf(k, cmd[s], e);
    if (c != cmd[s]) h.current_limited |= bit;
    cmd[s] = c;
  }
}

int16_t bridge_current_limited(const HoldConstants& k, int16_t cmd, real wheel_radps) {
  return limited_to_emf(k, cmd, round_scaled(wheel_radps, k.emf_duty_per_radps));
}

}  // namespace core
