#include "sim/run/board.h"

#include <algorithm>
#include <cmath>

#include "core/protocol.h"
#include "sim/sensors/sensor_imu.h"

namespace sim {

// ---------------------------------------------------------------------------------------------------
// Board conversions

namespace board {

uint16_t adc_counts(uint32_t mv) {
  const uint32_t c = static_cast<uint32_t>((static_cast<uint64_t>(mv) * 1023u) / kAdcRefMv);
  return static_cast<uint16_t>(c > 1023u ? 1023u : c);
}

uint32_t adc_mv_for_counts(uint16_t counts) {
  if (counts > 1023) counts = 1023;
  return (static_cast<uint32_t>(counts) * kAdcRefMv + 1022u) / 1023u;  // ceil(counts · 5000 / 1023)
}

uint16_t joystick_counts(double x) {
  if (std::isnan(x)) return 512;
  const double c = std::round(511.5 + 511.5 * x);
  return static_cast<uint16_t>(c < 0 ? 0 : (c > 1023 ? 1023 : c));
}

uint32_t volts_to_mv(double v) {
  if (!(v > 0)) return 0;
  const double mv = std::round(v * 1000.0);
  return mv > kAdcRefMv ? kAdcRefMv : static_cast<uint32_t>(mv);
}

double edge_time(double t0_s, double dt_s, int64_t n, int64_t k) {
  return t0_s + dt_s * (static_cast<double>(k) - 0.5) / static_cast<double>(n);
}

int64_t decoded_count(int64_t q, bool x4) {
  if (x4) return q;
  const int64_t a = q + 1;  // A changes on odd positions: floor((q + 1) / 2)
  return a >= 0 ? a / 2 : -((-a + 1) / 2);
}

uint8_t firmware_range_status(RangeStatus status, uint16_t range_mm) {
  return status == RangeStatus::kValid && range_mm < kVl53l0xOutOfRangeMm ? 0 : 4;
}

uint16_t lm75_register(double t) {
  if (std::isnan(t)) return 0;
  double half = std::floor(2.0 * t);
  half = half < -110.0 ? -110.0 : (half > 250.0 ? 250.0 : half);
  return static_cast<uint16_t>(static_cast<int16_t>(half) * 128);
}

float lm75_celsius(uint16_t reg) { return static_cast<float>(static_cast<int16_t>(reg & 0xFF80)) * (1.0f / 256.0f); }

int16_t mpu_accel_raw(double a) { return imu_to_raw(a, 2.0 * kStandardGravity_mps2); }
float mpu_accel_mps2(int16_t raw) { return static_cast<float>(raw) * (core::kGravity_mps2 / 16384.0f); }
int16_t mpu_gyro_raw(double w) { return imu_to_raw(w, 250.0 * kDegToRad); }
float mpu_gyro_radps(int16_t raw) { return static_cast<float>(raw) * (3.14159265358979f / 180.0f / 131.0f); }

}  // namespace board

int64_t BoardFrame::encoder_at(int side, double t_s) const {
  const int s = side ? 1 : 0;
  const int64_t d = encoder_to[s] - encoder_from[s];
  if (d == 0 || t_s < t0_s) return encoder_from[s];
  const int64_t n = d < 0 ? -d : d;
  // Edges k = 1..n at t0 + dt (k − ½)/n: those with edge_time ≤ t.
  int64_t k = static_cast<int64_t>(std::floor((t_s - t0_s) / dt_s * static_cast<double>(n) + 0.5));
  k = k < 0 ? 0 : (k > n ? n : k);
  while (k < n && board::edge_time(t0_s, dt_s, n, k + 1) <= t_s) ++k;
  while (k > 0 && board::edge_time(t0_s, dt_s, n, k) > t_s) --k;
  return encoder_from[s] + (d < 0 ? -k : k);
}

}  // namespace sim
