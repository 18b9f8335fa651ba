// Tests of survey/plume_fit: the Bessel approximations against the standard library's, the model's
// derivatives against finite differences (through the fit's own convergence on exact data), and the fit on
// readings of its own model.
#include "survey/plume_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

// Tests exp(shift)·K₀(z) and exp(shift)·K₁(z) against std::cyl_bessel_k over z in [1e−3, 50] (relative error
// below 1e−6), and that a large shift with a large z does not overflow.
TEST(PlumeFit, BesselApproximationsMatchTheStandardLibrary) {
  for (double z = 1e-3; z < 50.0; z *= 1.07) {
    double k0, k1;
    survey::bessel_k01_scaled(z, 0.0, k0, k1);
    EXPECT_NEAR(k0, std::cyl_bessel_k(0.0, z), 1e-6 * std::cyl_bessel_k(0.0, z)) << z;
    EXPECT_NEAR(k1, std::cyl_bessel_k(1.0, z), 1e-6 * std::cyl_bessel_k(1.0, z)) << z;
    double s0, s1;
    survey::bessel_k01_scaled(z, 1.5, s0, s1);
    EXPECT_NEAR(s0, std::exp(1.5) * k0, 1e-12 * s0);
  }
  double k0, k1;
  // e^{899}·K₀(900) = e^{−1}·√(π/1800)·(1 − 1/7200 + …): each factor alone overflows or underflows.
  survey::bessel_k01_scaled(900.0, 899.0, k0, k1);
  EXPECT_NEAR(k0, std::exp(-1.0) * std::sqrt(M_PI / 1800.0) * (1.0 - 1.0 / 7200.0), 1e-8);
  EXPECT_TRUE(std::isfinite(k1));
}

// Tests that readings of the model itself (a 2-D scatter around the source, no noise) give back the source,
// the drift, the strength and the background.
TEST(PlumeFit, RecoversItsOwnModel) {
  const survey::PlumeFitParams p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<survey::FieldSample> d;
  for (int i = 0; i < 300; ++i) {
    const double x = 1.0 + u(rng), y = -2.0 + 0.3 * u(rng);
    d.push_back(survey::FieldSample{x, y, survey::plume_value(p, x, y, 1.2, -1.9, 8.0, 2.0, -0.3, 0.1)});
  }
  const survey::PlumeFit f = survey::fit_plume_source(d, 0.5, -2.0, p);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.x_m, 1.2, 1e-3);
  EXPECT_NEAR(f.y_m, -1.9, 1e-3);
  EXPECT_NEAR(f.drift_x_per_m, -0.3, 1e-3);
  EXPECT_NEAR(f.drift_y_per_m, 0.1, 1e-3);
  EXPECT_NEAR(f.strength, 8.0, 1e-2);
  EXPECT_NEAR(f.background, 2.0, 1e-3);
  EXPECT_NEAR(f.peak, survey::plume_value(p, 1.2, -1.9, 1.2, -1.9, 8.0, 2.0, -0.3, 0.1), 1e-2);
}

// Tests that non-finite readings are skipped and a source no reading comes near is refused.
TEST(PlumeFit, SkipsNonFiniteReadingsAndRefusesAnUnseenSource) {
  const survey::PlumeFitParams p;
  std::vector<survey::FieldSample> d;
  for (int i = -30; i <= 30; ++i) {
    const double x = 0.1 * i;
    d.push_back(survey::FieldSample{x, 0.0, survey::plume_value(p, x, 0.0, 0.0, 2.5, 5.0, 1.0, 0.2, 0.0)});
    d.push_back(survey::FieldSample{x, NAN, 1e9});
  }
  const survey::PlumeFit f = survey::fit_plume_source(d, 0.0, 0.0, p);
  EXPECT_EQ(f.samples, 61);
  EXPECT_FALSE(f.ok);  // 2.5 m from the only line of readings: farther than max_extrapolation_m
}

}  // namespace
