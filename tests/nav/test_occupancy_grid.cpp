// Tests of nav/occupancy_grid: the cone inverse sensor model of the VL53L0X, status handling, clamping.
#include "nav/occupancy_grid.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>

namespace {

constexpr double kPi = 3.14159265358979323846;

// 4 m × 4 m at 0.05 m, centred on the world origin.
nav::OccupancyGrid make_grid() { return nav::OccupancyGrid(nav::grid_from_bounds(-2, -2, 2, 2, 0.05)); }

double log_odds_at(const nav::OccupancyGrid& g, double x, double y) {
  const nav::CellXY c = g.geometry().cell_at(x, y);
  return g.log_odds(c.cx, c.cy);
}

nav::RangeBeam beam(double range_m, uint8_t status, double yaw = 0.0, double x = 0.0, double y = 0.0) {
  return nav::RangeBeam{x, y, yaw, range_m, status};
}

// Tests that the default cells are 0.05 m and an unobserved cell has log-odds 0 (p = 0.5, unknown).
TEST(OccupancyGrid, StartsUnknownAtDefaultResolution) {
  const nav::OccupancyGrid g = make_grid();
  EXPECT_DOUBLE_EQ(g.geometry().resolution_m, 0.05);
  EXPECT_EQ(g.geometry().width_cells, 80);
  EXPECT_EQ(g.log_odds(40, 40), 0.0);
  EXPECT_DOUBLE_EQ(g.probability(40, 40), 0.5);
  EXPECT_EQ(g.state(40, 40), nav::CellState::kUnknown);
}

// Tests that one hit on the axis makes the axis cell at the range occupied (full log_odds_hit) and the
// cells before it free evidence (log_odds_free weighted by ~1 on the axis).
TEST(OccupancyGrid, HitOnTheAxisMarksTheRangeCellOccupiedAndTheBeamFree) {
  nav::OccupancyGrid g = make_grid();
  const nav::ConeBeamModel m;
  EXPECT_EQ(g.update(beam(1.01, 0), m), nav::BeamKind::kHit);
  EXPECT_FLOAT_EQ(log_odds_at(g, 1.01, 0.01), 0.85f);
  const nav::CellXY hit = g.geometry().cell_at(1.01, 0.01);
  EXPECT_EQ(g.state(hit.cx, hit.cy), nav::CellState::kOccupied);
  // Cell centre (0.525, 0.025): φ = atan(0.025/0.525) = 0.0476 rad; σ = 0.5 · 12.5° = 0.1091 rad;
  // w = exp(−0.0476² / (2 · 0.1091²)) = 0.909; −0.4 · 0.909 = −0.364.
  EXPECT_NEAR(log_odds_at(g, 0.51, 0.01), -0.4 * std::exp(-std::pow(std::atan(0.025 / 0.525), 2) /
                                                          (2 * std::pow(0.5 * 12.5 * kPi / 180, 2))), 1e-6);
  // Behind the sensor and beyond the hit band: untouched.
  EXPECT_EQ(log_odds_at(g, -0.5, 0.01), 0.0);
  EXPECT_EQ(log_odds_at(g, 1.2, 0.01), 0.0);
}

// Tests that the hit is spread over the arc across the cone, weighted: a cell near the edge of the 25°
// cone gets hit evidence but stays below the occupied threshold after one reading; a cell just outside
// the cone gets nothing. (A thin-ray model leaves the edge cell at 0; an unweighted arc makes it occupied.)
TEST(OccupancyGrid, HitArcIsWeightedAcrossTheCone) {
  nav::OccupancyGrid g = make_grid();
  const nav::ConeBeamModel m;
  g.update(beam(1.0, 0), m);
  // Cell centre (0.975, 0.175): r = 0.9906 (inside the band 1 ± 0.0375), φ = atan(0.175/0.975) = 0.1776
  // rad (10.2°, inside the 12.5° half angle).
  const double phi = std::atan(0.175 / 0.975);
  const double expected = 0.85 * nav::cone_weight(m, phi);
  EXPECT_NEAR(log_odds_at(g, 0.96, 0.16), expected, 1e-6);
  EXPECT_GT(expected, 0.05);
  const nav::CellXY edge = g.geometry().cell_at(0.96, 0.16);
  EXPECT_EQ(g.state(edge.cx, edge.cy), nav::CellState::kUnknown);
  // Cell centre (0.975, 0.225): φ = 13.0°, outside the cone.
  EXPECT_EQ(log_odds_at(g, 0.96, 0.21), 0.0);
  // Mirror side, same weight.
  EXPECT_NEAR(log_odds_at(g, 0.96, -0.16), expected, 1e-6);
}

// Tests that the cone turns with the sensor's yaw: a beam along +y marks the cell at (0, r).
TEST(OccupancyGrid, ConeFollowsTheSensorPose) {
  nav::OccupancyGrid g = make_grid();
  g.update(beam(0.81, 0, kPi / 2, 0.31, -0.4), nav::ConeBeamModel{});
  EXPECT_FLOAT_EQ(log_odds_at(g, 0.31, 0.41), 0.85f);
  EXPECT_LT(log_odds_at(g, 0.31, 0.0), 0.0);
  EXPECT_EQ(log_odds_at(g, 1.1, -0.4), 0.0);
}

// Tests the cone weight: 1 on the axis, exp(−2) at the edge with σ = half angle / 2, 0 outside.
TEST(OccupancyGrid, ConeWeight) {
  const nav::ConeBeamModel m;
  EXPECT_DOUBLE_EQ(nav::cone_weight(m, 0.0), 1.0);
  EXPECT_NEAR(nav::cone_weight(m, 0.5 * m.field_of_view_rad), std::exp(-2.0), 1e-12);
  EXPECT_EQ(nav::cone_weight(m, 0.5 * m.field_of_view_rad + 1e-6), 0.0);
  EXPECT_EQ(nav::cone_weight(m, std::nan("")), 0.0);
}

// Tests that status 4 (no return) frees up to no_return_free_fraction · max range (0.5 · 2 m) and marks
// nothing occupied or beyond.
TEST(OccupancyGrid, NoReturnFreesAConservativeFractionOfTheRange) {
  nav::OccupancyGrid g = make_grid();
  EXPECT_EQ(g.update(beam(8.191, 4), nav::ConeBeamModel{}), nav::BeamKind::kNoReturn);
  EXPECT_LT(log_odds_at(g, 0.51, 0.01), 0.0);
  EXPECT_LT(log_odds_at(g, 0.91, 0.01), 0.0);
  EXPECT_EQ(log_odds_at(g, 1.11, 0.01), 0.0);
  EXPECT_EQ(log_odds_at(g, 1.91, 0.01), 0.0);
  for (float l : g.log_odds_data()) EXPECT_LE(l, 0.0f);
}

// Tests that a no-return never lowers an occupied cell (a wall seen at a glancing angle returns nothing),
// while it still frees unknown cells and a hit's free evidence still clears an occupied one.
TEST(OccupancyGrid, NoReturnDoesNotEraseAnOccupiedCell) {
  nav::OccupancyGrid g = make_grid();
  for (int i = 0; i < 3; ++i) g.update(beam(0.81, 0), nav::ConeBeamModel{});
  const double before = log_odds_at(g, 0.81, 0.01);
  ASSERT_GT(before, 1.0);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(g.update(beam(8.191, 4), nav::ConeBeamModel{}), nav::BeamKind::kNoReturn);
  EXPECT_EQ(log_odds_at(g, 0.81, 0.01), before);
  EXPECT_LT(log_odds_at(g, 0.51, 0.01), -1.0);
  for (int i = 0; i < 10; ++i) g.update(beam(1.5, 0), nav::ConeBeamModel{});
  EXPECT_LT(log_odds_at(g, 0.81, 0.01), 0.0) << "a surface seen beyond it clears it";
}

// Tests that a no-return frees only the cone's core (|φ| ≤ no_return_core_fraction · 12.5° = 5°): a cell 10°
// off the axis at 0.8 m stays unknown after a no-return, while a hit at 1.5 m (a surface seen: nothing nearer
// anywhere in the cone) frees it. A glancing wall at the cone's edge need not return anything: freeing the
// whole sector cleared a thin wall's face on pillar_maze seed 10, and the rover crept into it.
TEST(OccupancyGrid, NoReturnFreesOnlyTheConesCore) {
  const double r = 0.8, off = 10.0 * kPi / 180.0;
  const double x = r * std::cos(off), y = r * std::sin(off);
  nav::OccupancyGrid g = make_grid();
  EXPECT_EQ(g.update(beam(8.191, 4), nav::ConeBeamModel{}), nav::BeamKind::kNoReturn);
  EXPECT_LT(log_odds_at(g, 0.8, 0.0), 0.0) << "the axis";
  EXPECT_LT(log_odds_at(g, 0.8, 0.8 * std::tan(3.0 * kPi / 180.0)), 0.0) << "3 deg off (the cell centre 1.8 deg): the core";
  EXPECT_EQ(log_odds_at(g, x, y), 0.0) << "10 deg off: outside the core";
  nav::ConeBeamModel whole;
  whole.no_return_core_fraction = 1.0;
  nav::OccupancyGrid w = make_grid();
  w.update(beam(8.191, 4), whole);
  EXPECT_LT(log_odds_at(w, x, y), 0.0) << "the whole sector when asked";
  nav::OccupancyGrid h = make_grid();
  EXPECT_EQ(h.update(beam(1.5, 0), nav::ConeBeamModel{}), nav::BeamKind::kHit);
  EXPECT_LT(log_odds_at(h, x, y), 0.0) << "a hit frees its whole cone";
  whole.no_return_core_fraction = 1.5;
  EXPECT_THROW(nav::validate(whole), std::invalid_argument);
}

// Tests that a "valid" range at the scanner's maximum (clamped) is evidence of nothing within range, not
// of a surface at the maximum.
TEST(OccupancyGrid, ValidRangeAtMaximumIsNoReturn) {
  nav::OccupancyGrid g = make_grid();
  EXPECT_EQ(g.update(beam(2.0, 0), nav::ConeBeamModel{}), nav::BeamKind::kNoReturn);
  for (float l : g.log_odds_data()) EXPECT_LE(l, 0.0f);
  EXPECT_EQ(log_odds_at(g, 1.91, 0.01), 0.0);
}

// Tests that a min-range fail (status 3) is a hit at the reported (minimum) range: something is close.
TEST(OccupancyGrid, MinRangeFailIsAHit) {
  nav::OccupancyGrid g = make_grid();
  EXPECT_EQ(g.update(beam(0.03, 3), nav::ConeBeamModel{}), nav::BeamKind::kHit);
  EXPECT_FLOAT_EQ(log_odds_at(g, 0.03, 0.0), 0.85f);
}

// Tests that timeouts (15), sigma/signal/hardware fails, NaN and negative ranges and NaN poses mark nothing.
TEST(OccupancyGrid, InvalidReadingsMarkNothing) {
  nav::OccupancyGrid g = make_grid();
  const nav::ConeBeamModel m;
  for (uint8_t status : {1, 2, 5, 15}) EXPECT_EQ(g.update(beam(1.0, status), m), nav::BeamKind::kIgnored);
  EXPECT_EQ(g.update(beam(std::nan(""), 0), m), nav::BeamKind::kIgnored);
  EXPECT_EQ(g.update(beam(-1.0, 0), m), nav::BeamKind::kIgnored);
  EXPECT_EQ(g.update(beam(1.0, 0, std::nan("")), m), nav::BeamKind::kIgnored);
  EXPECT_EQ(g.update(beam(1.0, 0, 0, std::nan("")), m), nav::BeamKind::kIgnored);
  EXPECT_EQ(g.update(beam(1.0, 4, 0, 0, INFINITY), m), nav::BeamKind::kIgnored);
  for (float l : g.log_odds_data()) EXPECT_EQ(l, 0.0f);
}

// Tests that repeated evidence is clamped to [log_odds_min, log_odds_max].
TEST(OccupancyGrid, LogOddsAreClamped) {
  nav::OccupancyGrid g = make_grid();
  const nav::ConeBeamModel m;
  for (int i = 0; i < 100; ++i) g.update(beam(1.01, 0), m);
  EXPECT_FLOAT_EQ(log_odds_at(g, 1.01, 0.01), 3.5f);
  EXPECT_FLOAT_EQ(log_odds_at(g, 0.51, 0.01), -2.0f);
  const nav::CellXY c = g.geometry().cell_at(0.51, 0.01);
  EXPECT_EQ(g.state(c.cx, c.cy), nav::CellState::kFree);
  // A clamped cell changes its mind after a bounded number of readings: ten free readings (−0.364 each
  // at that cell) undo 3.5.
  nav::OccupancyGrid h = make_grid();
  for (int i = 0; i < 100; ++i) h.update(beam(0.51, 0), m);
  for (int i = 0; i < 12; ++i) h.update(beam(1.01, 0), m);
  EXPECT_LT(log_odds_at(h, 0.51, 0.01), 0.0);
}

// Tests that a beam partly outside the grid updates the cells inside and nothing else (no crash), and
// a sensor outside the grid looking in still marks the hit.
TEST(OccupancyGrid, BeamsAreClippedToTheGrid) {
  nav::OccupancyGrid g = make_grid();
  const nav::ConeBeamModel m;
  g.update(beam(1.5, 0, 0, 1.0, 1.9), m);
  EXPECT_LT(log_odds_at(g, 1.51, 1.91), 0.0);
  g.update(beam(1.01, 0, 0, -2.5, 0.0), m);
  EXPECT_FLOAT_EQ(log_odds_at(g, -1.49, 0.01), 0.85f);
}

// Tests that out-of-range parameters are refused with the field's name.
TEST(OccupancyGrid, ParametersAreValidated) {
  nav::OccupancyParams p;
  p.log_odds_max = std::nan("");
  EXPECT_THROW(nav::OccupancyGrid(nav::grid_from_bounds(0, 0, 1, 1), p), std::invalid_argument);
  nav::ConeBeamModel m;
  m.field_of_view_rad = 0;
  try {
    nav::validate(m);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("field_of_view_rad"), std::string::npos);
  }
  m = nav::ConeBeamModel{};
  m.no_return_free_fraction = 1.5;
  EXPECT_THROW(nav::validate(m), std::invalid_argument);
  EXPECT_THROW(nav::grid_from_bounds(0, 0, 0, 1), std::invalid_argument);
  EXPECT_THROW(nav::grid_from_bounds(0, 0, 1, 1, 0.0), std::invalid_argument);
  EXPECT_THROW(nav::make_grid(0, 0, 0.05, 0, 10), std::invalid_argument);
}

// Tests (property) that the log-odds stay finite and within their bounds whatever readings arrive.
RC_GTEST_PROP(OccupancyGridProperty, LogOddsStayBounded, ()) {
  nav::OccupancyGrid g(nav::grid_from_bounds(-1, -1, 1, 1, 0.05));
  const nav::ConeBeamModel m;
  const int n = *rc::gen::inRange(1, 60);
  for (int i = 0; i < n; ++i) {
    const double x = *rc::gen::inRange(-1500, 1500) * 1e-3, y = *rc::gen::inRange(-1500, 1500) * 1e-3;
    const double yaw = *rc::gen::inRange(-4000, 4000) * 1e-3;
    const double r = *rc::gen::inRange(-100, 3000) * 1e-3;
    const uint8_t status = uint8_t(*rc::gen::element(0, 0, 0, 3, 4, 4, 1, 15));
    g.update(nav::RangeBeam{x, y, yaw, r, status}, m);
  }
  for (float l : g.log_odds_data()) {
    RC_ASSERT(std::isfinite(l));
    RC_ASSERT(l >= -2.0f);
    RC_ASSERT(l <= 3.5f);
  }
}

}  // namespace
