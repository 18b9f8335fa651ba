// Tests of the pin-level bridge (hil/pins.h): H-bridge duties from the timer/port registers, quadrature
// edges, and both against the test firmware (analogWrite and an x4 quadrature decoder on the real pins).
#include "hil/pins.h"

#include <gtest/gtest.h>

#include "hil/avr.h"
#include "sim/run/runner.h"
#include "sim/sensors/sensor_encoder.h"
#include "tests/hil/testfw.h"

namespace {

using hil_test::TestRig;

// Tests the duty of one pin: non-inverting PWM gives OCR, inverting 255 − OCR, a disconnected channel the
// PORT level (0 or 255), an input pin 0.
TEST(Pins, PinDutyFromComOcrAndPort) {
  EXPECT_EQ(hil::pin_duty(0b10, 77, true, false), 77);
  EXPECT_EQ(hil::pin_duty(0b10, 77, true, true), 77);   // PORT does not matter while the timer drives the pin
  EXPECT_EQ(hil::pin_duty(0b11, 77, true, false), 178);
  EXPECT_EQ(hil::pin_duty(0b00, 77, true, true), 255);  // analogWrite(255): digital HIGH
  EXPECT_EQ(hil::pin_duty(0b00, 77, true, false), 0);   // analogWrite(0): digital LOW
  EXPECT_EQ(hil::pin_duty(0b01, 77, true, true), 255);  // toggle mode is "disconnected" in the PWM modes
  EXPECT_EQ(hil::pin_duty(0b10, 77, false, true), 0);   // not an output: the TA6586 pulls it low
}

// Tests the pin → bridge mapping on registers set by hand: D9/D10 = OC1A/OC1B (left), D5/D6 = OC0B/OC0A
// (right).
TEST(Pins, DecodesBothBridgesFromRegisters) {
  hil::BridgeRegisters r;
  r.ddrb = (1 << 1) | (1 << 2);
  r.ddrd = (1 << 5) | (1 << 6);
  r.tccr1a = 0b10 << 6;  // OC1A PWM, OC1B disconnected
  r.ocr1a = 100;
  r.tccr0a = 0b10 << 6;  // OC0A (D6 = right IN2) PWM
  r.ocr0a = 40;
  const auto b = hil::decode_bridges(r);
  EXPECT_EQ(b[0].mode, core::BridgeMode::kForward);
  EXPECT_EQ(b[0].in1_duty, 100);
  EXPECT_EQ(b[0].in2_duty, 0);
  EXPECT_EQ(b[1].mode, core::BridgeMode::kReverse);
  EXPECT_EQ(b[1].in2_duty, 40);
  r.tccr1a = 0;
  r.portb = (1 << 1) | (1 << 2);  // both HIGH: brake
  r.tccr0a = 0;
  r.portd = 0;  // both LOW: coast
  const auto c = hil::decode_bridges(r);
  EXPECT_EQ(c[0].mode, core::BridgeMode::kBrake);
  EXPECT_EQ(c[1].mode, core::BridgeMode::kCoast);
}

// Tests analogWrite on the real pins of the test firmware, including the values the Arduino core turns into
// digitalWrite (0, 255) and Timer1's phase-correct mode that simavr does not model.
TEST(Pins, DecodesAnalogWriteOfTheTestFirmware) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.run_ms(1);
  struct Case {
    uint8_t d9, d10, d5, d6;
    core::BridgeMode left, right;
    int16_t left_duty, right_duty;
  } cases[] = {
      {0, 0, 0, 0, core::BridgeMode::kCoast, core::BridgeMode::kCoast, 0, 0},
      {128, 0, 0, 200, core::BridgeMode::kForward, core::BridgeMode::kReverse, 128, -200},
      {0, 1, 254, 0, core::BridgeMode::kReverse, core::BridgeMode::kForward, -1, 254},
      {255, 255, 255, 255, core::BridgeMode::kBrake, core::BridgeMode::kBrake, 0, 0},
      {255, 0, 0, 255, core::BridgeMode::kForward, core::BridgeMode::kReverse, 255, -255},
      {0, 0, 0, 0, core::BridgeMode::kCoast, core::BridgeMode::kCoast, 0, 0},
  };
  for (const Case& c : cases) {
    const auto r = rig.transact({'P', c.d9, c.d10, c.d5, c.d6}, 1);
    ASSERT_EQ(r.size(), 1u);
    const auto d = hil::bridge_pin_duties(hil::read_bridge_registers(*rig.avr));
    EXPECT_EQ(d[0], c.d9);
    EXPECT_EQ(d[1], c.d10);
    EXPECT_EQ(d[2], c.d5);
    EXPECT_EQ(d[3], c.d6);
    const auto b = hil::decode_bridges(hil::read_bridge_registers(*rig.avr));
    EXPECT_EQ(b[0].mode, c.left) << int(c.d9) << "/" << int(c.d10);
    EXPECT_EQ(b[1].mode, c.right) << int(c.d5) << "/" << int(c.d6);
    EXPECT_EQ(core::bridge_signed_duty(b[0]), c.left_duty);
    EXPECT_EQ(core::bridge_signed_duty(b[1]), c.right_duty);
  }
}

// Tests the edge list: one channel change per count, Gray order (A leads B counting up), times at
// edge_time, and the reverse direction.
TEST(Pins, EncoderEdgesFollowTheGrayCode) {
  std::vector<hil::EncoderEdge> e;
  hil::encoder_edges(0, 4, 1.0, 0.001, e);
  ASSERT_EQ(e.size(), 4u);
  EXPECT_FALSE(e[0].channel_b);  // 00 → 10: A rises
  EXPECT_TRUE(e[0].level);
  EXPECT_TRUE(e[1].channel_b);   // 10 → 11: B rises
  EXPECT_FALSE(e[2].channel_b);  // 11 → 01: A falls
  EXPECT_FALSE(e[2].level);
  EXPECT_TRUE(e[3].channel_b);   // 01 → 00: B falls
  EXPECT_DOUBLE_EQ(e[0].t_s, 1.0 + 0.001 * 0.5 / 4);
  EXPECT_DOUBLE_EQ(e[3].t_s, 1.0 + 0.001 * 3.5 / 4);
  e.clear();
  hil::encoder_edges(5, 2, 0.0, 0.001, e);
  ASSERT_EQ(e.size(), 3u);
  // Applying the edges to the levels of 5 reproduces the levels of each count on the way down.
  sim::QuadratureLevels l = sim::quadrature_levels(5);
  for (int k = 0; k < 3; ++k) {
    (e[k].channel_b ? l.b : l.a) = e[k].level;
    EXPECT_EQ(sim::quadrature_decode(sim::quadrature_levels(5 - k), l), -1);
    EXPECT_EQ(l.a, sim::quadrature_levels(4 - k).a);
    EXPECT_EQ(l.b, sim::quadrature_levels(4 - k).b);
  }
  e.clear();
  hil::encoder_edges(7, 7, 0.0, 0.001, e);
  EXPECT_TRUE(e.empty());
}

// Tests the encoder pins against the test firmware's x4 decoder (INT0/INT1 on A, PCINT on B): forward and
// backward runs of edges at realistic rates count exactly, with no decoder errors.
TEST(Pins, TestFirmwareCountsTheGeneratedEdges) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.avr->set_input('D', 2, false);
  rig.avr->set_input('D', 4, false);
  rig.avr->set_input('D', 3, false);
  rig.avr->set_input('D', 7, false);
  rig.run_ms(1);
  int64_t pos[2] = {0, 0};
  const int64_t plan[][2] = {{3, -2}, {7, 5}, {-9, 1}, {1, -13}};  // count changes per 1 ms step
  for (const auto& p : plan) {
    for (int s = 0; s < 2; ++s) {
      std::vector<hil::EncoderEdge> e;
      const double t0 = rig.avr->time_s();
      hil::encoder_edges(pos[s], pos[s] + p[s], t0, 0.001, e);
      for (const hil::EncoderEdge& x : e) {
        const int pin = s == 0 ? (x.channel_b ? 4 : 2) : (x.channel_b ? 7 : 3);
        const bool level = x.level;
        rig.avr->schedule(rig.avr->cycle_at(x.t_s), [&rig, pin, level] { rig.avr->set_input('D', pin, level); });
      }
      pos[s] += p[s];
    }
    rig.run_ms(1);
  }
  const auto r = rig.transact({'C'}, 15);
  ASSERT_EQ(r.size(), 15u);
  EXPECT_EQ(static_cast<int32_t>(hil_test::u32(r, 1)), pos[0]);
  EXPECT_EQ(static_cast<int32_t>(hil_test::u32(r, 5)), pos[1]);
  EXPECT_EQ(hil_test::u16(r, 9), 0u) << "quadrature errors";
}

// Tests board::decoded_count (the in-process controller's view of the encoders) against a step-by-step
// run of firmware/encoders.h's ISR rule: on every change of A, +1 if A != B, else −1.
TEST(Pins, X2DecodedCountMatchesTheFirmwareIsrRule) {
  int64_t fw_count = 0;
  sim::QuadratureLevels prev = sim::quadrature_levels(0);
  const int64_t walk[] = {1, 2, 3, 4, 5, 6, 5, 4, 3, 2, 1, 0, -1, -2, -3, -4, -5, -6, -7, -6, -5, -4, 1000};
  int64_t q = 0;
  for (int64_t target : walk) {
    while (q != target) {
      q += target > q ? 1 : -1;
      const sim::QuadratureLevels now = sim::quadrature_levels(q);
      if (now.a != prev.a) fw_count += (now.a != now.b) ? 1 : -1;
      prev = now;
      ASSERT_EQ(sim::board::decoded_count(q), fw_count) << "q " << q;
      ASSERT_EQ(sim::board::decoded_count(q, true), q);
    }
  }
}

}  // namespace
