// Tests of core/pose: the exact SE(2) step against the §4.5 analytic circle and against double-precision
// references written here, the Euler step's drift, and the small-angle branch.
#include "core/pose.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

struct PoseD {
  double x, y, yaw;
};

// §4.5's circle in double: X = R sin ωt, Y = R (1 − cos ωt), θ = ωt, R = v/ω.
PoseD circle_d(double v, double omega, double t) {
  const double r = v / omega;
  return PoseD{r * std::sin(omega * t), r * (1.0 - std::cos(omega * t)), omega * t};
}

// Fine forward Euler in double of ẋ = Rot(θ)[vx vy]ᵀ, θ̇ = ω, from p over duration t_s in n substeps.
PoseD fine_euler_d(PoseD p, double vx, double vy, double omega, double t_s, int n) {
  const double h = t_s / n;
  for (int k = 0; k < n; ++k) {
    // Midpoint heading of the substep keeps the reference second order at the same cost.
    const double th = p.yaw + 0.5 * omega * h;
    p.x += (std::cos(th) * vx - std::sin(th) * vy) * h;
    p.y += (std::sin(th) * vx + std::cos(th) * vy) * h;
    p.yaw += omega * h;
  }
  return p;
}

// The exact body-frame displacement over one step in double: [S −K; K S][vx vy]ᵀ dt.
PoseD exact_step_d(double vx, double vy, double omega, double dt) {
  const double a = omega * dt;
  const double s = std::sin(a) / a;
  const double k = (1.0 - std::cos(a)) / a;
  return PoseD{(s * vx - k * vy) * dt, (k * vx + s * vy) * dt, a};
}

double dist(const core::Pose2& p, const PoseD& q) { return std::hypot(p.x_m - q.x, p.y_m - q.y); }

// Tests that circle_pose is §4.5's circle (checked against the formula in double).
TEST(Pose, CirclePoseIsThePapersCircle) {
  for (double t : {0.0, 0.5, 2.0, 5.0, 10.0}) {
    const core::Pose2 p = core::circle_pose(0.825f, 0.625f, static_cast<float>(t));
    const PoseD q = circle_d(0.825, 0.625, t);
    EXPECT_NEAR(p.x_m, q.x, 2e-6) << "t " << t;
    EXPECT_NEAR(p.y_m, q.y, 2e-6) << "t " << t;
    EXPECT_NEAR(p.yaw_rad, q.yaw, 1e-6) << "t " << t;
  }
  const core::Pose2 line = core::circle_pose(0.8f, 0.0f, 2.0f);
  EXPECT_FLOAT_EQ(line.x_m, 1.6f);
  EXPECT_EQ(line.y_m, 0.0f);
  EXPECT_EQ(line.yaw_rad, 0.0f);
}

// Tests that circle_pose keeps its precision on a nearly straight arc, where Y = R(1 − cos ωt) computed as
// written cancels to nothing in float (ω = 1e-4 rad/s: Y = 4.125e-5 m after 1 s).
TEST(Pose, CirclePoseIsAccurateForSmallTurns) {
  const core::Pose2 p = core::circle_pose(0.825f, 1e-4f, 1.0f);
  const PoseD q = circle_d(0.825, double(1e-4f), 1.0);
  EXPECT_NEAR(p.x_m, q.x, 1e-6);
  EXPECT_NEAR(p.y_m, q.y, 1e-6 * q.y);
}

// Tests that integrate_exact at dt = 0.1 s follows the §4.5 circle for a full lap to 1e-5 m, while
// integrate_euler with the same steps drifts by orders of magnitude more.
TEST(Pose, ExactStepFollowsCircleWithBigSteps) {
  const float v = 0.825f, omega = 0.625f, dt = 0.1f;
  const int steps = 101;  // 10.1 s, just over one lap (2π/0.625 = 10.05 s)
  const core::BodyTwist twist{v, 0.0f, omega};
  core::Pose2 exact{0, 0, 0};
  core::Pose2 euler{0, 0, 0};
  double worst_exact = 0, worst_euler = 0;
  for (int k = 1; k <= steps; ++k) {
    exact = core::integrate_exact(exact, twist, dt);
    euler = core::integrate_euler(euler, twist, dt);
    const PoseD ref = circle_d(v, omega, k * double(dt));
    worst_exact = std::fmax(worst_exact, dist(exact, ref));
    worst_euler = std::fmax(worst_euler, dist(euler, ref));
    // The float circle_pose agrees too.
    const core::Pose2 c = core::circle_pose(v, omega, k * dt);
    ASSERT_NEAR(exact.x_m, c.x_m, 2e-5f) << "step " << k;
    ASSERT_NEAR(exact.y_m, c.y_m, 2e-5f) << "step " << k;
  }
  const PoseD end = circle_d(v, omega, steps * double(dt));
  EXPECT_LT(worst_exact, 1e-5);
  EXPECT_NEAR(exact.yaw_rad, end.yaw, 1e-5);  // not wrapped: 6.3125 rad
  EXPECT_GT(exact.yaw_rad, 6.0f);
  // Euler sums the velocity at each step's start, a left Riemann sum lagging by dt/2: its error peaks
  // half a lap in at about (dt/2)·|v(T/2) − v(0)| = 0.05 · 2 · 0.825 ≈ 0.08 m (and nearly cancels over a
  // whole lap).
  EXPECT_GT(worst_euler, 0.05);
  EXPECT_GT(worst_euler, 1e4 * worst_exact);
}

// Tests that a straight twist (ω = 0) moves exactly along the heading, from a non-zero pose.
TEST(Pose, StraightLineIsExact) {
  core::Pose2 p{1.0f, 2.0f, 0.3f};
  const core::BodyTwist twist{1.0f, 0.0f, 0.0f};
  for (int k = 0; k < 4; ++k) p = core::integrate_exact(p, twist, 0.5f);
  EXPECT_NEAR(p.x_m, 1.0 + 2.0 * std::cos(0.3), 1e-6);
  EXPECT_NEAR(p.y_m, 2.0 + 2.0 * std::sin(0.3), 1e-6);
  EXPECT_FLOAT_EQ(p.yaw_rad, 0.3f);
}

// Tests that the small-angle series (|ω dt| < 1e-3) and the closed form meet continuously: adjacent floats
// on either side of 1e-3 give the same displacement, and both match the exact displacement in double.
TEST(Pose, SmallAngleBranchIsContinuous) {
  const float edge = 1e-3f;
  const float below = std::nextafter(edge, 0.0f);
  for (float vy : {0.0f, 0.3f}) {
    const core::Pose2 a = core::integrate_exact({0, 0, 0}, {1.0f, vy, below}, 1.0f);
    const core::Pose2 b = core::integrate_exact({0, 0, 0}, {1.0f, vy, edge}, 1.0f);
    // y ≈ a/2 changes by about 0.5 · 1e-10 between the two: a few ulps of y at most.
    EXPECT_NEAR(a.y_m, b.y_m, 4.0f * (std::nextafter(b.y_m, 1.0f) - b.y_m) + 1e-7f * vy) << "vy " << vy;
    EXPECT_NEAR(a.x_m, b.x_m, 2e-7f) << "vy " << vy;
    for (double w : {0.999e-3, 1.001e-3, double(below), double(edge)}) {
      const core::Pose2 p = core::integrate_exact({0, 0, 0}, {1.0f, vy, static_cast<float>(w)}, 1.0f);
      const PoseD ref = exact_step_d(1.0, vy, double(static_cast<float>(w)), 1.0);
      EXPECT_NEAR(p.x_m, ref.x, 1e-6) << "omega " << w;
      if (vy == 0.0f) {
        // Pure forward motion: y = (1 − cos a)/a ≈ 5e-4 m, to 1e-5 relative (1 − cosf(a) alone is off 5 %).
        EXPECT_NEAR(p.y_m, ref.y, 1e-5 * ref.y) << "omega " << w;
      } else {
        EXPECT_NEAR(p.y_m, ref.y, 1e-6) << "omega " << w;
      }
    }
  }
}

// Tests that a twist with lateral slip (vy ≠ 0) is integrated exactly, against fine double Euler.
TEST(Pose, LateralVelocityIsIntegrated) {
  const core::BodyTwist twist{0.5f, 0.2f, 0.8f};
  core::Pose2 p{0.3f, -0.2f, 1.0f};
  PoseD ref{0.3, -0.2, 1.0};
  for (int k = 0; k < 10; ++k) {
    p = core::integrate_exact(p, twist, 0.5f);
    ref = fine_euler_d(ref, 0.5, 0.2, 0.8, 0.5, 20000);
    ASSERT_LT(dist(p, ref), 2e-6) << "step " << k;
  }
  EXPECT_NEAR(p.yaw_rad, ref.yaw, 1e-5);
  // Sanity of the reference: with vy the path is still a circle, of radius |v|/ω about a fixed centre.
  const double centre_x = 0.3 - (0.5 * std::sin(1.0) + 0.2 * std::cos(1.0)) / 0.8;
  const double centre_y = -0.2 + (0.5 * std::cos(1.0) - 0.2 * std::sin(1.0)) / 0.8;
  EXPECT_NEAR(std::hypot(p.x_m - centre_x, p.y_m - centre_y), std::hypot(0.5, 0.2) / 0.8, 2e-6);
}

// Tests that one Euler step moves along the tangent: (x + v cos θ dt, y + v sin θ dt, θ + ω dt).
TEST(Pose, EulerStepMovesAlongTangent) {
  const core::Pose2 p = core::integrate_euler({1.0f, 1.0f, 0.5f}, {2.0f, 0.0f, 1.0f}, 0.1f);
  EXPECT_NEAR(p.x_m, 1.0 + 0.2 * std::cos(0.5), 1e-6);
  EXPECT_NEAR(p.y_m, 1.0 + 0.2 * std::sin(0.5), 1e-6);
  EXPECT_FLOAT_EQ(p.yaw_rad, 0.6f);
}

}  // namespace
