// Tests of sim/friction: the regularised Coulomb contact force, its frozen-damping form, rolling
// resistance and the creep speed of a held contact.
#include "sim/vehicle/friction.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>

namespace {

// Tests that the smooth sign is odd, bounded by 1, has slope 1/ε at zero and tends to ±1.
TEST(Friction, SmoothSignShape) {
  const double eps = 0.002;
  EXPECT_DOUBLE_EQ(sim::smooth_sign(0.0, eps), 0.0);
  EXPECT_DOUBLE_EQ(sim::smooth_sign(0.01, eps), -sim::smooth_sign(-0.01, eps));
  EXPECT_NEAR(sim::smooth_sign(1e-7, eps) / 1e-7, 1.0 / eps, 1e-3 / eps);
  // At |v| = ε the value is 1/√2; at 100ε it is within 5e-5 of 1.
  EXPECT_NEAR(sim::smooth_sign(eps, eps), 1.0 / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(sim::smooth_sign(100 * eps, eps), 1.0, 5e-5);
  EXPECT_LT(sim::smooth_sign(1e3, eps), 1.0 + 1e-15);
}

// Tests that a sliding contact gives the Coulomb force μN opposite to the slip direction.
TEST(Friction, SlidingContactIsCoulomb) {
  const double mu = 0.8, n = 36.0, eps = 1e-3;
  // Slip 0.3 m/s at 30° from the wheel's axis: force magnitude μN·|s|/√(|s|²+ε²), direction −ŝ.
  const double sx = 0.3 * std::cos(0.5236), sy = 0.3 * std::sin(0.5236);
  const sim::Force2 f = sim::contact_force(mu, n, 1.0, eps, sx, sy);
  const double expected = mu * n * 0.3 / std::sqrt(0.09 + eps * eps);
  EXPECT_NEAR(std::hypot(f.x_n, f.y_n), expected, 1e-12);
  EXPECT_NEAR(f.x_n / f.y_n, sx / sy, 1e-12);
  EXPECT_LT(f.x_n, 0.0);
  EXPECT_LT(f.y_n, 0.0);
}

// Tests that anisotropy scales the lateral force by μ_y/μ_x and keeps the force on the friction ellipse.
TEST(Friction, AnisotropicFrictionEllipse) {
  const double mu = 0.6, n = 50.0, eps = 1e-3, ratio = 0.25;
  const sim::Force2 f = sim::contact_force(mu, n, ratio, eps, 0.2, -0.4);
  const double s = std::sqrt(0.04 + 0.16 + eps * eps);
  EXPECT_NEAR(f.x_n, -mu * n * 0.2 / s, 1e-12);
  EXPECT_NEAR(f.y_n, mu * ratio * n * 0.4 / s, 1e-12);
  const double ex = f.x_n / (mu * n), ey = f.y_n / (mu * ratio * n);
  EXPECT_LT(ex * ex + ey * ey, 1.0);
  EXPECT_NEAR(ex * ex + ey * ey, 1.0, 1e-4);  // sliding: on the ellipse up to the ε correction
}

// Tests that a lifted wheel (zero or negative load) transmits no force and no rolling resistance.
TEST(Friction, LiftedWheelCarriesNothing) {
  const sim::Force2 f = sim::contact_force(0.8, 0.0, 1.0, 1e-3, 0.5, 0.5);
  EXPECT_EQ(f.x_n, 0.0);
  EXPECT_EQ(f.y_n, 0.0);
  EXPECT_EQ(sim::contact_force(0.8, -3.0, 1.0, 1e-3, 0.5, 0.5).x_n, 0.0);
  EXPECT_EQ(sim::rolling_resistance_torque_nm(0.02, 0.0, 0.075, 10.0, 0.01), 0.0);
  EXPECT_EQ(sim::rolling_damping_nms(0.02, -1.0, 0.075, 10.0, 0.01), 0.0);
}

// Tests that the frozen-damping form reproduces the force at the slip it was evaluated at.
RC_GTEST_PROP(Friction, DampingFormEqualsForce, (int a, int b, int c, int d)) {
  const double mu = 0.1 + std::abs(a % 1000) / 1000.0;
  const double n = 1.0 + std::abs(b % 10000) / 100.0;
  const double sx = (c % 20001) / 10000.0, sy = (d % 20001) / 10000.0;
  const sim::ContactDamping dmp = sim::contact_damping(mu, n, 0.7, 1e-3, sx, sy);
  const sim::Force2 f = sim::contact_force(mu, n, 0.7, 1e-3, sx, sy);
  RC_ASSERT(std::fabs(f.x_n + dmp.x_nspm * sx) <= 1e-12 * (1 + std::fabs(f.x_n)));
  RC_ASSERT(std::fabs(f.y_n + dmp.y_nspm * sy) <= 1e-12 * (1 + std::fabs(f.y_n)));
  // Dissipative: the force never does positive work on the slip.
  RC_ASSERT(f.x_n * sx + f.y_n * sy <= 0.0);
  // Bounded by Coulomb.
  RC_ASSERT(std::hypot(f.x_n, f.y_n) <= mu * n * (1 + 1e-12));
}

// Tests that rolling resistance is C_rr N R when rolling and opposes the rotation.
TEST(Friction, RollingResistanceTorque) {
  const double crr = 0.02, n = 36.77, r = 0.075, eps = 0.01;
  // Rolling at 12 rad/s: rim 0.9 m/s ≫ ε, so the torque is C_rr N R to 6e-5 relative.
  EXPECT_NEAR(sim::rolling_resistance_torque_nm(crr, n, r, 12.0, eps), crr * n * r, 1e-4 * crr * n * r);
  EXPECT_NEAR(sim::rolling_resistance_torque_nm(crr, n, r, -12.0, eps), -crr * n * r, 1e-4 * crr * n * r);
  EXPECT_NEAR(sim::rolling_damping_nms(crr, n, r, 12.0, eps) * 12.0,
              sim::rolling_resistance_torque_nm(crr, n, r, 12.0, eps), 1e-15);
}

// Tests the creep speed against the force balance it solves: μN s/√(s²+ε²) = r μN.
TEST(Friction, CreepSpeedSolvesTheForceBalance) {
  const double eps = 1e-3;
  for (double r : {0.1, 0.5, 0.9, 0.99}) {
    const double s = sim::creep_speed_mps(r, eps);
    EXPECT_NEAR(sim::smooth_sign(s, eps), r, 1e-12) << r;
  }
  EXPECT_EQ(sim::creep_speed_mps(0.0, eps), 0.0);
  EXPECT_TRUE(std::isinf(sim::creep_speed_mps(1.0, eps)));
  // tan 20° / 0.5 = 0.72794: s = ε·0.72794/√(1 − 0.52990) = 1.06169 ε.
  EXPECT_NEAR(sim::creep_speed_mps(std::tan(20.0 * M_PI / 180.0) / 0.5, eps), 1.06169e-3, 1e-8);
}

// One contact with mass m (kg) over one backward-Euler step h (s): the slip the step would end with
// without friction is v (m/s); with damping c the end slip is s⁺ = v/(1 + h c/m), and the consistency
// ratio of c is t = c sqrt(s⁺² + ε²)/(μN). At t = 1 the force −c s⁺ is the regularised law at s⁺.
struct OneContact {
  double m, h, v, mun, eps;
  double slip(double c) const { return v / (1.0 + h * c / m); }
  double ratio(double c) const {
    const double s = slip(c);
    return c * std::sqrt(s * s + eps * eps) / mun;
  }
};

// Tests that the corrector drives one contact's damping from a bad first guess (the damping of a guessed
// slip g) to consistency, in every regime: sudden braking (g = 0, sliding at 0.4 m/s), steady sliding,
// deep sticking, both sides of the stick/slip threshold v = κ = h μN/m (the plateau where the fixed
// point alone converges slowly), a reversal, at 1 ms and 20 ms; and that the end slip then solves
// backward Euler of the law, s⁺ + κ s⁺/sqrt(s⁺² + ε²) = v.
TEST(Friction, DampingCorrectorSolvesOneContact) {
  const double mun = 0.7 * 36.77, eps = 1e-3;
  for (double h : {1e-3, 20e-3}) {
    for (double m : {3.75, 0.5}) {
      const double kappa = h * mun / m;
      const double cases[][2] = {{0.0, 0.4},           {0.3, 0.3 + 1e-4}, {0.0, 1e-5},        {0.05, 1e-4},
                                 {0.01, 0.99 * kappa}, {0.0, 1.01 * kappa}, {0.02, 0.9 * kappa}, {1.0, -0.5},
                                 {0.0, 0.0}};
      for (const auto& gv : cases) {
        const OneContact k{m, h, gv[1], mun, eps};
        double c = mun / std::sqrt(gv[0] * gv[0] + eps * eps);
        sim::DampingCorrector corr;
        int it = 0;
        for (; it < 40 && std::fabs(std::log(k.ratio(c))) > 1e-10; ++it) {
          const double f = std::log(k.ratio(c));
          c = std::exp(corr.next_log(std::log(c), f));
          // The first correction is the fixed point: for one contact it never crosses the root.
          if (it == 0) {
            EXPECT_GE(std::log(k.ratio(c)) * f, -1e-12) << h << " " << m << " " << gv[1];
          }
        }
        EXPECT_LT(it, 40) << h << " " << m << " " << gv[1];
        const double s = k.slip(c);
        EXPECT_NEAR(s + kappa * s / std::sqrt(s * s + eps * eps), gv[1], 1e-9) << h << " " << m << " " << gv[1];
        // Bounded by Coulomb, directed against the slip.
        EXPECT_LE(c * std::fabs(s), mun * (1 + 1e-9));
      }
    }
  }
}

// Tests the safeguards: a step never changes c by more than e^20; while both sides of the root have been
// seen within the last three calls, a secant that would leave that bracket is replaced by its midpoint;
// an older side is forgotten (the other coefficients of the vehicle's solve may have moved the root).
TEST(Friction, DampingCorrectorSafeguards) {
  sim::DampingCorrector corr;
  EXPECT_DOUBLE_EQ(corr.next_log(0.0, 100.0), -20.0);  // huge ratio: the fixed point, capped
  corr.reset();
  EXPECT_DOUBLE_EQ(corr.next_log(0.0, -1.0), 1.0);     // first call: fixed point x − f
  // Secant slope (0.01 + 1)/2 = 0.505: 2 − 0.01/0.505, inside the bracket [0, 2].
  EXPECT_NEAR(corr.next_log(2.0, 0.01), 2.0 - 0.01 / 0.505, 1e-12);
  corr.reset();
  EXPECT_DOUBLE_EQ(corr.next_log(0.0, -1.0), 1.0);
  EXPECT_NEAR(corr.next_log(2.0, 0.5), 2.0 - 0.5 / 0.75, 1e-12);
  // Nearly flat secants (slope 0.01, clipped to 1/64) would step by −20, out of [0, x]: midpoints.
  EXPECT_NEAR(corr.next_log(1.99, 0.4999), 0.995, 1e-12);
  EXPECT_NEAR(corr.next_log(1.98, 0.4998), 0.99, 1e-12);
  // The low side (x = 0) is now four calls old: forgotten, the capped step is taken.
  EXPECT_NEAR(corr.next_log(1.97, 0.4997), 1.97 - 20.0, 1e-12);
  // A slope that is not positive (only coupling can cause it) falls back to the fixed point.
  corr.reset();
  EXPECT_DOUBLE_EQ(corr.next_log(1.0, 0.2), 0.8);
  EXPECT_DOUBLE_EQ(corr.next_log(0.8, 0.3), 0.5);
}

// Tests that validation names a bad field.
TEST(Friction, ValidationNamesField) {
  sim::FrictionParams p;
  EXPECT_EQ(sim::validate(p), "");
  p.regularisation_mps = 0.0;
  EXPECT_NE(sim::validate(p).find("regularisation_mps"), std::string::npos);
  p = sim::FrictionParams{};
  p.lateral_ratio = NAN;
  EXPECT_NE(sim::validate(p).find("lateral_ratio"), std::string::npos);
}

}  // namespace
