#include "core/scan.h"

#include <string.h>

namespace core {

// Instantiated here so that the AVR check compiles the template (scripts/check-core-avr builds core/*.cpp).
template class ScanAssembler<kDefaultScanCapacity>;

bool scan_config_ok(const ScanConfig& config) {
  return is_finite(config.angle_step_rad) && config.angle_step_rad > 0 && config.angle_step_rad <= kTwoPi &&
         is_finite(config.max_range_m) && config.max_range_m > 0 && config.max_range_m <= 65.534f;
}

uint16_t scan_steps_per_revolution(real angle_step_rad) {
  if (!is_finite(angle_step_rad) || angle_step_rad <= 0) return 0;
  const real steps = kTwoPi / angle_step_rad + 0.5f;
  if (steps >= 65535.0f) return 65535;
  const uint16_t n = static_cast<uint16_t>(steps);
  return n == 0 ? 1 : n;
}

namespace {

// Writes the decimal digits of v (< 10^10) into out, most significant first; returns the count.
int write_unsigned(uint32_t v, char* out) {
  char tmp[10];
  int len = 0;
  do {
    tmp[len++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  for (int i = 0; i < len; ++i) out[i] = tmp[len - 1 - i];
  return len;
}

}  // namespace

int format_console_line(char* buf, size_t n, real angle_deg, uint16_t range_mm) {
  if (buf == nullptr || n == 0) return 0;
  buf[0] = '\0';
  if (!is_finite(angle_deg) || fabsf(angle_deg) >= 1.0e6f) return 0;
  // Split off the whole degrees first (exact in float), so the tenths are rounded without losing precision
  // even where angle·10 would no longer be representable to 0.5.
  const real magnitude = fabsf(angle_deg);
  uint32_t whole = static_cast<uint32_t>(magnitude);
  uint32_t tenth = static_cast<uint32_t>((magnitude - static_cast<real>(whole)) * 10.0f + 0.5f);
  if (tenth >= 10u) {
    ++whole;
    tenth = 0;
  }
  // Longest line: "-1000000.0,65535," = 17 characters.
  char line[24];
  int len = 0;
  if (angle_deg < 0 && (whole != 0 || tenth != 0)) line[len++] = '-';
  len += write_unsigned(whole, line + len);
  line[len++] = '.';
  line[len++] = static_cast<char>('0' + tenth);
  line[len++] = ',';
  len += write_unsigned(range_mm, line + len);
  line[len++] = ',';
  if (static_cast<size_t>(len) + 1u > n) return 0;
  memcpy(buf, line, static_cast<size_t>(len));
  buf[len] = '\0';
  return len;
}

}  // namespace core
