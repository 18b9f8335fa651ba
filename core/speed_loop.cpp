#include "core/speed_loop.h"

#include "core/real_bits.h"

namespace core {

GEOROVER_OUT_OF_LINE uint32_t count_distance(int32_t a, int32_t b) {
  const uint32_t d = static_cast<uint32_t>(a) - static_cast<uint32_t>(b);
  return d > 0x7FFFFFFFu ? 0u - d : d;
}

WheelSpeedConstants wheel_speed_constants(const ControllerParams& p) {
  WheelSpeedConstants k;
  k.rad_per_count = kTwoPi / static_cast<real>(p.encoder_counts_per_rev);
  k.inv_speed_tau = positive_finite(p.speed_filter_tau_s) ? 1.0f / p.speed_filter_tau_s : 0.0f;  // 0: raw
  k.max_counts_per_s = p.encoder_max_radps / k.rad_per_count;
  return k;
}

uint8_t wheel_speed_tick(real speed_radps[2], int32_t last_counts[2], const int32_t counts[2],
                         const WheelSpeedConstants& k, uint32_t dt_us) {
  const real dt_s = static_cast<real>(dt_us) * 1e-6f;
  const real inv_dt = 1e6f / static_cast<real>(dt_us);  // the one division per tick
  const real alpha = k.inv_speed_tau > 0 ? min_of(1.0f, dt_s * k.inv_speed_tau) : 1.0f;
  const real max_counts = k.max_counts_per_s * dt_s;
  uint8_t jumps = 0;
  for (uint8_t s = 0; s < 2; ++s) {
    const uint32_t mag = count_distance(counts[s], last_counts[s]);
    const bool negative = static_cast<uint32_t>(counts[s]) - static_cast<uint32_t>(last_counts[s]) > 0x7FFFFFFFu;
    last_counts[s] = counts[s];
    if (static_cast<real>(mag) > max_counts) {
      jumps |= static_cast<uint8_t>(1u << s);
      continue;
    }
    const real dtheta = (negative ? -static_cast<real>(mag) : static_cast<real>(mag)) * k.rad_per_count;
    speed_radps[s] += alpha * (dtheta * inv_dt - speed_radps[s]);
  }
  return jumps;
}

bool stall_tick(StallWatch& w, const ControllerParams& p, int16_t cmd, int32_t counts, uint16_t now_ms) {
  const int16_t mag = cmd < 0 ? static_cast<int16_t>(-cmd) : cmd;
  if (mag < p.stall_duty) {
    w.timing = false;
  } else if (!w.timing || count_distance(counts, w.ref_counts) > p.stall_min_counts) {
    w.timing = true;
    w.since_ms = now_ms;
    w.ref_counts = counts;
  } else if (static_cast<uint16_t>(now_ms - w.since_ms) >= p.stall_time_ms) {
    w.timing = false;
    return true;
  }
  return false;
}

real link_slowdown_scale(real scale, const real setpoint_radps[2], real decel_radps2, real dt_s) {
  if (!(scale > 0)) return scale;
  const real m = max_of(abs_of(setpoint_radps[0]), abs_of(setpoint_radps[1]));
  return m > 0 ? max_of(0.0f, scale - decel_radps2 * dt_s / m) : 0.0f;
}

}  // namespace core
