// Tests of core/pid: each behaviour of the controller (P, I, derivative on measurement and its filter,
// anti-windup, clamping, gain changes, bumpless transfer, reset, bad input) and a closed loop on the §5.1
// motor.
#include "core/pid.h"

#include "core/motor.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

core::PidConfig config(float kp, float ki, float kd, float lo = -100.0f, float hi = 100.0f, float tau = 0.0f) {
  return core::PidConfig{core::PidGains{kp, ki, kd}, lo, hi, tau};
}

// Tests that a proportional-only controller outputs Kp·e.
TEST(Pid, ProportionalOnlyIsKpTimesError) {
  core::Pid pid(config(2.0f, 0.0f, 0.0f));
  EXPECT_FLOAT_EQ(pid.update(5.0f, 2.0f, 0.01f), 6.0f);
  EXPECT_FLOAT_EQ(pid.update(5.0f, 4.0f, 0.01f), 2.0f);
  EXPECT_FLOAT_EQ(pid.update(5.0f, 7.0f, 0.01f), -4.0f);
  EXPECT_EQ(pid.integral(), 0.0f);
}

// Tests that the integral accumulates Ki·e·dt each step, including with a changing dt.
TEST(Pid, IntegralAccumulatesKiErrorDt) {
  core::Pid pid(config(0.0f, 0.5f, 0.0f));
  for (int k = 1; k <= 10; ++k) {
    const float out = pid.update(3.0f, 1.0f, 0.01f);  // e = 2: +0.5 · 2 · 0.01 = 0.01 per step
    EXPECT_NEAR(out, 0.01 * k, 1e-6) << "step " << k;
    EXPECT_NEAR(pid.integral(), 0.01 * k, 1e-6) << "step " << k;
  }
  for (int k = 1; k <= 5; ++k) pid.update(3.0f, 4.0f, 0.02f);  // e = −1: −0.01 per step
  EXPECT_NEAR(pid.integral(), 0.05, 1e-6);
}

// Tests that the derivative acts on the measurement: a setpoint step with a large Kd leaves the output at
// Kp·e (an error derivative would add Kd·Δe/dt = 5000), while a measurement rise of 1 in 10 ms subtracts
// Kd·100.
TEST(Pid, DerivativeOnMeasurementHasNoSetpointKick) {
  core::Pid pid(config(1.0f, 0.0f, 10.0f, -2000.0f, 2000.0f));
  EXPECT_EQ(pid.update(0.0f, 0.0f, 0.01f), 0.0f);  // first sample: no derivative
  EXPECT_FLOAT_EQ(pid.update(5.0f, 0.0f, 0.01f), 5.0f);  // setpoint step: Kp · 5 only
  EXPECT_FLOAT_EQ(pid.update(5.0f, 0.0f, 0.01f), 5.0f);
  // Measurement step 0 → 1: e = 4, −Kd (1 − 0)/0.01 = −1000.
  EXPECT_FLOAT_EQ(pid.update(5.0f, 1.0f, 0.01f), 4.0f - 1000.0f);
  // Measurement falling gives a positive derivative term: 1 → 0.5 adds +Kd · 50 = 500.
  EXPECT_FLOAT_EQ(pid.update(5.0f, 0.5f, 0.01f), 4.5f + 500.0f);
  // Held: the derivative term is gone again.
  EXPECT_FLOAT_EQ(pid.update(5.0f, 0.5f, 0.01f), 4.5f);
}

// Tests that the derivative filter (τ = 0.1 s, dt = 0.01 s, α = dt/(τ + dt) = 1/11) answers a unit-rate
// measurement ramp with −(1 − (1 − α)ⁿ) instead of −1 at once, and converges to the unfiltered value.
TEST(Pid, DerivativeFilterSmooths) {
  core::Pid raw(config(0.0f, 0.0f, 1.0f));
  core::Pid filtered(config(0.0f, 0.0f, 1.0f, -100.0f, 100.0f, 0.1f));
  raw.update(0.0f, 0.0f, 0.01f);
  filtered.update(0.0f, 0.0f, 0.01f);
  const double alpha = 0.01 / 0.11;
  for (int n = 1; n <= 300; ++n) {
    const float m = 0.01f * n;  // rising at 1 per second: dm/dt = 1
    const float r = raw.update(0.0f, m, 0.01f);
    const float f = filtered.update(0.0f, m, 0.01f);
    EXPECT_NEAR(r, -1.0, 1e-4) << "step " << n;
    EXPECT_NEAR(f, -(1.0 - std::pow(1.0 - alpha, n)), 1e-4) << "step " << n;
    if (n == 1) {
      EXPECT_LT(std::fabs(f), 0.1f * std::fabs(r));
    }
    if (n == 300) {
      EXPECT_NEAR(f, r, 1e-3);  // 30 τ later
    }
  }
}

// Tests anti-windup: after 100 s saturated with e = +100, an error reversal to −5 leaves saturation within
// a few steps; an unclamped integral (Ki · 100 · 100 s = 1000 V) would need ~197 000 steps.
TEST(Pid, AntiWindupLeavesSaturationQuickly) {
  const float kp = 0.5f, ki = 0.1f, dt = 0.01f, limit = 12.0f;
  core::Pid pid(core::PidConfig{core::PidGains{kp, ki, 0.05f}, -limit, limit, 0.0f});
  for (int k = 0; k < 10000; ++k) EXPECT_EQ(pid.update(100.0f, 0.0f, dt), limit);
  EXPECT_FLOAT_EQ(pid.integral(), limit);
  int steps = 0;
  while (pid.update(-5.0f, 0.0f, dt) >= limit && steps < 1000000) ++steps;
  ++steps;  // the step that left saturation
  EXPECT_LE(steps, 3);
  // Unclamped: I = Ki·e·T = 0.1 · 100 · 100 = 1000; it falls by Ki·5·dt per step and the output
  // Kp·(−5) + I drops below the limit once I < limit + 2.5.
  const double unclamped_integral = double(ki) * 100.0 * 100.0;
  const double unclamped_steps = (unclamped_integral - (limit + kp * 5.0)) / (double(ki) * 5.0 * dt);
  EXPECT_GT(unclamped_steps, 1e5);
  EXPECT_LT(steps * 1000.0, unclamped_steps);
}

// Tests that the output is clamped to asymmetric limits and passes through inside them.
TEST(Pid, OutputIsClampedToLimits) {
  core::Pid pid(config(10.0f, 0.0f, 0.0f, -2.0f, 3.0f));
  EXPECT_EQ(pid.update(1.0f, 0.0f, 0.01f), 3.0f);
  EXPECT_EQ(pid.update(-1.0f, 0.0f, 0.01f), -2.0f);
  EXPECT_FLOAT_EQ(pid.update(0.1f, 0.0f, 0.01f), 1.0f);
  EXPECT_EQ(pid.output(), pid.update(0.1f, 0.0f, 0.01f));
}

// Tests that changing gains while running does not bump the output: with e = 2 held, the integral (kept in
// output units) is unchanged by the change, so the next output is the previous one plus (Kp' − Kp)·e and
// the new step's Ki'·e·dt; a textbook Ki·∫e form would jump by a further (Ki' − Ki)·∫e = 0.3.
TEST(Pid, GainChangeDoesNotBumpOutput) {
  core::Pid pid(config(0.5f, 0.1f, 0.05f));
  float before = 0;
  for (int k = 0; k < 50; ++k) before = pid.update(3.0f, 1.0f, 0.01f);
  EXPECT_NEAR(before, 0.5 * 2 + 0.1 * 2 * 0.5, 1e-5);  // Kp e + Ki e t = 1.1
  const float integral = pid.integral();
  pid.set_gains({1.0f, 0.4f, 0.2f});
  EXPECT_EQ(pid.integral(), integral);
  const float after = pid.update(3.0f, 1.0f, 0.01f);
  EXPECT_NEAR(after - before, (1.0 - 0.5) * 2 + 0.4 * 2 * 0.01, 1e-5);
  const double textbook = 1.0 * 2 + 0.4 * (2 * 0.5 + 2 * 0.01);
  EXPECT_GT(std::fabs(after - textbook), 0.29);
  // Only Ki changed: the output moves by just that step's Ki'·e·dt.
  pid.set_gains({1.0f, 2.0f, 0.2f});
  EXPECT_NEAR(pid.update(3.0f, 1.0f, 0.01f) - after, 2.0 * 2 * 0.01, 1e-5);
  // Non-finite gains are refused.
  pid.set_gains({NAN, 1.0f, 1.0f});
  EXPECT_EQ(pid.config().gains.kp, 1.0f);
  EXPECT_EQ(pid.config().gains.ki, 2.0f);
}

// Tests the bumpless MANUAL → AUTO switch: with zero error the first AUTO output equals the last manual
// output (the integral starts from it), and MANUAL holds its output whatever update() is given.
TEST(Pid, ManualToAutoIsBumpless) {
  core::Pid pid(core::paper_pid_config(12.0f));
  for (int k = 0; k < 20; ++k) pid.update(10.0f, 0.2f * k, 0.01f);
  pid.set_mode(core::Pid::Mode::kManual, 4.2f, 3.0f);
  EXPECT_EQ(pid.mode(), core::Pid::Mode::kManual);
  EXPECT_EQ(pid.update(10.0f, 3.0f, 0.01f), 4.2f);
  EXPECT_EQ(pid.update(-50.0f, 8.0f, 0.01f), 4.2f);
  pid.set_mode(core::Pid::Mode::kAuto, 4.2f, 7.0f);
  EXPECT_EQ(pid.mode(), core::Pid::Mode::kAuto);
  EXPECT_FLOAT_EQ(pid.update(7.0f, 7.0f, 0.01f), 4.2f);
  EXPECT_FLOAT_EQ(pid.update(7.0f, 7.0f, 0.01f), 4.2f);
  // A manual output beyond the limits starts the integral at the limit.
  pid.set_mode(core::Pid::Mode::kManual, 20.0f, 7.0f);
  EXPECT_EQ(pid.output(), 12.0f);
  pid.set_mode(core::Pid::Mode::kAuto, 20.0f, 7.0f);
  EXPECT_EQ(pid.integral(), 12.0f);
}

// Tests that reset() clears the integral, derivative memory and output: afterwards the controller answers
// a sequence exactly as a new one does (including no derivative kick on the first sample).
TEST(Pid, ResetClearsState) {
  core::Pid used(core::paper_pid_config(12.0f));
  for (int k = 0; k < 100; ++k) used.update(12.0f, 0.1f * k, 0.01f);
  used.reset();
  EXPECT_EQ(used.integral(), 0.0f);
  EXPECT_EQ(used.output(), 0.0f);
  core::Pid fresh(core::paper_pid_config(12.0f));
  for (int k = 0; k < 50; ++k) {
    const float m = 5.0f + 0.3f * k;
    EXPECT_EQ(used.update(12.0f, m, 0.01f), fresh.update(12.0f, m, 0.01f)) << "step " << k;
  }
}

// Tests that a non-finite setpoint, measurement or dt, and dt ≤ 0, return the last output and leave the
// state untouched: a twin that never saw them answers the next valid inputs identically.
TEST(Pid, BadInputsLeaveStateUntouched) {
  core::Pid pid(core::paper_pid_config(12.0f));
  core::Pid twin(core::paper_pid_config(12.0f));
  for (int k = 0; k < 30; ++k) {
    pid.update(12.0f, 0.3f * k, 0.01f);
    twin.update(12.0f, 0.3f * k, 0.01f);
  }
  const float out = pid.output();
  const float integral = pid.integral();
  EXPECT_EQ(pid.update(NAN, 1.0f, 0.01f), out);
  EXPECT_EQ(pid.update(12.0f, INFINITY, 0.01f), out);
  EXPECT_EQ(pid.update(12.0f, -INFINITY, 0.01f), out);
  EXPECT_EQ(pid.update(12.0f, 1.0f, NAN), out);
  EXPECT_EQ(pid.update(12.0f, 1.0f, INFINITY), out);
  EXPECT_EQ(pid.update(12.0f, 1.0f, 0.0f), out);
  EXPECT_EQ(pid.update(12.0f, 1.0f, -0.01f), out);
  EXPECT_EQ(pid.integral(), integral);
  for (int k = 30; k < 40; ++k) EXPECT_EQ(pid.update(12.0f, 0.3f * k, 0.01f), twin.update(12.0f, 0.3f * k, 0.01f));
  // A configuration with non-finite gains or filter constant is made safe rather than producing NaN.
  core::Pid bad(core::PidConfig{core::PidGains{NAN, INFINITY, 1.0f}, -1.0f, 1.0f, NAN});
  EXPECT_EQ(bad.config().gains.kp, 0.0f);
  EXPECT_EQ(bad.config().derivative_filter_tau_s, 0.0f);
  EXPECT_TRUE(std::isfinite(bad.update(1.0f, 0.0f, 0.01f)));
}

// Tests that set_output_limits clamps the integral and the output into the new limits, and ignores
// limits with min ≥ max.
TEST(Pid, SetOutputLimitsClampsIntegral) {
  core::Pid pid(config(0.0f, 1.0f, 0.0f, -10.0f, 10.0f));
  for (int k = 0; k < 100; ++k) pid.update(5.0f, 0.0f, 0.01f);  // I = 1 · 5 · 1 s = 5
  EXPECT_NEAR(pid.integral(), 5.0f, 1e-5f);
  pid.set_output_limits(-2.0f, 3.0f);
  EXPECT_EQ(pid.integral(), 3.0f);
  EXPECT_EQ(pid.output(), 3.0f);
  EXPECT_EQ(pid.config().output_min, -2.0f);
  pid.set_output_limits(4.0f, 4.0f);  // ignored
  pid.set_output_limits(NAN, 1.0f);   // ignored
  EXPECT_EQ(pid.config().output_min, -2.0f);
  EXPECT_EQ(pid.config().output_max, 3.0f);
  // The next step starts from the clamped integral: 3 − 1 · 5 · 0.01 with e = −5.
  EXPECT_NEAR(pid.update(0.0f, 5.0f, 0.01f), 2.95f, 1e-6f);
}

// Tests the closed loop of §4.4: the paper's PID (±12 V) on the §5.1 motor (exact step, 1 kHz) drives the
// speed to a 12 rad/s target with no steady-state error (a P-only loop would stay 2.3 rad/s short).
TEST(Pid, ClosedLoopRegulatesMotorWithoutSteadyError) {
  const core::MotorParams motor;
  const float dt = 1e-3f;
  const core::MotorDiscrete d = core::motor_discretize(motor, dt);
  core::Pid pid(core::paper_pid_config(12.0f));
  core::Pid p_only(core::PidConfig{core::PidGains{0.5f, 0.0f, 0.0f}, -12.0f, 12.0f, 0.0f});
  core::MotorState s{0, 0}, sp{0, 0};
  for (int k = 0; k < 120000; ++k) {  // 120 s
    s = core::motor_step(d, s, pid.update(12.0f, s.speed_radps, dt), 0.0f);
    sp = core::motor_step(d, sp, p_only.update(12.0f, sp.speed_radps, dt), 0.0f);
    ASSERT_TRUE(std::isfinite(s.speed_radps));
  }
  EXPECT_NEAR(s.speed_radps, 12.0f, 1e-4f);
  // The integral holds the voltage that keeps 12 rad/s: 12 (R B + Kt Ke)/Kt = 1.44 V (to the motor
  // model's float resolution at this step, ~0.05 %).
  EXPECT_NEAR(pid.integral(), 1.44f, 1e-3f);
  // P only: ω = Kp G r / (1 + Kp G) with DC gain G = 0.02/0.0024 = 8.333 (rad/s)/V → 9.68 rad/s.
  const double g = 0.02 / 0.0024;
  EXPECT_NEAR(sp.speed_radps, 0.5 * g * 12.0 / (1.0 + 0.5 * g), 0.02);
}

}  // namespace
