// Tests of sim/drivetrain: the default gearmotor's figures (docs/vehicle-model.md), the paper motor's
// weakness, and the exact discretisation against a fine reference integration.
#include "sim/vehicle/drivetrain.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

// Tests the gearmotor's stall torque, no-load speed and torque at 12 rad/s, computed by hand from
// R 1.5 Ω, Kt = Ke = 0.012, B 2e-6, G 50 at 12 V.
TEST(Drivetrain, GearmotorFigures) {
  const sim::DrivetrainParams p = sim::DrivetrainParams::gearmotor_12v();
  EXPECT_EQ(sim::validate(p), "");
  // G Kt U / R = 50 · 0.012 · 12 / 1.5 = 4.8 N·m.
  EXPECT_NEAR(sim::wheel_stall_torque_nm(p, 12.0), 4.8, 1e-5);
  // Kt U / (G (R B + Kt Ke)) = 0.144 / (50 · 1.47e-4) = 19.592 rad/s.
  EXPECT_NEAR(sim::wheel_no_load_speed_radps(p, 12.0), 19.592, 2e-3);
  // At 12 rad/s: back-EMF 7.2 V, i = 3.2 A, torque 50 (0.0384 − 0.0012) = 1.86 N·m.
  EXPECT_NEAR(sim::wheel_torque_nm(p, 12.0, 12.0), 1.86, 1e-5);
  // J_rotor G² + J_w = 5e-6 · 2500 + 8.4375e-4 = 0.01334 kg·m².
  EXPECT_NEAR(sim::wheel_side_inertia_kgm2(p), 0.0133438, 1e-7);
}

// Tests that the paper's §5.1 motor gives only Kt U / R = 0.12 N·m at 12 V, far below the ≈1.4 N·m per
// wheel a skid turn of the 15 kg robot on μ = 0.8 needs (docs/vehicle-model.md).
TEST(Drivetrain, PaperMotorIsTooWeakToSkidTurn) {
  const sim::DrivetrainParams p = sim::DrivetrainParams::paper_motor();
  EXPECT_EQ(sim::validate(p), "");
  EXPECT_NEAR(sim::wheel_stall_torque_nm(p, 12.0), 0.12, 1e-6);
  const double needed = 0.8 * 15.0 * 9.80665 / 4.0 * 0.075 * 0.1 / std::hypot(0.1, 0.12);
  EXPECT_NEAR(needed, 1.41, 0.01);
  EXPECT_LT(sim::wheel_stall_torque_nm(p, 12.0), needed / 10.0);
  EXPECT_GT(sim::wheel_torque_nm(sim::DrivetrainParams::gearmotor_12v(), 12.0, 12.0), needed);
}

// Reference: classical RK4 in double on the continuous model at the wheel-reflected inertia.
void rk4_reference(const sim::DrivetrainParams& p, double u, double load, double t_end, double* i_out,
                   double* w_out) {
  const double r = p.motor.resistance_ohm, l = p.motor.inductance_h, ke = p.motor.back_emf_vs_per_rad;
  const double kt = p.motor.torque_nm_per_a, b = p.motor.viscous_nms_per_rad, g = p.motor.gear_ratio;
  const double j = double(p.motor.inertia_kgm2) + p.wheel_inertia_kgm2 / (g * g);
  auto f = [&](double i, double w, double* di, double* dw) {
    *di = (u - r * i - ke * w) / l;
    *dw = (kt * i - b * w - load) / j;
  };
  const int n = 200000;
  const double h = t_end / n;
  double i = 0, w = 0;
  for (int k = 0; k < n; ++k) {
    double a1, b1, a2, b2, a3, b3, a4, b4;
    f(i, w, &a1, &b1);
    f(i + 0.5 * h * a1, w + 0.5 * h * b1, &a2, &b2);
    f(i + 0.5 * h * a2, w + 0.5 * h * b2, &a3, &b3);
    f(i + h * a3, w + h * b3, &a4, &b4);
    i += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    w += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
  }
  *i_out = i;
  *w_out = w;
}

// Tests that 200 exact 1 ms steps match a fine RK4 run with voltage and load held (both motors).
TEST(Drivetrain, DiscretisationMatchesReference) {
  for (const sim::DrivetrainParams& p :
       {sim::DrivetrainParams::gearmotor_12v(), sim::DrivetrainParams::paper_motor()}) {
    const double u = 9.0, load = 0.002;  // N·m at the motor shaft
    const sim::DrivetrainDiscrete d = sim::drivetrain_discretize(p, 1e-3);
    double i = 0, w = 0;
    for (int k = 0; k < 200; ++k) {
      const double i1 = d.phi[0][0] * i + d.phi[0][1] * w + d.gamma[0][0] * u + d.gamma[0][1] * load;
      const double w1 = d.phi[1][0] * i + d.phi[1][1] * w + d.gamma[1][0] * u + d.gamma[1][1] * load;
      i = i1;
      w = w1;
    }
    double i_ref, w_ref;
    rk4_reference(p, u, load, 0.2, &i_ref, &w_ref);
    // Φ and Γ come from core in single precision: allow 1e-4 relative.
    EXPECT_NEAR(i, i_ref, 1e-4 * std::fabs(i_ref) + 1e-6);
    EXPECT_NEAR(w, w_ref, 1e-4 * std::fabs(w_ref) + 1e-6);
  }
}

// Tests that the locked-rotor current decays by e^{−R dt/L} per step (gearmotor: L/R = 1 ms).
TEST(Drivetrain, LockedRotorCurrentDecay) {
  const sim::DrivetrainDiscrete d = sim::drivetrain_discretize(sim::DrivetrainParams::gearmotor_12v(), 1e-3);
  EXPECT_NEAR(d.locked_current_decay, std::exp(-1.0), 1e-6);
  EXPECT_DOUBLE_EQ(d.dt_s, 1e-3);
}

// Tests that validation reports a bad motor field and a negative wheel inertia.
TEST(Drivetrain, ValidationNamesField) {
  sim::DrivetrainParams p;
  p.motor.gear_ratio = 0.5f;
  EXPECT_NE(sim::validate(p).find("gear_ratio"), std::string::npos);
  p = sim::DrivetrainParams{};
  p.wheel_inertia_kgm2 = -1;
  EXPECT_NE(sim::validate(p).find("wheel_inertia_kgm2"), std::string::npos);
}

}  // namespace
