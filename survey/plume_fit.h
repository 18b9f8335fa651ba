#pragma once
/// \file plume_fit.h
/// A gas source placed by fitting the steady plume of a point source in a draught to the readings around it.
///
/// A gallery's draught carries a gas downwind: the concentration falls off steeply upwind of the source and
/// slowly downwind, so a symmetric bump fitted to it (field_fit.h) is centred downwind of the source, by about
/// as far as the plume is asymmetric over the readings. The steady solution of advection–diffusion with
/// removal, U·∇c = D∇²c − k·c + q·δ(p − s), for gas well mixed over a layer (a gallery's height) is
///   c(p) = A · exp(κ·(p − s)) · K₀(β·|p − s|),   κ = U/(2D),   β = sqrt(|κ|² + k/D)
/// (K₀ the modified Bessel function of the second kind; Carslaw & Jaeger's moving line source). The fit is
///   v(p) = b + A · exp(κ·d) · K₀(β·ρ),   d = p − s,   ρ = sqrt(|d|² + r₀²),   β = sqrt(|κ|² + γ²)
/// with the source s = (sx, sy), the strength A > 0, the background b and the drift vector κ (1/m) free, and
/// two fixed constants: r₀ (the sensor and the source are not points; it keeps the model finite at the
/// source) and γ (the least decay rate, 1/m: ventilation dilutes every plume; it keeps the still-air model,
/// κ = 0, finite). Least squares by Levenberg–Marquardt with the analytic Jacobian (dK₀/dx = −K₁), started
/// from the guess with κ = 0 and κ along ±x, ±y; the best run is kept. The covariance is the residual
/// variance times (JᵀJ)⁻¹; the 1σ radius is the square root of the larger eigenvalue of its position block.
/// The wind is not an input: the rover has no anemometer; κ is what the readings' asymmetry says.
/// A fit is rejected (ok = false) when it does not converge, the strength is not above 3 standard errors,
/// |κ| exceeds max_drift_per_m, or the source lies farther from every reading than max_extrapolation_m.
#include <vector>

#include "survey/field_fit.h"

namespace survey {

struct PlumeFitParams {
  double radius_m = 4.0;            ///< readings within this of the guess are fitted (m), > 0
  double core_m = 0.15;             ///< r₀ (m), > 0
  double min_decay_per_m = 0.05;    ///< γ (1/m), > 0
  double max_drift_per_m = 2.0;     ///< |κ| allowed (1/m), > 0
  double start_drift_per_m = 0.25;  ///< |κ| of the four directional starts (1/m), > 0
  double max_extrapolation_m = 1.5; ///< the source must lie this close to a reading (m), > 0
  int max_iterations = 80;
  int min_samples = 12;
};

struct PlumeFit {
  bool ok = false;
  double x_m = 0, y_m = 0;          ///< source (m)
  double strength = 0;              ///< A (the readings' unit)
  double background = 0;            ///< b (unit)
  double drift_x_per_m = 0, drift_y_per_m = 0;  ///< κ = U/(2D) (1/m): points downwind
  double peak = 0;                  ///< the model at the source (unit)
  double uncertainty_m = 0;         ///< 1σ radius of the source (m)
  double residual_std = 0;          ///< RMS residual (unit)
  double rss = 0;                   ///< sum of squared residuals (unit²)
  int samples = 0;
  int iterations = 0;
};

/// exp(shift)·K₀(z) and exp(shift)·K₁(z) for z > 0 (polynomial approximations, Abramowitz & Stegun 9.8.1–9.8.8,
/// relative error below about 1e−6), formed without overflow when shift and z are both large.
void bessel_k01_scaled(double z, double shift, double& k0, double& k1);

/// The model's value at (x, y) for a source (sx, sy), strength A, background b and drift κ.
double plume_value(const PlumeFitParams& p, double x_m, double y_m, double sx_m, double sy_m, double strength,
                   double background, double drift_x_per_m, double drift_y_per_m);

/// Fits around (guess_x_m, guess_y_m) (see the file comment).
PlumeFit fit_plume_source(const std::vector<FieldSample>& samples, double guess_x_m, double guess_y_m,
                          const PlumeFitParams& params);

}  // namespace survey
