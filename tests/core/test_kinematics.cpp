// Tests of core/kinematics: the §4.3 differential drive, the four-wheel Jacobian J(θ) and the ICR model,
// against hand-derived numbers and as rapidcheck properties.
#include "core/kinematics.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace {

// rapidcheck picks a random seed unless RC_PARAMS sets one; fix it (unless the caller chose one) so that
// every run checks the same cases. The configuration is read on the first property, after this runs.
const bool kFixedRapidcheckSeed = [] { return setenv("RC_PARAMS", "seed=20240611", 0) == 0; }();

const core::DriveGeometry kPaper{0.075f, 0.24f};  // Table 1: R = 0.075 m, C = 0.24 m
constexpr float kHalfPi = 1.57079632679f;

// A real number in [lo, hi] on a grid of 1e-4 of the span, from rapidcheck's integer generator.
float gen_real(float lo, float hi) {
  const int k = *rc::gen::inRange(0, 10001);
  return lo + (hi - lo) * static_cast<float>(k) / 10000.0f;
}

// Tests that the §4.3 example gives the paper's v = 0.825 m/s, ω = 0.625 rad/s and Rt = 1.32 m.
TEST(Kinematics, PaperExampleToFloatPrecision) {
  // v = 0.075 (12 + 10)/2 = 0.825; ω = 0.075 (12 − 10)/0.24 = 0.625; Rt = 0.825/0.625 = 1.32.
  const core::BodyTwist t = core::diff_drive_forward(kPaper, {10.0f, 12.0f});
  EXPECT_FLOAT_EQ(t.vx_mps, 0.825f);
  EXPECT_EQ(t.vy_mps, 0.0f);
  EXPECT_FLOAT_EQ(t.omega_radps, 0.625f);
  const core::TurnRadius r = core::turning_radius(t.vx_mps, t.omega_radps);
  EXPECT_EQ(r.kind, core::MotionKind::kArc);
  EXPECT_FLOAT_EQ(r.radius_m, 1.32f);
}

// Tests that equal wheel speeds drive straight (no yaw, kStraight) at v = R ω.
TEST(Kinematics, EqualWheelSpeedsDriveStraight) {
  const core::BodyTwist t = core::diff_drive_forward(kPaper, {10.0f, 10.0f});
  EXPECT_FLOAT_EQ(t.vx_mps, 0.75f);
  EXPECT_EQ(t.omega_radps, 0.0f);
  EXPECT_EQ(core::turning_radius(t.vx_mps, t.omega_radps).kind, core::MotionKind::kStraight);
}

// Tests that opposite wheel speeds spin in place: v = 0, ω = 2 R ωR / C, radius 0.
TEST(Kinematics, OppositeWheelSpeedsSpinInPlace) {
  const core::BodyTwist t = core::diff_drive_forward(kPaper, {-10.0f, 10.0f});
  EXPECT_EQ(t.vx_mps, 0.0f);
  EXPECT_FLOAT_EQ(t.omega_radps, 6.25f);  // 0.075 · 20 / 0.24
  const core::TurnRadius r = core::turning_radius(t.vx_mps, t.omega_radps);
  EXPECT_EQ(r.kind, core::MotionKind::kSpinInPlace);
  EXPECT_EQ(r.radius_m, 0.0f);
}

// Tests that wheels at rest give a stopped twist, and that values within eps count as zero.
TEST(Kinematics, StoppedWheelsGiveStoppedTwist) {
  const core::BodyTwist t = core::diff_drive_forward(kPaper, {0.0f, 0.0f});
  EXPECT_EQ(t.vx_mps, 0.0f);
  EXPECT_EQ(t.omega_radps, 0.0f);
  EXPECT_EQ(core::turning_radius(t.vx_mps, t.omega_radps).kind, core::MotionKind::kStopped);
  EXPECT_EQ(core::turning_radius(5e-7f, -5e-7f).kind, core::MotionKind::kStopped);
  EXPECT_EQ(core::turning_radius(0.1f, 0.0f, 1e-6f, 0.01f).kind, core::MotionKind::kStraight);
}

// Tests the REP 103 signs: ωR > ωL turns left (ω > 0, centre on the left, radius > 0), the mirror turns
// right, and reversing while yawing left puts the centre on the right.
TEST(Kinematics, SignConventionsFollowRep103) {
  const core::BodyTwist left = core::diff_drive_forward(kPaper, {10.0f, 12.0f});
  EXPECT_GT(left.omega_radps, 0.0f);
  EXPECT_GT(core::turning_radius(left.vx_mps, left.omega_radps).radius_m, 0.0f);
  const core::BodyTwist right = core::diff_drive_forward(kPaper, {12.0f, 10.0f});
  EXPECT_FLOAT_EQ(right.vx_mps, 0.825f);
  EXPECT_FLOAT_EQ(right.omega_radps, -0.625f);
  EXPECT_FLOAT_EQ(core::turning_radius(right.vx_mps, right.omega_radps).radius_m, -1.32f);
  // Reversing with the left side faster backwards (ωR > ωL): v < 0, and the body still yaws left (ω > 0).
  const core::BodyTwist back = core::diff_drive_forward(kPaper, {-12.0f, -10.0f});
  EXPECT_FLOAT_EQ(back.vx_mps, -0.825f);
  EXPECT_FLOAT_EQ(back.omega_radps, 0.625f);
  // The zero-velocity point of the body is at y = v/ω = −1.32 m: on the right.
  EXPECT_FLOAT_EQ(core::turning_radius(back.vx_mps, back.omega_radps).radius_m, -1.32f);
}

// Tests that a wheel's contact point moves at R ω (§4.1), also at compile time.
TEST(Kinematics, WheelLinearSpeedIsRadiusTimesOmega) {
  static_assert(core::wheel_linear_speed_mps(0.5f, 4.0f) == 2.0f, "R ω at compile time");
  EXPECT_FLOAT_EQ(core::wheel_linear_speed_mps(0.075f, 10.0f), 0.75f);
  EXPECT_FLOAT_EQ(core::wheel_linear_speed_mps(0.075f, -12.0f), -0.9f);
}

// Tests that the inverse drive recovers the §4.3 wheel speeds from v = 0.825, ω = 0.625, and back.
TEST(Kinematics, InverseRoundTripsThePaperExample) {
  const core::WheelSpeeds w = core::diff_drive_inverse(kPaper, 0.825f, 0.625f);
  EXPECT_FLOAT_EQ(w.left_radps, 10.0f);   // (0.825 − 0.625·0.12)/0.075
  EXPECT_FLOAT_EQ(w.right_radps, 12.0f);  // (0.825 + 0.625·0.12)/0.075
  const core::BodyTwist t = core::diff_drive_forward(kPaper, w);
  EXPECT_FLOAT_EQ(t.vx_mps, 0.825f);
  EXPECT_FLOAT_EQ(t.omega_radps, 0.625f);
}

// Tests J(θ) against hand values for wheels (10, 10, 12, 12) at θ = 0 and θ = π/2:
// Ẋ = R/4 Σω = 0.825 along the heading, θ̇ = R/(2C)(12+12−10−10) = 0.625.
TEST(Kinematics, JacobianAtZeroAndQuarterTurn) {
  const float wheels[4] = {10.0f, 10.0f, 12.0f, 12.0f};  // FL, RL, FR, RR
  const core::WorldVelocity q0 = core::apply(core::four_wheel_jacobian(kPaper, 0.0f), wheels);
  EXPECT_FLOAT_EQ(q0.x_dot_mps, 0.825f);
  EXPECT_EQ(q0.y_dot_mps, 0.0f);
  EXPECT_FLOAT_EQ(q0.theta_dot_radps, 0.625f);
  const core::WorldVelocity q90 = core::apply(core::four_wheel_jacobian(kPaper, kHalfPi), wheels);
  EXPECT_NEAR(q90.x_dot_mps, 0.0f, 1e-6f);
  EXPECT_FLOAT_EQ(q90.y_dot_mps, 0.825f);
  EXPECT_FLOAT_EQ(q90.theta_dot_radps, 0.625f);
  // Facing backwards (θ = π) the robot moves along −X.
  const core::WorldVelocity q180 = core::apply(core::four_wheel_jacobian(kPaper, 2.0f * kHalfPi), wheels);
  EXPECT_FLOAT_EQ(q180.x_dot_mps, -0.825f);
  EXPECT_NEAR(q180.y_dot_mps, 0.0f, 1e-6f);
}

// Tests that J(θ) equals the differential drive of each side's mean wheel speed rotated by body_to_world.
TEST(Kinematics, JacobianEqualsRotatedDiffDrive) {
  const float wheels[4] = {9.0f, 11.0f, 13.5f, 10.5f};  // left mean 10, right mean 12
  for (float theta : {-2.5f, -0.7f, 0.0f, 0.4f, 1.2f, 3.0f}) {
    const core::WorldVelocity q = core::apply(core::four_wheel_jacobian(kPaper, theta), wheels);
    const core::BodyTwist t = core::diff_drive_forward(kPaper, {10.0f, 12.0f});
    const core::Vec2 v = core::body_to_world(theta, {t.vx_mps, t.vy_mps});
    EXPECT_NEAR(q.x_dot_mps, v.x, 1e-6f) << "theta " << theta;
    EXPECT_NEAR(q.y_dot_mps, v.y, 1e-6f) << "theta " << theta;
    EXPECT_FLOAT_EQ(q.theta_dot_radps, t.omega_radps) << "theta " << theta;
    // And the hand form: (0.825 cos θ, 0.825 sin θ).
    EXPECT_NEAR(q.x_dot_mps, 0.825 * std::cos(theta), 1e-6) << "theta " << theta;
    EXPECT_NEAR(q.y_dot_mps, 0.825 * std::sin(theta), 1e-6) << "theta " << theta;
  }
}

// Tests that world_to_body undoes body_to_world, and that body_to_world is the §4.9 rotation.
TEST(Kinematics, WorldToBodyInvertsBodyToWorld) {
  const core::Vec2 ex = core::body_to_world(kHalfPi, {1.0f, 0.0f});  // body x points along world Y
  EXPECT_NEAR(ex.x, 0.0f, 1e-7f);
  EXPECT_FLOAT_EQ(ex.y, 1.0f);
  const core::Vec2 ey = core::body_to_world(kHalfPi, {0.0f, 1.0f});  // body y points along world −X
  EXPECT_FLOAT_EQ(ey.x, -1.0f);
  EXPECT_NEAR(ey.y, 0.0f, 1e-7f);
  for (float theta : {-3.1f, -1.0f, 0.0f, 0.3f, 2.0f, 7.0f}) {
    const core::Vec2 v{0.8f, -0.3f};
    const core::Vec2 back = core::world_to_body(theta, core::body_to_world(theta, v));
    EXPECT_NEAR(back.x, v.x, 1e-6f) << "theta " << theta;
    EXPECT_NEAR(back.y, v.y, 1e-6f) << "theta " << theta;
  }
}

// Tests that the ideal ICRs (±C/2, x_v = 0) reduce the ICR model to the differential drive.
TEST(Kinematics, IcrIdealReducesToDiffDrive) {
  const core::IcrParams icr = core::icr_ideal(kPaper.track_m);
  EXPECT_FLOAT_EQ(icr.y_icr_left_m, 0.12f);
  EXPECT_FLOAT_EQ(icr.y_icr_right_m, -0.12f);
  EXPECT_EQ(icr.x_icr_v_m, 0.0f);
  for (const core::WheelSpeeds w : {core::WheelSpeeds{10, 12}, core::WheelSpeeds{-7, 3}, core::WheelSpeeds{5, 5},
                                    core::WheelSpeeds{-4, 4}, core::WheelSpeeds{0, 0}}) {
    const core::BodyTwist a = core::icr_forward(icr, kPaper.wheel_radius_m, w);
    const core::BodyTwist b = core::diff_drive_forward(kPaper, w);
    EXPECT_FLOAT_EQ(a.vx_mps, b.vx_mps);
    EXPECT_EQ(a.vy_mps, 0.0f);
    EXPECT_FLOAT_EQ(a.omega_radps, b.omega_radps);
    const core::WheelSpeeds wi = core::icr_inverse(icr, kPaper.wheel_radius_m, b.vx_mps, b.omega_radps);
    const core::WheelSpeeds wd = core::diff_drive_inverse(kPaper, b.vx_mps, b.omega_radps);
    EXPECT_FLOAT_EQ(wi.left_radps, wd.left_radps);
    EXPECT_FLOAT_EQ(wi.right_radps, wd.right_radps);
  }
}

// Tests that an ICR coefficient χ = 1.5 widens the turn by χ: with V_l = 0.75, V_r = 0.9 and y = ±0.18,
// vx = (0.9·0.18 + 0.75·0.18)/0.36 = 0.825 (unchanged), ω = 0.15/0.36 = 0.41667, radius 1.98 = 1.5 · 1.32.
TEST(Kinematics, IcrSymmetricChiWidensTurn) {
  const core::IcrParams icr = core::icr_symmetric(kPaper.track_m, 1.5f);
  EXPECT_FLOAT_EQ(icr.y_icr_left_m, 0.18f);
  EXPECT_FLOAT_EQ(icr.y_icr_right_m, -0.18f);
  const core::BodyTwist t = core::icr_forward(icr, kPaper.wheel_radius_m, {10.0f, 12.0f});
  EXPECT_FLOAT_EQ(t.vx_mps, 0.825f);
  EXPECT_EQ(t.vy_mps, 0.0f);
  EXPECT_FLOAT_EQ(t.omega_radps, 0.15f / 0.36f);
  const float radius = core::turning_radius(t.vx_mps, t.omega_radps).radius_m;
  EXPECT_NEAR(radius, 1.98f, 1e-6f);
  EXPECT_NEAR(radius / 1.32f, 1.5f, 1e-6f);
}

// Tests that a vehicle ICR at x_v gives the lateral slip vy = −ω x_v, on an asymmetric example derived by
// hand: y_l = 0.15, y_r = −0.13, x_v = 0.05, V_l = 0.75, V_r = 0.9.
TEST(Kinematics, IcrLongitudinalOffsetGivesLateralSlip) {
  const core::IcrParams icr{0.15f, -0.13f, 0.05f};
  const core::BodyTwist t = core::icr_forward(icr, kPaper.wheel_radius_m, {10.0f, 12.0f});
  const double omega = 0.15 / 0.28;                      // (V_r − V_l)/(y_l − y_r)
  const double vx = (0.9 * 0.15 + 0.75 * 0.13) / 0.28;  // (V_r y_l − V_l y_r)/(y_l − y_r)
  EXPECT_NEAR(t.omega_radps, omega, 1e-6);
  EXPECT_NEAR(t.vx_mps, vx, 1e-6);
  EXPECT_NEAR(t.vy_mps, -omega * 0.05, 1e-7);
  // Each side's ICR is where the body's forward speed equals that side's tread speed: vx − ω y = V.
  EXPECT_NEAR(t.vx_mps - t.omega_radps * icr.y_icr_left_m, 0.75f, 1e-6f);
  EXPECT_NEAR(t.vx_mps - t.omega_radps * icr.y_icr_right_m, 0.9f, 1e-6f);
  // The vehicle ICR (x_v, vx/ω) is the body point at rest: (vx − ω y, vy + ω x) = 0.
  EXPECT_NEAR(t.vy_mps + t.omega_radps * icr.x_icr_v_m, 0.0f, 1e-7f);
}

// Tests that icr_inverse undoes icr_forward on an asymmetric example.
TEST(Kinematics, IcrInverseUndoesForward) {
  const core::IcrParams icr{0.17f, -0.15f, -0.03f};
  const core::WheelSpeeds w{-3.0f, 8.0f};
  const core::BodyTwist t = core::icr_forward(icr, kPaper.wheel_radius_m, w);
  const core::WheelSpeeds back = core::icr_inverse(icr, kPaper.wheel_radius_m, t.vx_mps, t.omega_radps);
  EXPECT_NEAR(back.left_radps, w.left_radps, 1e-5f);
  EXPECT_NEAR(back.right_radps, w.right_radps, 1e-5f);
}

// Tests that diff_drive_inverse undoes diff_drive_forward for random wheel speeds and geometry.
RC_GTEST_PROP(KinematicsProperty, DiffDriveInverseUndoesForward, ()) {
  const core::DriveGeometry g{gen_real(0.03f, 0.2f), gen_real(0.1f, 0.6f)};
  const core::WheelSpeeds w{gen_real(-40.0f, 40.0f), gen_real(-40.0f, 40.0f)};
  const core::BodyTwist t = core::diff_drive_forward(g, w);
  const core::WheelSpeeds back = core::diff_drive_inverse(g, t.vx_mps, t.omega_radps);
  // Relative to the largest wheel speed: a few float roundings in each direction.
  const float tol = 1e-5f * std::max(std::fabs(w.left_radps), std::fabs(w.right_radps)) + 1e-6f;
  RC_ASSERT(std::fabs(back.left_radps - w.left_radps) <= tol);
  RC_ASSERT(std::fabs(back.right_radps - w.right_radps) <= tol);
}

// Tests that J(θ) only rotates the body velocity: |(Ẋ, Ẏ)| and θ̇ do not depend on θ, and
// (Ẋ, Ẏ)(θ) = Rot(θ) (Ẋ, Ẏ)(0), for random wheel speeds and headings.
RC_GTEST_PROP(KinematicsProperty, JacobianIsRotationInvariant, ()) {
  const core::DriveGeometry g{gen_real(0.03f, 0.2f), gen_real(0.1f, 0.6f)};
  const float wheels[4] = {gen_real(-30, 30), gen_real(-30, 30), gen_real(-30, 30), gen_real(-30, 30)};
  const float theta = gen_real(-7.0f, 7.0f);
  const core::WorldVelocity q0 = core::apply(core::four_wheel_jacobian(g, 0.0f), wheels);
  const core::WorldVelocity q = core::apply(core::four_wheel_jacobian(g, theta), wheels);
  const float scale = g.wheel_radius_m * (std::fabs(wheels[0]) + std::fabs(wheels[1]) + std::fabs(wheels[2]) +
                                          std::fabs(wheels[3]));
  const float tol = 1e-6f * scale + 1e-7f;
  RC_ASSERT(std::fabs(std::hypot(q.x_dot_mps, q.y_dot_mps) - std::hypot(q0.x_dot_mps, q0.y_dot_mps)) <= tol);
  RC_ASSERT(q.theta_dot_radps == q0.theta_dot_radps);
  const core::Vec2 rotated = core::body_to_world(theta, {q0.x_dot_mps, q0.y_dot_mps});
  RC_ASSERT(std::fabs(q.x_dot_mps - rotated.x) <= tol);
  RC_ASSERT(std::fabs(q.y_dot_mps - rotated.y) <= tol);
}

// Tests that icr_forward undoes icr_inverse for random χ ≥ 1, x_v and twists, with vy = −ω x_v.
RC_GTEST_PROP(KinematicsProperty, IcrForwardUndoesInverse, ()) {
  const float track = gen_real(0.1f, 0.6f);
  const float radius = gen_real(0.03f, 0.2f);
  core::IcrParams icr = core::icr_symmetric(track, gen_real(1.0f, 3.0f));
  icr.x_icr_v_m = gen_real(-0.3f, 0.3f);
  const float vx = gen_real(-2.0f, 2.0f);
  const float omega = gen_real(-5.0f, 5.0f);
  const core::WheelSpeeds w = core::icr_inverse(icr, radius, vx, omega);
  const core::BodyTwist t = core::icr_forward(icr, radius, w);
  const float scale = std::fabs(vx) + std::fabs(omega) * icr.y_icr_left_m;  // largest tread speed
  RC_ASSERT(std::fabs(t.vx_mps - vx) <= 1e-5f * scale + 1e-7f);
  RC_ASSERT(std::fabs(t.omega_radps - omega) <= 1e-5f * scale / icr.y_icr_left_m + 1e-7f);
  RC_ASSERT(std::fabs(t.vy_mps + omega * icr.x_icr_v_m) <= 1e-5f * scale + 1e-7f);
}

}  // namespace
