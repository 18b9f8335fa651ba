// Tests of core/hbridge: the TA6586 truth table, deadband compensation, pin decoding, voltages, slew limit.
#include "core/hbridge.h"

#include <gtest/gtest.h>

namespace {

using core::BridgeMode;
using core::BridgeOutput;

void expect_output(const BridgeOutput& o, int in1, int in2, BridgeMode mode) {
  EXPECT_EQ(o.in1_duty, in1);
  EXPECT_EQ(o.in2_duty, in2);
  EXPECT_EQ(o.mode, mode);
}

// Tests that encoding gives each row of the truth table: PWM/LOW forward, LOW/PWM reverse, LOW/LOW coast,
// HIGH/HIGH brake — the paper's sketch with the default arguments.
TEST(HBridge, EncodeTruthTable) {
  expect_output(core::bridge_encode(100), 100, 0, BridgeMode::kForward);
  expect_output(core::bridge_encode(-100), 0, 100, BridgeMode::kReverse);
  expect_output(core::bridge_encode(0), 0, 0, BridgeMode::kCoast);
  expect_output(core::bridge_encode(0, true), 255, 255, BridgeMode::kBrake);
  // The brake flag only concerns zero: a nonzero command still drives.
  expect_output(core::bridge_encode(7, true), 7, 0, BridgeMode::kForward);
  expect_output(core::bridge_encode(255), 255, 0, BridgeMode::kForward);
  expect_output(core::bridge_encode(-255), 0, 255, BridgeMode::kReverse);
}

// Tests that commands outside −255..255 are clamped.
TEST(HBridge, EncodeClampsCommand) {
  expect_output(core::bridge_encode(300), 255, 0, BridgeMode::kForward);
  expect_output(core::bridge_encode(-32768), 0, 255, BridgeMode::kReverse);
  expect_output(core::bridge_encode(32767, false, 30), 255, 0, BridgeMode::kForward);
}

// Tests that decoding pin duties classifies every row of the truth table and the mixed cases.
TEST(HBridge, DecodeTruthTable) {
  expect_output(core::decode_pins(255, 0), 255, 0, BridgeMode::kForward);
  expect_output(core::decode_pins(40, 0), 40, 0, BridgeMode::kForward);
  expect_output(core::decode_pins(0, 255), 0, 255, BridgeMode::kReverse);
  expect_output(core::decode_pins(0, 1), 0, 1, BridgeMode::kReverse);
  expect_output(core::decode_pins(0, 0), 0, 0, BridgeMode::kCoast);
  expect_output(core::decode_pins(255, 255), 255, 255, BridgeMode::kBrake);
  // Equal nonzero duties: both HIGH for the same part of the period → brake part time, coast otherwise.
  expect_output(core::decode_pins(100, 100), 100, 100, BridgeMode::kBrake);
  // IN1 HIGH, IN2 PWM 100: forward for (255 − 100)/255 of the period, brake the rest.
  expect_output(core::decode_pins(255, 100), 255, 100, BridgeMode::kForward);
  EXPECT_EQ(core::bridge_signed_duty(core::decode_pins(255, 100)), 155);
  expect_output(core::decode_pins(30, 200), 30, 200, BridgeMode::kReverse);
  EXPECT_EQ(core::bridge_signed_duty(core::decode_pins(30, 200)), -170);
}

// Tests the deadband edges: 1 → deadband, 255 → 255, −1 → reverse at the deadband, 0 stays 0.
TEST(HBridge, DeadbandEdges) {
  EXPECT_EQ(core::deadband_compensate(0, 30), 0);
  EXPECT_EQ(core::deadband_compensate(1, 30), 30);
  EXPECT_EQ(core::deadband_compensate(255, 30), 255);
  EXPECT_EQ(core::deadband_compensate(400, 30), 255);
  // 30 + floor(128·225/255) = 30 + floor(112.94) = 142; 30 + floor(254·225/255) = 30 + floor(224.12) = 254.
  EXPECT_EQ(core::deadband_compensate(128, 30), 142);
  EXPECT_EQ(core::deadband_compensate(254, 30), 254);
  // Identity without deadband.
  for (uint16_t m = 0; m <= 255; ++m) EXPECT_EQ(core::deadband_compensate(m, 0), m);
  expect_output(core::bridge_encode(1, false, 30), 30, 0, BridgeMode::kForward);
  expect_output(core::bridge_encode(-1, false, 30), 0, 30, BridgeMode::kReverse);
  expect_output(core::bridge_encode(255, false, 30), 255, 0, BridgeMode::kForward);
  expect_output(core::bridge_encode(0, false, 30), 0, 0, BridgeMode::kCoast);
  expect_output(core::bridge_encode(0, true, 30), 255, 255, BridgeMode::kBrake);
}

// Tests that the compensated duty is non-decreasing, never below the deadband for m ≥ 1, and ≤ 255.
TEST(HBridge, DeadbandMonotone) {
  for (int db = 0; db <= 255; db += 15) {
    int previous = core::deadband_compensate(1, static_cast<uint8_t>(db));
    for (uint16_t m = 1; m <= 255; ++m) {
      const int d = core::deadband_compensate(m, static_cast<uint8_t>(db));
      EXPECT_GE(d, previous);
      EXPECT_GE(d, db);
      EXPECT_LE(d, 255);
      previous = d;
    }
    EXPECT_EQ(previous, 255);
  }
}

// Tests the average terminal voltage: ±duty/255·V when driving, 0 in coast (open circuit) and brake (shorted).
TEST(HBridge, Voltage) {
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(core::bridge_encode(255), 12.0f), 12.0f);
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(core::bridge_encode(51), 12.0f), 2.4f);     // 51/255 = 0.2
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(core::bridge_encode(-102), 12.0f), -4.8f);  // 102/255 = 0.4
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(core::bridge_encode(-255), 7.4f), -7.4f);
  const BridgeOutput coast = core::bridge_encode(0);
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(coast, 12.0f), 0.0f);
  EXPECT_TRUE(core::bridge_is_open_circuit(coast));
  const BridgeOutput brake = core::bridge_encode(0, true);
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(brake, 12.0f), 0.0f);
  EXPECT_FALSE(core::bridge_is_open_circuit(brake));
  EXPECT_FALSE(core::bridge_is_open_circuit(core::bridge_encode(10)));
  // Mixed duties from the pins: (255 − 100)/255 · 12 V.
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(core::decode_pins(255, 100), 12.0f), 155.0f / 255.0f * 12.0f);
  // Bad supply gives 0 V, not NaN.
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(core::bridge_encode(255), -12.0f), 0.0f);
  EXPECT_FLOAT_EQ(core::bridge_voltage_v(core::bridge_encode(255), NAN), 0.0f);
}

// Tests decode(encode(c)) == encode(c) for every command, both zero behaviours and two deadbands, and that
// without deadband the signed duty returns the command.
TEST(HBridge, RoundTripAllCommands) {
  for (int brake = 0; brake <= 1; ++brake) {
    for (uint8_t db : {uint8_t{0}, uint8_t{30}}) {
      for (int c = -255; c <= 255; ++c) {
        const BridgeOutput e = core::bridge_encode(static_cast<int16_t>(c), brake == 1, db);
        const BridgeOutput d = core::decode_pins(e.in1_duty, e.in2_duty);
        EXPECT_EQ(d.in1_duty, e.in1_duty) << c;
        EXPECT_EQ(d.in2_duty, e.in2_duty) << c;
        EXPECT_EQ(d.mode, e.mode) << c;
        // The expected mode from the sign alone.
        const BridgeMode want = c > 0 ? BridgeMode::kForward
                                : c < 0 ? BridgeMode::kReverse
                                        : (brake ? BridgeMode::kBrake : BridgeMode::kCoast);
        EXPECT_EQ(e.mode, want) << c;
        if (db == 0) {
          EXPECT_EQ(core::bridge_signed_duty(d), c);
        }
      }
    }
  }
}

// Tests that the slew limiter moves at most max_step per call, lands exactly on the target, and survives
// extreme inputs.
TEST(HBridge, SlewLimit) {
  EXPECT_EQ(core::slew_limit(0, 100, 10), 10);
  EXPECT_EQ(core::slew_limit(0, -100, 10), -10);
  EXPECT_EQ(core::slew_limit(95, 100, 10), 100);
  EXPECT_EQ(core::slew_limit(100, 100, 10), 100);
  EXPECT_EQ(core::slew_limit(-255, 255, 510), 255);
  EXPECT_EQ(core::slew_limit(0, 100, 0), 100);   // disabled
  EXPECT_EQ(core::slew_limit(0, 100, -3), 100);  // disabled
  EXPECT_EQ(core::slew_limit(-32768, 32767, 100), -32668);
  EXPECT_EQ(core::slew_limit(32767, -32768, 1), 32766);
  // From −255 to 255 in steps of 7: ceil(510/7) = 73 calls.
  int16_t c = -255;
  int calls = 0;
  while (c != 255 && calls < 1000) {
    const int16_t next = core::slew_limit(c, 255, 7);
    EXPECT_LE(next - c, 7);
    EXPECT_GT(next, c);
    c = next;
    ++calls;
  }
  EXPECT_EQ(calls, 73);
}

}  // namespace
