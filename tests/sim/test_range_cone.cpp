// Tests of sim/range_cone: the VL53L0X's cone of view in the world — its rays, the signal weighting,
// partial targets, and the ground (plane and heightmap) rising into the beam.
#include "sim/sensors/range_cone.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace {

constexpr double kPi = 3.141592653589793238463;
constexpr double kHalfFov = 0.5 * 0.4363;  // the default cone's half-angle (rad)

sim::Vl53l0xParams thin_ray() {
  sim::Vl53l0xParams p;
  p.fov_rad = 0.0;
  return p;
}

// A level sensor at the origin looking along +x, at height z.
Eigen::Vector3d at(double z = 0.2) { return Eigen::Vector3d(0.0, 0.0, z); }
Eigen::Matrix3d level() { return Eigen::Matrix3d::Identity(); }
Eigen::Matrix3d pitched_down(double pitch_rad) {
  sim::RangerMount m;
  m.pitch_rad = pitch_rad;
  return sim::RangeCone::sensor_frame(Eigen::Matrix3d::Identity(), 0.0, m);
}

// Tests that the rays have equal weights summing to 1, all lie inside the half-angle, and are spread
// evenly (their mean direction is the axis, their mean cos θ that of a uniform cap).
TEST(RangeCone, RaysFillTheConeEvenly) {
  const sim::Vl53l0xParams p;
  sim::RangeCone cone(p, nullptr, nullptr);
  ASSERT_EQ(cone.ray_count(), 64);
  double sum = 0.0, mean_cos = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < cone.ray_count(); ++i) {
    const Eigen::Vector3d& u = cone.rays_S()[i];
    EXPECT_NEAR(u.norm(), 1.0, 1e-12);
    EXPECT_LE(std::acos(std::min(1.0, u.x())), kHalfFov + 1e-12);
    sum += cone.weights()[i];
    mean += cone.weights()[i] * u;
    mean_cos += cone.weights()[i] * u.x();
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(mean_cos, 0.5 * (1.0 + std::cos(kHalfFov)), 1e-12);
  EXPECT_LT(std::hypot(mean.y(), mean.z()), 0.01 * kHalfFov);
  EXPECT_EQ(sim::RangeCone(thin_ray(), nullptr, nullptr).ray_count(), 1);
}

// Tests that a plane perpendicular to the axis reads its distance (the calibration), up to the maximum
// range and not beyond, with the cone as with the thin ray; and that a mounted pitch tilts the axis down.
TEST(RangeCone, PerpendicularWallReadsItsDistanceUpToMaxRange) {
  for (const double d : {0.3, 1.0, 1.999}) {
    sim::Obstacles obs;
    obs.add_wall({sim::Vec2(d, -10.0), sim::Vec2(d, 10.0)});
    sim::RangeCone cone(sim::Vl53l0xParams{}, &obs, nullptr);
    const sim::ConeReturn r = cone.cast(at(), level(), 3.0);
    EXPECT_NEAR(r.distance_m, d, 1e-9) << d;
    EXPECT_EQ(r.rays_hit, 64);
    EXPECT_GE(r.signal, 1.0);
    sim::RangeCone thin(thin_ray(), &obs, nullptr);
    EXPECT_NEAR(thin.cast(at(), level(), 3.0).distance_m, d, 1e-12);
  }
  sim::Obstacles far;
  far.add_wall({sim::Vec2(2.001, -10.0), sim::Vec2(2.001, 10.0)});
  sim::RangeCone cone(sim::Vl53l0xParams{}, &far, nullptr);
  const sim::ConeReturn r = cone.cast(at(), level(), 3.0);
  EXPECT_TRUE(std::isinf(r.distance_m));
  EXPECT_EQ(r.rays_hit, 64);
  EXPECT_LT(r.signal, 1.0);
  // The frame: pitch +0.3 rad turns the axis down, yaw turns it left.
  sim::RangerMount m;
  m.pitch_rad = 0.3;
  const Eigen::Matrix3d R = sim::RangeCone::sensor_frame(Eigen::Matrix3d::Identity(), kPi / 2, m);
  EXPECT_NEAR(R.col(0).x(), 0.0, 1e-12);
  EXPECT_NEAR(R.col(0).y(), std::cos(0.3), 1e-12);
  EXPECT_NEAR(R.col(0).z(), -std::sin(0.3), 1e-12);
}

// Tests that a wall whose edge is inside the cone but off the axis (4.3° off, half-angle 12.5°) is
// seen: the thin ray passed beside it.
TEST(RangeCone, WallOffTheAxisInsideTheHalfAngleIsSeen) {
  sim::Obstacles obs;
  obs.add_wall({sim::Vec2(0.8, 0.06), sim::Vec2(0.8, 3.0)});
  sim::RangeCone thin(thin_ray(), &obs, nullptr);
  EXPECT_TRUE(std::isinf(thin.cast(at(), level(), 3.0).distance_m));
  sim::RangeCone cone(sim::Vl53l0xParams{}, &obs, nullptr);
  const sim::ConeReturn r = cone.cast(at(), level(), 3.0);
  ASSERT_TRUE(std::isfinite(r.distance_m));
  EXPECT_GT(r.rays_hit, 8);
  EXPECT_LT(r.rays_hit, 32);
  EXPECT_NEAR(r.distance_m, 0.8, 0.02);
  // The same wall's edge beyond the half-angle (y = 0.2 at 0.8 m: 14°) is not in the cone at all.
  sim::Obstacles outside;
  outside.add_wall({sim::Vec2(0.8, 0.2), sim::Vec2(0.8, 3.0)});
  sim::RangeCone cone2(sim::Vl53l0xParams{}, &outside, nullptr);
  EXPECT_EQ(cone2.cast(at(), level(), 3.0).rays_hit, 0);
}

// Tests that a pillar just beside the axis, in front of a wall, is reported at its nearest distance,
// where the thin ray reads the wall behind it.
TEST(RangeCone, PillarBesideTheAxisIsReportedAtItsNearestDistance) {
  sim::Obstacles obs;
  obs.add_circle(sim::Vec2(1.0, 0.2), 0.15);  // the axis passes 5 cm beside it
  obs.add_wall({sim::Vec2(1.8, -10.0), sim::Vec2(1.8, 10.0)});
  const double nearest = std::hypot(1.0, 0.2) - 0.15;  // 0.870 m
  sim::RangeCone thin(thin_ray(), &obs, nullptr);
  EXPECT_NEAR(thin.cast(at(), level(), 3.0).distance_m, 1.8, 1e-12);
  sim::RangeCone cone(sim::Vl53l0xParams{}, &obs, nullptr);
  const sim::ConeReturn r = cone.cast(at(), level(), 3.0);
  EXPECT_GT(r.distance_m, nearest - 0.005);
  EXPECT_LT(r.distance_m, nearest + 0.03);
  EXPECT_GE(r.reported_share, 0.25);
  EXPECT_LT(r.reported_share, 1.0);  // the wall behind is not averaged in
}

// Tests the weighting below the share: a post 6 mm square on the axis 0.6 m ahead carries about a
// sixth of the signal, so the reading blends it with the wall behind (nearer than the wall, far from
// the post); asking for the nearest surface alone (a tiny share) reads the post. 1024 rays resolve the
// post's share (the default 64 are 2.7° apart: a post that thin falls between them or on one).
TEST(RangeCone, BelowTheShareTheReadingBlends) {
  sim::Obstacles obs;
  obs.add_polygon({sim::Vec2(0.597, -0.003), sim::Vec2(0.603, -0.003), sim::Vec2(0.603, 0.003), sim::Vec2(0.597, 0.003)});
  obs.add_wall({sim::Vec2(1.5, -10.0), sim::Vec2(1.5, 10.0)});
  sim::Vl53l0xParams fine;
  fine.cone_rays = 1024;
  sim::RangeCone cone(fine, &obs, nullptr);
  const sim::ConeReturn r = cone.cast(at(), level(), 3.0);
  EXPECT_GT(r.distance_m, 1.2);
  EXPECT_LT(r.distance_m, 1.5 - 0.05);
  EXPECT_NEAR(r.reported_share, 1.0, 1e-12);
  fine.return_share = 1e-6;
  sim::RangeCone cone_nearest(fine, &obs, nullptr);
  EXPECT_NEAR(cone_nearest.cast(at(), level(), 3.0).distance_m, 0.597, 0.01);
  // A post 4 times as wide carries more than the share: it is the reading.
  sim::Obstacles thick;
  thick.add_polygon({sim::Vec2(0.588, -0.012), sim::Vec2(0.612, -0.012), sim::Vec2(0.612, 0.012), sim::Vec2(0.588, 0.012)});
  thick.add_wall({sim::Vec2(1.5, -10.0), sim::Vec2(1.5, 10.0)});
  fine.return_share = 0.25;
  sim::RangeCone cone_thick(fine, &thick, nullptr);
  EXPECT_NEAR(cone_thick.cast(at(), level(), 3.0).distance_m, 0.59, 0.01);
}

// Tests that ground rising into the beam returns a range on it: a ramp 0.6 m ahead climbing 0.5 m
// over 1 m, seen by a level sensor 0.2 m up (the axis meets it at x = 1.0 m). The same ground without
// the ramp gives no return, and the thin ray (which ignored the ground) now meets the ramp too.
TEST(RangeCone, RisingRampAheadReturnsARangeOnTheRamp) {
  sim::GridSpec g;
  g.origin_x_m = -1.0;
  g.origin_y_m = -2.0;
  g.cell_m = 0.05;
  g.cols = 121;
  g.rows = 81;
  sim::RampShape ramp;
  ramp.start_x_m = 0.6;
  ramp.length_m = 1.0;
  ramp.width_m = 2.0;
  ramp.rise_m = 0.5;
  ramp.plateau_length_m = 1.0;
  const sim::Terrain with_ramp = sim::Terrain::from_shapes(g, {ramp});
  const sim::Terrain flat = sim::Terrain::from_shapes(g, {sim::PlaneShape{}});
  sim::RangeCone cone(sim::Vl53l0xParams{}, nullptr, &with_ramp);
  const sim::ConeReturn r = cone.cast(at(), level(), 3.0);
  ASSERT_TRUE(std::isfinite(r.distance_m));
  EXPECT_TRUE(r.ground_in_return);
  EXPECT_GT(r.distance_m, 0.6);   // beyond the ramp's foot ...
  EXPECT_LT(r.distance_m, 1.05);  // ... and not beyond where the axis meets it
  sim::RangeCone thin(thin_ray(), nullptr, &with_ramp);
  EXPECT_NEAR(thin.cast(at(), level(), 3.0).distance_m, 1.0, 1e-6);
  sim::RangeCone on_flat(sim::Vl53l0xParams{}, nullptr, &flat);
  EXPECT_TRUE(std::isinf(on_flat.cast(at(), level(), 3.0).distance_m));
}

// Tests the flat floor: level at 0.2 m, the cone's lower edge reaches the floor 0.90 m ahead (inside
// the 2 m range) but at grazing incidence: too little signal, no return. Pitched down 0.35 rad (20°),
// the floor is a target, read nearer than where the axis meets it (h / sin(pitch)): the near part of the
// floor returns more signal. A PlaneGround and a heightmap of the same plane agree.
TEST(RangeCone, FlatFloorIsSeenOnlyWhenThePitchBringsItIn) {
  const sim::PlaneGround plane;
  sim::RangeCone cone(sim::Vl53l0xParams{}, nullptr, &plane);
  const sim::ConeReturn lv = cone.cast(at(), level(), 3.0);
  EXPECT_TRUE(std::isinf(lv.distance_m));
  EXPECT_GT(lv.rays_ground, 0);  // the geometry puts the floor in the cone ...
  EXPECT_LT(lv.signal, 1.0);     // ... the signal is below the threshold
  EXPECT_NEAR(0.2 / std::tan(kHalfFov), 0.90, 0.005);
  const sim::ConeReturn dn = cone.cast(at(), pitched_down(0.35), 3.0);
  ASSERT_TRUE(std::isfinite(dn.distance_m));
  EXPECT_LT(dn.distance_m, 0.2 / std::sin(0.35));
  EXPECT_GT(dn.distance_m, 0.2 / std::sin(0.35 + kHalfFov));
  EXPECT_TRUE(dn.ground_in_return);
  // The same on a tilted plane, exact (PlaneGround) against ray-marched (heightmap of that plane).
  const sim::PlaneGround tilted(0.8, 0.02, 0.1, -0.05);
  sim::GridSpec g;
  g.origin_x_m = -3.0;
  g.origin_y_m = -3.0;
  g.cell_m = 0.1;
  g.cols = 61;
  g.rows = 61;
  sim::PlaneShape ps;
  ps.grade_x = 0.1;
  ps.grade_y = -0.05;
  const sim::Terrain map = sim::Terrain::from_shapes(g, {ps});
  sim::RangeCone a(sim::Vl53l0xParams{}, nullptr, &tilted), b(sim::Vl53l0xParams{}, nullptr, &map);
  for (const double pitch : {0.0, 0.2, 0.35, 0.6}) {
    const sim::ConeReturn ra = a.cast(at(), pitched_down(pitch), 3.0), rb = b.cast(at(), pitched_down(pitch), 3.0);
    EXPECT_EQ(std::isinf(ra.distance_m), std::isinf(rb.distance_m)) << pitch;
    if (std::isfinite(ra.distance_m)) {
      EXPECT_NEAR(ra.distance_m, rb.distance_m, 1e-6) << pitch;
    }
    EXPECT_EQ(ra.rays_ground, rb.rays_ground) << pitch;
  }
}

// Tests the figures docs/sensors.md quotes: how far a wall is seen at an incidence (the Lambertian
// signal), and the pitch from which the flat floor is a target and what it reads.
TEST(RangeCone, IncidenceAndPitchFigures) {
  auto seen_at = [](double incidence_deg, double d) {
    const double a = incidence_deg * kPi / 180.0;
    const sim::Vec2 along(-std::sin(a), std::cos(a)), p(d, 0.0);
    sim::Obstacles obs;
    obs.add_wall({p - 10.0 * along, p + 10.0 * along});
    sim::RangeCone cone(sim::Vl53l0xParams{}, &obs, nullptr);
    return std::isfinite(cone.cast(at(), level(), 3.0).distance_m);
  };
  const double limits[][2] = {{30, 1.875}, {45, 1.715}, {60, 1.495}, {75, 1.255}};
  for (const auto& l : limits) {
    EXPECT_TRUE(seen_at(l[0], l[1] - 0.005)) << l[0];
    EXPECT_FALSE(seen_at(l[0], l[1] + 0.01)) << l[0];
  }
  const sim::PlaneGround plane;
  sim::RangeCone cone(sim::Vl53l0xParams{}, nullptr, &plane);
  EXPECT_NEAR(cone.cast(at(), level(), 3.0).signal, 0.088, 0.001);
  EXPECT_TRUE(std::isinf(cone.cast(at(), pitched_down(9.0 * kPi / 180.0), 3.0).distance_m));
  const double reads[][2] = {{10, 0.719}, {15, 0.587}, {20, 0.500}};
  for (const auto& r : reads) EXPECT_NEAR(cone.cast(at(), pitched_down(r[0] * kPi / 180.0), 3.0).distance_m, r[1], 0.001) << r[0];
}

// Tests a sensor inside a solid (distance 0, the chip's min-range case) and bad input (no return).
TEST(RangeCone, InsideASolidAndBadInput) {
  sim::Obstacles obs;
  obs.add_circle(sim::Vec2(0.0, 0.0), 0.5);
  sim::RangeCone cone(sim::Vl53l0xParams{}, &obs, nullptr);
  EXPECT_EQ(cone.cast(at(), level(), 3.0).distance_m, 0.0);
  EXPECT_TRUE(std::isinf(cone.cast(Eigen::Vector3d(NAN, 0, 0), level(), 3.0).distance_m));
  EXPECT_TRUE(std::isinf(cone.cast(Eigen::Vector3d(3, 0, 0), level(), -1.0).distance_m));
  sim::Vl53l0xParams bad;
  bad.return_share = 0.0;
  EXPECT_THROW(sim::RangeCone(bad, nullptr, nullptr), std::invalid_argument);
  bad = sim::Vl53l0xParams{};
  bad.fov_rad = NAN;
  EXPECT_THROW(sim::RangeCone(bad, nullptr, nullptr), std::invalid_argument);
  sim::RangerMount m;
  m.height_m = 0.0;
  EXPECT_THROW(sim::validate(m), std::invalid_argument);
}

// Tests that completes_by(t) says exactly when step(t, ·) uses its distance.
TEST(RangeCone, ScannerCompletesByAgreesWithStep) {
  sim::ScannerParams p;
  p.loop_overhead_s = 0.0007;
  sim::RangeScanner sc(p, 3, 30);
  int completed = 0;
  for (int k = 0; k <= 5000; ++k) {
    const double t = k * 0.001;
    const bool predicted = sc.completes_by(t);
    const bool done = sc.step(t, 1.0);
    ASSERT_EQ(predicted, done) << "t=" << t;
    completed += done;
  }
  EXPECT_GT(completed, 130);
}

}  // namespace
