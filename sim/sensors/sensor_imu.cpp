#include "sim/sensors/sensor_imu.h"

#include <cmath>
#include <stdexcept>

namespace sim {

Eigen::Vector3d specific_force_B(const Eigen::Vector3d& accel_W_mps2, const Eigen::Matrix3d& R_WB) {
  const Eigen::Vector3d g_W(0.0, 0.0, -kStandardGravity_mps2);
  return R_WB.transpose() * (accel_W_mps2 - g_W);
}

Inclination inclination_from_accel(const Eigen::Vector3d& f) {
  Inclination inc;
  inc.roll_rad = std::atan2(f.y(), f.z());
  inc.pitch_rad = std::atan2(-f.x(), std::sqrt(f.y() * f.y() + f.z() * f.z()));
  return inc;
}

namespace {
int16_t saturate_round(double counts) {
  if (std::isnan(counts)) return 0;
  if (counts >= 32767.0) return 32767;
  if (counts <= -32768.0) return -32768;
  return static_cast<int16_t>(std::lround(counts));
}
// What the reading shows for a channel: the register value in physical units, or (quantize off) the
// value clipped to ±full scale. NaN stays NaN so that the consumer can see a NaN fault.
double output_value(double v, int16_t raw, double full_scale, bool quantize) {
  if (std::isnan(v)) return v;
  if (quantize) return imu_from_raw(raw, full_scale);
  return v > full_scale ? full_scale : (v < -full_scale ? -full_scale : v);
}
}  // namespace

int16_t imu_to_raw(double value, double full_scale) { return saturate_round(value / imu_lsb(full_scale)); }

int16_t imu_temperature_to_raw(double temperature_c) { return saturate_round((temperature_c - 36.53) * 340.0); }

std::array<uint8_t, 14> mpu6050_register_bytes(const ImuRaw& raw) {
  const int16_t words[7] = {raw.accel[0], raw.accel[1], raw.accel[2], raw.temperature,
                            raw.gyro[0],  raw.gyro[1],  raw.gyro[2]};
  std::array<uint8_t, 14> b{};
  for (int i = 0; i < 7; ++i) {
    const uint16_t u = static_cast<uint16_t>(words[i]);
    b[2 * i] = static_cast<uint8_t>(u >> 8);
    b[2 * i + 1] = static_cast<uint8_t>(u & 0xFF);
  }
  return b;
}

ImuRaw imu_raw_from_register_bytes(const std::array<uint8_t, 14>& b) {
  int16_t w[7];
  for (int i = 0; i < 7; ++i) {
    const uint16_t u = static_cast<uint16_t>((b[2 * i] << 8) | b[2 * i + 1]);
    w[i] = static_cast<int16_t>(u);  // two's complement (defined since C++20, and on every target we use)
  }
  ImuRaw raw;
  raw.accel = {w[0], w[1], w[2]};
  raw.temperature = w[3];
  raw.gyro = {w[4], w[5], w[6]};
  return raw;
}

void validate(const ImuParams& p) {
  const char* who = "ImuParams";
  require_positive(p.rate_hz, who, "rate_hz");
  require_positive(p.gyro_full_scale_radps, who, "gyro_full_scale_radps");
  for (int i = 0; i < 3; ++i) require_finite(p.gyro_bias_radps[i], who, "gyro_bias_radps");
  require_non_negative(p.gyro_turn_on_bias_std_radps, who, "gyro_turn_on_bias_std_radps");
  require_non_negative(p.gyro_noise_std_radps, who, "gyro_noise_std_radps");
  require_non_negative(p.gyro_bias_random_walk_radps_per_sqrt_s, who, "gyro_bias_random_walk_radps_per_sqrt_s");
  require_positive(p.accel_full_scale_mps2, who, "accel_full_scale_mps2");
  for (int i = 0; i < 3; ++i) require_finite(p.accel_bias_mps2[i], who, "accel_bias_mps2");
  require_non_negative(p.accel_noise_std_mps2, who, "accel_noise_std_mps2");
  validate(p.gyro_faults, "ImuParams.gyro");
  validate(p.accel_faults, "ImuParams.accel");
}

Imu::Imu(const ImuParams& p, uint64_t scenario_seed, uint64_t sensor_id)
    : p_((validate(p), p)),
      clock_(p.rate_hz),
      noise_(sensor_seed(scenario_seed, sensor_id, RngStream::kNoise)),
      gyro_fault_(p.gyro_faults, sensor_seed(scenario_seed, sensor_id, RngStream::kFaults), 3, "ImuParams.gyro"),
      accel_fault_(p.accel_faults, sensor_seed(scenario_seed, sensor_id, RngStream::kAux), 3, "ImuParams.accel"),
      gyro_bias_(p.gyro_bias_radps) {
  for (int i = 0; i < 3; ++i) gyro_bias_[i] += noise_.gaussian(p_.gyro_turn_on_bias_std_radps);
}

bool Imu::step(double t_s, const ImuTruth& truth) {
  if (!clock_.step(t_s)) return false;
  // Bias random walk over the time since the previous sample.
  const double dt = clock_.last_interval_s();
  if (p_.gyro_bias_random_walk_radps_per_sqrt_s > 0.0 && dt > 0.0) {
    const double s = p_.gyro_bias_random_walk_radps_per_sqrt_s * std::sqrt(dt);
    for (int i = 0; i < 3; ++i) gyro_bias_[i] += noise_.gaussian(s);
  }
  double g[3];
  double a[3];
  // Always draw the same numbers in the same order (gyro xyz, accel xyz), whatever the config.
  for (int i = 0; i < 3; ++i) g[i] = truth.omega_B_radps[i] + gyro_bias_[i] + noise_.gaussian(p_.gyro_noise_std_radps);
  for (int i = 0; i < 3; ++i) {
    a[i] = truth.specific_force_B_mps2[i] + p_.accel_bias_mps2[i] + noise_.gaussian(p_.accel_noise_std_mps2);
  }
  bool g_ok = false;
  bool a_ok = false;
  gyro_faults_active_ = gyro_fault_.process(t_s, g, &g_ok);
  accel_faults_active_ = accel_fault_.process(t_s, a, &a_ok);

  // A dropped sample leaves registers and reading as they were (the consumer gets no new data).
  for (int i = 0; i < 3; ++i) {
    if (g_ok) {
      raw_.gyro[i] = imu_to_raw(g[i], p_.gyro_full_scale_radps);
      reading_.gyro_radps[i] = output_value(g[i], raw_.gyro[i], p_.gyro_full_scale_radps, p_.quantize);
    }
    if (a_ok) {
      raw_.accel[i] = imu_to_raw(a[i], p_.accel_full_scale_mps2);
      reading_.accel_mps2[i] = output_value(a[i], raw_.accel[i], p_.accel_full_scale_mps2, p_.quantize);
    }
  }
  raw_.temperature = imu_temperature_to_raw(truth.temperature_c);
  reading_.gyro_valid = g_ok;
  reading_.accel_valid = a_ok;
  reading_.t_s = t_s;
  return true;
}

}  // namespace sim
