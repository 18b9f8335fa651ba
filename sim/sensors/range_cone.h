#pragma once
/// \file range_cone.h
/// What the VL53L0X's cone of view sees in the world: the world side of the range sensor (the chip side,
/// noise and status, is sim::Vl53l0x in sensor_range.h). The field of view is sampled by rays of equal
/// solid angle; each ray ends on the nearest obstacle (obstacles are infinitely tall, sim/world/geometry.h) or
/// on the ground (a heightmap sim::Terrain, or a sim::PlaneGround), in 3D, so terrain that rises into
/// the beam, or ground the pitched sensor looks at, returns a range.
///
/// Weighting (docs/sensors.md, "The cone"): ray i of solid-angle weight w_i that hits a surface at
/// distance d_i with incidence cosine c_i returns the signal s_i = w_i·c_i/d_i² (a Lambertian surface
/// of one reflectance everywhere, the white target that defines the maximum range). The cone detects a
/// target when the total signal S = Σ s_i is at least what a plane perpendicular to the axis at the
/// maximum range returns. The hits, sorted by distance, form surfaces (a gap of more than surface_gap_m
/// between consecutive distances starts a new surface); walking them from the nearest, the reported
/// distance is the signal-weighted mean distance of the nearest surfaces that together carry at least
/// return_share of S (with return_share = 1: the centroid of every photon; close to 0: the nearest
/// surface alone), divided by the same ratio for a perpendicular plane, so a flat target filling the
/// cone reads its perpendicular distance (the chip's calibration on such a target).
#include <Eigen/Core>
#include <vector>

#include "sim/world/geometry.h"
#include "sim/world/ground.h"
#include "sim/sensors/sensor_range.h"
#include "sim/world/terrain.h"

namespace sim {

/// Where the ranger sits on the body and how it is tilted.
struct RangerMount {
  double x_m = 0.10;       ///< ahead of the chassis centre along body x (m)
  double height_m = 0.20;  ///< above the contact plane along body z (m), > 0
  /// Tilt of the beam about the turning sensor's own y axis (rad), REP 103 pitch: positive = beam
  /// down. Applied after the scanner's yaw, so the tilt turns with the beam.
  double pitch_rad = 0.0;
};

/// Throws std::invalid_argument naming the field if a value is out of range.
void validate(const RangerMount& m);

/// Result of one cone cast.
struct ConeReturn {
  /// The distance the chip measures before noise (m): +inf when the signal is below the detection
  /// threshold (no target, too far, too small or too oblique). 0 when the sensor is inside a solid.
  double distance_m = 0.0;
  double signal = 0.0;          ///< total signal S over the detection threshold (-); ≥ 1 detected
  double reported_share = 0.0;  ///< share of S carried by the surfaces averaged into distance_m (-)
  int rays_hit = 0;             ///< rays that ended on a surface within the cast range
  int rays_ground = 0;          ///< of those, rays that ended on the ground
  bool ground_in_return = false;  ///< a ground ray is among the surfaces averaged into distance_m
};

/// The cone of one VL53L0X. Precomputes the rays; cast() uses internal scratch space (no allocation
/// after construction), so one object serves one caller at a time.
class RangeCone {
 public:
  /// p: fov_rad, cone_rays, return_share, surface_gap_m, max_range_m (validated: throws
  /// std::invalid_argument). obstacles and ground may be null (nothing of that kind to hit); a ground
  /// that is a sim::Terrain is ray-marched on its heightmap, a sim::PlaneGround is intersected exactly,
  /// any other Ground is sampled along the ray every 0.02 m.
  RangeCone(const Vl53l0xParams& p, const Obstacles* obstacles, const Ground* ground);

  /// Casts the cone from origin_W with the sensor frame R_WS (columns: the beam axis, the sensor's left
  /// and up, in W) out to cast_range_m (m).
  ConeReturn cast(const Eigen::Vector3d& origin_W, const Eigen::Matrix3d& R_WS, double cast_range_m);

  /// The sensor frame of a ranger on a body with attitude R_WB, its beam at body yaw beam_yaw_B_rad:
  /// R_WB · Rz(beam yaw) · Ry(mount pitch).
  static Eigen::Matrix3d sensor_frame(const Eigen::Matrix3d& R_WB, double beam_yaw_B_rad, const RangerMount& m);

  int ray_count() const { return static_cast<int>(dirs_S_.size()); }
  /// Ray directions in the sensor frame (x = beam axis) and their weights (sum 1).
  const std::vector<Eigen::Vector3d>& rays_S() const { return dirs_S_; }
  const std::vector<double>& weights() const { return w_; }

 private:
  struct Hit {
    double d, s;
    bool ground;
  };
  double ground_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& u, double t_max, double* cos_inc) const;

  Vl53l0xParams p_;
  const Obstacles* obstacles_;
  const Ground* ground_;
  const Terrain* terrain_ = nullptr;  // ground_ as a heightmap
  bool plane_ = false;                // ground_ is a PlaneGround: z = gx·x + gy·y
  double plane_gx_ = 0.0, plane_gy_ = 0.0;
  double lipschitz_ = 0.0;  // steepest grade of the heightmap (m/m)
  double terrain_max_z_ = 0.0;
  std::vector<Eigen::Vector3d> dirs_S_;
  std::vector<double> w_;
  double floor_at_1m_ = 1.0;  // Σ w cos³θ: the signal of a perpendicular plane at 1 m
  double plane_ratio_ = 1.0;  // Σ w cos²θ / Σ w cos³θ: raw distance / distance for that plane
  std::vector<Hit> hits_;
};

}  // namespace sim
