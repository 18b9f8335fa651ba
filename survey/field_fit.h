#pragma once
/// \file field_fit.h
/// A local source fit for a scalar field sampled along the rover's path: the readings near a first guess are
/// fitted by least squares (Levenberg–Marquardt) with a background plus a Gaussian bump,
///   v(x, y) = b + a · exp(−((x − cx)² + (y − cy)²) / (2 s²)),
/// so that a hot spot, a low-oxygen pocket or a gas source beside the path is placed at its centre rather
/// than at the path's closest point (where the kernel map's extremum lies). The covariance is the residual
/// variance times (JᵀJ)⁻¹; the 1σ radius is the square root of the larger eigenvalue of its position block.
/// A fit is rejected (ok = false) when it does not converge, the bump has the wrong sign or is not above
/// the noise, its width leaves the allowed range, or its centre lies farther from every reading than
/// max_extrapolation_m (the data do not see it).
#include <vector>

namespace survey {

struct FieldSample {
  double x_m = 0, y_m = 0;  ///< where the reading was taken (m)
  double value = 0;         ///< the reading (the quantity's unit)
};

struct FieldFitParams {
  int sign = +1;                    ///< +1: a peak (heat, gas); −1: a dip (oxygen)
  double radius_m = 4.0;            ///< readings within this of the first guess are fitted (m), > 0
  double min_width_m = 0.2;         ///< allowed range of the bump's width s (m)
  double max_width_m = 5.0;
  double max_extrapolation_m = 1.5; ///< the centre must lie this close to a reading (m), > 0
  double min_amplitude = 0.0;       ///< |a| must exceed this (unit) and 3 standard errors
  int max_iterations = 60;
  int min_samples = 12;
};

struct FieldFit {
  bool ok = false;
  double x_m = 0, y_m = 0;      ///< centre (m)
  double amplitude = 0;         ///< a (unit)
  double background = 0;        ///< b (unit)
  double width_m = 0;           ///< s (m)
  double peak = 0;              ///< b + a: the value at the centre (unit)
  double uncertainty_m = 0;     ///< 1σ radius of the centre (m)
  double residual_std = 0;      ///< RMS residual (unit)
  int samples = 0;              ///< readings used
  int iterations = 0;
};

/// The fitted field at (x, y): background + amplitude · exp(−r² / (2 width²)), r from the centre.
double field_value(const FieldFit& fit, double x_m, double y_m);

/// Fits around (guess_x_m, guess_y_m).
FieldFit fit_field_source(const std::vector<FieldSample>& samples, double guess_x_m, double guess_y_m,
                          const FieldFitParams& params);

}  // namespace survey
