#include "core/joystick.h"

namespace core {

int32_t arduino_map(int32_t x, int32_t in_min, int32_t in_max, int32_t out_min, int32_t out_max) {
  if (in_max == in_min) return out_min;
  // Same expression as Arduino's WMath.cpp map(); C/C++ integer division truncates toward zero.
  return (x - in_min) * (out_max - out_min) / (in_max - in_min) + out_min;
}

int16_t joystick_to_command(uint16_t adc, int16_t dead_zone) {
  if (adc > kAdcMax) adc = kAdcMax;
  const int32_t raw = arduino_map(adc, 0, kAdcMax, -kCommandMax, kCommandMax);
  const int32_t magnitude = raw < 0 ? -raw : raw;
  if (magnitude < dead_zone) return 0;
  return static_cast<int16_t>(raw);
}

real joystick_to_normalized(uint16_t adc, int16_t dead_zone) {
  return static_cast<real>(joystick_to_command(adc, dead_zone)) / static_cast<real>(kCommandMax);
}

SideCommands mix_skid_steer(int16_t throttle, int16_t steer) {
  const int32_t t = clamp_i32(throttle, -kCommandMax, kCommandMax);
  const int32_t s = clamp_i32(steer, -kCommandMax, kCommandMax);
  int32_t left = t + s;
  int32_t right = t - s;
  const int32_t abs_left = left < 0 ? -left : left;
  const int32_t abs_right = right < 0 ? -right : right;
  const int32_t peak = abs_left > abs_right ? abs_left : abs_right;
  if (peak > kCommandMax) {
    // Scale both sides by the same factor; peak ≤ 510, so the products stay far inside int32.
    left = left * kCommandMax / peak;
    right = right * kCommandMax / peak;
  }
  return SideCommands{static_cast<int16_t>(left), static_cast<int16_t>(right)};
}

SideCommands joystick_mix(uint16_t throttle_adc, uint16_t steer_adc, int16_t dead_zone) {
  return mix_skid_steer(joystick_to_command(throttle_adc, dead_zone), joystick_to_command(steer_adc, dead_zone));
}

}  // namespace core
