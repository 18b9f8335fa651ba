// Tests of core/joystick: the paper's map() + dead zone, exactly, and the two-axis skid-steer mix.
#include "core/joystick.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "core/kinematics.h"

namespace {

// Tests that arduino_map reproduces hand-computed values of Arduino's integer map(), truncation included.
TEST(Joystick, ArduinoMapHandValues) {
  // 511·510/1023 = 254.75 → 254, − 255 = −1; 512·510/1023 = 255.24 → 255 → 0.
  EXPECT_EQ(core::arduino_map(511, 0, 1023, -255, 255), -1);
  EXPECT_EQ(core::arduino_map(512, 0, 1023, -255, 255), 0);
  EXPECT_EQ(core::arduino_map(0, 0, 1023, -255, 255), -255);
  EXPECT_EQ(core::arduino_map(1023, 0, 1023, -255, 255), 255);
  // Truncation toward zero on a negative quotient: (−1 − 0)·10/3 = −3.33 → −3 (floor would give −4).
  EXPECT_EQ(core::arduino_map(-1, 0, 3, 0, 10), -3);
  // Reversed output range: 1·(0 − 10)/3 = −3.33 → −3, + 10 = 7.
  EXPECT_EQ(core::arduino_map(1, 0, 3, 10, 0), 7);
  // Degenerate input range does not divide by zero.
  EXPECT_EQ(core::arduino_map(5, 3, 3, -7, 7), -7);
}

// Tests the paper's table: 0 → −255, 511 → 0 (raw −1 in the dead zone), 512 → 0, 1023 → 255.
TEST(Joystick, PaperTable) {
  EXPECT_EQ(core::joystick_to_command(0), -255);
  EXPECT_EQ(core::joystick_to_command(511), 0);
  EXPECT_EQ(core::joystick_to_command(512), 0);
  EXPECT_EQ(core::joystick_to_command(1023), 255);
  // Without a dead zone the raw map shows through.
  EXPECT_EQ(core::joystick_to_command(511, 0), -1);
  EXPECT_EQ(core::joystick_to_command(512, 0), 0);
}

// Tests both sides of each dead-zone edge, found by hand from raw = floor(x·510/1023) − 255:
// raw −20 at 473 (241230/1023 = 235.8), raw −19 at 474 (241740/1023 = 236.3), raw 19 at 551
// (281010/1023 = 274.7), raw 20 at 552 (281520/1023 = 275.2).
TEST(Joystick, DeadZoneEdges) {
  EXPECT_EQ(core::joystick_to_command(473, 0), -20);
  EXPECT_EQ(core::joystick_to_command(474, 0), -19);
  EXPECT_EQ(core::joystick_to_command(551, 0), 19);
  EXPECT_EQ(core::joystick_to_command(552, 0), 20);
  EXPECT_EQ(core::joystick_to_command(473), -20);
  EXPECT_EQ(core::joystick_to_command(474), 0);
  EXPECT_EQ(core::joystick_to_command(551), 0);
  EXPECT_EQ(core::joystick_to_command(552), 20);
  // 550: 280500/1023 = 274.2 → raw 19, still in the zone.
  EXPECT_EQ(core::joystick_to_command(550), 0);
}

// Tests that ADC values above 1023 are clamped and a negative dead zone means none.
TEST(Joystick, BadInputIsClamped) {
  EXPECT_EQ(core::joystick_to_command(1024), 255);
  EXPECT_EQ(core::joystick_to_command(65535), 255);
  EXPECT_EQ(core::joystick_to_command(511, -5), -1);
}

// Tests over all 1024 inputs that the command is non-decreasing, in range, and zero exactly in 474..551.
TEST(Joystick, MonotoneOverAllInputs) {
  int16_t previous = core::joystick_to_command(0);
  for (uint16_t adc = 0; adc <= 1023; ++adc) {
    const int16_t c = core::joystick_to_command(adc);
    EXPECT_GE(c, previous) << "adc " << adc;
    EXPECT_GE(c, -255);
    EXPECT_LE(c, 255);
    EXPECT_EQ(c == 0, adc >= 474 && adc <= 551) << "adc " << adc;
    previous = c;
  }
}

// Tests that the normalized variant is the command over 255.
TEST(Joystick, NormalizedIsCommandOver255) {
  EXPECT_FLOAT_EQ(core::joystick_to_normalized(0), -1.0f);
  EXPECT_FLOAT_EQ(core::joystick_to_normalized(1023), 1.0f);
  EXPECT_FLOAT_EQ(core::joystick_to_normalized(512), 0.0f);
  EXPECT_FLOAT_EQ(core::joystick_to_normalized(552), 20.0f / 255.0f);
}

// Tests that pure throttle drives both sides equally.
TEST(Joystick, MixPureThrottle) {
  const core::SideCommands a = core::mix_skid_steer(200, 0);
  EXPECT_EQ(a.left, 200);
  EXPECT_EQ(a.right, 200);
  const core::SideCommands b = core::mix_skid_steer(-255, 0);
  EXPECT_EQ(b.left, -255);
  EXPECT_EQ(b.right, -255);
}

// Tests that pure steer spins in place, and that steer right turns clockwise (negative yaw rate, REP 103).
TEST(Joystick, MixPureSteerSpinsClockwiseForRight) {
  const core::SideCommands s = core::mix_skid_steer(0, 100);
  EXPECT_EQ(s.left, 100);
  EXPECT_EQ(s.right, -100);
  const core::BodyTwist twist = core::diff_drive_forward(core::DriveGeometry{0.075f, 0.24f},
                                                         core::WheelSpeeds{static_cast<core::real>(s.left),
                                                                           static_cast<core::real>(s.right)});
  EXPECT_FLOAT_EQ(twist.vx_mps, 0.0f);
  EXPECT_LT(twist.omega_radps, 0.0f);
  const core::SideCommands full = core::mix_skid_steer(0, -255);
  EXPECT_EQ(full.left, -255);
  EXPECT_EQ(full.right, 255);
}

// Tests that saturation scales both sides by the same factor (hand values).
TEST(Joystick, MixSaturationKeepsRatio) {
  // 200 + 100 = 300, 200 − 100 = 100 → ×255/300: 255 and 85 (3:1 kept).
  const core::SideCommands a = core::mix_skid_steer(200, 100);
  EXPECT_EQ(a.left, 255);
  EXPECT_EQ(a.right, 85);
  // −200 + 100 = −100, −200 − 100 = −300 → −85 and −255.
  const core::SideCommands b = core::mix_skid_steer(-200, 100);
  EXPECT_EQ(b.left, -85);
  EXPECT_EQ(b.right, -255);
  // Full throttle and full steer: 510 and 0 → 255 and 0 (pivot on the right side).
  const core::SideCommands c = core::mix_skid_steer(255, 255);
  EXPECT_EQ(c.left, 255);
  EXPECT_EQ(c.right, 0);
  // Out-of-range inputs are clamped first: (1000, 0) is (255, 0).
  const core::SideCommands d = core::mix_skid_steer(1000, 0);
  EXPECT_EQ(d.left, 255);
  EXPECT_EQ(d.right, 255);
}

// Tests the stick-to-sides path: centred stick is still, full forward is (255, 255), full right spins.
TEST(Joystick, MixFromAdc) {
  EXPECT_EQ(core::joystick_mix(512, 511).left, 0);
  EXPECT_EQ(core::joystick_mix(512, 511).right, 0);
  EXPECT_EQ(core::joystick_mix(1023, 512).left, 255);
  EXPECT_EQ(core::joystick_mix(1023, 512).right, 255);
  EXPECT_EQ(core::joystick_mix(512, 1023).left, 255);
  EXPECT_EQ(core::joystick_mix(512, 1023).right, -255);
}

// Tests that mirroring the steer swaps the sides and negating both inputs negates both sides.
RC_GTEST_PROP(Joystick, MixSymmetry, ()) {
  const int16_t t = *rc::gen::inRange<int16_t>(-255, 256);
  const int16_t s = *rc::gen::inRange<int16_t>(-255, 256);
  const core::SideCommands m = core::mix_skid_steer(t, s);
  const core::SideCommands mirrored = core::mix_skid_steer(t, static_cast<int16_t>(-s));
  RC_ASSERT(mirrored.left == m.right);
  RC_ASSERT(mirrored.right == m.left);
  const core::SideCommands negated = core::mix_skid_steer(static_cast<int16_t>(-t), static_cast<int16_t>(-s));
  RC_ASSERT(negated.left == -m.left);
  RC_ASSERT(negated.right == -m.right);
}

// Tests that the mix stays in range and, when saturated, the larger side is ±255 and the other is the exact
// proportional value to within one count of truncation.
RC_GTEST_PROP(Joystick, MixInRangeAndProportional, ()) {
  const int32_t t = *rc::gen::inRange<int32_t>(-255, 256);
  const int32_t s = *rc::gen::inRange<int32_t>(-255, 256);
  const core::SideCommands m = core::mix_skid_steer(static_cast<int16_t>(t), static_cast<int16_t>(s));
  RC_ASSERT(m.left >= -255 && m.left <= 255 && m.right >= -255 && m.right <= 255);
  const int32_t left = t + s;
  const int32_t right = t - s;
  const int32_t peak = std::max(std::abs(left), std::abs(right));
  if (peak <= 255) {
    RC_ASSERT(m.left == left);
    RC_ASSERT(m.right == right);
  } else {
    RC_ASSERT(std::max(std::abs(int32_t{m.left}), std::abs(int32_t{m.right})) == 255);
    // |m·peak − exact·255| < peak  ⇔  m is within one count of exact·255/peak.
    RC_ASSERT(std::abs(m.left * peak - left * 255) < peak);
    RC_ASSERT(std::abs(m.right * peak - right * 255) < peak);
    // Sign of each side is kept (no side flips direction).
    RC_ASSERT(int32_t{m.left} * left >= 0);
    RC_ASSERT(int32_t{m.right} * right >= 0);
  }
}

}  // namespace
