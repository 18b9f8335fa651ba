#pragma once
/// \file joystick.h
/// Joystick mapping of the paper's TA6586 sketch (§4.13): analogRead 0..1023 → Arduino map() to −255..255 in
/// `long` integer arithmetic → dead zone |s| < 20 → 0. Plus a two-axis skid-steer mix for the left and right
/// drivers, and a normalized (−1..1) form for the controller.
///
/// Stick convention (document it on the hardware): an axis reads 0 at one end, ~512 at rest, 1023 at the other.
///  - throttle axis (the paper's VRy on A0): 1023 = stick pushed forward (up), 0 = pulled back;
///  - steer axis (VRx): 1023 = stick pushed right, 0 = pushed left. Positive steer = "turn right".
/// Wire or invert the axes so that these hold; the functions below assume them.
#include "core/types.h"

namespace core {

/// Largest value analogRead returns on the Uno's 10-bit ADC.
constexpr uint16_t kAdcMax = 1023;
/// Largest motor command magnitude (the PWM duty range of analogWrite).
constexpr int16_t kCommandMax = 255;
/// The paper's dead zone: commands with |s| < 20 become 0.
constexpr int16_t kPaperDeadZone = 20;

/// Arduino's map(): (x − in_min)·(out_max − out_min)/(in_max − in_min) + out_min in 32-bit (`long`) integer
/// arithmetic, the division truncating toward zero like C. No clamping: x outside [in_min, in_max] maps
/// outside the output range, as on the Arduino.
/// Preconditions: the product (x − in_min)·(out_max − out_min) fits in int32 (it does for ADC ranges).
/// in_max == in_min (Arduino divides by zero) returns out_min instead of crashing.
int32_t arduino_map(int32_t x, int32_t in_min, int32_t in_max, int32_t out_min, int32_t out_max);

/// The paper's sketch: command = map(adc, 0, 1023, −255, 255), then |command| < dead_zone → 0.
/// Returns −255..255. adc > 1023 is clamped to 1023; dead_zone < 0 is treated as 0 (no dead zone).
/// Values: 0 → −255, 511 → 0 (raw −1), 512 → 0 (raw 0), 1023 → 255; the zone edges are 473 → −20,
/// 474..551 → 0, 552 → 20.
int16_t joystick_to_command(uint16_t adc, int16_t dead_zone = kPaperDeadZone);

/// joystick_to_command scaled to −1..1 (command / 255) for the controller.
real joystick_to_normalized(uint16_t adc, int16_t dead_zone = kPaperDeadZone);

/// Left and right side commands of a skid-steer robot, each −255..255 (PWM duty with sign; + = forward).
struct SideCommands {
  int16_t left;
  int16_t right;
};

/// Mixes a throttle command and a steer command (each −255..255, + = forward and + = turn right) into side
/// commands: left = throttle + steer, right = throttle − steer. Positive steer therefore drives the left
/// side faster than the right, which turns the robot clockwise seen from above (negative yaw rate in
/// REP 103) — in reverse too: steer right always means clockwise, like tank controls, not like a car.
/// When a side would exceed ±255 both sides are scaled by the same factor 255/max(|left|, |right|)
/// (integer, truncating toward zero), so the left:right ratio — the turn radius — is kept instead of
/// clipping one side. Inputs outside −255..255 are clamped first.
/// Pure throttle: left = right = throttle. Pure steer: left = −right = steer (spin in place).
SideCommands mix_skid_steer(int16_t throttle, int16_t steer);

/// Both stick axes (ADC 0..1023, see the convention above) → dead-zoned commands → mix_skid_steer.
SideCommands joystick_mix(uint16_t throttle_adc, uint16_t steer_adc, int16_t dead_zone = kPaperDeadZone);

}  // namespace core
