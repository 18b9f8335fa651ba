// Tests of core/motor: the §4.4/§5.1 DC motor's steady state, the paper's Euler scheme, RK4 and the exact
// zero-order-hold step, against hand values and a double-precision RK4 reference written here.
#include "core/motor.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

struct StateD {
  double i, w;
};

// The motor ODE in double: L di/dt = U − R i − Ke ω, J dω/dt = Kt i − B ω − τ.
StateD rates_d(const core::MotorParams& p, StateD s, double u, double load) {
  return StateD{(u - double(p.resistance_ohm) * s.i - double(p.back_emf_vs_per_rad) * s.w) / p.inductance_h,
                (double(p.torque_nm_per_a) * s.i - double(p.viscous_nms_per_rad) * s.w - load) / p.inertia_kgm2};
}

// Reference: classical RK4 in double over t_s in n substeps, inputs held.
StateD rk4_d(const core::MotorParams& p, StateD s, double u, double load, double t_s, int n) {
  const double h = t_s / n;
  for (int k = 0; k < n; ++k) {
    const StateD k1 = rates_d(p, s, u, load);
    const StateD k2 = rates_d(p, {s.i + 0.5 * h * k1.i, s.w + 0.5 * h * k1.w}, u, load);
    const StateD k3 = rates_d(p, {s.i + 0.5 * h * k2.i, s.w + 0.5 * h * k2.w}, u, load);
    const StateD k4 = rates_d(p, {s.i + h * k3.i, s.w + h * k3.w}, u, load);
    s.i += h / 6 * (k1.i + 2 * k2.i + 2 * k3.i + k4.i);
    s.w += h / 6 * (k1.w + 2 * k2.w + 2 * k3.w + k4.w);
  }
  return s;
}

// §5.1: Kt U / (R B + Kt Ke) = 0.02 · 2.5 / (2 · 0.001 + 0.02 · 0.02) = 0.05 / 0.0024.
constexpr double kSteadySpeed25 = 0.05 / 0.0024;           // 20.8333 rad/s
constexpr double kSteadyCurrent25 = 0.001 * kSteadySpeed25 / 0.02;  // B ω / Kt = 1.041667 A

// The slow eigenvalue of A = [−R/L −Ke/L; Kt/J −B/J] (1/s): det / (the fast one), without cancellation.
double slow_pole(const core::MotorParams& p) {
  const double a11 = -double(p.resistance_ohm) / p.inductance_h, a12 = -double(p.back_emf_vs_per_rad) / p.inductance_h;
  const double a21 = double(p.torque_nm_per_a) / p.inertia_kgm2, a22 = -double(p.viscous_nms_per_rad) / p.inertia_kgm2;
  const double s = 0.5 * (a11 + a22), det = a11 * a22 - a12 * a21;
  return det / (s - std::sqrt(s * s - det));
}

// Spacing of floats at x.
double ulp_of(double x) {
  const float f = static_cast<float>(x);
  return double(std::nextafter(f, 2.0f * f)) - double(f);
}

core::MotorParams stiff_motor() {
  core::MotorParams p;
  p.inductance_h = 0.5e-3f;  // electrical pole at −R/L = −4000 1/s
  return p;
}

// Tests the §5.1 steady state ω_ss = 20.833 rad/s, i_ss = 1.0417 A at U = 2.5 V, where both rates vanish.
TEST(Motor, SteadyStateOfSection51) {
  const core::MotorParams p;
  EXPECT_NEAR(core::motor_steady_speed_radps(p, 2.5f), kSteadySpeed25, 1e-5 * kSteadySpeed25);
  EXPECT_NEAR(core::motor_steady_current_a(p, 2.5f), kSteadyCurrent25, 1e-5 * kSteadyCurrent25);
  const core::MotorRates r = core::motor_rates(
      p, {static_cast<float>(kSteadyCurrent25), static_cast<float>(kSteadySpeed25)}, 2.5f, 0.0f);
  EXPECT_NEAR(r.di_dt_aps, 0.0f, 1e-5f);
  EXPECT_NEAR(r.domega_dt_radps2, 0.0f, 1e-5f);
  EXPECT_NEAR(core::motor_steady_speed_radps(p, -2.5f), -kSteadySpeed25, 1e-5 * kSteadySpeed25);
}

// Tests the signs and values of motor_rates: voltage drives current up, back-EMF and resistance pull it
// down, current accelerates the shaft, friction and load torque decelerate it.
TEST(Motor, RatesHaveTheRightSigns) {
  const core::MotorParams p;
  // At rest, 2.5 V: di/dt = U/L = 5 A/s, dω/dt = 0.
  core::MotorRates r = core::motor_rates(p, {0, 0}, 2.5f, 0.0f);
  EXPECT_FLOAT_EQ(r.di_dt_aps, 5.0f);
  EXPECT_EQ(r.domega_dt_radps2, 0.0f);
  // i = 1 A, ω = 10 rad/s, U = 2.5 V, τ = 0.005 N·m: di/dt = (2.5 − 2 − 0.2)/0.5 = 0.6,
  // dω/dt = (0.02 − 0.01 − 0.005)/0.01 = 0.5.
  r = core::motor_rates(p, {1.0f, 10.0f}, 2.5f, 0.005f);
  EXPECT_FLOAT_EQ(r.di_dt_aps, 0.6f);
  EXPECT_FLOAT_EQ(r.domega_dt_radps2, 0.5f);
  // A load torque alone decelerates: −τ/J.
  r = core::motor_rates(p, {0, 0}, 0.0f, 0.01f);
  EXPECT_FLOAT_EQ(r.domega_dt_radps2, -1.0f);
  // Spinning with no voltage: back-EMF drives current negative, friction slows the shaft.
  r = core::motor_rates(p, {0, 10.0f}, 0.0f, 0.0f);
  EXPECT_FLOAT_EQ(r.di_dt_aps, -0.4f);
  EXPECT_FLOAT_EQ(r.domega_dt_radps2, -1.0f);
  // Negative voltage: negative current rate.
  EXPECT_LT(core::motor_rates(p, {0, 0}, -1.0f, 0.0f).di_dt_aps, 0.0f);
}

// Tests that the paper's Euler scheme at Δt = 0.01 s over 10 s gives what that recurrence gives in double,
// which is still well short of the steady state (the slow pole is −0.12 1/s, an 8.3 s time constant).
TEST(Motor, PaperEulerTenSecondsIsWhatTheRecurrenceGives) {
  const core::MotorParams p;
  core::MotorState s{0, 0};
  StateD e{0, 0};
  for (int k = 0; k < 1000; ++k) {
    s = core::motor_step_paper_euler(p, s, 2.5f, 0.01f);
    const StateD r = rates_d(p, e, 2.5, 0.0);  // both updates from step-k values, as §5.1 writes
    e = StateD{e.i + r.i * 0.01, e.w + r.w * 0.01};
  }
  EXPECT_NEAR(s.speed_radps, e.w, 1e-4 * e.w);
  EXPECT_NEAR(s.current_a, e.i, 1e-4 * e.i);
  // After 10 s the speed is ~70 % of ω_ss and the current still 6 % above i_ss: not converged.
  EXPECT_LT(e.w, 0.8 * kSteadySpeed25);
  EXPECT_GT(e.w, 0.6 * kSteadySpeed25);
  EXPECT_GT(e.i, 1.05 * kSteadyCurrent25);
  // And Euler at this step stays close to the continuous solution (0.5 % here).
  const StateD exact = rk4_d(p, {0, 0}, 2.5, 0.0, 10.0, 100000);
  EXPECT_NEAR(e.w, exact.w, 5e-3 * exact.w);
}

// Tests that the paper's Euler, RK4 and the exact step all settle on (i_ss, ω_ss) after a long run (200 s).
TEST(Motor, IntegratorsConvergeToSteadyState) {
  const core::MotorParams p;
  const core::MotorDiscrete d = core::motor_discretize(p, 0.01f);
  core::MotorState euler{0, 0}, rk4{0, 0}, zoh{0, 0};
  for (int k = 0; k < 20000; ++k) {
    euler = core::motor_step_paper_euler(p, euler, 2.5f, 0.01f);
    rk4 = core::motor_step_rk4(p, rk4, 2.5f, 0.0f, 0.01f);
    zoh = core::motor_step(d, zoh, 2.5f, 0.0f);
  }
  for (const core::MotorState& s : {euler, rk4, zoh}) {
    EXPECT_NEAR(s.speed_radps, kSteadySpeed25, 2e-4 * kSteadySpeed25);
    EXPECT_NEAR(s.current_a, kSteadyCurrent25, 2e-4 * kSteadyCurrent25);
  }
}

// Tests that the exact ZOH step matches a fine double RK4 reference at dt = 1e-4, 1e-3, 1e-2 and 0.1 s, for
// a voltage step and reversal (2.5 V for 2 s, then −1 V), without and with a 5 mN·m load.
TEST(Motor, ExactStepMatchesReference) {
  const core::MotorParams p;
  for (float load : {0.0f, 0.005f}) {
    for (float dt : {1e-4f, 1e-3f, 1e-2f, 0.1f}) {
      const core::MotorDiscrete d = core::motor_discretize(p, dt);
      EXPECT_EQ(d.dt_s, dt);
      const int steps = static_cast<int>(std::lround(4.0 / dt));
      const int sub = static_cast<int>(std::lround(dt / 1e-5)) > 0 ? static_cast<int>(std::lround(dt / 1e-5)) : 1;
      core::MotorState s{0, 0};
      StateD ref{0, 0};
      double worst_w = 0, worst_i = 0, w_at_reversal = 0;
      for (int k = 0; k < steps; ++k) {
        const float u = k * double(dt) < 2.0 - 1e-9 ? 2.5f : -1.0f;
        if (k == steps / 2) w_at_reversal = ref.w;
        s = core::motor_step(d, s, u, load);
        ref = rk4_d(p, ref, u, load, dt, sub);
        worst_w = std::fmax(worst_w, std::fabs(s.speed_radps - ref.w));
        worst_i = std::fmax(worst_i, std::fabs(s.current_a - ref.i));
      }
      // 1e-4 of the speed scale (≈ 15 rad/s) and of the current scale (≈ 1.5 A): float resolution over
      // up to 40 000 steps.
      EXPECT_LT(worst_w, 2e-3) << "dt " << dt << " load " << load;
      EXPECT_LT(worst_i, 2e-4) << "dt " << dt << " load " << load;
      EXPECT_LT(ref.w, w_at_reversal - 1.0) << "dt " << dt;  // the reversal slowed the shaft
    }
  }
}

// Tests that a stiff motor (L = 0.5 mH, R = 2 Ω: pole −4000 1/s) at dt = 1 ms diverges under RK4
// (|λ dt| = 4 > 2.79) but is stable and accurate under the exact step.
TEST(Motor, ExactStepIsStableForStiffMotor) {
  const core::MotorParams p = stiff_motor();
  core::MotorState rk4{0, 0};
  for (int k = 0; k < 50; ++k) rk4 = core::motor_step_rk4(p, rk4, 2.5f, 0.0f, 1e-3f);
  EXPECT_FALSE(std::fabs(rk4.current_a) < 1e6f) << "RK4 grows ×5 per step at λ dt = −4";
  // The same RK4 at a stable step (λ dt = −0.4) stays bounded: the divergence is the step, not the model.
  core::MotorState rk4_small{0, 0};
  for (int k = 0; k < 500; ++k) rk4_small = core::motor_step_rk4(p, rk4_small, 2.5f, 0.0f, 1e-4f);
  EXPECT_LT(std::fabs(rk4_small.current_a), 2.0f);

  const core::MotorDiscrete d = core::motor_discretize(p, 1e-3f);
  core::MotorState s{0, 0};
  StateD ref{0, 0};
  double worst_w = 0, worst_i = 0;
  for (int k = 0; k < 1000; ++k) {
    s = core::motor_step(d, s, 2.5f, 0.002f);
    ref = rk4_d(p, ref, 2.5, 0.002, 1e-3, 1000);  // λ h = −0.004
    worst_w = std::fmax(worst_w, std::fabs(s.speed_radps - ref.w));
    worst_i = std::fmax(worst_i, std::fabs(s.current_a - ref.i));
  }
  EXPECT_LT(worst_w, 1e-4);
  EXPECT_LT(worst_i, 1e-4);
  // And a long run settles on the same steady state as the slow motor (L does not enter it), to the
  // resolution of a float state: it stops once |λ_slow| dt |ω − ω_ss| < ulp(ω)/2.
  for (int k = 0; k < 200000; ++k) s = core::motor_step(d, s, 2.5f, 0.0f);
  const double stall = ulp_of(kSteadySpeed25) / (2.0 * std::fabs(slow_pole(p)) * 1e-3);  // ≈ 8e-3 rad/s
  EXPECT_NEAR(s.speed_radps, kSteadySpeed25, 1.5 * stall);
  EXPECT_NEAR(s.current_a, kSteadyCurrent25, 1.5 * stall * kSteadyCurrent25 / kSteadySpeed25 + 1e-5);
}

// Tests that motor_discretize gives finite matrices for long steps of a stiff motor (e^{sh} cosh(qh) would
// overflow: qh = 2000 at dt = 1 s) and that one such step lands where the reference does.
TEST(Motor, ExactStepHandlesLongSteps) {
  const core::MotorParams p = stiff_motor();
  for (float dt : {0.1f, 1.0f, 10.0f, 1000.0f}) {
    const core::MotorDiscrete d = core::motor_discretize(p, dt);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        ASSERT_TRUE(std::isfinite(d.phi[i][j])) << "dt " << dt;
        ASSERT_TRUE(std::isfinite(d.gamma[i][j])) << "dt " << dt;
      }
    const core::MotorState s = core::motor_step(d, {0, 0}, 2.5f, 0.0f);
    // The reference over dt in 1e-5 s substeps; after 1000 s (120 slow time constants) it is the steady state.
    const StateD ref = dt > 20.0f ? StateD{kSteadyCurrent25, kSteadySpeed25}
                                  : rk4_d(p, {0, 0}, 2.5, 0.0, dt, static_cast<int>(std::lround(dt / 1e-5)));
    EXPECT_NEAR(s.speed_radps, ref.w, 1e-4 * kSteadySpeed25) << "dt " << dt;
    EXPECT_NEAR(s.current_a, ref.i, 1e-4 * kSteadyCurrent25 + 1e-5) << "dt " << dt;
  }
}

// Tests that a step that is not a positive finite time holds the state (Φ = I, Γ = 0).
TEST(Motor, InvalidStepHoldsState) {
  const core::MotorParams p;
  for (float dt : {0.0f, -0.01f, NAN, INFINITY}) {
    const core::MotorDiscrete d = core::motor_discretize(p, dt);
    const core::MotorState s = core::motor_step(d, {0.5f, 3.0f}, 2.5f, 0.01f);
    EXPECT_EQ(s.current_a, 0.5f) << "dt " << dt;
    EXPECT_EQ(s.speed_radps, 3.0f) << "dt " << dt;
  }
}

// Tests the exact step on an underdamped motor (J = 1e-5 kg·m², B = 0: complex poles −2 ± 8.7i 1/s).
TEST(Motor, ExactStepMatchesReferenceForUnderdampedMotor) {
  core::MotorParams p;
  p.inertia_kgm2 = 1e-5f;
  p.viscous_nms_per_rad = 0.0f;
  for (float dt : {1e-3f, 1e-2f, 0.1f}) {
    const core::MotorDiscrete d = core::motor_discretize(p, dt);
    core::MotorState s{0, 0};
    StateD ref{0, 0};
    double worst = 0;
    for (int k = 0; k < static_cast<int>(std::lround(3.0 / dt)); ++k) {
      s = core::motor_step(d, s, 2.5f, 0.0f);
      ref = rk4_d(p, ref, 2.5, 0.0, dt, static_cast<int>(std::lround(dt / 1e-5)));
      worst = std::fmax(worst, std::fabs(s.speed_radps - ref.w));
    }
    EXPECT_LT(worst, 2e-3) << "dt " << dt;  // speeds up to ~190 rad/s (overshoot of U/Ke = 125)
    EXPECT_NEAR(ref.w, 125.0, 1.0);          // B = 0: ω_ss = U/Ke
  }
}

// Tests that motor_voltage_for_speed_v inverts the steady speed: 12 rad/s needs 12 · 0.0024/0.02 = 1.44 V.
TEST(Motor, VoltageForSpeedInvertsSteadySpeed) {
  const core::MotorParams p;
  EXPECT_FLOAT_EQ(core::motor_voltage_for_speed_v(p, 12.0f), 1.44f);
  EXPECT_NEAR(core::motor_voltage_for_speed_v(p, static_cast<float>(kSteadySpeed25)), 2.5f, 1e-6f);
  for (float u : {-12.0f, -1.0f, 0.0f, 0.3f, 2.5f, 12.0f}) {
    EXPECT_NEAR(core::motor_voltage_for_speed_v(p, core::motor_steady_speed_radps(p, u)), u, 1e-6f * 12) << u;
  }
}

// Tests that saturate_voltage clamps to ±supply and passes values inside unchanged.
TEST(Motor, SaturateVoltage) {
  EXPECT_EQ(core::saturate_voltage(15.0f, 12.0f), 12.0f);
  EXPECT_EQ(core::saturate_voltage(-15.0f, 12.0f), -12.0f);
  EXPECT_EQ(core::saturate_voltage(5.5f, 12.0f), 5.5f);
  EXPECT_EQ(core::saturate_voltage(-12.0f, 12.0f), -12.0f);
  static_assert(core::saturate_voltage(3.0f, 2.5f) == 2.5f, "usable at compile time");
}

}  // namespace
