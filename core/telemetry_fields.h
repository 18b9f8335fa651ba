#pragma once
/// \file telemetry_fields.h
/// The sensor and odometry fields of a Telemetry message, as free functions of what the Controller sensed
/// (tests/core/test_telemetry_fields.cpp). The Controller fills the rest (mode, status, faults, counters)
/// from its own state.
#include "core/pose.h"
#include "core/protocol.h"

namespace core {

/// Differential-drive odometry of two wheel-angle increments (rad) as one constant-twist arc: path length
/// ds = R·(Δθl + Δθr)/2, heading change Δψ = (R/C)·(Δθr − Δθl), and the displacement the arc's chord of
/// length ds·sin(h)/h at the mean heading h = Δψ/2 (integrate_exact's ds·[sin Δψ, 1 − cos Δψ]/Δψ with one
/// division and one sin/cos pair). Exact for constant wheel speeds.
Pose2 diff_drive_arc(real dtheta_left_rad, real dtheta_right_rad, real wheel_radius_m, real yaw_per_wheel_rad);

/// The IMU fields: yaw rate (mrad/s), specific force (mm/s²) and the inclination from vertical (mrad,
/// 0..3142, from the gravity direction); kNotAvailableI16 / 0xFFFF for all of them when !imu_ok.
void encode_imu_fields(proto::Telemetry& t, bool imu_ok, real gyro_z_radps, const real accel_mps2[3]);

/// The temperature field (0.01 °C), kNotAvailableI16 for an invalid or non-finite reading.
int16_t encode_temperature(bool valid, real temperature_c);

}  // namespace core
