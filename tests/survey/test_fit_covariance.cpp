#include "survey/fit_covariance.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace {

TEST(FitCovariance, TheRadiusIsTheLongerSemiAxisWhateverTheEllipsesTurn) {
  EXPECT_DOUBLE_EQ(survey::position_sigma_radius_m(Eigen::Vector2d(4.0, 1.0).asDiagonal().toDenseMatrix()), 2.0);
  for (double a : {0.0, 0.3, 1.1, 2.5}) {
    const Eigen::Matrix2d r = Eigen::Rotation2Dd(a).toRotationMatrix();
    const Eigen::Matrix2d cov = r * Eigen::Vector2d(0.09, 0.01).asDiagonal() * r.transpose();
    EXPECT_NEAR(survey::position_sigma_radius_m(cov), 0.3, 1e-12) << a;
  }
  // Round-off may leave a tiny negative eigenvalue: the radius stays a number.
  EXPECT_EQ(survey::position_sigma_radius_m(Eigen::Matrix2d::Constant(-1e-18)), 0.0);
}

// A parabola y = c0 + c1·x + c2·x² fitted to noisy points: the covariance is the textbook σ²·(XᵀX)⁻¹, and over
// many repetitions the spread of each fitted coefficient matches its predicted standard error.
TEST(FitCovariance, TheLeastSquaresCovarianceOfAPolynomialMatchesItsSpread) {
  std::vector<double> xs;
  for (int i = 0; i < 20; ++i) xs.push_back(0.5 * i - 3.0);
  const double sigma = 0.2;
  const auto row = [](double x, Eigen::Vector3d& g) { g << 1.0, x, x * x; };
  const auto cov = survey::least_squares_covariance<3>(xs, sigma * sigma, row);
  ASSERT_TRUE(cov.has_value());
  Eigen::MatrixXd X(xs.size(), 3);
  for (std::size_t i = 0; i < xs.size(); ++i) X.row(i) << 1.0, xs[i], xs[i] * xs[i];
  const Eigen::Matrix3d expected = sigma * sigma * (X.transpose() * X).inverse();
  EXPECT_LT((*cov - expected).norm(), 1e-12 * expected.norm());

  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  const int runs = 4000;
  const Eigen::Matrix3d solve = (X.transpose() * X).inverse();
  for (int k = 0; k < runs; ++k) {
    Eigen::VectorXd y(xs.size());
    for (std::size_t i = 0; i < xs.size(); ++i) y[i] = 1.0 + 0.5 * xs[i] - 0.1 * xs[i] * xs[i] + noise(rng);
    const Eigen::Vector3d c = solve * (X.transpose() * y);
    sum += c;
    sum2 += c.cwiseProduct(c);
  }
  for (int j = 0; j < 3; ++j) {
    const double sd = std::sqrt(sum2[j] / runs - (sum[j] / runs) * (sum[j] / runs));
    EXPECT_NEAR(sd / std::sqrt((*cov)(j, j)), 1.0, 0.05) << j;
  }
}

TEST(FitCovariance, AParameterTheDataDoNotDetermineGivesNoCovariance) {
  // Every point at x = 2 or x = -2: x² is the same for all, so the constant and the x² term are confounded.
  const std::vector<double> xs = {2.0, -2.0, 2.0, -2.0, 2.0, -2.0};
  EXPECT_FALSE(survey::least_squares_covariance<3>(xs, 1.0, [](double x, Eigen::Vector3d& g) { g << 1.0, x, x * x; }));
}

}  // namespace
