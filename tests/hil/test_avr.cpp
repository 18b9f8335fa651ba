// Tests of hil::Avr, the simavr wrapper, against the bridge's test firmware (tests/hil/fw/testfw.c).
#include "hil/avr.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "tests/hil/testfw.h"

namespace {

using hil_test::TestRig;
using hil_test::u16;
using hil_test::u32;

// Tests that a missing file, a non-ELF file and an ELF for another machine give one-line FirmwareErrors.
TEST(Avr, BadFirmwareFilesFailWithOneLine) {
  EXPECT_THROW(hil::Avr("/nonexistent/georover.elf"), hil::FirmwareError);
  const std::string text = testing::TempDir() + "/not_an_elf.elf";
  {
    std::ofstream f(text);
    f << "this is not firmware\n";
  }
  try {
    hil::Avr a(text);
    FAIL() << "accepted a text file";
  } catch (const hil::FirmwareError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("not an ELF"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  // The test binary itself is an x86-64 ELF: right format, wrong machine.
  try {
    hil::Avr a("/proc/self/exe");
    FAIL() << "accepted a host executable";
  } catch (const hil::FirmwareError& e) {
    EXPECT_NE(std::string(e.what()).find("not an AVR"), std::string::npos) << e.what();
  }
}

// Tests that simulated time is the cycle count at 16 MHz and that run_until stops within one instruction.
TEST(Avr, RunsToTheRequestedCycle) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  hil::Avr avr(fw);
  EXPECT_EQ(avr.cycle_at(1e-3), 16000u);
  ASSERT_TRUE(avr.run_until(160000));
  EXPECT_GE(avr.cycle(), 160000u);
  EXPECT_LT(avr.cycle(), 160000u + 5u);  // the longest AVR instruction takes 5 cycles
  EXPECT_NEAR(avr.time_s(), 0.01, 1e-6);
  EXPECT_FALSE(avr.halted());
}

// Tests that events run at their exact cycle, in order, including events scheduled from an event.
TEST(Avr, EventsRunAtTheirCycleInOrder) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  hil::Avr avr(fw);
  std::vector<std::pair<int, uint64_t>> seen;
  avr.schedule(5000, [&] { seen.push_back({2, avr.cycle()}); });
  avr.schedule(1000, [&] {
    seen.push_back({1, avr.cycle()});
    avr.schedule(1500, [&] { seen.push_back({11, avr.cycle()}); });
  });
  avr.schedule(5000, [&] { seen.push_back({3, avr.cycle()}); });
  ASSERT_TRUE(avr.run_until(10000));
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0].first, 1);
  EXPECT_EQ(seen[1].first, 11);
  EXPECT_EQ(seen[2].first, 2);
  EXPECT_EQ(seen[3].first, 3);
  // An event runs between instructions: at its cycle or within the one instruction that spans it.
  EXPECT_LT(seen[0].second - 1000, 5u);
  EXPECT_LT(seen[1].second - 1500, 5u);
  EXPECT_LT(seen[2].second - 5000, 5u);
}

// Tests that every main loop of the test firmware executes one WDR and that the kicks are counted.
TEST(Avr, CountsWatchdogKicks) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.run_ms(5);
  const uint64_t kicks = rig.avr->wdr_count();
  EXPECT_GT(kicks, 1000u);  // an idle loop is a few dozen cycles: thousands of kicks in 5 ms
  // The firmware's own loop counter ('G') agrees with the kick count (one WDR per loop).
  const auto r = rig.transact({'G'}, 7);
  ASSERT_EQ(r.size(), 7u);
  EXPECT_EQ(r[0], 'g');
  const uint32_t loops = u32(r, 1);
  EXPECT_NEAR(static_cast<double>(loops), static_cast<double>(rig.avr->wdr_count()), 0.01 * loops + 50);
}

// Tests that an ADC input set in millivolts reads back with simavr's transfer function mv·1023/5000.
TEST(Avr, AdcReadsMillivolts) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.run_ms(1);
  const uint32_t mv[4] = {0, 1234, 2500, 5000};
  for (int ch = 0; ch < 4; ++ch) rig.avr->set_adc_mv(ch, mv[ch]);
  const auto r = rig.transact({'A'}, 9);
  ASSERT_EQ(r.size(), 9u);
  EXPECT_EQ(r[0], 'a');
  for (int ch = 0; ch < 4; ++ch) EXPECT_EQ(u16(r, 1 + 2 * ch), mv[ch] * 1023u / 5000u) << "A" << ch;
}

// Tests that set_input survives the firmware's pull-up writes: each host edge on the pulled-up D8 and D13
// gives exactly one pin-change interrupt, and only falling edges are counted by the firmware.
TEST(Avr, ExternalInputsGiveOneInterruptPerEdge) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.run_ms(1);
  rig.avr->set_input('B', 0, true);
  rig.avr->set_input('B', 5, true);
  rig.run_ms(0.2);
  for (int i = 0; i < 7; ++i) {
    rig.avr->set_input('B', 0, false);
    rig.run_ms(0.1);
    rig.avr->set_input('B', 0, true);
    rig.run_ms(0.1);
  }
  for (int i = 0; i < 3; ++i) {
    rig.avr->set_input('B', 5, false);
    rig.run_ms(0.1);
    // The firmware writes PORTB (a step pulse) while the line is low: it must stay low.
    if (i == 0) {
      const auto s = rig.transact({'S', 1, 1}, 1);
      ASSERT_EQ(s.size(), 1u);
    }
    rig.avr->set_input('B', 5, true);
    rig.run_ms(0.1);
  }
  const auto r = rig.transact({'C'}, 15);
  ASSERT_EQ(r.size(), 15u);
  EXPECT_EQ(u16(r, 11), 7u) << "index falls";
  EXPECT_EQ(u16(r, 13), 3u) << "geiger falls";
}

// Tests that output pins the firmware drives are reported on change, with the level.
TEST(Avr, WatchesOutputPins) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  rig.run_ms(1);  // set-up done: the pins are outputs and low
  std::vector<std::pair<bool, uint64_t>> step, dir;
  rig.avr->watch_output('B', 3, [&](bool v) { step.push_back({v, rig.avr->cycle()}); });
  rig.avr->watch_output('B', 4, [&](bool v) { dir.push_back({v, rig.avr->cycle()}); });
  const auto s = rig.transact({'S', 4, 1}, 1, 50);
  ASSERT_EQ(s.size(), 1u);
  ASSERT_EQ(dir.size(), 1u);
  EXPECT_TRUE(dir[0].first);
  ASSERT_EQ(step.size(), 8u);  // 4 × (rise, fall)
  for (size_t i = 0; i < step.size(); ++i) EXPECT_EQ(step[i].first, i % 2 == 0);
  // 500 µs high (the firmware's micros() has 4 µs steps).
  EXPECT_NEAR(static_cast<double>(step[1].second - step[0].second) / 16.0, 500.0, 12.0);
}

// Tests the code symbols from the ELF: main and the ISRs are there, sorted, and a PC inside the running
// main loop resolves to main (the test firmware spends its idle time there).
TEST(Avr, CodeSymbolsResolveTheProgramCounter) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  hil::Avr avr(fw);
  const auto& syms = avr.code_symbols();
  ASSERT_FALSE(syms.empty());
  for (size_t i = 1; i < syms.size(); ++i) EXPECT_LE(syms[i - 1].first, syms[i].first);
  bool has_main = false, has_isr = false;
  for (const auto& s : syms) {
    has_main |= s.second == "main";
    has_isr |= s.second == "__vector_18";  // USART_RX
    EXPECT_FALSE(s.second.size() > 4 && s.second.rfind("__", 0) == 0 && s.second.substr(s.second.size() - 2) == "__") << s.second;
  }
  EXPECT_TRUE(has_main);
  EXPECT_TRUE(has_isr);
  ASSERT_TRUE(avr.run_until(16000));
  int in_main = 0;
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(avr.run_until(avr.cycle() + 37));
    in_main += avr.symbol_at(avr.pc()) == "main";
  }
  EXPECT_GT(in_main, 10);  // the rest: the UART ring read and the Timer0 interrupt
}

}  // namespace
