// Tests of sim/turn: the circle fit, and the steady-turn validation of the vehicle model —
// (a) the kinematic limit and the analytic ICR coefficient χ = 1 + (k_y/k_x)(2a/C)² at low speed,
// (b) realistic friction: radius above the kinematic 1.32 m, ICRs that shift with speed and curvature,
// checked against an independent quasi-static solution of the steady-turn force balance.
#include "sim/vehicle/turn.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace {

constexpr double kG = 9.80665;
// Table 1 robot: a = 0.10 m, b = C/2 = 0.12 m; low-speed χ of an isotropic contact: 1 + (a/b)².
constexpr double kChiIsotropic = 1.0 + (0.10 / 0.12) * (0.10 / 0.12);

// Tests that the fit recovers an exact circle from a 60° arc and gives zero residual.
TEST(Turn, FitCircleExactArc) {
  std::vector<double> x, y;
  for (int k = 0; k <= 60; ++k) {
    const double t = k * M_PI / 180.0;
    x.push_back(3.0 + 2.5 * std::cos(t));
    y.push_back(-1.0 + 2.5 * std::sin(t));
  }
  const sim::CircleFit f = sim::fit_circle(x, y);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.center_x_m, 3.0, 1e-9);
  EXPECT_NEAR(f.center_y_m, -1.0, 1e-9);
  EXPECT_NEAR(f.radius_m, 2.5, 1e-9);
  EXPECT_LT(f.rms_m, 1e-9);
}

// Tests that collinear, too few or mismatched points are reported as not ok.
TEST(Turn, FitCircleDegenerate) {
  EXPECT_FALSE(sim::fit_circle({0, 1}, {0, 1}).ok);
  EXPECT_FALSE(sim::fit_circle({0, 1, 2}, {0, 1}).ok);
  const sim::CircleFit line = sim::fit_circle({0, 1, 2, 3}, {0, 1, 2, 3});
  EXPECT_TRUE(!line.ok || line.radius_m > 1e6);
}

// Tests, for (a), the kinematic limit: with lateral friction ≪ longitudinal (μ_y/μ_x = 0.01) and low speed
// (ω_L = 1, ω_R = 1.2 rad/s: the paper's 10:12 ratio, so the same 1.32 m), the circle is within 2% of
// R(ω_R+ω_L)/2 / (R(ω_R−ω_L)/C) = 1.32 m, and χ matches 1 + 0.01 (a/b)² = 1.0069.
TEST(Turn, KinematicLimitWithNegligibleLateralScrub) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::VehicleParams p;
  p.friction.lateral_ratio = 0.01;
  const sim::TurnMeasurement m = sim::measure_turn(p, flat, 1.0, 1.2, 10.0, 40.0);
  EXPECT_NEAR(m.kinematic_radius_m, 1.32, 1e-6);  // Table 1 values are single precision
  EXPECT_NEAR(m.radius_m, 1.32, 0.02 * 1.32);
  EXPECT_NEAR(m.chi, 1.0 + 0.01 * (kChiIsotropic - 1.0), 2e-3);
  EXPECT_LT(m.fit_rms_m, 1e-4);
  // At the paper's own speeds (v = 0.825 m/s) the centripetal force 15·0.825·0.625 = 7.7 N needs more
  // lateral grip than 0.01·μ·Mg = 1.2 N; with μ_y/μ_x = 0.1 (11.8 N) and every wheel held at its side's
  // speed (per-wheel loops) the circle is still within 2%.
  p.friction.lateral_ratio = 0.1;
  sim::TurnOptions per_wheel;
  per_wheel.speed_loop.mode = sim::SpeedLoopMode::kPerWheel;
  const sim::TurnMeasurement fast = sim::measure_turn(p, flat, 10.0, 12.0, 8.0, 10.0, per_wheel);
  EXPECT_NEAR(fast.radius_m, 1.32, 0.02 * 1.32);
}

// Tests, for (a), the isotropic low-speed turn against the analytic χ = 1 + (a/b)² = 1.6944: the circle is
// χ·1.32 = 2.2366 m, not the paper's 1.32 m, and the side ICRs sit at ±χ C/2.
TEST(Turn, IsotropicLowSpeedMatchesAnalyticChi) {
  const sim::PlaneGround flat(0.8, 0.02);
  const sim::TurnMeasurement m = sim::measure_turn(sim::VehicleParams{}, flat, 1.0, 1.2, 10.0, 40.0);
  EXPECT_NEAR(m.chi, kChiIsotropic, 2e-3 * kChiIsotropic);
  EXPECT_NEAR(m.radius_m, kChiIsotropic * 1.32, 5e-3 * kChiIsotropic * 1.32);
  EXPECT_NEAR(m.icr_y_left_m, kChiIsotropic * 0.12, 1e-3);
  EXPECT_NEAR(m.icr_y_right_m, -kChiIsotropic * 0.12, 1e-3);
  EXPECT_NEAR(m.icr_x_v_m, 0.0, 5e-3);
}

// Tests, for (a), the linear contact regime explicitly: a large regularisation (ε = 0.5 m/s ≫ every slip) makes
// the forces linear, F = −(μN/ε)(s_x, λ s_y), so k_y/k_x = λ; with λ = 0.5, χ = 1 + 0.5 (a/b)² = 1.3472.
TEST(Turn, LinearContactRegimeMatchesAnalyticChi) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::VehicleParams p;
  p.friction.regularisation_mps = 0.5;
  p.friction.lateral_ratio = 0.5;
  const sim::TurnMeasurement m = sim::measure_turn(p, flat, 1.0, 1.2, 10.0, 30.0);
  EXPECT_NEAR(m.chi, 1.0 + 0.5 * (kChiIsotropic - 1.0), 3e-3);
}

// ---------------------------------------------------------------------------------------------
// Independent quasi-static steady turn of the Table 1 robot with the default gearmotor on flat ground.
// Unknowns z = (v_x, v_y, ω, ω_FL, ω_RL, ω_FR, ω_RR, U_L, U_R). Body: ΣF_x = −M ω v_y, ΣF_y = M ω v_x,
// ΣM_z = 0 (CoG at the centre), loads transferred by the steady CoG acceleration (−ω v_y, ω v_x), contact
// force F = −N μ (s_x, λ s_y)/√(s_x² + s_y² + ε²). Wheels, in one of two ways:
//  - held:     every wheel at its side's speed (what per-wheel PI loops give in steady state);
//  - per side: both wheels of a side at the same voltage U_side, each in torque balance
//              G (Kt (U − Ke G ω)/R_m − B G ω) = R F_x + C_rr N R sgn_ε(R ω), and the side's mean speed
//              at the setpoint (what per-side PI loops give).
// Solved by Newton's method with a numerical Jacobian and a backtracking line search.
struct SteadyTurn {
  double vx, vy, w;
  double wheel[4];
};

void gauss_solve(int n, double a[9][9], double b[9]) {
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int r = c + 1; r < n; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    for (int k = 0; k < n; ++k) std::swap(a[c][k], a[piv][k]);
    std::swap(b[c], b[piv]);
    for (int r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int r = n - 1; r >= 0; --r) {
    for (int k = r + 1; k < n; ++k) b[r] -= a[r][k] * b[k];
    b[r] /= a[r][r];
  }
}

SteadyTurn solve_steady_turn(double mu, double lambda, double eps, double wl, double wr, bool per_side) {
  const double m = 15.0, h = 0.12, a = 0.10, b = 0.12, r = 0.075, crr = 0.02, eps_r = 0.01;
  const double rm = 1.5, kt = 0.012, ke = 0.012, bv = 2e-6, g = 50.0;
  const double xs[4] = {a, -a, a, -a}, ys[4] = {b, b, -b, -b};
  const double side_speed[4] = {wl, wl, wr, wr};
  auto residual = [&](const double z[9], double res[9]) {
    const double vx = z[0], vy = z[1], w = z[2];
    const double xp = -h * (-w * vy) / kG, yp = -h * (w * vx) / kG;
    double fx = 0, fy = 0, mz = 0;
    for (int i = 0; i < 4; ++i) {
      const double n = m * kG / 4 * (1 + xs[i] * xp / (a * a) + ys[i] * yp / (b * b));
      const double wi = z[3 + i];
      const double sx = vx - w * ys[i] - r * wi, sy = vy + w * xs[i];
      const double den = std::sqrt(sx * sx + sy * sy + eps * eps);
      const double fxi = -n * mu * sx / den, fyi = -n * mu * lambda * sy / den;
      fx += fxi;
      fy += fyi;
      mz += xs[i] * fyi - ys[i] * fxi;
      if (per_side) {
        const double u = i < 2 ? z[7] : z[8];
        const double motor = g * (kt * (u - ke * g * wi) / rm - bv * g * wi);
        const double rim = r * wi;
        res[3 + i] = motor - r * fxi - crr * n * r * rim / std::sqrt(rim * rim + eps_r * eps_r);
      } else {
        res[3 + i] = wi - side_speed[i];
      }
    }
    res[0] = fx + m * w * vy;
    res[1] = fy - m * w * vx;
    res[2] = mz;
    if (per_side) {
      res[7] = 0.5 * (z[3] + z[4]) - wl;
      res[8] = 0.5 * (z[5] + z[6]) - wr;
    } else {
      res[7] = z[7];
      res[8] = z[8];
    }
  };
  auto norm2 = [](const double f[9]) {
    double s2 = 0;
    for (int k = 0; k < 9; ++k) s2 += f[k] * f[k];
    return s2;
  };
  double z[9] = {r * (wl + wr) / 2, 0.0, r * (wr - wl) / (2 * b) / kChiIsotropic, wl, wl, wr, wr,
                 per_side ? ke * g * wl : 0.0, per_side ? ke * g * wr : 0.0};
  double f0[9];
  residual(z, f0);
  for (int it = 0; it < 200 && norm2(f0) > 1e-24; ++it) {
    double j[9][9];
    for (int c = 0; c < 9; ++c) {
      double zp[9];
      for (int k = 0; k < 9; ++k) zp[k] = z[k];
      const double dz = 1e-8 * (1 + std::fabs(z[c]));
      zp[c] += dz;
      double f1[9];
      residual(zp, f1);
      for (int rr = 0; rr < 9; ++rr) j[rr][c] = (f1[rr] - f0[rr]) / dz;
    }
    double delta[9];
    for (int k = 0; k < 9; ++k) delta[k] = -f0[k];
    gauss_solve(9, j, delta);
    double t = 1.0, trial[9], ft[9];
    for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
      for (int k = 0; k < 9; ++k) trial[k] = z[k] + t * delta[k];
      residual(trial, ft);
      if (norm2(ft) < norm2(f0)) break;
    }
    for (int k = 0; k < 9; ++k) {
      z[k] = trial[k];
      f0[k] = ft[k];
    }
  }
  SteadyTurn out{z[0], z[1], z[2], {z[3], z[4], z[5], z[6]}};
  return out;
}

// Tests, for (b), the simulated steady turns against the independent quasi-static solution at three speeds of
// the paper's 10:12 ratio on μ = 0.8, for per-side loops (the default) and per-wheel loops: the dynamic
// simulation must settle on the same twist, ICRs and wheel speeds.
TEST(Turn, SimulationMatchesQuasiStaticSteadyTurn) {
  const sim::PlaneGround flat(0.8, 0.02);
  const sim::VehicleParams p;
  for (bool per_side : {true, false}) {
    sim::TurnOptions o;
    o.speed_loop.mode = per_side ? sim::SpeedLoopMode::kPerSide : sim::SpeedLoopMode::kPerWheel;
    for (double k : {0.25, 0.6, 1.0}) {
      const sim::TurnMeasurement m = sim::measure_turn(p, flat, 10 * k, 12 * k, 8.0, 10.0, o);
      const SteadyTurn ss = solve_steady_turn(0.8, 1.0, p.friction.regularisation_mps, 10 * k, 12 * k, per_side);
      const double chi_ss = 0.075 * (12 * k - 10 * k) / (0.24 * ss.w);
      EXPECT_NEAR(m.chi, chi_ss, 2e-3 * chi_ss) << k << " " << per_side;
      EXPECT_NEAR(m.icr_x_v_m, -ss.vy / ss.w, 2e-3) << k << " " << per_side;
      EXPECT_NEAR(m.radius_m, std::hypot(ss.vx, ss.vy) / ss.w, 3e-3 * m.radius_m) << k << " " << per_side;
      EXPECT_NEAR(m.omega_radps, ss.w, 2e-3 * ss.w) << k << " " << per_side;
    }
  }
  // With one voltage per side, the front and rear wheels of a side run at different speeds: in a left
  // turn the front-left and rear-right wheels turn faster (they lead the slip pattern).
  const SteadyTurn ss = solve_steady_turn(0.8, 1.0, p.friction.regularisation_mps, 10, 12, true);
  EXPECT_GT(ss.wheel[0], ss.wheel[1]);
  EXPECT_GT(ss.wheel[3], ss.wheel[2]);
}

// Tests, for (b), realistic friction at the paper's ω_L = 10, ω_R = 12 rad/s: the radius is well above the
// kinematic 1.32 m (χ in the plausible 1.2–3 band), and the lateral deviation from the kinematic circle is
// not negligible (the paper's table says "negligible").
TEST(Turn, RealisticFrictionTurnsWiderThanKinematic) {
  const sim::PlaneGround flat(0.8, 0.02);
  const sim::TurnMeasurement m = sim::measure_turn(sim::VehicleParams{}, flat, 10.0, 12.0, 8.0, 15.0);
  EXPECT_NEAR(m.wheel_left_radps, 10.0, 0.01);
  EXPECT_NEAR(m.wheel_right_radps, 12.0, 0.01);
  EXPECT_GT(m.radius_m, 1.5 * 1.32);
  EXPECT_GT(m.chi, 1.2);
  EXPECT_LT(m.chi, 3.0);
  EXPECT_GT(m.max_lateral_deviation_m, 1.0);
  EXPECT_LT(m.fit_rms_m, 1e-3);
  EXPECT_FALSE(m.tipped_over);
}

// Tests, for (b), the trends with speed (fixed 10:12 ratio): as the lateral acceleration grows the vehicle ICR
// x_v moves forward (toward the front axle, x_v → a), both side ICRs shift toward the turn centre, and χ
// falls from its low-speed value 1 + (a/b)²; every χ stays in 1.2–3.
TEST(Turn, IcrsShiftWithSpeed) {
  const sim::PlaneGround flat(0.8, 0.02);
  const sim::VehicleParams p;
  double last_xv = -1, last_chi = 10, last_yr = -1;
  for (double k : {0.1, 0.3, 0.6, 1.0}) {
    const sim::TurnMeasurement m = sim::measure_turn(p, flat, 10 * k, 12 * k, 8.0, 10.0);
    EXPECT_GT(m.icr_x_v_m, last_xv) << k;
    EXPECT_LT(m.chi, last_chi + 1e-4) << k;
    EXPECT_GT(m.icr_y_right_m, last_yr) << k;
    EXPECT_GT(m.chi, 1.2);
    EXPECT_LT(m.chi, 3.0);
    EXPECT_LT(m.icr_x_v_m, 0.10);  // inside the axle base: the turn is stable (Kozłowski & Pazderski)
    last_xv = m.icr_x_v_m;
    last_chi = m.chi;
    last_yr = m.icr_y_right_m;
  }
  EXPECT_LT(last_chi, kChiIsotropic - 0.03);
}

// Tests, for (b), the trends with curvature at a fixed mean wheel speed of 9 rad/s: sharper turns (larger
// ω_R − ω_L) move x_v forward and lower χ, and the radius always exceeds the kinematic one.
TEST(Turn, IcrsShiftWithCurvature) {
  const sim::PlaneGround flat(0.8, 0.02);
  const sim::VehicleParams p;
  double last_xv = -1, last_chi = 10;
  for (double d : {0.5, 2.0, 4.0, 8.0}) {
    const sim::TurnMeasurement m = sim::measure_turn(p, flat, 9 - d / 2, 9 + d / 2, 6.0, 8.0);
    EXPECT_GT(m.icr_x_v_m, last_xv) << d;
    EXPECT_LT(m.chi, last_chi) << d;
    EXPECT_GT(m.radius_m, 1.2 * m.kinematic_radius_m) << d;
    EXPECT_GT(m.chi, 1.2);
    EXPECT_LT(m.chi, 3.0);
    last_xv = m.icr_x_v_m;
    last_chi = m.chi;
  }
}

// Tests the finding about the paper's motor: with §5.1's motor at the wheel (0.12 N·m stall at 12 V) the
// robot cannot skid-turn — the sides cannot hold different speeds and the path is nearly straight.
TEST(Turn, PaperMotorCannotSkidTurn) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::VehicleParams p;
  p.drivetrain = sim::DrivetrainParams::paper_motor();
  const sim::TurnMeasurement m = sim::measure_turn(p, flat, 10.0, 12.0, 20.0, 10.0);
  EXPECT_GT(m.radius_m, 50 * 1.32);
  EXPECT_LT(std::fabs(m.wheel_right_radps - m.wheel_left_radps), 0.1);
}

// Tests that bad arguments are rejected.
TEST(Turn, BadArguments) {
  const sim::PlaneGround flat;
  EXPECT_THROW(sim::measure_turn(sim::VehicleParams{}, flat, NAN, 1, 1, 1), std::invalid_argument);
  EXPECT_THROW(sim::measure_turn(sim::VehicleParams{}, flat, 1, 1, -1, 1), std::invalid_argument);
  EXPECT_THROW(sim::measure_turn(sim::VehicleParams{}, flat, 1, 1, 1, 0), std::invalid_argument);
  sim::TurnOptions o;
  o.dt_s = 0;
  EXPECT_THROW(sim::measure_turn(sim::VehicleParams{}, flat, 1, 1, 1, 1, o), std::invalid_argument);
}

}  // namespace
