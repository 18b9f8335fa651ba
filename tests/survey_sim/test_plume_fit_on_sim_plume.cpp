// The plume fit (survey/plume_fit.h) against the simulator's planar plume (sim/world/fields.h): readings taken along
// a drift that passes beside a source in a draught. The symmetric bump (survey/field_fit.h) is centred
// downwind; the plume fit places the source and says which way the draught blows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "sim/world/fields.h"
#include "survey/field_fit.h"
#include "survey/plume_fit.h"

namespace {

struct Case {
  double wind_x_mps, wind_y_mps;
  double path_offset_m;  // the drift's centre line passes this far from the source (y)
};

// A 1.6 m wide drift along x from x = −6 to 6 m, driven there and back along two lanes, a reading every 0.1 m,
// CO in ppm with 1 ppm noise, the source at the origin, the draught 2 cm/s.
std::vector<survey::FieldSample> readings(const Case& c, unsigned seed) {
  sim::GasPlume plume;
  plume.gas = sim::Gas::kCarbonMonoxide;
  plume.position_W_m = Eigen::Vector3d(0, 0, 0.5);
  plume.emission_m3_s = 2e-5;
  plume.diffusivity_m2_s = 0.04;
  plume.planar = true;
  plume.mixing_height_m = 3.0;
  plume.wind_W_mps = Eigen::Vector2d(c.wind_x_mps, c.wind_y_mps);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<survey::FieldSample> out;
  for (double lane : {-0.4, 0.4})
    for (double x = -6.0; x <= 6.0; x += 0.1) {
      const double y = c.path_offset_m + lane;
      const double ppm = 1e6 * sim::plume_fraction(plume, Eigen::Vector3d(x, y, 0.2));
      out.push_back(survey::FieldSample{x, y, ppm + noise(rng)});
    }
  return out;
}

// Tests the fit with the draught along the drift (both ways) and across it, the drift beside the source or
// over it: the source within 0.3 m, the drift vector pointing downwind, and the symmetric bump farther off
// whenever the draught blows along the drift.
TEST(PlumeFitOnTheSimulatedPlume, PlacesTheSourceThatTheSymmetricFitPutsDownwind) {
  const Case cases[] = {{0.02, 0, 0.6}, {-0.02, 0, 0.6}, {0.02, 0, 0.0}, {0, 0.02, -0.9}, {0.01, 0, 0.3}};
  int seed = 1;
  for (const Case& c : cases) {
    const std::vector<survey::FieldSample> d = readings(c, unsigned(seed++));
    // The guess: the highest reading, as the kernel map's extremum would give.
    const survey::FieldSample* top = &d[0];
    for (const auto& q : d)
      if (q.value > top->value) top = &q;
    survey::PlumeFitParams pp;
    pp.radius_m = 4.0;
    const survey::PlumeFit f = survey::fit_plume_source(d, top->x_m, top->y_m, pp);
    ASSERT_TRUE(f.ok) << "wind " << c.wind_x_mps << ", " << c.wind_y_mps;
    EXPECT_LT(std::hypot(f.x_m, f.y_m), 0.3) << "at (" << f.x_m << ", " << f.y_m << ") wind " << c.wind_x_mps << ", " << c.wind_y_mps;
    const double along = f.drift_x_per_m * c.wind_x_mps + f.drift_y_per_m * c.wind_y_mps;
    EXPECT_GT(along, 0.0) << "the drift vector points downwind";
    EXPECT_GT(f.uncertainty_m, 0.0);
    EXPECT_LT(f.uncertainty_m, 0.5);
    survey::FieldFitParams gp;
    gp.radius_m = 4.0;
    const survey::FieldFit g = survey::fit_field_source(d, top->x_m, top->y_m, gp);
    std::printf("wind (%.2f, %.2f) m/s, drift %.1f m off: plume fit %.2f m off, drift (%.2f, %.2f) /m; symmetric bump %s %.2f m off\n",
                c.wind_x_mps, c.wind_y_mps, c.path_offset_m, std::hypot(f.x_m, f.y_m), f.drift_x_per_m, f.drift_y_per_m,
                g.ok ? "" : "(rejected)", std::hypot(g.x_m, g.y_m));
    if (c.wind_x_mps != 0.0) {
      if (g.ok) {
        EXPECT_GT(std::hypot(g.x_m, g.y_m), std::hypot(f.x_m, f.y_m)) << "wind " << c.wind_x_mps;
        EXPECT_GT(g.x_m * c.wind_x_mps, 0.0) << "the symmetric bump lies downwind";
      }
    }
  }
}

// Tests that readings with no plume in them (noise about a background) give no accepted source.
TEST(PlumeFitOnTheSimulatedPlume, NoiseAloneIsNotASource) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  int accepted = 0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<survey::FieldSample> d;
    for (double x = -6.0; x <= 6.0; x += 0.1) d.push_back(survey::FieldSample{x, 0.3, 5.0 + noise(rng)});
    const survey::PlumeFit f = survey::fit_plume_source(d, 0.0, 0.3, survey::PlumeFitParams{});
    accepted += f.ok;
  }
  EXPECT_LE(accepted, 1);
}

// Tests the rejections: too few readings, and readings that do not reach the guess.
TEST(PlumeFitOnTheSimulatedPlume, TooFewReadingsAreNoFit) {
  std::vector<survey::FieldSample> d;
  for (int i = 0; i < 5; ++i) d.push_back(survey::FieldSample{0.1 * i, 0, 10.0 + i});
  EXPECT_FALSE(survey::fit_plume_source(d, 0, 0, survey::PlumeFitParams{}).ok);
  EXPECT_FALSE(survey::fit_plume_source(readings(Case{0.02, 0, 0.6}, 3), 40.0, 40.0, survey::PlumeFitParams{}).ok);
}

}  // namespace
