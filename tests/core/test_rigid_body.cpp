// Tests of core/rigid_body: the chassis yaw inertia of Table 1 and the §4.2 Newton–Euler relations.
#include "core/rigid_body.h"

#include <gtest/gtest.h>

namespace {

// Tests that I_z = M (L² + W²)/12 gives 15 (0.35² + 0.25²)/12 = 0.23125 kg·m² for Table 1.
TEST(RigidBody, YawInertiaOfTable1) {
  EXPECT_FLOAT_EQ(core::yaw_inertia_box_kgm2(15.0f, 0.35f, 0.25f), 0.23125f);
  EXPECT_FLOAT_EQ(core::yaw_inertia_kgm2(core::RobotParams{}), 0.23125f);
  // A 1 kg, 1 m square plate: 2/12.
  EXPECT_FLOAT_EQ(core::yaw_inertia_box_kgm2(1.0f, 1.0f, 1.0f), 1.0f / 6.0f);
  static_assert(core::yaw_inertia_box_kgm2(12.0f, 1.0f, 0.0f) == 1.0f, "usable at compile time");
}

// Tests that F = M v̇ and τ = I_z ω̇ hold both ways: 30 N on 15 kg gives 2 m/s², 2 N·m on 0.23125 kg·m²
// gives 8.6486 rad/s², and the inverse recovers the wrench.
TEST(RigidBody, NewtonEulerForwardAndInverseAgree) {
  const float iz = core::yaw_inertia_kgm2(core::RobotParams{});
  const core::PlanarAccel a = core::newton_euler_accel(15.0f, iz, 30.0f, 2.0f);
  EXPECT_FLOAT_EQ(a.linear_mps2, 2.0f);
  EXPECT_FLOAT_EQ(a.angular_radps2, 2.0f / 0.23125f);
  const core::PlanarWrench w = core::newton_euler_wrench(15.0f, iz, a);
  EXPECT_FLOAT_EQ(w.force_n, 30.0f);
  EXPECT_FLOAT_EQ(w.torque_nm, 2.0f);
  const core::PlanarAccel back = core::newton_euler_accel(15.0f, iz, -45.0f, -0.5f);
  EXPECT_FLOAT_EQ(back.linear_mps2, -3.0f);
  EXPECT_FLOAT_EQ(back.angular_radps2, -0.5f / 0.23125f);
}

// Tests that four wheels each applying τ_w = M a R/4 push the chassis with F = 4 τ_w / R = M a:
// 15 kg at 2 m/s² with R = 0.075 m needs 0.5625 N·m per wheel.
TEST(RigidBody, WheelTorqueForAcceleration) {
  const float tau = core::wheel_torque_for_accel_nm(15.0f, 0.075f, 2.0f);
  EXPECT_FLOAT_EQ(tau, 0.5625f);
  const float force = 4.0f * tau / 0.075f;
  EXPECT_FLOAT_EQ(core::newton_euler_accel(15.0f, 1.0f, force, 0.0f).linear_mps2, 2.0f);
  EXPECT_FLOAT_EQ(core::wheel_torque_for_accel_nm(15.0f, 0.075f, -1.0f), -0.28125f);
}

}  // namespace
