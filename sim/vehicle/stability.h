#pragma once
/// \file stability.h
/// The wheel-load and tip-over model lives in nav/stability.h (pure, without sim/ includes, so that the
/// navigation layer can use the same model); the simulator uses it under its old names.
#include "nav/stability.h"

namespace sim {

using nav::ForceAngleMargin;
using nav::RectForceAngle;
using nav::SupportGeometry;
using nav::SupportLoads;
using nav::force_angle_margin;
using nav::support_loads;
using nav::wheel_positions;

}  // namespace sim
