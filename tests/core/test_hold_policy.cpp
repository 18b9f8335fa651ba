// Tests of core/hold_policy: HOLD's braking, the hill hold's position loop and the ground-speed observer,
// each rule alone on its plain state (the Controller's own tests and the HIL tests drive them together).
#include "core/hold_policy.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <climits>
#include <cstdlib>
#include <cstring>
#include <cmath>

namespace {

using core::ControllerParams;
using core::HoldConstants;
using core::HoldState;
using core::HoldTick;
using core::real;

HoldState zero_state() {
  HoldState h;
  std::memset(&h, 0, sizeof h);
  return h;
}

struct Tick {
  int32_t counts[2] = {0, 0};
  real speed[2] = {0, 0};
  HoldTick t{};
  Tick(uint16_t now_ms, real dt_s = 0.005f) {
    t.encoder_counts = counts;
    t.speed_radps = speed;
    t.accel_x_mps2 = 0;
    t.gyro_z_radps = 0;
    t.stalled = 0;
    t.now_ms = now_ms;
    t.dt_s = dt_s;
  }
};

// The position loop: duty = kp·(count error) − kd·ω + ff·(the slope's pull at HOLD), with the defaults
// kp 24 duty/count, kd 8 duty·s/rad, ff 14 duty·s²/m.
TEST(HoldPolicy, PositionDutyIsProportionalDampedAndFedForward) {
  const ControllerParams p;
  HoldState h = zero_state();
  core::hold_capture(h, 0, 100);
  h.brake_imu = true;
  h.brake_ax0_mps2 = 1.0f;  // pulled forward (nose down on a slope): the hold pushes back
  EXPECT_EQ(core::hold_position_duty(h, p, 0, 97, 0.5f), 3 * 24 - 4 + 14);   // behind the count: forward
  EXPECT_EQ(core::hold_position_duty(h, p, 0, 103, 0.5f), -3 * 24 - 4 + 14);  // past it: back
  EXPECT_EQ(core::hold_position_duty(h, p, 0, 100, -1.0f), 8 + 14);           // damping against the motion
  // Without the IMU at HOLD the slope's pull is unknown: no feedforward.
  h.brake_imu = false;
  EXPECT_EQ(core::hold_position_duty(h, p, 0, 97, 0.0f), 72);
}

TEST(HoldPolicy, PositionDutySaturatesAndSurvivesTheCounterWrapping) {
  const ControllerParams p;
  HoldState h = zero_state();
  core::hold_capture(h, 1, 0);
  EXPECT_EQ(core::hold_position_duty(h, p, 1, -50, 0.0f), p.hold_position_duty_max);
  EXPECT_EQ(core::hold_position_duty(h, p, 1, 50, 0.0f), -p.hold_position_duty_max);
  // Held at INT32_MAX; the counter has wrapped 3 counts forward past it: an error of −3, not 2³²−3.
  core::hold_capture(h, 1, INT32_MAX);
  EXPECT_EQ(core::hold_position_duty(h, p, 1, INT32_MIN + 2, 0.0f), -3 * 24);
}

// Property: the duty always stays within ±hold_position_duty_max, and points back toward the held count.
RC_GTEST_PROP(HoldPolicy, PositionDutyIsBoundedAndRestoring, (int32_t held, int16_t offset)) {
  ControllerParams p;
  p.hold_position_kd_duty_per_radps = 0;
  p.hold_position_ff_duty_per_mps2 = 0;
  HoldState h = zero_state();
  core::hold_capture(h, 0, held);
  const int32_t counts = static_cast<int32_t>(static_cast<uint32_t>(held) + static_cast<uint32_t>(static_cast<int32_t>(offset)));
  const int16_t d = core::hold_position_duty(h, p, 0, counts, 0.0f);
  RC_ASSERT(std::abs(d) <= p.hold_position_duty_max);
  if (offset > 0) RC_ASSERT(d < 0);
  if (offset < 0) RC_ASSERT(d > 0);
  if (offset == 0) RC_ASSERT(d == 0);
}

// The first tick in HOLD: a side still turning is braked, a side at rest waits for its capture
// (hold_position_capture_ms, 40 ms) — or takes its count at once when HOLD came from BOOT.
TEST(HoldPolicy, TheFirstTickBrakesATurningSideAndHoldsAResting) {
  const ControllerParams p;
  const HoldConstants k = core::hold_constants(p);
  HoldState h = zero_state();
  core::hold_enter(h, true, false, 0.0f, 1000);
  EXPECT_EQ(h.active_brake, core::kHoldBrakeStarting);
  Tick in(1000);
  in.speed[0] = 10.0f;  // ≥ hold_brake_min_radps 2
  in.speed[1] = 0.5f;
  in.counts[1] = 77;
  int16_t cmd[2] = {200, 0};
  core::hold_braking_tick(h, p, k, in.t, cmd);
  EXPECT_EQ(h.active_brake, 1u) << "left braked, right not";
  EXPECT_LT(cmd[0], 0) << "against the motion (encoders: full reverse)";
  EXPECT_EQ(cmd[0], -p.hold_reverse_duty);
  EXPECT_EQ(h.hold_pending, 2u);
  EXPECT_FALSE(core::hold_capture_due(h, p, 1, 1039));
  EXPECT_TRUE(core::hold_capture_due(h, p, 1, 1040));
  int16_t c = 0;
  EXPECT_TRUE(core::hold_side_command(h, p, 1, 77, 0.0f, 1040, c));
  EXPECT_EQ(h.hold_counts[1], 77);
  EXPECT_TRUE(h.hold_position & 2u);

  HoldState b = zero_state();
  core::hold_enter(b, true, true, 0.0f, 5);
  Tick parked(5);
  parked.counts[0] = 11;
  parked.counts[1] = -4;
  int16_t cmd_b[2] = {0, 0};
  core::hold_braking_tick(b, p, k, parked.t, cmd_b);
  EXPECT_EQ(b.active_brake, 0u);
  EXPECT_EQ(b.hold_position, 3u) << "from BOOT: both counts held at once";
  EXPECT_EQ(b.hold_counts[0], 11);
  EXPECT_EQ(b.hold_counts[1], -4);
}

// Braking on the IMU's ground speed follows the back-EMF less the brake current's I·R/n, and lets go once the
// speed half a tick ahead is below hold_release_mps.
TEST(HoldPolicy, BrakingFollowsTheBackEmfAndReleasesNearTheStop) {
  const ControllerParams p;
  const HoldConstants k = core::hold_constants(p);
  HoldState h = zero_state();
  h.observer_ok = true;
  h.brake_v_mps = 0.6f;
  core::hold_enter(h, true, false, 0.0f, 0);
  Tick in(0);
  in.speed[0] = in.speed[1] = 0.6f / 0.075f;
  in.t.accel_x_mps2 = -3.0f;  // decelerating
  int16_t cmd[2] = {0, 0};
  core::hold_braking_tick(h, p, k, in.t, cmd);
  ASSERT_TRUE(h.brake_imu);
  ASSERT_EQ(h.active_brake, 3u);
  // E = 0.6 V·s/rad · 8 rad/s = 4.8 V → 102 duty; I·R/n = 7 A · 1.5 Ω / 2 = 5.25 V → 112 duty.
  EXPECT_EQ(cmd[0], 102 - 112);
  EXPECT_EQ(cmd[1], 102 - 112);
  // Nearly stopped: 0.02 m/s now, −3 m/s² · 2.5 ms ahead → 0.0125 m/s < 0.02: released, capture pending.
  h.brake_v_mps = 0.02f;
  Tick later(100);
  later.t.accel_x_mps2 = -3.0f;
  core::hold_braking_tick(h, p, k, later.t, cmd);
  EXPECT_EQ(h.active_brake, 0u);
  EXPECT_EQ(cmd[0], 0);
  EXPECT_EQ(h.hold_pending, 3u);
}

TEST(HoldPolicy, BrakingEndsOnTimeAndNeverHoldsAStalledSide) {
  const ControllerParams p;
  const HoldConstants k = core::hold_constants(p);
  HoldState h = zero_state();
  core::hold_enter(h, true, false, 0.0f, 0);
  Tick in(0);
  in.speed[0] = in.speed[1] = 10.0f;
  int16_t cmd[2] = {0, 0};
  core::hold_braking_tick(h, p, k, in.t, cmd);
  ASSERT_EQ(h.active_brake, 3u);
  Tick stalled(50);
  stalled.speed[0] = stalled.speed[1] = 9.0f;
  stalled.t.stalled = 2;
  core::hold_braking_tick(h, p, k, stalled.t, cmd);
  EXPECT_EQ(h.active_brake, 1u);
  EXPECT_EQ(cmd[1], 0);
  EXPECT_FALSE(h.hold_pending & 2u) << "a stalled side coasts";
  Tick late(p.hold_reverse_max_ms);
  late.speed[0] = 9.0f;
  core::hold_braking_tick(h, p, k, late.t, cmd);
  EXPECT_EQ(h.active_brake, 0u) << "hold_reverse_max_ms";
  EXPECT_EQ(cmd[0], 0);
}

// The observer on a 10 % slope: the wheels stand still while the IMU reads g·sin θ forward; its slow part
// converges to that reading and the speed estimate to zero. Under braking it integrates the IMU alone.
TEST(HoldPolicy, ObserverLearnsTheSlopesPullAndIntegratesAloneWhileBraking) {
  HoldState h = zero_state();
  const real still[2] = {0, 0};
  const real pull = 9.80665f * std::sin(std::atan(0.1f));
  core::ground_speed_observer_tick(h, 0.075f, still, 0.0f, true, 0.005f);  // first tick: initialises
  for (int i = 0; i < 400; ++i) core::ground_speed_observer_tick(h, 0.075f, still, pull, true, 0.005f);
  EXPECT_NEAR(h.accel_bias_mps2, pull, 0.01f);
  EXPECT_NEAR(h.brake_v_mps, 0.0f, 0.005f);
  h.active_brake = 1;
  const real bias = h.accel_bias_mps2;
  const real v0 = h.brake_v_mps;
  for (int i = 0; i < 20; ++i) core::ground_speed_observer_tick(h, 0.075f, still, bias - 2.0f, true, 0.005f);
  EXPECT_NEAR(h.brake_v_mps - v0, -2.0f * 0.1f, 1e-4f) << "−2 m/s² for 0.1 s";
  EXPECT_EQ(h.accel_bias_mps2, bias);
  core::ground_speed_observer_tick(h, 0.075f, still, 0.0f, false, 0.005f);
  EXPECT_FALSE(h.observer_ok);
}

// The current limit keeps |V − E| within I·R/n: 4 A through 1.5 Ω motors, two per bridge → 3 V = 64 duty.
TEST(HoldPolicy, CurrentLimitKeepsTheCommandNearTheBackEmf) {
  ControllerParams p;
  p.bridge_current_limit_a = 4.0f;
  const HoldConstants k = core::hold_constants(p);
  EXPECT_EQ(k.current_margin_duty, 64);
  EXPECT_EQ(core::bridge_current_limited(k, 255, 0.0f), 64) << "a start from rest";
  EXPECT_EQ(core::bridge_current_limited(k, -255, 10.0f), 128 - 64) << "a stop from 10 rad/s: E = 6 V";
  EXPECT_EQ(core::bridge_current_limited(k, 100, 10.0f), 100) << "within the margin";
  HoldState h = zero_state();
  const real speed[2] = {0.0f, 10.0f};
  int16_t cmd[2] = {255, 0};
  core::bridge_current_limit_tick(h, p, k, speed, 0.0f, 0, cmd);
  EXPECT_EQ(cmd[0], 64);
  EXPECT_EQ(cmd[1], 128 - 64) << "a shorted motor at speed draws E/R: braked with a forward voltage";
  EXPECT_EQ(h.current_limited, 3u);
  p.bridge_current_limit_a = 0;
  EXPECT_EQ(core::hold_constants(p).current_margin_duty, 0) << "off";
}

// Tests the constants the braking ticks use instead of dividing: the brake margin is hold_brake_current_a's
// I·R/n (7 A · 1.5 Ω / 2 = 5.25 V = 112 duty at 12 V), the back-EMF per m/s is that per wheel rad/s over
// the wheel radius; and a current so large that its margin would overflow the duty's rounding gives the
// widest margin (2·255: no bound), not 0 or 1 (a rover that cannot drive, or brakes with nothing).
TEST(HoldPolicy, ConstantsAreExactAndAHugeCurrentMeansNoBound) {
  ControllerParams p;
  p.bridge_current_limit_a = 8.0f;
  const HoldConstants k = core::hold_constants(p);
  EXPECT_EQ(k.brake_margin_duty, 112);
  EXPECT_EQ(k.current_margin_duty, 128) << "8 A: 6 V";
  EXPECT_FLOAT_EQ(k.emf_duty_per_mps, k.emf_duty_per_radps / p.geometry.wheel_radius_m);
  p.bridge_current_limit_a = 1e6f;
  p.hold_brake_current_a = 1e6f;
  const HoldConstants big = core::hold_constants(p);
  EXPECT_EQ(big.current_margin_duty, 2 * core::kCommandMax);
  EXPECT_EQ(big.brake_margin_duty, 2 * core::kCommandMax);
  EXPECT_EQ(core::bridge_current_limited(big, 255, 0.0f), 255) << "a start from rest is not bounded";
}

}  // namespace
