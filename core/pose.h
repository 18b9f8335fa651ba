#pragma once
/// \file pose.h
/// Planar pose of the body B in a world (or odometry) frame W, its integration over a step, and the
/// analytic circle of §4.5.
#include "core/kinematics.h"

namespace core {

/// Pose of B in W: position (m) and yaw (rad, counter-clockwise from W's x axis).
struct Pose2 {
  real x_m;
  real y_m;
  real yaw_rad;
};

/// Integrates a body twist held constant over dt_s exactly (the SE(2) exponential): the pose moves on
/// the arc the twist describes, not on its tangent. Falls back to a Taylor series when |ω dt| is tiny,
/// so a straight line is exact too. The yaw is not wrapped (it accumulates).
Pose2 integrate_exact(const Pose2& pose_WB, const BodyTwist& twist_B, real dt_s);

/// Forward-Euler pose update (moves along the tangent), for comparison with integrate_exact.
Pose2 integrate_euler(const Pose2& pose_WB, const BodyTwist& twist_B, real dt_s);

/// §4.5's analytic circle from the origin at heading 0: X = R sin(ωt), Y = R(1 − cos ωt), θ = ωt with
/// R = v/ω. For ω = 0 it returns the straight line X = v t.
Pose2 circle_pose(real v_mps, real omega_radps, real t_s);

}  // namespace core
