#pragma once
/// \file stability.h
/// Normal loads on the four wheels and the tip-over margin. Pure (Eigen only): the simulator uses it for
/// its physics (sim/vehicle/stability.h forwards here) and the navigation layer for the traversability margin.
///
/// Frame: the contact-plane frame P of the body: origin at the chassis centre on the plane fitted to the
/// four contacts, x forward and y left in that plane, z along its normal. The wheels touch at
/// (±a, ±b, 0) with a = axle_base/2, b = track/2; the centre of gravity (CoG) is at (x_c, y_c, h).
///
/// Loads: f_r = m (g − a) is the net non-contact force on the body at the CoG (gravity plus the inertial
/// force of the CoG acceleration). Its normal part W = −f_r,z presses the wheels; its tangential part,
/// applied h above the plane, moves the centre of pressure to (x_c + h f_x/W, y_c + h f_y/W). Four
/// supports are statically indeterminate: we take the minimum-norm solution (equal compliance at each
/// wheel, no chassis twist): N_i = W/4 · (1 + x_i x_p/a² + y_i y_p/b²). If that makes a load negative,
/// the wheel lifts: it is set to 0 and the other three carry W exactly (a determinate 3-support
/// problem); any load still negative is clamped to 0 (the body is then tipping, see below).
///
/// Margin: the force-angle stability measure of Papadopoulos & Rey (1996) over the support polygon with
/// f_r at the CoG and no external moment: for each tip-over axis (polygon edge) i, θ_i is the signed
/// angle between f_r (projected normal to the axis) and the axis normal l_i through the CoG, positive when
/// the line of action of f_r passes inside the polygon; d_i is the distance from that line to the axis;
/// β = min_i θ_i ‖d_i‖ ‖f_r‖ (N·m). β < 0 means the body tips over axis i.
#include <Eigen/Core>
#include <array>

namespace nav {

/// Support geometry and CoG in the contact-plane frame.
struct SupportGeometry {
  double half_axle_base_m;  ///< a (m), > 0
  double half_track_m;      ///< b (m), > 0
  double cog_x_m;           ///< x_c (m)
  double cog_y_m;           ///< y_c (m)
  double cog_height_m;      ///< h (m), > 0
};

/// Wheel normal loads (N) in core::WheelIndex order and the centre of pressure.
struct SupportLoads {
  std::array<double, 4> normal_n;  ///< ≥ 0 each
  double pressing_n;               ///< W = −f_r,z (N); ≤ 0 means nothing presses the wheels down
  double cop_x_m;                  ///< centre of pressure x_p (m); the CoG x when W ≤ 0
  double cop_y_m;                  ///< centre of pressure y_p (m)
  int lifted_wheel;                ///< index of the wheel lifted off (load set to 0), or −1
};

/// Wheel positions (x, y) of core::WheelIndex order (FL, RL, FR, RR) for half axle base a and half track b.
inline void wheel_positions(double a, double b, double x[4], double y[4]) {
  x[0] = a;  y[0] = b;   // front-left
  x[1] = -a; y[1] = b;   // rear-left
  x[2] = a;  y[2] = -b;  // front-right
  x[3] = -a; y[3] = -b;  // rear-right
}

/// Normal loads for net non-contact force f_r (N, plane frame) at the CoG. Never throws; W ≤ 0 gives
/// zero loads.
SupportLoads support_loads(const SupportGeometry& g, const Eigen::Vector3d& f_r_P);

/// Result of the force-angle measure.
struct ForceAngleMargin {
  double margin_nm;      ///< β = min_i θ_i ‖d_i‖ ‖f_r‖ (N·m); < 0 means tipping
  double min_angle_rad;  ///< min_i θ_i (rad): the angular margin alone
  int critical_edge;     ///< edge i (from contact i to contact i+1) that gives β
};

/// Force-angle measure for a convex support polygon of n ≥ 3 contacts (m) ordered counter-clockwise when
/// seen from the CoG's side of the support plane ("from above"), a CoG position (m) and the net force f_r
/// (N). Edge i runs from contact i to contact i+1. Returns margin and angle −infinity if n < 3 or f_r = 0.
ForceAngleMargin force_angle_margin(const Eigen::Vector3d* contacts_ccw, int n, const Eigen::Vector3d& cog,
                                    const Eigen::Vector3d& f_r);

/// The same measure for the fixed rectangle of the four wheels and a fixed CoG, with every edge's axis
/// and axis normal precomputed so that one evaluation costs four atan2 calls. Edges, counter-clockwise:
/// 0 = right side (RR→FR), 1 = front (FR→FL), 2 = left side (FL→RL), 3 = rear (RL→RR).
class RectForceAngle {
 public:
  explicit RectForceAngle(const SupportGeometry& g);
  /// β etc. for net force f_r (N, plane frame). Equals force_angle_margin() on the same polygon.
  ForceAngleMargin evaluate(const Eigen::Vector3d& f_r_P) const;

 private:
  Eigen::Vector3d axis_[4];    // unit tip-over axes, counter-clockwise around +z
  Eigen::Vector3d normal_[4];  // l_i: from the CoG to axis i, perpendicular to it
};

}  // namespace nav
