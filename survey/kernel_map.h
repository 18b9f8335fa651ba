#pragma once
/// \file kernel_map.h
/// A hazard layer: the kernel extrapolation mean and variance map of point readings (Lilienthal et al. 2009,
/// "Kernel DM+V"), on a bounded grid (nav::GridGeometry). Each reading r_i at x_i adds, to every cell k
/// within cutoff_sigmas·σ, the weight ω = exp(−|x_k − x_i|²/(2σ²)):
///   Ω_k = Σ ω,   R_k = Σ ω·r_i,   S_k = Σ ω·r_i²,   W_k = Σ ω².
/// The confidence α_k = 1 − exp(−Ω_k²/σ_Ω²) blends the cell's weighted statistics with a prior where few
/// readings fall:
///   mean_k     = α_k·R_k/Ω_k + (1 − α_k)·prior_mean
///   variance_k = α_k·(S_k/Ω_k − (R_k/Ω_k)²) + (1 − α_k)·prior_variance.
/// The variance is the readings' weighted spread inside the kernel (DM+V takes the residuals against the mean
/// map at each reading; the two agree where the mean is flat over a kernel). standard_error_k =
/// sqrt(spread·W_k)/Ω_k is the standard error of the weighted mean (effective sample count Ω²/W).
/// Adding is incremental: a reading costs (2·cutoff·σ/resolution)² cell updates.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "nav/grid.h"

namespace survey {

struct KernelMapParams {
  double kernel_sigma_m = 0.5;   ///< σ of the Gaussian kernel (m), > 0
  double cutoff_sigmas = 3.0;    ///< kernel support (σ), in [1, 10]
  double confidence_scale = 1.0; ///< σ_Ω: the total weight at which α = 1 − 1/e (-), > 0
  double prior_mean = 0.0;       ///< value assumed where nothing was measured (the quantity's unit)
  double prior_variance = 0.0;   ///< its variance (unit²), ≥ 0
};

/// Empty when every field is in range, else "field: must be … (got …)".
std::string check(const KernelMapParams& p);

/// The strongest (or weakest) reading region of a layer.
struct Extremum {
  bool found = false;
  double x_m = 0.0, y_m = 0.0;  ///< the cell centre of the extremum (m)
  double value = 0.0;           ///< the layer's mean there (unit)
  double standard_error = 0.0;  ///< of that mean (unit)
  /// 1σ position uncertainty (m): the RMS distance from the extremum of the cells whose mean is within one
  /// standard error of it (they cannot be told from it), at least half a cell.
  double uncertainty_m = 0.0;
};

/// Accepts a cell by its centre (m).
using CellFilter = std::function<bool(double x_m, double y_m)>;

class KernelMap {
 public:
  /// Throws std::invalid_argument when a parameter or the grid is invalid.
  KernelMap(const nav::GridGeometry& grid, const KernelMapParams& params);
  /// Adds a reading at (x, y); NaN/inf positions or values are ignored and counted. Readings outside the grid
  /// still add to the cells their kernel reaches.
  void add(double x_m, double y_m, double value);

  const nav::GridGeometry& grid() const { return grid_; }
  const KernelMapParams& params() const { return p_; }
  std::size_t readings() const { return readings_; }
  std::size_t rejected() const { return rejected_; }

  double weight(int cx, int cy) const { return omega_[grid_.index(cx, cy)]; }
  /// Multiplies every reading added so far (and the prior) by f: the layer of the same readings in a unit f
  /// times smaller (e.g. a gas layer after its sensor's R0 was corrected).
  void scale_values(double f);
  double confidence(int cx, int cy) const;
  /// The weight from which the confidence reaches c: confidence(cx, cy) ≥ c ⇔ weight(cx, cy) ≥ this (0 for
  /// c ≤ 0, infinite for c ≥ 1) — a threshold on the weight instead of an exp per cell.
  double weight_for_confidence(double c) const;
  double mean(int cx, int cy) const;
  /// R/Ω without the prior (the readings' weighted mean); the prior where no reading reaches.
  double weighted_mean(int cx, int cy) const;
  double variance(int cx, int cy) const;
  double standard_error(int cx, int cy) const;
  /// Mean at a world point (nearest cell); the prior outside the grid.
  double mean_at(double x_m, double y_m) const;

  /// The cell of the largest weighted mean (find_max) or smallest (find_min) among cells whose confidence is
  /// at least min_confidence, with its uncertainty region (see Extremum). The weighted mean, not the blend with
  /// the prior, so that the edge of the surveyed area does not look like a low.
  /// A non-empty `where` also excludes the cells whose centre it rejects (e.g. cells the map does not know
  /// to be free: the kernel reaches through walls, a source cannot lie inside one).
  Extremum find_max(double min_confidence, const CellFilter& where = {}) const { return find(min_confidence, +1, where); }
  Extremum find_min(double min_confidence, const CellFilter& where = {}) const { return find(min_confidence, -1, where); }

 private:
  Extremum find(double min_confidence, int sign, const CellFilter& where) const;
  double spread(std::size_t i) const;

  nav::GridGeometry grid_;
  KernelMapParams p_;
  std::vector<double> omega_, sum_r_, sum_r2_, sum_w2_;
  std::vector<double> wx_;  // add()'s scratch: the kernel's weights by column
  std::size_t readings_ = 0, rejected_ = 0;
};

}  // namespace survey
