#pragma once
/// \file ground.h
/// What the vehicle dynamics need to know about the ground under a wheel. Implemented by the terrain
/// (heightmap + friction map) and by FlatGround for tests. World frame W: x, y horizontal, z up (REP 103).
#include <Eigen/Core>

namespace sim {

/// The ground at one horizontal position.
struct GroundContact {
  double height_m = 0.0;                               ///< terrain height z at (x, y) (m)
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  ///< unit surface normal in W (points up)
  double friction_coeff = 0.8;                         ///< Coulomb friction coefficient μ (-)
  double rolling_resistance_coeff = 0.02;              ///< rolling resistance coefficient C_rr (-)
};

/// A ground model: terrain height, slope and friction at any horizontal position. Must be cheap (it is
/// called for every wheel at every physics step) and must not throw.
class Ground {
 public:
  virtual ~Ground() = default;
  /// The ground at world position (x_m, y_m). Outside a finite map, the nearest edge value.
  virtual GroundContact at(double x_m, double y_m) const = 0;
};

/// An infinite plane through the origin with uniform friction; optionally tilted: the height rises by
/// `grade_x` m per m along +x and `grade_y` m per m along +y.
class PlaneGround final : public Ground {
 public:
  explicit PlaneGround(double friction_coeff = 0.8, double rolling_resistance_coeff = 0.02, double grade_x = 0.0,
                       double grade_y = 0.0)
      : grade_x_(grade_x), grade_y_(grade_y) {
    contact_.friction_coeff = friction_coeff;
    contact_.rolling_resistance_coeff = rolling_resistance_coeff;
    contact_.normal_W = Eigen::Vector3d(-grade_x, -grade_y, 1.0).normalized();
  }
  GroundContact at(double x_m, double y_m) const override {
    GroundContact c = contact_;
    c.height_m = grade_x_ * x_m + grade_y_ * y_m;
    return c;
  }

 private:
  double grade_x_;
  double grade_y_;
  GroundContact contact_;
};

}  // namespace sim
