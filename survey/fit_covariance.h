#pragma once
/// \file fit_covariance.h
/// What the survey's least-squares and likelihood fits share once they have converged: the parameter
/// covariance and the 1σ radius of a fitted position.
/// - Least squares (Gauss–Newton at the minimum): cov = σ̂²·(JᵀJ)⁻¹ with σ̂² = RSS/(n − p), J the model's
///   gradient at each reading.
/// - The 1σ radius of a position is the square root of the larger eigenvalue of its 2×2 covariance block:
///   the semi-major axis of the 1σ ellipse, so a report's circle never understates the longer axis.
#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Dense>

namespace survey {

/// The 1σ radius (m) of a position whose covariance is `cov` (m²); NaN-free: a slightly negative
/// eigenvalue from round-off counts as zero.
inline double position_sigma_radius_m(const Eigen::Matrix2d& cov) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (cov + cov.transpose()));
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

/// σ̂²·(JᵀJ)⁻¹ of a least-squares fit with N parameters: `gradient(sample, g)` writes the model's gradient
/// with respect to the parameters at one sample into g. Empty when JᵀJ is singular (a parameter the data do
/// not determine).
template <int N, class Samples, class Gradient>
std::optional<Eigen::Matrix<double, N, N>> least_squares_covariance(const Samples& samples, double residual_variance,
                                                                    Gradient&& gradient) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  Mat jtj = Mat::Zero();
  Vec g;
  for (const auto& s : samples) {
    gradient(s, g);
    jtj += g * g.transpose();
  }
  Eigen::FullPivLU<Mat> lu(jtj);
  if (!lu.isInvertible()) return std::nullopt;
  return Mat(residual_variance * lu.inverse());
}

}  // namespace survey
