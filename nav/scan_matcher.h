#pragma once
/// \file scan_matcher.h
/// Scan-to-map correction: the points of one sweep (in the body frame of a prior pose) are matched against a
/// likelihood field — the Euclidean distance to the nearest occupied cell — built from an occupancy grid
/// given through a small interface, so that this file does not depend on any particular grid class.
/// A correlative search over a window around the prior finds the best cell-level alignment; Gauss–Newton
/// with Huber weights refines it. The result carries a covariance from the information matrix (built from
/// the points' surface normals, fitted to the sweep's neighbouring points), a quality
/// score, and a status that rejects poor matches and reports a degenerate direction (a featureless
/// corridor along its axis, where the match says nothing).
#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "nav/se2.h"

namespace nav {

/// An occupancy grid as the matcher needs it. Cell (ix, iy) spans [origin + i·res, origin + (i+1)·res) on
/// each axis (cell (0, 0) is the lower-left one, x along columns, y along rows).
struct OccupancyGridView {
  double resolution_m = 0.05;  ///< cell side (m), > 0
  double origin_x_m = 0;       ///< world x of the lower-left corner of cell (0, 0) (m)
  double origin_y_m = 0;       ///< world y of that corner (m)
  int width = 0;               ///< cells along x, ≥ 1
  int height = 0;              ///< cells along y, ≥ 1
  std::function<bool(int ix, int iy)> occupied;  ///< true for an occupied cell
};

/// Distance to the nearest occupied cell centre at every cell, clamped at max_distance_m (exact Euclidean
/// distance transform, Felzenszwalb & Huttenlocher 2012).
class LikelihoodField {
 public:
  /// Throws std::invalid_argument on a bad grid (non-positive or non-finite resolution, empty, > 2^26 cells,
  /// no occupied() function) or max_distance_m not in (0, 100].
  LikelihoodField(const OccupancyGridView& grid, double max_distance_m);

  /// Distance (m) at a world point, bilinear between cell centres; max_distance_m outside the grid.
  double distance_m(double x_m, double y_m) const;
  /// The same with its gradient (1/1, m per m).
  double distance_m(double x_m, double y_m, double& gx, double& gy) const;
  /// Distance of the nearest cell centre (no interpolation), for the correlative search.
  double distance_nearest_m(double x_m, double y_m) const;

  double max_distance_m() const { return max_distance_m_; }
  double resolution_m() const { return res_; }
  int occupied_cells() const { return occupied_cells_; }

 private:
  double at(int ix, int iy) const;
  double res_, ox_, oy_;
  int w_, h_;
  double max_distance_m_;
  int occupied_cells_ = 0;
  std::vector<float> dist_;
};

/// Tunables of match_scan().
struct ScanMatchParams {
  double search_xy_m = 0.3;          ///< correlative window half-width in x and y around the prior (m)
  double search_yaw_rad = 0.15;      ///< correlative window half-width in yaw (rad)
  double search_step_xy_m = 0.05;    ///< its translation step (m)
  double search_step_yaw_rad = 0.02; ///< its rotation step (rad)
  double sigma_m = 0.03;             ///< standard deviation of a point's distance to its wall (m)
  double huber_m = 0.05;             ///< Huber threshold of the Gauss–Newton residuals (m)
  int max_iterations = 20;           ///< Gauss–Newton iterations at most
  double inlier_distance_m = 0.08;   ///< a point this close to the map after the match is an inlier (m)
  double min_inlier_fraction = 0.6;  ///< fewer inliers than this: a poor match, rejected
  int min_points = 15;               ///< fewer finite points: rejected
  /// Points' surface normals come from a line fit to the sweep's points within this radius (m).
  double normal_radius_m = 0.15;
  /// Degenerate: the weakest direction of the information matrix (yaw scaled by the points' RMS radius)
  /// has a standard deviation above max_sigma_m, or is below min_information_ratio of the strongest.
  double max_sigma_m = 0.05;
  double min_information_ratio = 0.01;
  /// Refuse corrections larger than this (m, rad): a jump the prior's uncertainty cannot explain.
  double max_correction_m = 0.5;
  double max_correction_rad = 0.3;
  /// false: the heading stays the prior's and only the translation is matched (the result's yaw variance is
  /// then 1e6 rad², uncorrelated). For a rover whose gyro keeps the heading better than one sweep of a slow
  /// cone scanner against its own map can.
  bool estimate_yaw = true;
  /// The refinement is run from the correlative optimum and from the prior; the correlative one is kept
  /// when its cost is below this fraction of the prior's (-), in (0, 1].
  double correlative_gain = 0.9;
  /// A point with a sweep normal gets no residual where |ĝ·n| (the field's gradient against its normal) is
  /// below this (-), in [0, 1]; 0: always the point-to-line residual.
  double min_normal_agreement = 0.7;
};

/// Empty when p is valid, else "field: must be … (got …)".
std::string validate(const ScanMatchParams& p);

enum class ScanMatchStatus : uint8_t {
  kOk,            ///< the correction can be used
  kTooFewPoints,  ///< fewer than min_points finite points
  kPoorMatch,     ///< too few inliers, or the correction is implausibly large
  kDegenerate,    ///< the geometry does not constrain every direction (see degenerate_direction)
};

const char* to_string(ScanMatchStatus s);

/// The result of one match.
struct ScanMatchResult {
  ScanMatchStatus status = ScanMatchStatus::kTooFewPoints;
  Pose2d pose;                            ///< matched pose of the body in the map frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< of (x, y, yaw) (m², m·rad, rad²)
  double inlier_fraction = 0;             ///< points within inlier_distance_m after the match (-)
  double score = 0;                       ///< mean exp(−d²/2σ²) over the points, in [0, 1] (-)
  double rms_m = 0;                       ///< RMS distance of the inliers (m)
  /// Unit vector (x, y, yaw·r) of the weakest direction; meaningful for every status but kTooFewPoints.
  Eigen::Vector3d degenerate_direction = Eigen::Vector3d::Zero();
  double weakest_sigma_m = 0;             ///< standard deviation along that direction (m)
  int iterations = 0;                     ///< Gauss–Newton iterations used
  int points = 0;                         ///< finite points used
};

/// Matches sweep points given in the body frame of `prior` against the field.
ScanMatchResult match_scan(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points_B,
                           const Pose2d& prior, const ScanMatchParams& params = ScanMatchParams{});

/// Tunables of relocalise_scan(): a wide correlative search (a loop closure against a map made earlier, when
/// the prior may be off by more than match_scan's window), then match_scan's refinement from its best cell.
struct RelocaliseParams {
  double search_xy_m = 1.5;      ///< window half-width in x and y around the prior (m), (0, 10]
  double search_yaw_rad = 0.2;   ///< window half-width in yaw (rad), [0, π]
  double step_xy_m = 0.1;        ///< its translation step (m), (0, search_xy_m]
  double step_yaw_rad = 0.04;    ///< its rotation step (rad), > 0
  double sigma_m = 0.05;         ///< a point scores 1/(1 + d²/2σ²) at distance d from the map's walls (m), > 0
  /// A candidate farther than rival_distance_m from the best that scores at least rival_ratio of it is a
  /// rival: the sweep fits the map there nearly as well. Rivals spread along one line through the best
  /// (their offsets' spread across it below line_spread_m) make the match degenerate along that line (a
  /// corridor; at least three rivals); rivals spread otherwise, or fewer than three, make it ambiguous
  /// (rejected). A best candidate on the window's edge is rejected too (the optimum may lie beyond).
  double rival_ratio = 0.9;      ///< (-), (0, 1)
  double rival_distance_m = 0.3; ///< (m), > 0
  double line_spread_m = 0.1;    ///< (m), > 0
  /// The best candidate's mean score must reach this (-), [0, 1].
  double min_score = 0.35;
  /// The refinement from the best candidate (its correlative window is set to one step around it, its
  /// largest correction to 1.5 steps).
  ScanMatchParams refine;
};

/// Empty when p is valid, else "field: must be … (got …)".
std::string validate(const RelocaliseParams& p);

/// The result of relocalise_scan().
struct RelocaliseResult {
  /// The refined match from the best candidate: pose, covariance, status. kPoorMatch also when the search is
  /// ambiguous or its best scores below min_score; kDegenerate (with degenerate_direction along the line)
  /// when the rivals lie along a line.
  ScanMatchResult match;
  double best_score = 0;   ///< mean score of the best candidate (-)
  double rival_score = 0;  ///< of the best rival, 0 without one (-)
  int rivals = 0;          ///< candidates that are rivals
  bool ambiguous = false;  ///< rivals not along one line
};

/// Matches sweep points given in the body frame of `prior` against the field over the wide window.
/// Throws std::invalid_argument for invalid params.
RelocaliseResult relocalise_scan(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points_B,
                                 const Pose2d& prior, const RelocaliseParams& params = RelocaliseParams{});

}  // namespace nav
