// Tests of sim/vehicle: rest, straight driving, battery sag, sliding and holding on slopes, tipping on a
// cross slope, load transfer, stability of the integrator for the stiff friction, and determinism.
// Expectations are derived by hand in the comments (docs/vehicle-model.md has the same derivations).
#include "sim/vehicle/vehicle.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>

#include "sim/run/speed_loop.h"

namespace {

constexpr double kG = 9.80665;
constexpr double kDeg = M_PI / 180.0;

sim::VehicleInput held() {
  sim::VehicleInput in;
  in.hold = {true, true, true, true};
  return in;
}

sim::VehicleInput volts(double left, double right) {
  sim::VehicleInput in;
  in.voltage_v = {left, left, right, right};
  return in;
}

// Tests that at rest on flat ground the loads are Mg/4, the accelerometer reads +g on z, the margin is
// the hand value atan(a/h)·a·Mg = 10.2195 N·m, and nothing moves without input.
TEST(Vehicle, RestOnFlatGround) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  for (int k = 0; k < 1000; ++k) v.step(sim::VehicleInput{});
  const sim::VehicleState& s = v.state();
  for (double n : s.normal_n) EXPECT_NEAR(n, 15.0 * kG / 4, 1e-9);
  EXPECT_NEAR(s.specific_force_B_mps2[0], 0.0, 1e-12);
  EXPECT_NEAR(s.specific_force_B_mps2[1], 0.0, 1e-12);
  EXPECT_NEAR(s.specific_force_B_mps2[2], kG, 1e-12);
  // (Table 1 is stored in single precision, hence the 1e-6 relative tolerance.)
  EXPECT_NEAR(s.stability_margin_nm, std::atan(0.10 / 0.12) * 0.10 * 15.0 * kG, 1e-5);
  EXPECT_EQ(s.x_m, 0.0);
  EXPECT_EQ(s.y_m, 0.0);
  EXPECT_FALSE(s.tipped_over);
  EXPECT_NEAR(s.time_s, 1.0, 1e-9);
}

// Tests that a straight run at 12 rad/s per side reaches v = R ω = 0.9 m/s, keeps straight, and that the
// steady motor current is what rolling resistance and viscous friction need:
// i = (C_rr N R / G + B G ω)/Kt = (0.02·36.775·0.075/50 + 2e-6·600)/0.012 = 0.1919 A.
TEST(Vehicle, StraightRunReachesCommandedSpeed) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  sim::SpeedLoop loop;
  for (int k = 0; k < 3000; ++k) v.step(loop.update(sim::side_setpoints(12, 12), v.state(), 1e-3));
  // The launch is traction-limited: the wheels spin ahead of the body, so the encoders already read more
  // distance than was driven (wheel odometry overestimates a hard start).
  const double spin_m = v.state().wheel_angle_rad[0] * 0.075 - v.state().x_m;
  EXPECT_GT(spin_m, 0.01);
  const double angle0 = v.state().wheel_angle_rad[0], x0 = v.state().x_m;
  for (int k = 0; k < 1000; ++k) v.step(loop.update(sim::side_setpoints(12, 12), v.state(), 1e-3));
  const sim::VehicleState& s = v.state();
  EXPECT_NEAR(s.vx_mps, 0.075 * 12.0, 1e-4);
  for (double w : s.wheel_speed_radps) EXPECT_NEAR(w, 12.0, 1e-3);
  EXPECT_NEAR(s.vy_mps, 0.0, 1e-9);
  EXPECT_NEAR(s.omega_radps, 0.0, 1e-9);
  EXPECT_NEAR(s.y_m, 0.0, 1e-6);
  EXPECT_NEAR(s.yaw_rad, 0.0, 1e-9);
  const double n = 15.0 * kG / 4;
  const double i_expected = (0.02 * n * 0.075 / 50.0 + 2e-6 * 600.0) / 0.012;
  for (double i : s.motor_current_a) EXPECT_NEAR(i, i_expected, 2e-3);
  // In cruise the slip is ~1e-12 m/s: the encoder increment is the distance over R.
  EXPECT_NEAR((s.wheel_angle_rad[0] - angle0) * 0.075, s.x_m - x0, 1e-6);
  // Accelerometer truth in cruise: no horizontal specific force.
  EXPECT_NEAR(s.specific_force_B_mps2[0], 0.0, 1e-6);
  // In a steady state the guessed contact damping is already consistent: one linear solve per step.
  EXPECT_EQ(s.contact_solves, 1);
}

// Tests that the battery's SoC falls and the bus sags by R_int·I during a full-voltage launch (high
// current, little back-EMF in the first 50 ms), and that the SoC integrates the bus current.
TEST(Vehicle, BatteryDrainsAndSags) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::VehicleParams p;
  sim::Vehicle v(p, flat, 0, 0, 0, 0.8);
  for (int k = 0; k < 50; ++k) v.step(volts(14.0, 14.0));
  const sim::VehicleState& s = v.state();
  EXPECT_LT(s.soc, 0.8);
  EXPECT_GT(s.bus_current_a, 10.0);
  const double ocv = sim::battery_ocv_v(p.battery, s.soc);
  // The step's bus voltage comes from the previous step's power; over a step the current changes little.
  EXPECT_LT(s.bus_voltage_v, ocv - 0.5);
  EXPECT_NEAR(s.bus_voltage_v, ocv - p.battery.internal_resistance_ohm * s.bus_current_a, 0.05);
  // The saturated terminal voltage is the bus voltage, not the 14 V commanded.
  EXPECT_DOUBLE_EQ(s.motor_voltage_v[0], s.bus_voltage_v);
  // Charge balance: ΔSoC · 3600 · C = ∫ I dt (within the 1-step lag).
  sim::Vehicle w(p, flat, 0, 0, 0, 0.8);
  double charge = 0;
  for (int k = 0; k < 2000; ++k) {
    w.step(volts(10.0, 10.0));
    charge += w.state().bus_current_a * 1e-3;
  }
  EXPECT_NEAR((0.8 - w.state().soc) * 3600.0 * p.battery.capacity_ah, charge, 1e-9);
}

// Tests sliding on a slope steeper than the friction angle (tan 30° = 0.577 > μ = 0.5) with the wheels
// held: the acceleration down the slope is g (sin θ − μ cos θ) = 0.6569 m/s². It is the small difference
// of gravity (4.90 m/s²) and friction (4.25 m/s²); the frozen-damping step overestimates the friction by
// about h·a/|s| ≈ 5e-4 relative, so 1% of the net value is allowed.
TEST(Vehicle, SlidesDownSlopeSteeperThanFrictionAngle) {
  const double theta = 30.0 * kDeg;
  const sim::PlaneGround slope(0.5, 0.02, std::tan(theta), 0.0);
  sim::Vehicle v(sim::VehicleParams{}, slope);
  for (int k = 0; k < 1000; ++k) v.step(held());
  const double v1 = v.state().vx_mps;
  for (int k = 0; k < 1000; ++k) v.step(held());
  const double accel = (v.state().vx_mps - v1) / 1.0;
  const double expected = -kG * (std::sin(theta) - 0.5 * std::cos(theta));
  EXPECT_NEAR(accel, expected, 0.01 * std::fabs(expected));
  EXPECT_LT(v.state().x_m, -0.5);
  for (double w : v.state().wheel_speed_radps) EXPECT_EQ(w, 0.0);
  // Pitch: nose up is negative in REP 103.
  EXPECT_NEAR(sim::pitch_rad(v.state()), -theta, 1e-12);
}

// Tests that on a gentler slope (tan 20° = 0.364 < μ = 0.5) the held robot holds: without static
// friction (stiction_time_s = 0) it only creeps at the regularisation's creep speed ε r/√(1 − r²),
// r = tan θ/μ (1.06 mm/s for ε = 1 mm/s), orders of magnitude below the sliding case.
TEST(Vehicle, HoldsOnSlopeGentlerThanFrictionAngle) {
  const double theta = 20.0 * kDeg;
  const sim::PlaneGround slope(0.5, 0.02, std::tan(theta), 0.0);
  const sim::VehicleParams p;  // default: no static friction
  sim::Vehicle v(p, slope);
  for (int k = 0; k < 5000; ++k) v.step(held());
  const double r = std::tan(theta) / 0.5;
  const double creep = p.friction.regularisation_mps * r / std::sqrt(1 - r * r);
  EXPECT_NEAR(v.state().vx_mps, -creep, 0.02 * creep);
  EXPECT_GT(v.state().x_m, -0.006);  // < 6 mm in 5 s
  EXPECT_FALSE(v.state().tipped_over);
}

// Tests static friction (stiction_time_s = 0.05 s): the held robot on the same 20° slope, and on
// 27 % and 10 % grades at μ = 0.8, comes to rest instead of creeping: the contacts' deflection takes up
// the creep slip, so after the deflection τ·creep (τ = 0.05 s: 53 µm at 20°) it stops (speed < 1 µm/s
// after 5 s, < 0.2 mm of travel in 60 s, where the regularised law alone creeps 64 mm).
sim::VehicleParams stiction_params() {
  sim::VehicleParams p;
  p.friction.stiction_time_s = 0.05;
  return p;
}
TEST(Vehicle, StictionStopsTheCreepOfAHeldRobot) {
  struct Case {
    double mu, grade;
  };
  for (const Case c : {Case{0.5, std::tan(20.0 * kDeg)}, Case{0.8, 0.27}, Case{0.8, -0.27}, Case{0.8, 0.1}}) {
    const sim::PlaneGround slope(c.mu, 0.02, c.grade, 0.0);
    sim::Vehicle v(stiction_params(), slope);
    for (int k = 0; k < 5000; ++k) v.step(held());
    EXPECT_LT(std::abs(v.state().vx_mps), 1e-6) << "grade " << c.grade;
    for (int k = 0; k < 55000; ++k) v.step(held());
    EXPECT_LT(std::abs(v.state().x_m), 2e-4) << "grade " << c.grade;
    EXPECT_LT(std::abs(v.state().vx_mps), 1e-6) << "grade " << c.grade;
  }
  // A slope steeper than the friction angle still slides (stiction never exceeds μN).
  const sim::PlaneGround steep(0.5, 0.02, std::tan(30.0 * kDeg), 0.0);
  sim::Vehicle w(stiction_params(), steep);
  for (int k = 0; k < 1000; ++k) w.step(held());
  EXPECT_LT(w.state().x_m, -0.2);
}

// Tests that with unpowered (shorted) motors the robot rolls down a 10° slope at the speed where gravity
// balances back-EMF braking, viscous friction and rolling resistance, per wheel:
// (M g sin θ /4) R − C_rr N R = G² (Kt Ke / R_m + B) ω.
TEST(Vehicle, RollsDownSlopeAgainstBackEmfBraking) {
  const double theta = 10.0 * kDeg;
  const sim::PlaneGround slope(0.8, 0.02, std::tan(theta), 0.0);
  sim::Vehicle v(sim::VehicleParams{}, slope);
  for (int k = 0; k < 3000; ++k) v.step(sim::VehicleInput{});
  const double n = 15.0 * kG * std::cos(theta) / 4;
  const double drive = 15.0 * kG * std::sin(theta) / 4 * 0.075;
  const double damping = 2500.0 * (0.012 * 0.012 / 1.5 + 2e-6);
  // Fixed point with the smoothed sign of the rolling resistance (rim speed ≫ ε_r, correction < 0.3%).
  double w = 0;
  for (int it = 0; it < 50; ++it) {
    const double rim = 0.075 * w;
    w = -(drive - 0.02 * n * 0.075 * std::fabs(rim) / std::sqrt(rim * rim + 1e-4)) / damping;
  }
  for (double ws : v.state().wheel_speed_radps) EXPECT_NEAR(ws, w, 2e-3 * std::fabs(w));
  EXPECT_NEAR(v.state().vx_mps, 0.075 * w, 2e-3 * std::fabs(0.075 * w));
}

// Tests that a CoG far enough off-centre toward the downhill side of a 30° cross slope tips the robot
// while the centred CoG does not. Critical offset: the centre of pressure y_c − h tan φ reaches −b, so
// y_c* = −0.12 + 0.12 tan 30° = −0.0507 m.
TEST(Vehicle, TipsOnCrossSlopeWithOffsetCog) {
  const double phi = 30.0 * kDeg;
  const sim::PlaneGround cross(0.8, 0.02, 0.0, std::tan(phi));  // left side uphill
  const double critical = -0.12 + 0.12 * std::tan(phi);
  EXPECT_NEAR(critical, -0.0507, 1e-4);
  for (double yc : {0.0, critical + 0.005, critical - 0.005, -0.08}) {
    sim::VehicleParams p;
    p.cog_offset_y_m = yc;
    sim::Vehicle v(p, cross);
    for (int k = 0; k < 100; ++k) v.step(held());
    const bool should_tip = yc < critical;
    EXPECT_EQ(v.state().tipped_over, should_tip) << yc;
    if (should_tip) {
      EXPECT_LT(v.state().stability_margin_nm, 0.0);
      EXPECT_EQ(v.state().critical_edge, 0);  // the right (downhill) side
      // Frozen after tipping: the pose no longer changes whatever the command.
      const double x = v.state().x_m, y = v.state().y_m;
      for (int k = 0; k < 100; ++k) v.step(volts(12, 12));
      EXPECT_EQ(v.state().x_m, x);
      EXPECT_EQ(v.state().y_m, y);
      EXPECT_TRUE(v.state().tipped_over);
    } else {
      EXPECT_GT(v.state().stability_margin_nm, 0.0);
    }
  }
  // The centred CoG's margin is the hand value (π/4 − φ)·√(b²+h²)·sin(π/4 − φ)·Mg = 1.6915 N·m, and the
  // roll angle is the slope.
  sim::Vehicle centred(sim::VehicleParams{}, cross);
  centred.step(held());
  EXPECT_NEAR(centred.state().stability_margin_nm,
              (M_PI / 4 - phi) * std::hypot(0.12, 0.12) * std::sin(M_PI / 4 - phi) * 15.0 * kG, 1e-6);
  EXPECT_NEAR(sim::roll_rad(centred.state()), phi, 1e-12);
}

// Tests longitudinal load transfer during a full-voltage launch: the rear wheels carry more, the total
// stays M g, and the difference matches the filtered acceleration: ΔN per wheel = M a h /(4a).
TEST(Vehicle, LaunchTransfersLoadToTheRear) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  for (int k = 0; k < 99; ++k) v.step(volts(12, 12));
  const double a = v.state().cog_accel_filtered_mps2[0];  // what the next step's loads use
  v.step(volts(12, 12));
  const sim::VehicleState& s = v.state();
  EXPECT_GT(s.normal_n[1], s.normal_n[0] + 1.0);
  EXPECT_NEAR(s.normal_n[0] + s.normal_n[1] + s.normal_n[2] + s.normal_n[3], 15.0 * kG, 1e-9);
  EXPECT_GT(a, 1.0);
  EXPECT_NEAR(s.normal_n[1] - s.normal_n[0], 2 * 15.0 * a * 0.12 / (4 * 0.10), 1e-5);
}

// Tests that a payload adds to the loads and to the box yaw inertia M (L² + W²)/12.
TEST(Vehicle, PayloadAddsMass) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::VehicleParams p;
  p.payload_mass_kg = 5.0;
  sim::Vehicle v(p, flat);
  v.step(sim::VehicleInput{});
  EXPECT_DOUBLE_EQ(v.total_mass_kg(), 20.0);
  EXPECT_NEAR(v.yaw_inertia_cog_kgm2(), 20.0 * (0.35 * 0.35 + 0.25 * 0.25) / 12.0, 1e-6);
  for (double n : v.state().normal_n) EXPECT_NEAR(n, 20.0 * kG / 4, 1e-9);
}

// Tests that roll and pitch follow the plane when heading across a slope: facing +y on a plane rising
// along +x, the left side (−x) is low, so roll = −atan(grade) and pitch = 0.
TEST(Vehicle, AttitudeFollowsPlane) {
  const sim::PlaneGround slope(0.8, 0.02, 0.2, 0.0);
  sim::Vehicle v(sim::VehicleParams{}, slope, 1.0, 2.0, M_PI / 2);
  v.step(held());
  EXPECT_NEAR(v.state().grade_left, -0.2, 1e-12);
  EXPECT_NEAR(v.state().grade_forward, 0.0, 1e-12);
  EXPECT_NEAR(sim::roll_rad(v.state()), -std::atan(0.2), 1e-12);
  EXPECT_NEAR(sim::pitch_rad(v.state()), 0.0, 1e-12);
  EXPECT_NEAR(v.state().z_m, 0.2, 1e-12);  // height of the plane under (1, 2)
}

// Tests that rotation_WB is orthonormal and equals Rz(ψ) Ry(pitch) Rx(roll) on a doubly tilted plane.
TEST(Vehicle, RotationMatchesEulerAngles) {
  const sim::PlaneGround slope(0.8, 0.02, 0.15, -0.25);
  sim::Vehicle v(sim::VehicleParams{}, slope, 0.0, 0.0, 0.7);
  for (int k = 0; k < 2000; ++k) v.step(held());  // settle into the (sub-mm/s) steady creep
  const Eigen::Matrix3d r = sim::rotation_WB(v.state());
  EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  const double yaw = v.state().yaw_rad, pitch = sim::pitch_rad(v.state()), roll = sim::roll_rad(v.state());
  const Eigen::Matrix3d euler = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  EXPECT_LT((r - euler).norm(), 1e-12);
  // The body z axis is the ground normal (−g_x, −g_y, 1)/‖·‖ in W.
  EXPECT_LT((r.col(2) - Eigen::Vector3d(-0.15, 0.25, 1.0).normalized()).norm(), 1e-12);
  // The gravity in the body frame is what the accelerometer reads when parked, negated.
  const Eigen::Vector3d g_b = r.transpose() * Eigen::Vector3d(0, 0, -kG);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(v.state().specific_force_B_mps2[k], -g_b(k), 1e-6);
}

// Tests unconditional stability for the stiff friction: from a violent initial state (body sliding and
// spinning, wheels spinning against it) with the motors shorted, the kinetic energy never increases
// from one step to the next, at 1 kHz and at a 20 ms step — where explicit Euler's stiffness number
// h·(μN/ε)(R²/J + 4/M) is about 400 (it needs h·λ < 2) — whether the contact solve runs to convergence
// or is cut off after 0 or 1 corrections of the damping.
TEST(Vehicle, IntegratorIsDissipativeAtAnyStep) {
  const sim::PlaneGround flat(0.8, 0.02);
  const sim::VehicleParams p;
  sim::Vehicle probe(p, flat);
  const double lambda = 0.8 * 15.0 * kG / 4 / p.friction.regularisation_mps *
                        (0.075 * 0.075 / probe.wheel_side_inertia_kgm2() + 4.0 / 15.0);
  EXPECT_GT(1e-3 * lambda, 15.0);  // explicit Euler at 1 kHz would diverge
  for (double dt : {1e-3, 20e-3}) for (int iterations : {0, 1, 30}) {
    // 0 corrections = the damping of the start-of-step slip; any positive damping must dissipate.
    sim::VehicleParams pi = p;
    pi.contact_max_iterations = iterations;
    sim::Vehicle v(pi, flat);
    sim::VehicleState s = v.state();
    s.vx_mps = 1.2;
    s.vy_mps = -0.4;
    s.omega_radps = 3.0;
    s.wheel_speed_radps = {18.0, -7.0, 0.0, 25.0};
    v.set_state(s);
    double e_prev = v.kinetic_energy_j();
    int increases = 0;
    for (int k = 0; k < int(5.0 / dt); ++k) {
      v.step(sim::VehicleInput{}, dt);
      const double e = v.kinetic_energy_j();
      if (e > e_prev * (1 + 1e-12)) ++increases;
      e_prev = e;
    }
    EXPECT_EQ(increases, 0) << dt << " " << iterations;
    EXPECT_LT(e_prev, 1e-9) << dt << " " << iterations;  // came to rest
  }
}

// Tests convergence in the step: a 2 s open-loop turning launch (3 V left, 12 V right) at 1 ms is within
// 2.5 mm and 2.5 mrad of a 0.1 ms reference, and the error shrinks with the step like a first-order
// method (4 ms has over 3 times the 1 ms error). (The start-of-step damping alone gave 7.7 mm.)
TEST(Vehicle, ConvergesAsTheStepShrinks) {
  const sim::PlaneGround flat(0.8, 0.02);
  auto run = [&](double dt) {
    sim::Vehicle v(sim::VehicleParams{}, flat);
    const int n = int(std::lround(2.0 / dt));
    for (int k = 0; k < n; ++k) v.step(volts(3.0, 12.0), dt);
    return v.state();
  };
  const sim::VehicleState ref = run(1e-4), a = run(1e-3), b = run(4e-3);
  const double err_a = std::hypot(a.x_m - ref.x_m, a.y_m - ref.y_m);
  const double err_b = std::hypot(b.x_m - ref.x_m, b.y_m - ref.y_m);
  EXPECT_LT(err_a, 2.5e-3);
  EXPECT_GT(err_b, 3 * err_a);
  EXPECT_NEAR(a.yaw_rad, ref.yaw_rad, 2.5e-3);
  EXPECT_GT(std::fabs(ref.yaw_rad), 1.0);  // it did turn
}

// Largest ratio, over the four contacts, of the contact force to its Coulomb limit on the friction
// ellipse, sqrt((F_x/μN)² + (F_y/(λμN))²); a force on a lifted wheel counts as infinite.
double coulomb_ratio(const sim::VehicleState& s, double lateral_ratio) {
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double fx = s.force_x_n[i], fy = s.force_y_n[i];
    if (!(s.normal_n[i] > 0.0)) {
      if (fx != 0.0 || fy != 0.0) return INFINITY;
      continue;
    }
    const double lim = s.mu[i] * s.normal_n[i];
    worst = std::fmax(worst, std::hypot(fx / lim, fy / (lateral_ratio * lim)));
  }
  return worst;
}

// Drives straight at v with the per-side speed loop on `ground` until steady (4 s).
void cruise(sim::Vehicle& v, double speed_mps) {
  sim::SpeedLoop loop;
  const double w = speed_mps / 0.075;
  for (int k = 0; k < 4000; ++k) v.step(loop.update(sim::side_setpoints(w, w), v.state(), 1e-3));
}

// Tests braking (all four wheels held) from a straight run at 0.4 and 0.9 m/s on μ = 0.7: the held
// wheels skid, so the body decelerates at the Coulomb limit μg = 6.865 m/s² (ΣμN = μMg whatever the load
// transfer) and stops after t = v/(μg) (58.3 ms, 131 ms) and d = v²/(2μg) (11.65 mm, 59.0 mm). The peak
// acceleration stays at μg (never a one-step stop) and the robot does not tip: it needs a/g > a/h = 0.833.
TEST(Vehicle, BrakingSkidsToAStopAtMuG) {
  const double mu = 0.7;
  const sim::PlaneGround flat(mu, 0.02);
  for (double v0 : {0.4, 0.9}) {
    sim::Vehicle v(sim::VehicleParams{}, flat);
    cruise(v, v0);
    ASSERT_NEAR(v.state().vx_mps, v0, 1e-3);
    const double x0 = v.state().x_m, t0 = v.state().time_s;
    double t_stop = -1, peak = 0, worst = 0;
    for (int k = 0; k < 1000; ++k) {
      const double vx = v.state().vx_mps, vy = v.state().vy_mps;
      v.step(held());
      const sim::VehicleState& s = v.state();
      peak = std::fmax(peak, std::hypot(s.vx_mps - vx, s.vy_mps - vy) / 1e-3);
      worst = std::fmax(worst, coulomb_ratio(s, 1.0));
      if (t_stop < 0 && s.vx_mps < 1e-3) t_stop = s.time_s - t0;
      ASSERT_FALSE(s.tipped_over) << v0 << " at " << s.time_s - t0;
    }
    const double a = mu * kG;
    EXPECT_NEAR(t_stop, (v0 - 1e-3) / a, 0.05 * v0 / a) << v0;
    EXPECT_NEAR(v.state().x_m - x0, v0 * v0 / (2 * a), 0.05 * v0 * v0 / (2 * a)) << v0;
    EXPECT_LT(peak, 1.1 * a) << v0;
    EXPECT_GT(peak, 0.95 * a) << v0;  // it does skid at the limit
    EXPECT_LT(worst, 1.002) << v0;
    EXPECT_LT(std::fabs(v.state().vx_mps), 1e-6) << v0;  // at rest (flat ground: no creep)
    EXPECT_GT(v.state().stability_margin_nm, 0.0);
  }
}

// Tests that braking tips the robot exactly when the physics says so: skidding at μg, the resultant of
// gravity and the inertial force passes outside the front contacts when μ > a/h = 0.10/0.12 = 0.833.
// μ = 0.78 stops without tipping; μ = 0.95 tips over the front edge (RectForceAngle edge 1) once the
// lagged acceleration (τ = 20 ms) reaches g a/h: t = −τ ln(1 − (a/h)/μ) = 42 ms after the brakes close,
// not in the first steps. Start: rolling straight at 0.9 m/s (set directly: a traction-limited launch at
// μ = 0.95 would itself tip the robot backwards).
TEST(Vehicle, BrakingTipsOverTheFrontOnlyAboveMuOfAOverH) {
  for (double mu : {0.78, 0.95}) {
    const sim::PlaneGround flat(mu, 0.02);
    sim::Vehicle v(sim::VehicleParams{}, flat);
    sim::VehicleState s0 = v.state();
    s0.vx_mps = 0.9;
    s0.wheel_speed_radps = {12.0, 12.0, 12.0, 12.0};
    v.set_state(s0);
    double t_tip = -1, peak = 0;
    for (int k = 0; k < 300 && t_tip < 0; ++k) {
      const double vx = v.state().vx_mps;
      v.step(held());
      if (v.state().tipped_over) {
        t_tip = v.state().time_s;
      } else {
        peak = std::fmax(peak, std::fabs(v.state().vx_mps - vx) / 1e-3);
      }
    }
    EXPECT_LT(peak, 1.1 * mu * kG) << mu;
    if (mu < 0.1 / 0.12) {
      EXPECT_LT(t_tip, 0.0) << mu;
      EXPECT_LT(v.state().vx_mps, 1e-3);
    } else {
      const double expected = -0.02 * std::log(1 - (0.10 / 0.12) / mu);
      EXPECT_NEAR(t_tip, expected, 0.004) << mu;
      EXPECT_EQ(v.state().critical_edge, 1);  // front: FR→FL
    }
  }
}

// Tests that sudden changes of the wheel speed command keep every contact force within its Coulomb limit
// μN (tolerance 0.2%) in every step: from a 0.4 m/s cruise on μ = 0.7, a speed-loop setpoint step to
// 12 rad/s, voltage jumps to +12 V and to −12 V on all wheels, and opposite ±12 V jumps per side (spin).
// Each case makes the wheels break loose (slip > 5 cm/s), so the bound is exercised while sliding.
TEST(Vehicle, CommandStepsKeepContactForcesWithinCoulomb) {
  const sim::PlaneGround flat(0.7, 0.02);
  for (int c = 0; c < 4; ++c) {
    sim::Vehicle v(sim::VehicleParams{}, flat);
    cruise(v, 0.4);
    sim::SpeedLoop loop;
    double worst = 0, max_slip = 0;
    for (int k = 0; k < 400; ++k) {
      sim::VehicleInput in;
      if (c == 0) in = loop.update(sim::side_setpoints(12, 12), v.state(), 1e-3);
      if (c == 1) in = volts(12, 12);
      if (c == 2) in = volts(-12, -12);
      if (c == 3) in = volts(12, -12);
      v.step(in);
      worst = std::fmax(worst, coulomb_ratio(v.state(), 1.0));
      for (int i = 0; i < 4; ++i)
        max_slip = std::fmax(max_slip, std::hypot(v.state().slip_x_mps[i], v.state().slip_y_mps[i]));
    }
    EXPECT_LT(worst, 1.002) << c;
    EXPECT_GT(max_slip, 0.05) << c;
    EXPECT_FALSE(v.state().tipped_over) << c;
  }
}

// Tests a sideways push (a collision leaves the parked robot sliding left at 0.5 m/s, wheels held): the
// contacts slide laterally at the Coulomb limit, so it stops after v/(μg) = 72.8 ms and 18.2 mm (μ = 0.7),
// without yawing, with every force within μN.
TEST(Vehicle, SidewaysPushSlidesOutAtMuG) {
  const double mu = 0.7, v0 = 0.5, a = mu * kG;
  const sim::PlaneGround flat(mu, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  for (int k = 0; k < 100; ++k) v.step(held());
  {
    sim::VehicleState s_init = v.state();
    s_init.vy_mps = v0;
    v.set_state(s_init);
  }
  double t_stop = -1, worst = 0;
  for (int k = 0; k < 300; ++k) {
    v.step(held());
    worst = std::fmax(worst, coulomb_ratio(v.state(), 1.0));
    if (t_stop < 0 && v.state().vy_mps < 1e-3) t_stop = v.state().time_s - 0.1;
  }
  EXPECT_NEAR(t_stop, (v0 - 1e-3) / a, 0.03 * v0 / a);
  EXPECT_NEAR(v.state().y_m, v0 * v0 / (2 * a), 0.03 * v0 * v0 / (2 * a));
  EXPECT_NEAR(v.state().yaw_rad, 0.0, 1e-9);
  EXPECT_LT(worst, 1.002);
  EXPECT_FALSE(v.state().tipped_over);
}

// Tests that one long step (20 ms) is backward Euler of the regularised Coulomb law, not of a damping
// frozen at the start slip: braking from 0.4 m/s on μ = 0.7 with all wheels held, every contact has the
// slip v, so v⁺ solves v⁺ + κ v⁺/sqrt(v⁺² + ε²) = v with κ = μ g h = 0.1373 m/s (solved here by bisection):
// 0.2627, 0.1254, then it sticks with a few mm/s left, and never reverses. (The frozen damping μN/|v|
// would give v⁺ = v/(1 + κ/v) = 0.298 in the first step.)
TEST(Vehicle, LongStepIsBackwardEulerOfCoulomb) {
  const double mu = 0.7, h = 0.02, eps = 1e-3, kappa = mu * kG * h;
  const sim::PlaneGround flat(mu, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  {
    sim::VehicleState s_init = v.state();
    s_init.vx_mps = 0.4;
    v.set_state(s_init);
  }
  double expected = 0.4;
  for (int k = 0; k < 4; ++k) {
    double lo = 0.0, hi = expected;  // the root lies in [0, v] (the left side is increasing in v⁺)
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mid + kappa * mid / std::sqrt(mid * mid + eps * eps) > expected ? hi : lo) = mid;
    }
    expected = 0.5 * (lo + hi);
    v.step(held(), h);
    // The contact solve stops at 0.1% of the force: 1.4e-4 m/s here.
    EXPECT_NEAR(v.state().vx_mps, expected, 2e-4) << k;
    EXPECT_GE(v.state().vx_mps, 0.0) << k;
    expected = v.state().vx_mps;
  }
  EXPECT_LT(v.state().vx_mps, 0.005);
}

// Tests, with a fixed seed, random violent states (body and wheel velocities), random voltages and
// brakes, slopes, μ, anisotropy and steps from 0.1 to 20 ms: every contact force stays inside its
// friction ellipse (up to the 0.1% tolerance of the contact solve), every state stays finite, the solve
// never needs more than its iteration limit, and sliding actually happens (so the bound is exercised).
TEST(Vehicle, ContactForcesNeverExceedCoulombLimit) {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int sliding_steps = 0;
  for (int c = 0; c < 40; ++c) {
    const double mu = 0.3 + 0.8 * uni(rng), lat = uni(rng) < 0.5 ? 1.0 : 0.2 + 0.8 * uni(rng);
    const sim::PlaneGround ground(mu, 0.03, 0.3 * (uni(rng) - 0.5), 0.3 * (uni(rng) - 0.5));
    sim::VehicleParams p;
    p.friction.lateral_ratio = lat;
    sim::Vehicle v(p, ground);
    sim::VehicleState s0 = v.state();
    s0.vx_mps = 3.0 * (uni(rng) - 0.5);
    s0.vy_mps = 2.0 * (uni(rng) - 0.5);
    s0.omega_radps = 8.0 * (uni(rng) - 0.5);
    for (double& w : s0.wheel_speed_radps) w = 40.0 * (uni(rng) - 0.5);
    v.set_state(s0);
    const double dt = std::pow(10.0, -4.0 + 2.3 * uni(rng));
    sim::VehicleInput in;
    for (int k = 0; k < 300; ++k) {
      if (k % 50 == 0) {
        for (int i = 0; i < 4; ++i) {
          in.voltage_v[i] = 28.0 * (uni(rng) - 0.5);
          in.hold[i] = uni(rng) < 0.2;
        }
      }
      v.step(in, dt);
      const sim::VehicleState& s = v.state();
      if (s.tipped_over) break;
      ASSERT_LE(coulomb_ratio(s, lat), 1.0 + p.contact_tolerance + 1e-9) << c << " step " << k;
      ASSERT_LE(s.contact_solves, p.contact_max_iterations + 1);
      ASSERT_TRUE(std::isfinite(s.x_m) && std::isfinite(s.vx_mps) && std::isfinite(s.omega_radps)) << c;
      for (int i = 0; i < 4; ++i)
        if (std::hypot(s.slip_x_mps[i], s.slip_y_mps[i]) > 0.05) ++sliding_steps;
    }
  }
  EXPECT_GT(sliding_steps, 1000);
}

// Tests that two identical runs give bit-identical states (no randomness, no hidden state).
TEST(Vehicle, Deterministic) {
  const sim::PlaneGround slope(0.7, 0.03, 0.05, -0.03);
  auto run = [&] {
    sim::Vehicle v(sim::VehicleParams{}, slope, 0.3, -0.2, 0.4);
    for (int k = 0; k < 3000; ++k) v.step(volts(4.0 + 0.002 * (k % 700), 11.0));
    return v.state();
  };
  const sim::VehicleState a = run(), b = run();
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.y_m, b.y_m);
  EXPECT_EQ(a.yaw_rad, b.yaw_rad);
  EXPECT_EQ(a.soc, b.soc);
  EXPECT_EQ(a.motor_current_a, b.motor_current_a);
}

// Tests that in a steady turn the accelerometer's lateral specific force is the centripetal v ω.
TEST(Vehicle, SpecificForceInSteadyTurn) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  sim::SpeedLoop loop;
  for (int k = 0; k < 8000; ++k) v.step(loop.update(sim::side_setpoints(10, 12), v.state(), 1e-3));
  const sim::VehicleState& s = v.state();
  EXPECT_NEAR(s.specific_force_B_mps2[1], s.vx_mps * s.omega_radps, 1e-4);
  EXPECT_NEAR(s.specific_force_B_mps2[0], -s.vy_mps * s.omega_radps, 1e-4);
  EXPECT_GT(s.specific_force_B_mps2[1], 0.2);
  EXPECT_EQ(s.contact_solves, 1);  // steady: the first guess of the contact damping is consistent
}

// Tests bad input: invalid parameters throw with the field's name, a bad dt throws, a NaN voltage is 0 V.
TEST(Vehicle, BadInput) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::VehicleParams p;
  p.cog_offset_y_m = 0.5;
  try {
    sim::Vehicle v(p, flat);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cog_offset_y_m"), std::string::npos);
  }
  p = sim::VehicleParams{};
  p.robot.track_m = -1;
  EXPECT_THROW(sim::Vehicle(p, flat), std::invalid_argument);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  EXPECT_THROW(v.step(sim::VehicleInput{}, 0.0), std::invalid_argument);
  EXPECT_THROW(v.step(sim::VehicleInput{}, NAN), std::invalid_argument);
  for (int k = 0; k < 100; ++k) v.step(volts(NAN, NAN));
  EXPECT_EQ(v.state().motor_voltage_v[0], 0.0);
  EXPECT_EQ(v.state().x_m, 0.0);
  EXPECT_THROW(v.reset(0, 0, 0, 1.5), std::invalid_argument);
  p = sim::VehicleParams{};
  p.contact_tolerance = 0.0;
  EXPECT_EQ(sim::validate(p), "contact_tolerance must be in (0, 1)");
  p.contact_tolerance = NAN;
  EXPECT_NE(sim::validate(p).find("contact_tolerance"), std::string::npos);
  p = sim::VehicleParams{};
  p.contact_max_iterations = -1;
  EXPECT_NE(sim::validate(p).find("contact_max_iterations"), std::string::npos);
}

}  // namespace
