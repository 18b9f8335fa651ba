// Tests of sim/terrain: bilinear height and exact patch normal, PGM heightmaps, analytic shapes, friction
// painting, clamping at the edge and slope reports — all against hand calculations.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/world/terrain.h"

namespace {

const std::string kData = std::string(GEOROVER_SOURCE_DIR) + "/tests/data/";
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

// A grid whose nodes lie on the plane z = z0 + gx·x + gy·y.
sim::Terrain plane_terrain(const sim::GridSpec& g, double z0, double gx, double gy) {
  std::vector<double> h;
  for (int i = 0; i < g.rows; ++i)
    for (int j = 0; j < g.cols; ++j)
      h.push_back(z0 + gx * (g.origin_x_m + j * g.cell_m) + gy * (g.origin_y_m + i * g.cell_m));
  return sim::Terrain(g, h);
}

sim::GridSpec grid(double ox, double oy, double cell, int rows, int cols) {
  sim::GridSpec g;
  g.origin_x_m = ox;
  g.origin_y_m = oy;
  g.cell_m = cell;
  g.rows = rows;
  g.cols = cols;
  return g;
}

// Tests that a tilted plane is reproduced exactly: bilinear height and the normal (−gx, −gy, 1)/‖·‖.
TEST(Terrain, TiltedPlaneHeightAndNormalAreExact) {
  const double gx = 0.3, gy = -0.7;
  const sim::Terrain t = plane_terrain(grid(-2.0, 1.0, 0.25, 9, 13), 0.5, gx, gy);
  const Eigen::Vector3d n_expected = Eigen::Vector3d(-gx, -gy, 1.0) / std::sqrt(gx * gx + gy * gy + 1.0);
  for (double x : {-2.0, -1.9, -0.13, 0.0, 0.99, 1.0}) {
    for (double y : {1.0, 1.01, 2.3, 3.0}) {
      const sim::GroundContact c = t.at(x, y);
      EXPECT_NEAR(c.height_m, 0.5 + gx * x + gy * y, 1e-12) << x << "," << y;
      EXPECT_NEAR((c.normal_W - n_expected).norm(), 0.0, 1e-14);
      EXPECT_NEAR(c.normal_W.norm(), 1.0, 1e-15);
      EXPECT_NEAR(t.slope_deg(x, y), std::atan(std::hypot(gx, gy)) * kDeg, 1e-10);
    }
  }
}

// Tests that a plane is exact at arbitrary points and that outside the grid the nearest edge point answers.
RC_GTEST_PROP(Terrain, PlaneExactEverywhereAndClampedOutside, ()) {
  const double gx = *rc::gen::inRange(-2000, 2000) / 1000.0;
  const double gy = *rc::gen::inRange(-2000, 2000) / 1000.0;
  const sim::Terrain t = plane_terrain(grid(1.0, -3.0, 0.2, 6, 8), 0.1, gx, gy);
  const double x = *rc::gen::inRange(-3000, 6000) / 1000.0;
  const double y = *rc::gen::inRange(-6000, 1000) / 1000.0;
  const double xc = std::clamp(x, 1.0, 1.0 + 7 * 0.2), yc = std::clamp(y, -3.0, -3.0 + 5 * 0.2);
  const sim::GroundContact c = t.at(x, y);
  RC_ASSERT(std::abs(c.height_m - (0.1 + gx * xc + gy * yc)) < 1e-12);
  const Eigen::Vector3d n = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
  RC_ASSERT((c.normal_W - n).norm() < 1e-13);
}

// Tests that height, patch gradient and max slope of one non-planar cell match hand values.
TEST(Terrain, BilinearCellMatchesHandCalculation) {
  // Nodes: z00 = 0 at (0, 0), z10 = 1 at (0.5, 0), z01 = 2 at (0, 0.5), z11 = 5 at (0.5, 0.5).
  const sim::Terrain t(grid(0, 0, 0.5, 2, 2), {0.0, 1.0, 2.0, 5.0});
  // (u, v) = (0.25, 0.5): 0 + 1·0.25·0.5 + 2·0.75·0.5 + 5·0.25·0.5 = 1.5.
  EXPECT_NEAR(t.height_m(0.125, 0.25), 1.5, 1e-15);
  // ∂z/∂x = ((1−0)(1−v) + (5−2)v)/h = 2/0.5 = 4; ∂z/∂y = ((2−0)(1−u) + (5−1)u)/h = 2.5/0.5 = 5.
  const Eigen::Vector2d g = t.gradient(0.125, 0.25);
  EXPECT_NEAR(g.x(), 4.0, 1e-14);
  EXPECT_NEAR(g.y(), 5.0, 1e-14);
  const Eigen::Vector3d n_expected = Eigen::Vector3d(-4, -5, 1) / std::sqrt(42.0);
  EXPECT_NEAR((t.at(0.125, 0.25).normal_W - n_expected).norm(), 0.0, 1e-15);
  EXPECT_NEAR((t.normal_W(0.125, 0.25) - n_expected).norm(), 0.0, 1e-15);
  // Nodes are reproduced.
  EXPECT_DOUBLE_EQ(t.height_m(0.5, 0.5), 5.0);
  EXPECT_DOUBLE_EQ(t.height_m(0.5, 0.0), 1.0);
  // Steepest point of the cell is the corner (1, 1): ∇z = (3, 4)/0.5 = (6, 8), |∇z| = 10.
  EXPECT_NEAR(t.max_slope_deg(), std::atan(10.0) * kDeg, 1e-10);
  // Over the left half only (u ≤ 0.5): corners (0.5, 1): ∇z = (6, (2·0.5 + 4·0.5)/0.5) = (6, 6).
  EXPECT_NEAR(t.max_slope_deg(0.0, 0.0, 0.25, 0.5), std::atan(std::sqrt(72.0)) * kDeg, 1e-10);
}

// Tests that the analytic normal agrees with central differences of the height inside cells.
TEST(Terrain, NormalMatchesFiniteDifferences) {
  std::vector<sim::TerrainShape> shapes{sim::GaussianHillShape{1.0, 1.0, 0.8, 0.6, 0.9, 0.4}};
  const sim::Terrain t = sim::Terrain::from_shapes(grid(0, 0, 0.1, 21, 21), shapes);
  const double e = 1e-6;
  for (double x : {0.33, 0.71, 1.27, 1.52}) {
    for (double y : {0.44, 0.96, 1.63}) {
      const double gx = (t.height_m(x + e, y) - t.height_m(x - e, y)) / (2 * e);
      const double gy = (t.height_m(x, y + e) - t.height_m(x, y - e)) / (2 * e);
      const Eigen::Vector3d n = Eigen::Vector3d(-gx, -gy, 1).normalized();
      EXPECT_NEAR((t.at(x, y).normal_W - n).norm(), 0.0, 1e-7) << x << "," << y;
    }
  }
}

// Tests that an 8-bit ASCII heightmap maps grey levels linearly, north up, with origin and cell size.
TEST(Terrain, FromPgmMapsGreyToHeightNorthUp) {
  // Grey 20 + 10·j + 30·i (i from the bottom) with range 0..2.55 m: h = 0.2 + 0.1·j + 0.3·i.
  const sim::Terrain t = sim::Terrain::from_pgm(kData + "tilted_plane_p2_8bit.pgm", 1.0, -2.0, 0.5, 0.0, 2.55);
  EXPECT_EQ(t.grid().rows, 3);
  EXPECT_EQ(t.grid().cols, 4);
  EXPECT_NEAR(t.node_height_m(0, 0), 0.2, 1e-12);  // bottom-left = last image row, first column
  EXPECT_NEAR(t.node_height_m(2, 0), 0.8, 1e-12);  // top-left = first image row
  EXPECT_NEAR(t.node_height_m(2, 3), 1.1, 1e-12);
  // In world coordinates: h = 0.2 + 0.2·(x − 1) + 0.6·(y + 2).
  EXPECT_NEAR(t.height_m(1.7, -1.4), 0.2 + 0.2 * 0.7 + 0.6 * 0.6, 1e-12);
  const Eigen::Vector3d n = Eigen::Vector3d(-0.2, -0.6, 1).normalized();
  EXPECT_NEAR((t.at(2.2, -1.1).normal_W - n).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.max_x_m(), 2.5);
  EXPECT_DOUBLE_EQ(t.max_y_m(), -1.0);
}

// Tests that 8-bit binary and 16-bit binary heightmaps of the same plane give the same terrain.
TEST(Terrain, FromPgmSixteenBitMatchesEightBit) {
  const sim::Terrain a = sim::Terrain::from_pgm(kData + "tilted_plane_p5_8bit.pgm", 0, 0, 0.5, 0.0, 2.55);
  const sim::Terrain b = sim::Terrain::from_pgm(kData + "tilted_plane_p5_16bit.pgm", 0, 0, 0.5, 0.0, 2.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(a.node_height_m(i, j), 0.2 + 0.1 * j + 0.3 * i, 1e-12);
      EXPECT_NEAR(b.node_height_m(i, j), 0.2 + 0.1 * j + 0.3 * i, 1e-12);
    }
  // An offset height range: h = −5 + 10·g/maxval.
  const sim::Terrain c = sim::Terrain::from_pgm(kData + "tilted_plane_p5_16bit.pgm", 0, 0, 0.5, -5.0, 5.0);
  EXPECT_NEAR(c.node_height_m(0, 0), -5.0 + 10.0 * 200.0 / 2000.0, 1e-12);
}

// Tests that bad heightmap files and parameters give clear errors.
TEST(Terrain, FromPgmErrors) {
  const std::string missing = kData + "no_such_map.pgm";
  try {
    sim::Terrain::from_pgm(missing, 0, 0, 0.1, 0, 1);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), missing + ": cannot open file for reading");
  }
  EXPECT_THROW(sim::Terrain::from_pgm(kData + "truncated_p5.pgm", 0, 0, 0.1, 0, 1), std::runtime_error);
  EXPECT_THROW(sim::Terrain::from_pgm(kData + "tilted_plane_p2_8bit.pgm", 0, 0, 0.1, 1, 0), std::invalid_argument);
  EXPECT_THROW(sim::Terrain::from_pgm(kData + "tilted_plane_p2_8bit.pgm", 0, 0, 0.0, 0, 1), std::invalid_argument);
}

// Tests that invalid grids, heights and surfaces are rejected with the field named.
TEST(Terrain, ConstructorValidates) {
  EXPECT_THROW(sim::Terrain(grid(0, 0, 0.1, 1, 3), {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(sim::Terrain(grid(0, 0, 0.1, 2, 2), {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(sim::Terrain(grid(0, 0, -0.1, 2, 2), {1, 2, 3, 4}), std::invalid_argument);
  EXPECT_THROW(sim::Terrain(grid(0, 0, 0.1, 2, 2), {1, 2, NAN, 4}), std::invalid_argument);
  try {
    sim::Terrain(grid(0, 0, 0.1, 2, 2), {1, 2, 3, 4}, sim::Surface{-0.1, 0.02});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("friction_coeff"), std::string::npos) << e.what();
  }
  try {
    sim::Terrain::from_shapes(grid(0, 0, 0.1, 3, 3), {sim::GaussianHillShape{0, 0, 1, 0.0, 1, 0}});
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hill: sigma_x_m"), std::string::npos) << e.what();
  }
}

// Tests that non-finite query coordinates still give a finite, unit-normal answer (no throw, no NaN).
TEST(Terrain, NonFiniteQueriesAreClamped) {
  const sim::Terrain t = plane_terrain(grid(0, 0, 1, 3, 3), 0, 0.5, 0.25);
  const double inf = std::numeric_limits<double>::infinity();
  for (double x : {std::nan(""), inf, -inf}) {
    const sim::GroundContact c = t.at(x, x);
    EXPECT_TRUE(std::isfinite(c.height_m));
    EXPECT_NEAR(c.normal_W.norm(), 1.0, 1e-12);
  }
  EXPECT_NEAR(t.at(inf, -inf).height_m, 0.5 * 2.0, 1e-12);  // corner (2, 0)
}

// Tests that each analytic shape gives its formula's height at hand-computed points.
TEST(Terrain, AnalyticShapesMatchTheirFormulas) {
  // Plane.
  EXPECT_DOUBLE_EQ(sim::shape_height_m(sim::PlaneShape{1.0, 0.5, -0.25}, 2.0, 4.0), 1.0 + 1.0 - 1.0);
  // Ramp heading +y from (1, 0): 2 m long, 1 m wide, rises 0.4 m, 1 m plateau.
  const sim::RampShape ramp{1.0, 0.0, kPi / 2, 2.0, 1.0, 0.4, 1.0};
  EXPECT_NEAR(sim::shape_height_m(ramp, 1.0, 0.5), 0.1, 1e-12);  // quarter way up
  EXPECT_NEAR(sim::shape_height_m(ramp, 1.4, 1.0), 0.2, 1e-12);  // half way, inside the band
  EXPECT_NEAR(sim::shape_height_m(ramp, 1.0, 2.5), 0.4, 1e-12);  // plateau
  EXPECT_DOUBLE_EQ(sim::shape_height_m(ramp, 1.6, 1.0), 0.0);    // beside the band
  EXPECT_DOUBLE_EQ(sim::shape_height_m(ramp, 1.0, 3.5), 0.0);    // past the plateau
  EXPECT_DOUBLE_EQ(sim::shape_height_m(ramp, 1.0, -0.1), 0.0);   // before the foot
  // Hill rotated 90°: its x axis (σ = 2) is W's y.
  const sim::GaussianHillShape hill{0.0, 0.0, 3.0, 2.0, 1.0, kPi / 2};
  EXPECT_NEAR(sim::shape_height_m(hill, 0.0, 2.0), 3.0 * std::exp(-0.5), 1e-12);
  EXPECT_NEAR(sim::shape_height_m(hill, 1.0, 0.0), 3.0 * std::exp(-0.5), 1e-12);
  EXPECT_NEAR(sim::shape_height_m(hill, 1.0, 2.0), 3.0 * std::exp(-1.0), 1e-12);
  // Ridge from (0, 0) to (4, 0), σ = 0.5: 1 m off the crest, and 1 m past an end.
  const sim::GaussianRidgeShape ridge{0, 0, 4, 0, 2.0, 0.5};
  EXPECT_NEAR(sim::shape_height_m(ridge, 2.0, 1.0), 2.0 * std::exp(-2.0), 1e-12);
  EXPECT_NEAR(sim::shape_height_m(ridge, 5.0, 0.0), 2.0 * std::exp(-2.0), 1e-12);
  // Valley: depth 1.5, half width 2: at d = 1, −1.5·(1 − 1/4).
  const sim::ValleyShape valley{0, 0, 0, 10, 1.5, 2.0};
  EXPECT_NEAR(sim::shape_height_m(valley, 1.0, 5.0), -1.125, 1e-12);
  EXPECT_DOUBLE_EQ(sim::shape_height_m(valley, 2.5, 5.0), 0.0);
  // Shapes add.
  EXPECT_NEAR(sim::shapes_height_m({sim::PlaneShape{1, 0, 0}, valley}, -1.0, 5.0), 1.0 - 1.125, 1e-12);
}

// Tests that a hill's max slope converges (first order in the cell) to atan(A·e^(−1/2)/σ).
TEST(Terrain, MaxSlopeOfHillMatchesAnalytic) {
  const double peak = 2.0, sigma = 1.5;
  const double expected = std::atan(sim::gaussian_hill_max_grade(peak, sigma)) * kDeg;  // 38.96°
  EXPECT_NEAR(sim::gaussian_hill_max_grade(peak, sigma), 2.0 * 0.60653066 / 1.5, 1e-8);
  double previous_error = 1e9;
  for (double cell : {0.08, 0.04, 0.02}) {
    const int n = static_cast<int>(std::lround(10.0 / cell)) + 1;
    const sim::Terrain t =
        sim::Terrain::from_shapes(grid(-5, -5, cell, n, n), {sim::GaussianHillShape{0, 0, peak, sigma, sigma, 0}});
    const double error = std::abs(t.max_slope_deg() - expected);
    EXPECT_LT(error, 8.0 * cell) << "cell " << cell;  // first order: about 6.5°/m · cell here
    EXPECT_LT(error, 0.6 * previous_error) << "cell " << cell;
    previous_error = error;
    if (cell == 0.02) {
      // Near the summit (|r| ≤ 0.2): slope ≤ atan(A·0.2/σ²) (the gradient is A·r/σ²·e^(−r²/2σ²) ≤ A·r/σ²).
      EXPECT_LT(t.max_slope_deg(-0.1, -0.1, 0.1, 0.1), std::atan(peak * 0.2 / (sigma * sigma)) * kDeg);
      // Box corners in any order.
      EXPECT_DOUBLE_EQ(t.max_slope_deg(2, 2, -2, -2), t.max_slope_deg(-2, -2, 2, 2));
    }
  }
}

// Tests that a 20° plane plus a hill flank reaches the summed, tip-over grade g + A·e^(−1/2)/σ.
TEST(Terrain, MountainSlopeScenarioReachesTipOverSlopes) {
  const double g = std::tan(20.0 / kDeg);
  const sim::Terrain t = sim::Terrain::from_shapes(
      grid(0, -5, 0.05, 201, 401), {sim::PlaneShape{0, g, 0}, sim::GaussianHillShape{12, 0, 2.0, 1.5, 1.5, 0}});
  EXPECT_NEAR(t.max_slope_deg(0, -5, 4, 5), 20.0, 1e-3);  // far from the hill: the plane
  // Uphill flank of the hill: grades add along x at (12 − σ, 0): g + A·e^(−1/2)/σ.
  EXPECT_NEAR(t.max_slope_deg(), std::atan(g + sim::gaussian_hill_max_grade(2.0, 1.5)) * kDeg, 0.1);
  EXPECT_GT(t.max_slope_deg(), 45.0);
}

// Tests that rect/polygon patches set exactly the nodes inside them and queries take the nearest node.
TEST(Terrain, FrictionPatches) {
  sim::Terrain t = plane_terrain(grid(0, 0, 1.0, 5, 5), 0, 0, 0);
  const sim::Surface rock{0.8, 0.02}, mud{0.3, 0.15}, wet{0.5, 0.03};
  EXPECT_DOUBLE_EQ(t.at(2, 2).friction_coeff, 0.8);
  // Nodes x ∈ {1, 2}, y ∈ {1, 2, 3}: 6 nodes.
  EXPECT_EQ(t.paint_rect(2.5, 3.0, 0.6, 1.0, mud), 6);
  EXPECT_DOUBLE_EQ(t.at(1.0, 1.0).friction_coeff, 0.3);
  EXPECT_DOUBLE_EQ(t.at(2.4, 3.4).rolling_resistance_coeff, 0.15);  // nearest node (2, 3) is mud
  EXPECT_DOUBLE_EQ(t.at(2.6, 3.4).friction_coeff, 0.8);             // nearest node (3, 3) is rock
  EXPECT_DOUBLE_EQ(t.at(0.4, 2.0).friction_coeff, 0.8);
  // Triangle (1.5, −1), (5.5, −1), (5.5, 3): inside means y ≤ x − 2.5 (and x ≤ 5.5, y ≥ −1): the nodes
  // (x, y) = (3, 0), (4, 0), (4, 1).
  EXPECT_EQ(t.paint_polygon({sim::Vec2(1.5, -1), sim::Vec2(5.5, -1), sim::Vec2(5.5, 3)}, wet), 3);
  EXPECT_DOUBLE_EQ(t.surface_at(4, 1).friction_coeff, 0.5);
  EXPECT_DOUBLE_EQ(t.surface_at(3, 1).friction_coeff, 0.8);
  EXPECT_DOUBLE_EQ(t.node_surface(0, 3).rolling_resistance_coeff, 0.03);
  // Outside the map: the edge node.
  EXPECT_DOUBLE_EQ(t.at(9.0, -3.0).friction_coeff, 0.5);
  t.set_uniform_surface(rock);
  EXPECT_DOUBLE_EQ(t.at(1, 1).friction_coeff, 0.8);
  EXPECT_THROW(t.paint_rect(0, 0, 1, 1, sim::Surface{NAN, 0}), std::invalid_argument);
  EXPECT_THROW(t.paint_polygon({sim::Vec2(0, 0), sim::Vec2(1, 1)}, mud), std::invalid_argument);
}

// Tests that a friction PGM maps grey levels linearly to μ and C_rr, north up, stretched over the grid.
TEST(Terrain, FrictionFromPgm) {
  // Image (rows top to bottom): [0 51; 0 255]. Black μ 0.3 / C_rr 0.15, white μ 0.8 / C_rr 0.02.
  sim::Terrain t = plane_terrain(grid(0, 0, 1.0, 2, 2), 0, 0, 0);
  t.paint_from_pgm(kData + "friction_2x2_p2.pgm", 0.3, 0.8, 0.15, 0.02);
  EXPECT_DOUBLE_EQ(t.node_surface(0, 0).friction_coeff, 0.3);  // bottom-left: black
  EXPECT_DOUBLE_EQ(t.node_surface(0, 1).friction_coeff, 0.8);  // bottom-right: white
  EXPECT_NEAR(t.node_surface(0, 1).rolling_resistance_coeff, 0.02, 1e-15);
  EXPECT_NEAR(t.node_surface(1, 1).friction_coeff, 0.3 + 0.5 * 0.2, 1e-12);  // top-right: grey 51/255 = 0.2
  EXPECT_NEAR(t.node_surface(1, 1).rolling_resistance_coeff, 0.15 - 0.13 * 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(t.node_surface(1, 0).friction_coeff, 0.3);
  // Stretched over a 3×5 grid: node columns 0..4 → image columns round(j/4): 0, 0(0.25), 1(0.5), 1, 1.
  sim::Terrain s = plane_terrain(grid(0, 0, 1.0, 3, 5), 0, 0, 0);
  s.paint_from_pgm(kData + "friction_2x2_p2.pgm", 0.3, 0.8, 0.15, 0.02);
  EXPECT_DOUBLE_EQ(s.node_surface(0, 1).friction_coeff, 0.3);
  EXPECT_DOUBLE_EQ(s.node_surface(0, 3).friction_coeff, 0.8);
  EXPECT_THROW(s.paint_from_pgm(kData + "friction_2x2_p2.pgm", -1, 0.8, 0.15, 0.02), std::invalid_argument);
  EXPECT_THROW(s.paint_from_pgm(kData + "truncated_p5.pgm", 0.3, 0.8, 0.15, 0.02), std::runtime_error);
}

// Tests that the terrain answers identically through the Ground interface.
TEST(Terrain, WorksThroughGroundInterface) {
  const sim::Terrain t = plane_terrain(grid(0, 0, 0.5, 4, 4), 1.0, 0.1, 0.2);
  const sim::Ground& g = t;
  const sim::GroundContact a = g.at(0.7, 1.3), b = t.at(0.7, 1.3);
  EXPECT_EQ(a.height_m, b.height_m);
  EXPECT_EQ(a.normal_W, b.normal_W);
  EXPECT_EQ(a.friction_coeff, 0.8);
  EXPECT_EQ(a.rolling_resistance_coeff, 0.02);
  EXPECT_DOUBLE_EQ(t.min_height_m(), 1.0);
  EXPECT_NEAR(t.max_height_m(), 1.0 + 0.1 * 1.5 + 0.2 * 1.5, 1e-12);
}

}  // namespace
