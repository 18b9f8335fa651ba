// Tests of sim/geometry: ray casts, penetration of circles and the chassis rectangle, inside/distance
// queries against hand geometry, degenerate input, and grid-index results equal to the linear scan.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/world/geometry.h"

namespace {

using sim::Vec2;
constexpr double kPi = 3.14159265358979323846;

// Tests that a ray hits an axis-aligned wall at the hand distance, with the normal facing the ray.
TEST(Geometry, RayHitsAxisAlignedWall) {
  sim::Obstacles obs;
  const int id = obs.add_wall({Vec2(2, -1), Vec2(2, 1)});
  const sim::RayHit h = obs.ray_cast(Vec2(0, 0), 0.0, 10.0);
  ASSERT_TRUE(h.hit);
  EXPECT_DOUBLE_EQ(h.distance_m, 2.0);
  EXPECT_NEAR((h.point_W - Vec2(2, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((h.normal_W - Vec2(-1, 0)).norm(), 0.0, 1e-15);
  EXPECT_EQ(h.obstacle_id, id);
  // From the other side the normal flips.
  const sim::RayHit back = obs.ray_cast(Vec2(5, 0.5), kPi, 10.0);
  EXPECT_NEAR(back.distance_m, 3.0, 1e-12);
  EXPECT_NEAR((back.normal_W - Vec2(1, 0)).norm(), 0.0, 1e-12);
  // Oblique: 20° off the normal, distance 2/cos 20°, hit at y = 2·tan 20° = 0.73 < 1.
  EXPECT_NEAR(obs.ray_cast(Vec2(0, 0), kPi / 9, 10.0).distance_m, 2.0 / std::cos(kPi / 9), 1e-12);
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), kPi / 6, 10.0).hit);  // 30°: y = 1.15 at x = 2, past the end
  // Exactly through the end point (2, 1): sqrt(5). Just past it: miss.
  EXPECT_NEAR(obs.ray_cast(Vec2(0, 0), Vec2(2, 1), 10.0).distance_m, std::sqrt(5.0), 1e-12);
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), Vec2(2, 1.001), 10.0).hit);
}

// Tests that a ray meets a circle seen at an angle at d = 5 cos δ − sqrt(r² − (5 sin δ)²).
TEST(Geometry, RayHitsCircleAtAngle) {
  sim::Obstacles obs;
  obs.add_circle(Vec2(3, 4), 1.0);
  const double bearing = std::atan2(4.0, 3.0);
  for (double delta : {0.0, 0.05, -0.1, 0.19}) {
    const double s = 5 * std::sin(delta);
    const double expected = 5 * std::cos(delta) - std::sqrt(1.0 - s * s);
    const sim::RayHit h = obs.ray_cast(Vec2(0, 0), bearing + delta, 20.0);
    ASSERT_TRUE(h.hit) << delta;
    EXPECT_NEAR(h.distance_m, expected, 1e-12) << delta;
    EXPECT_NEAR((h.point_W - Vec2(3, 4)).norm(), 1.0, 1e-12);
    EXPECT_NEAR((h.normal_W - (h.point_W - Vec2(3, 4))).norm(), 0.0, 1e-12);  // unit radius: normal = offset
  }
  // Beyond the tangent angle asin(1/5) the ray misses.
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), bearing + std::asin(0.2) + 1e-6, 20.0).hit);
}

// Tests that rays into a corner of two walls hit the corner itself and never slip through the joint.
TEST(Geometry, RayIntoCornerHitsCorner) {
  sim::Obstacles obs;
  obs.add_wall({Vec2(5, -5), Vec2(5, 5), Vec2(-5, 5)});
  const sim::RayHit h = obs.ray_cast(Vec2(0, 0), kPi / 4, 20.0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance_m, 5.0 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR((h.point_W - Vec2(5, 5)).norm(), 0.0, 1e-12);
}

// Tests that every ray inside a closed square room hits the wall at a / max(|cos|, |sin|).
RC_GTEST_PROP(Geometry, RaysInsideClosedRoomAlwaysHitTheWall, ()) {
  sim::Obstacles obs;
  obs.add_wall({Vec2(-3, -3), Vec2(3, -3), Vec2(3, 3), Vec2(-3, 3)}, true);
  const bool indexed = *rc::gen::arbitrary<bool>();
  if (indexed) obs.build_index(0.7);
  const double yaw = *rc::gen::inRange(0, 100000) * (2 * kPi / 100000.0);
  const sim::RayHit h = obs.ray_cast(Vec2(0, 0), yaw, 100.0);
  RC_ASSERT(h.hit);
  const double expected = 3.0 / std::max(std::abs(std::cos(yaw)), std::abs(std::sin(yaw)));
  RC_ASSERT(std::abs(h.distance_m - expected) < 1e-9);
}

// Tests that a ray with nothing in range reports no hit and the max range.
TEST(Geometry, NoHitReturnsMaxRange) {
  sim::Obstacles obs;
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), 0.3, 4.0).hit);  // empty scene
  obs.add_wall({Vec2(2, -1), Vec2(2, 1)});
  obs.add_circle(Vec2(-3, 0), 0.5);
  const sim::RayHit away = obs.ray_cast(Vec2(0, 0), kPi / 2, 4.0);
  EXPECT_FALSE(away.hit);
  EXPECT_DOUBLE_EQ(away.distance_m, 4.0);
  EXPECT_EQ(away.obstacle_id, -1);
  EXPECT_NEAR((away.point_W - Vec2(0, 4)).norm(), 0.0, 1e-15);
  const sim::RayHit short_range = obs.ray_cast(Vec2(0, 0), 0.0, 1.5);  // wall at 2 m
  EXPECT_FALSE(short_range.hit);
  EXPECT_DOUBLE_EQ(short_range.distance_m, 1.5);
  EXPECT_TRUE(obs.ray_cast(Vec2(0, 0), kPi, 2.5).hit);  // circle front at 2.5 m: inclusive
}

// Tests that zero directions, non-finite input, rays from inside and point walls never give NaN.
TEST(Geometry, DegenerateInputGivesNoNaN) {
  sim::Obstacles obs;
  obs.add_wall({Vec2(1, 1), Vec2(1, 1)});  // a point
  obs.add_circle(Vec2(5, 0), 1.0);
  obs.add_circle(Vec2(-5, 0), 0.0);
  obs.add_polygon({Vec2(0, -5), Vec2(1, -5), Vec2(1, -4), Vec2(0, -4)});
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), Vec2(0, 0), 10.0).hit);
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), Vec2(NAN, 1), 10.0).hit);
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), 0.0, -1.0).hit);
  EXPECT_FALSE(obs.ray_cast(Vec2(NAN, 0), 0.0, 10.0).hit);
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), 0.0, std::numeric_limits<double>::infinity()).hit);
  EXPECT_FALSE(obs.ray_cast(Vec2(0, 0), kPi, 10.0).hit);  // zero-radius circle is invisible to rays
  // Starting inside the circle and inside the polygon: distance 0, normal against the ray.
  const sim::RayHit in_circle = obs.ray_cast(Vec2(5.2, 0.1), 0.7, 10.0);
  EXPECT_TRUE(in_circle.hit);
  EXPECT_EQ(in_circle.distance_m, 0.0);
  EXPECT_EQ(in_circle.obstacle_id, 1);
  EXPECT_NEAR((in_circle.normal_W + Vec2(std::cos(0.7), std::sin(0.7))).norm(), 0.0, 1e-15);
  EXPECT_EQ(obs.ray_cast(Vec2(0.5, -4.5), 2.0, 10.0).distance_m, 0.0);
  // A circle centred exactly on the zero-length wall, and one near it.
  const sim::Contact on = obs.penetration(sim::Circle{Vec2(1, 1), 0.2});
  EXPECT_TRUE(on.colliding);
  EXPECT_NEAR(on.depth_m, 0.2, 1e-15);
  EXPECT_NEAR(on.normal_W.norm(), 1.0, 1e-15);
  const sim::Contact near = obs.penetration(sim::Circle{Vec2(1.1, 1), 0.2});
  EXPECT_NEAR(near.depth_m, 0.1, 1e-12);
  EXPECT_NEAR((near.normal_W - Vec2(1, 0)).norm(), 0.0, 1e-12);
  // A rectangle centred on the point; and a rectangle of zero size.
  const sim::Contact r = obs.penetration(sim::OrientedRect{Vec2(1, 1), 0.3, 0.35, 0.25});
  EXPECT_TRUE(r.colliding);
  EXPECT_TRUE(std::isfinite(r.depth_m) && r.normal_W.allFinite());
  EXPECT_NEAR(r.depth_m, 0.125, 1e-12);  // the short way out: half the width
  const sim::Contact z = obs.penetration(sim::OrientedRect{Vec2(5, 0), 0.0, 0.0, 0.0});
  EXPECT_TRUE(z.colliding && z.normal_W.allFinite());
  // Bad obstacles are rejected.
  EXPECT_THROW(obs.add_wall({Vec2(0, 0)}), std::invalid_argument);
  EXPECT_THROW(obs.add_polygon({Vec2(0, 0), Vec2(1, 1), Vec2(2, 2)}), std::invalid_argument);  // zero area
  EXPECT_THROW(obs.add_circle(Vec2(0, 0), -1.0), std::invalid_argument);
  EXPECT_THROW(obs.add_wall({Vec2(0, 0), Vec2(NAN, 1)}), std::invalid_argument);
}

// Tests that circle penetration of a wall, a circle and a polygon has the hand depth and normal.
TEST(Geometry, CirclePenetration) {
  sim::Obstacles obs;
  obs.add_wall({Vec2(2, -1), Vec2(2, 1)});
  obs.add_circle(Vec2(0, 5), 1.0);
  obs.add_polygon({Vec2(-4, -1), Vec2(-2, -1), Vec2(-2, 1), Vec2(-4, 1)});
  const sim::Contact w = obs.penetration(sim::Circle{Vec2(1.9, 0.3), 0.25});
  ASSERT_TRUE(w.colliding);
  EXPECT_NEAR(w.depth_m, 0.15, 1e-12);
  EXPECT_NEAR((w.normal_W - Vec2(-1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((w.point_W - Vec2(2, 0.3)).norm(), 0.0, 1e-12);
  // Past the wall's end: distance to the end point (2, 1) from (2.1, 1.1) is 0.1·√2.
  const sim::Contact end = obs.penetration(sim::Circle{Vec2(2.1, 1.1), 0.2});
  EXPECT_NEAR(end.depth_m, 0.2 - 0.1 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR((end.normal_W - Vec2(1, 1).normalized()).norm(), 0.0, 1e-12);
  // Circle–circle: centres 1.1 apart, radii 1 + 0.25.
  const sim::Contact c = obs.penetration(sim::Circle{Vec2(0, 3.9), 0.25});
  EXPECT_NEAR(c.depth_m, 0.15, 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(0, -1)).norm(), 0.0, 1e-12);
  // Against the polygon from outside, and with the centre inside (0.3 from the right edge).
  const sim::Contact p = obs.penetration(sim::Circle{Vec2(-1.8, 0), 0.25});
  EXPECT_NEAR(p.depth_m, 0.05, 1e-12);
  EXPECT_NEAR((p.normal_W - Vec2(1, 0)).norm(), 0.0, 1e-12);
  const sim::Contact deep = obs.penetration(sim::Circle{Vec2(-2.3, 0.2), 0.25});
  EXPECT_NEAR(deep.depth_m, 0.3 + 0.25, 1e-12);
  EXPECT_NEAR((deep.normal_W - Vec2(1, 0)).norm(), 0.0, 1e-12);
  // Free space.
  EXPECT_FALSE(obs.penetration(sim::Circle{Vec2(0, 0), 0.5}).colliding);
}

// Tests that the 0.35 × 0.25 m chassis penetrates a square pillar by the hand depth at each heading.
TEST(Geometry, RectanglePolygonPenetration) {
  sim::Obstacles obs;
  const int id = obs.add_polygon({Vec2(1, -1), Vec2(3, -1), Vec2(3, 1), Vec2(1, 1)});
  // Heading +x: front face at 0.9 + 0.175 = 1.075, 0.075 into the pillar.
  sim::Contact c = obs.penetration(sim::OrientedRect{Vec2(0.9, 0), 0.0, 0.35, 0.25});
  ASSERT_TRUE(c.colliding);
  EXPECT_NEAR(c.depth_m, 0.075, 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(-1, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(c.obstacle_id, id);
  EXPECT_NEAR(c.point_W.x(), 1.0, 1e-12);  // on the pillar face
  // Heading +y: half extent along x is 0.125 → 0.025.
  c = obs.penetration(sim::OrientedRect{Vec2(0.9, 0), kPi / 2, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.025, 1e-12);
  // Heading 30°: extent along x = 0.175 cos 30° + 0.125 sin 30°; deepest corner on the face.
  const double ex = 0.175 * std::cos(kPi / 6) + 0.125 * std::sin(kPi / 6);
  c = obs.penetration(sim::OrientedRect{Vec2(0.9, 0.2), kPi / 6, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.9 + ex - 1.0, 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(-1, 0)).norm(), 0.0, 1e-12);
  // The front-right corner (+x, −y in the body) is the deepest: its y = 0.2 + 0.175 sin 30° − 0.125 cos 30°.
  EXPECT_NEAR(c.point_W.y(), 0.2 + 0.175 * std::sin(kPi / 6) - 0.125 * std::cos(kPi / 6), 1e-12);
  // Just touching is no contact; a hair more is.
  EXPECT_FALSE(obs.penetration(sim::OrientedRect{Vec2(1.0 - 0.175, 0), 0.0, 0.35, 0.25}).colliding);
  EXPECT_TRUE(obs.penetration(sim::OrientedRect{Vec2(1.0 - 0.175 + 1e-9, 0), 0.0, 0.35, 0.25}).colliding);
  // Centre inside the pillar, 0.1 from its left face: push out left by 0.1 + 0.175.
  c = obs.penetration(sim::OrientedRect{Vec2(1.1, 0.3), 0.0, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.275, 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(-1, 0)).norm(), 0.0, 1e-12);
  // Over the pillar's corner (3, 1): heading 45° (ux = (1, 1)/√2), centre s = 0.15 beyond the corner
  // along ux, so the rear face (0.175 behind the centre) is 0.025 past the corner: the corner pokes in.
  const double s = 0.15;
  const Vec2 centre = Vec2(3, 1) + s * Vec2(1, 1).normalized();
  c = obs.penetration(sim::OrientedRect{centre, kPi / 4, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.175 - s, 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(1, 1).normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((c.point_W - Vec2(3, 1)).norm(), 0.0, 1e-12);  // the pillar corner is the contact point
}

// Tests that the chassis against circles and gallery walls gives hand depths, normals and contacts.
TEST(Geometry, RectangleCircleAndWallPenetration) {
  sim::Obstacles obs;
  obs.add_circle(Vec2(0.3, 0), 0.2);
  sim::Contact c = obs.penetration(sim::OrientedRect{Vec2(0, 0), 0.0, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.2 - (0.3 - 0.175), 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(-1, 0)).norm(), 0.0, 1e-12);
  // Corner: circle centre 0.1 beyond each face of the corner (0.175, 0.125): distance 0.1·√2.
  sim::Obstacles o2;
  o2.add_circle(Vec2(0.275, 0.225), 0.2);
  c = o2.penetration(sim::OrientedRect{Vec2(0, 0), 0.0, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.2 - 0.1 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(-1, -1).normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((c.point_W - Vec2(0.175, 0.125)).norm(), 0.0, 1e-12);
  // Circle centre inside the rectangle, 0.05 from the front face: out through the front.
  sim::Obstacles o3;
  o3.add_circle(Vec2(0.125, 0.0), 0.1);
  c = o3.penetration(sim::OrientedRect{Vec2(0, 0), 0.0, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.05 + 0.1, 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(-1, 0)).norm(), 0.0, 1e-12);
  // A gallery 2 m wide: walls y = ±1. Chassis at y = 0.9 sticks 0.025 into the upper wall.
  sim::Obstacles g;
  g.add_wall({Vec2(0, 1), Vec2(10, 1)});
  g.add_wall({Vec2(0, -1), Vec2(10, -1)});
  c = g.penetration(sim::OrientedRect{Vec2(5, 0.9), 0.0, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.025, 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(0, -1)).norm(), 0.0, 1e-12);
  // Crossed the wall (centre beyond it): pushed out on the far side, the short way.
  c = g.penetration(sim::OrientedRect{Vec2(5, 1.1), 0.0, 0.35, 0.25});
  EXPECT_NEAR(c.depth_m, 0.025, 1e-12);
  EXPECT_NEAR((c.normal_W - Vec2(0, 1)).norm(), 0.0, 1e-12);
  // Across the whole gallery (a 2.2 m long rectangle at 90°): both walls are contacts.
  std::vector<sim::Contact> all;
  g.contacts(sim::OrientedRect{Vec2(5, 0), kPi / 2, 2.2, 0.25}, all);
  EXPECT_EQ(all.size(), 2u);
  // A ray along the gallery axis at 30° hits the upper wall at 1/sin 30° = 2 m.
  EXPECT_NEAR(g.ray_cast(Vec2(1, 0), kPi / 6, 10).distance_m, 2.0, 1e-12);
}

// Tests that inside and nearest-obstacle distance match hand values (walls have no inside).
TEST(Geometry, InsideAndDistance) {
  sim::Obstacles obs;
  EXPECT_EQ(obs.distance_m(Vec2(0, 0)), std::numeric_limits<double>::infinity());
  obs.add_wall({Vec2(2, -1), Vec2(2, 1)});
  obs.add_circle(Vec2(-3, 0), 0.5);
  // An L-shaped (non-convex) polygon.
  obs.add_polygon({Vec2(0, 3), Vec2(2, 3), Vec2(2, 4), Vec2(1, 4), Vec2(1, 5), Vec2(0, 5)});
  EXPECT_DOUBLE_EQ(obs.distance_m(Vec2(0, 0)), 2.0);
  EXPECT_DOUBLE_EQ(obs.distance_m(Vec2(-1.0, 0)), 1.5);
  EXPECT_NEAR(obs.distance_m(Vec2(3, 2)), std::sqrt(2.0), 1e-12);  // nearest: wall end (2, 1)
  EXPECT_FALSE(obs.inside(Vec2(1.9, 0)));                          // walls have no inside
  EXPECT_TRUE(obs.inside(Vec2(-3.2, 0.2)));
  EXPECT_TRUE(obs.inside(Vec2(0.5, 4.5)));
  EXPECT_FALSE(obs.inside(Vec2(1.5, 4.5)));  // the notch of the L
  EXPECT_EQ(obs.distance_m(Vec2(0.5, 4.5)), 0.0);
  EXPECT_NEAR(obs.distance_m(Vec2(1.5, 4.5)), 0.5, 1e-12);
  EXPECT_EQ(obs.obstacle_count(), 3);
  EXPECT_EQ(obs.segment_count(), 1u + 6u);
}

// Tests that with the grid index, ray casts and contacts equal the linear scan exactly.
RC_GTEST_PROP(Geometry, IndexGivesSameResultsAsLinearScan, ()) {
  sim::Obstacles plain;
  auto coord = [] { return *rc::gen::inRange(-10000, 10000) / 1000.0; };
  const int n_walls = *rc::gen::inRange(1, 6);
  for (int w = 0; w < n_walls; ++w) {
    std::vector<Vec2> pts;
    const int n = *rc::gen::inRange(2, 6);
    for (int k = 0; k < n; ++k) pts.emplace_back(coord(), coord());
    plain.add_wall(pts, *rc::gen::arbitrary<bool>());
  }
  const int n_circles = *rc::gen::inRange(0, 5);
  for (int k = 0; k < n_circles; ++k) plain.add_circle(Vec2(coord(), coord()), *rc::gen::inRange(0, 2000) / 1000.0);
  const Vec2 pc(coord(), coord());
  plain.add_polygon({pc, pc + Vec2(1.5, 0.2), pc + Vec2(0.7, 1.9)});
  sim::Obstacles indexed = plain;
  indexed.build_index(*rc::gen::inRange(0, 3000) / 1000.0);  // 0 = automatic
  RC_ASSERT(indexed.indexed());
  for (int q = 0; q < 8; ++q) {
    const Vec2 o(coord() * 1.3, coord() * 1.3);
    const double yaw = *rc::gen::inRange(0, 6283) / 1000.0;
    const double range = *rc::gen::inRange(1, 30000) / 1000.0;
    const sim::RayHit a = plain.ray_cast(o, yaw, range), b = indexed.ray_cast(o, yaw, range);
    RC_ASSERT(a.hit == b.hit);
    RC_ASSERT(a.distance_m == b.distance_m);
    const sim::OrientedRect rect{Vec2(coord(), coord()), yaw, *rc::gen::inRange(0, 3000) / 1000.0,
                                 *rc::gen::inRange(0, 3000) / 1000.0};
    std::vector<sim::Contact> ca, cb;
    plain.contacts(rect, ca);
    indexed.contacts(rect, cb);
    RC_ASSERT(ca.size() == cb.size());
    RC_ASSERT(plain.penetration(rect).depth_m == indexed.penetration(rect).depth_m);
    const sim::Circle circ{rect.center_W, rect.width_m};
    plain.contacts(circ, ca);
    indexed.contacts(circ, cb);
    RC_ASSERT(ca.size() == cb.size());
    RC_ASSERT(plain.penetration(circ).depth_m == indexed.penetration(circ).depth_m);
  }
  // Adding after indexing invalidates the index (and results stay correct).
  indexed.add_circle(Vec2(50, 50), 1.0);
  RC_ASSERT(!indexed.indexed());
  RC_ASSERT(indexed.ray_cast(Vec2(40, 50), 0.0, 20.0).distance_m == 9.0);
}

// Tests that closest point, even–odd inside test and signed area match hand values.
TEST(Geometry, FreeHelpers) {
  EXPECT_EQ(sim::closest_point_on_segment(Vec2(5, 5), Vec2(0, 0), Vec2(0, 0)), Vec2(0, 0));
  EXPECT_NEAR((sim::closest_point_on_segment(Vec2(1, 3), Vec2(0, 0), Vec2(4, 0)) - Vec2(1, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((sim::closest_point_on_segment(Vec2(-1, 3), Vec2(0, 0), Vec2(4, 0)) - Vec2(0, 0)).norm(), 0, 1e-15);
  const std::vector<Vec2> sq{Vec2(0, 0), Vec2(2, 0), Vec2(2, 2), Vec2(0, 2)};
  EXPECT_DOUBLE_EQ(sim::polygon_signed_area(sq), 4.0);
  EXPECT_DOUBLE_EQ(sim::polygon_signed_area({sq.rbegin(), sq.rend()}), -4.0);
  EXPECT_TRUE(sim::point_in_polygon(Vec2(1, 1), sq));
  EXPECT_FALSE(sim::point_in_polygon(Vec2(3, 1), sq));
  EXPECT_FALSE(sim::point_in_polygon(Vec2(1, 1), {Vec2(0, 0), Vec2(1, 1)}));
}

}  // namespace

namespace {

// Tests the obstacles' bounding box over walls, polygons and circles, and that an empty scene has none.
TEST(Geometry, BoundsCoverEveryObstacle) {
  sim::Obstacles o;
  sim::Vec2 lo, hi;
  EXPECT_FALSE(o.bounds(&lo, &hi));
  o.add_wall({sim::Vec2(0, 0), sim::Vec2(4, 1)});
  o.add_polygon({sim::Vec2(-2, 3), sim::Vec2(-1, 3), sim::Vec2(-1.5, 5)});
  o.add_circle(sim::Vec2(6, -1), 0.5);
  ASSERT_TRUE(o.bounds(&lo, &hi));
  EXPECT_DOUBLE_EQ(lo.x(), -2.0);
  EXPECT_DOUBLE_EQ(lo.y(), -1.5);
  EXPECT_DOUBLE_EQ(hi.x(), 6.5);
  EXPECT_DOUBLE_EQ(hi.y(), 5.0);
}

}  // namespace
