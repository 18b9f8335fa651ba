#include "core/telemetry_fields.h"

#include "core/real_bits.h"

namespace core {

Pose2 diff_drive_arc(real dtheta_left_rad, real dtheta_right_rad, real wheel_radius_m, real yaw_per_wheel_rad) {
  const real ds = 0.5f * wheel_radius_m * (dtheta_left_rad + dtheta_right_rad);
  const real dpsi = yaw_per_wheel_rad * (dtheta_right_rad - dtheta_left_rad);
  const real h = 0.5f * dpsi;
  if (h == 0) return Pose2{ds, 0, 0};
  const real sh = sinf(h);
  const real chord = ds * sh / h;
  return Pose2{chord * cosf(h), chord * sh, dpsi};
}

void encode_imu_fields(proto::Telemetry& t, bool imu_ok, real gyro_z_radps, const real accel_mps2[3]) {
  t.gyro_z_mrad_s = imu_ok ? proto::to_fixed_i16(gyro_z_radps, 1000.0f) : proto::kNotAvailableI16;
  for (int i = 0; i < 3; ++i) t.accel_mm_s2[i] = imu_ok ? proto::to_fixed_i16(accel_mps2[i], 1000.0f) : proto::kNotAvailableI16;
  if (imu_ok) {
    const real ax = accel_mps2[0], ay = accel_mps2[1];
    const real tilt = atan2f(sqrtf(ax * ax + ay * ay), accel_mps2[2]);  // 0..π, telemetry rate only
    t.tilt_mrad = static_cast<uint16_t>(tilt * 1000.0f + 0.5f);
  } else {
    t.tilt_mrad = 0xFFFFu;
  }
}

int16_t encode_temperature(bool valid, real temperature_c) {
  return (valid && finite_bits(temperature_c)) ? proto::to_fixed_i16(temperature_c, 100.0f) : proto::kNotAvailableI16;
}

}  // namespace core
