// Tests of hil::UartLink (host ↔ firmware serial pacing) with the bridge's test firmware.
#include "hil/uart_link.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/hil/testfw.h"

namespace {

using hil_test::TestRig;

// Tests that the pacing interval is the slower of the host's 8N1 byte time and simavr's byte time for the
// firmware's UBRR: 16 MHz · 10 / 115200 = 1389 cycles; (16 + 1) · 8 · 11 bits = 1496 with U2X, UBRR 16.
TEST(UartLink, PacesAtTheSlowerOfHostAndSimavrByteTimes) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  EXPECT_EQ(rig.avr->uart_cycles_per_byte(), 0u) << "before set-up the receiver is off";
  EXPECT_EQ(rig.link->interval_cycles(), 1389u);
  rig.run_ms(1);
  EXPECT_EQ(rig.avr->uart_cycles_per_byte(), 1496u);
  EXPECT_EQ(rig.link->interval_cycles(), 1496u);
  // A slower host wins: 9600 baud is 16667 cycles per byte.
  hil::UartLinkParams slow;
  slow.host_baud = 9600;
  hil::UartLink slow_link(*rig.avr, slow);
  EXPECT_EQ(slow_link.interval_cycles(), 16667u);
}

// Tests that 600 bytes queued at once reach the firmware unchanged, in order, none lost (its 64-byte receive
// ring never overflows), and no faster than one per interval.
TEST(UartLink, DeliversABurstWithoutLossAtTheWireRate) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.run_ms(1);
  std::mt19937 gen(3);
  std::vector<uint8_t> payload(600);
  for (uint8_t& b : payload) b = static_cast<uint8_t>(gen());
  std::vector<uint8_t> cmd = {'X', static_cast<uint8_t>(payload.size() & 0xFF), static_cast<uint8_t>(payload.size() >> 8)};
  cmd.insert(cmd.end(), payload.begin(), payload.end());
  const uint64_t c0 = rig.avr->cycle();
  rig.send(cmd);
  ASSERT_TRUE(rig.wait_rx(0, payload.size(), 200));
  EXPECT_EQ(std::vector<uint8_t>(rig.rx.begin(), rig.rx.begin() + static_cast<long>(payload.size())), payload);
  EXPECT_EQ(rig.link->sent(), cmd.size());
  // 603 bytes at ≥ 1496 cycles each: the last echo cannot come before 602 intervals.
  EXPECT_GE(rig.rx_cycles.back() - c0, 602u * 1496u);
  const auto g = rig.transact({'G'}, 7);
  ASSERT_EQ(g.size(), 7u);
  EXPECT_EQ(hil_test::u16(g, 5), 0u) << "receive-ring overflows in the firmware";
}

// Tests that bytes queued before the firmware has switched its receiver on wait instead of being lost.
TEST(UartLink, WaitsForTheReceiver) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.send({'X', 3, 0, 'a', 'b', 'c'});  // at cycle 0, before set-up
  ASSERT_TRUE(rig.wait_rx(0, 3, 20));
  EXPECT_EQ(rig.rx[0], 'a');
  EXPECT_EQ(rig.rx[2], 'c');
}

// Tests that the firmware's bytes come back in order with the cycle of each UDR write: the firmware's own
// clock (micros(), Timer0) advances by the same time as those cycles.
TEST(UartLink, ReportsFirmwareBytesWithTheirCycle) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.run_ms(1);
  const auto a = rig.transact({'M'}, 5);
  const uint64_t ca = rig.rx_cycles[rig.rx_cycles.size() - 5];
  rig.run_ms(5);
  const auto b = rig.transact({'M'}, 5);
  const uint64_t cb = rig.rx_cycles[rig.rx_cycles.size() - 5];
  ASSERT_EQ(a.size(), 5u);
  ASSERT_EQ(b.size(), 5u);
  EXPECT_EQ(a[0], 'm');
  EXPECT_EQ(rig.link->received(), 10u);
  for (size_t i = 1; i < rig.rx_cycles.size(); ++i) EXPECT_GE(rig.rx_cycles[i], rig.rx_cycles[i - 1]);
  const double dus = static_cast<double>(hil_test::u32(b, 1)) - static_cast<double>(hil_test::u32(a, 1));
  EXPECT_NEAR(dus, static_cast<double>(cb - ca) / 16.0, 8.0);  // micros() has 4 µs steps
}

}  // namespace
