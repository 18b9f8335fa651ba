#include "survey/field_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>


namespace {

// Readings of a Gaussian bump (centre cx, cy; amplitude a over background b; width s) with noise, along a
// straight path y = 0 from x = 0 to 8 and a short return leg at y = 0.6, one every 5 cm.
std::vector<survey::FieldSample> path_readings(double cx, double cy, double a, double b, double s, double noise,
                                               unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> n(0.0, noise);
  std::vector<survey::FieldSample> out;
  auto add = [&](double x, double y) {
    const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
    out.push_back(survey::FieldSample{x, y, b + a * std::exp(-r2 / (2 * s * s)) + n(gen)});
  };
  for (double x = 0; x <= 8.0; x += 0.05) add(x, 0.0);
  for (double x = 8.0; x >= 2.0; x -= 0.05) add(x, 0.6);
  return out;
}

// Tests that a hot spot 1.2 m beside the path is placed at its centre by the fit (within 0.25 m, with a 1σ
// radius that covers the error within 3σ), starting from the hottest reading, which lies on the path.
TEST(FieldFit, PlacesASourceBesideThePathAtItsCentre) {
  const std::vector<survey::FieldSample> d = path_readings(4.0, -1.2, 9.0, 17.0, 1.0, 0.05, 1);
  // The hottest reading is on the path, 1.2 m from the centre: the first guess.
  const survey::FieldSample* hot = &d[0];
  for (const auto& q : d) hot = q.value > hot->value ? &q : hot;
  EXPECT_GT(std::hypot(hot->x_m - 4.0, hot->y_m + 1.2), 1.1);
  survey::FieldFitParams p;
  p.min_amplitude = 3.0;
  const survey::FieldFit f = survey::fit_field_source(d, hot->x_m, hot->y_m, p);
  ASSERT_TRUE(f.ok);
  const double err = std::hypot(f.x_m - 4.0, f.y_m + 1.2);
  EXPECT_LT(err, 0.25);
  EXPECT_LT(err, 3.0 * f.uncertainty_m + 0.02);
  EXPECT_NEAR(f.peak, 26.0, 1.5);
  EXPECT_NEAR(f.width_m, 1.0, 0.2);
}

// Tests a dip (an oxygen pocket) the same way.
TEST(FieldFit, PlacesADipAtItsCentre) {
  const std::vector<survey::FieldSample> d = path_readings(5.0, 0.9, -2.5, 20.9, 1.2, 0.02, 2);
  survey::FieldFitParams p;
  p.sign = -1;
  p.min_amplitude = 0.5;
  const survey::FieldFit f = survey::fit_field_source(d, 5.0, 0.3, p);
  ASSERT_TRUE(f.ok);
  EXPECT_LT(std::hypot(f.x_m - 5.0, f.y_m - 0.9), 0.2);
  EXPECT_NEAR(f.peak, 18.4, 0.3);
}

// Tests that a flat noisy field and a bump whose centre the readings cannot see (4 m off the path) are
// rejected.
TEST(FieldFit, RejectsNoSourceAndOneTheDataDoNotSee) {
  survey::FieldFitParams p;
  p.min_amplitude = 3.0;
  EXPECT_FALSE(survey::fit_field_source(path_readings(4.0, 0.0, 0.0, 17.0, 1.0, 0.05, 3), 4.0, 0.0, p).ok);
  EXPECT_FALSE(survey::fit_field_source(path_readings(4.0, -4.0, 9.0, 17.0, 1.0, 0.05, 4), 4.0, 0.0, p).ok);
  EXPECT_FALSE(survey::fit_field_source({}, 0.0, 0.0, p).ok);
}

}  // namespace
