// Tests of core/scan: angle bookkeeping of the stepper-swept range scan, status 4, clamping, capacity,
// index handling and the Serial Monitor line.
#include "core/scan.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

namespace {

// 8 steps per revolution (45° each) keeps the hand bookkeeping small.
constexpr core::real kStep = core::kTwoPi / 8.0f;
const core::ScanConfig kConfig{kStep, 1.2f};

// Tests the steps-per-revolution rounding for common steppers and bad steps.
TEST(Scan, StepsPerRevolution) {
  EXPECT_EQ(core::scan_steps_per_revolution(core::kTwoPi / 200.0f), 200);
  EXPECT_EQ(core::scan_steps_per_revolution(1.8f * core::kPi / 180.0f), 200);
  EXPECT_EQ(core::scan_steps_per_revolution(2.4f * core::kPi / 180.0f), 150);
  EXPECT_EQ(core::scan_steps_per_revolution(kStep), 8);
  EXPECT_EQ(core::scan_steps_per_revolution(core::kTwoPi), 1);
  EXPECT_EQ(core::scan_steps_per_revolution(0.0f), 0);
  EXPECT_EQ(core::scan_steps_per_revolution(NAN), 0);
}

// Tests that an invalid configuration leaves the assembler inert instead of misbehaving.
TEST(Scan, InvalidConfigIsInert) {
  for (const core::ScanConfig& bad : {core::ScanConfig{0.0f, 1.2f}, core::ScanConfig{NAN, 1.2f},
                                      core::ScanConfig{7.0f, 1.2f}, core::ScanConfig{kStep, 0.0f},
                                      core::ScanConfig{kStep, 70.0f}, core::ScanConfig{kStep, INFINITY}}) {
    core::ScanAssembler<16> a(bad);
    EXPECT_FALSE(a.config_ok());
    a.on_index();
    const core::ScanPoint p = a.add_reading(500, 0);
    EXPECT_FALSE(p.valid);
    EXPECT_EQ(a.current_info().points, 0);
    EXPECT_FALSE(a.has_complete());
  }
  EXPECT_TRUE(core::scan_config_ok(kConfig));
}

// Tests that reading k after the index is at k·step and the ranges are stored in metres.
TEST(Scan, AngleSequence) {
  core::ScanAssembler<16> a(kConfig);
  ASSERT_TRUE(a.config_ok());
  EXPECT_EQ(a.steps_per_revolution(), 8);
  a.on_index();
  for (uint16_t k = 0; k < 8; ++k) {
    EXPECT_FLOAT_EQ(a.next_angle_rad(), k * core::kPi / 4.0f);
    const core::ScanPoint p = a.add_reading(static_cast<uint16_t>(100 + k), 0);
    EXPECT_FLOAT_EQ(p.angle_rad, k * core::kPi / 4.0f);
    EXPECT_FLOAT_EQ(p.range_m, (100 + k) / 1000.0f);
    EXPECT_TRUE(p.valid);
  }
  EXPECT_EQ(a.current_info().points, 8);
  EXPECT_FLOAT_EQ(a.current_point(3).angle_rad, 3 * core::kPi / 4.0f);
  EXPECT_FLOAT_EQ(a.current_point(3).range_m, 0.103f);
  EXPECT_FALSE(a.current_point(8).valid);  // out of range index
}

// Tests that the index closes the revolution, publishes it, and restarts at angle 0; the partial turn before
// the first index is discarded, and the published turn survives while the next one fills.
TEST(Scan, IndexReset) {
  core::ScanAssembler<16> a(kConfig);
  a.add_reading(900, 0);
  a.add_reading(901, 0);
  a.add_reading(902, 0);
  a.on_index();  // first index: the three unaligned points are dropped
  EXPECT_FALSE(a.has_complete());
  EXPECT_EQ(a.current_info().points, 0);
  EXPECT_TRUE(a.current_info().index_aligned);
  EXPECT_FLOAT_EQ(a.next_angle_rad(), 0.0f);
  for (uint16_t k = 0; k < 8; ++k) a.add_reading(static_cast<uint16_t>(200 + k), 0);
  a.on_index();
  ASSERT_TRUE(a.has_complete());
  EXPECT_EQ(a.revolutions(), 1u);
  const core::ScanRevolutionInfo info = a.complete_info();
  EXPECT_EQ(info.points, 8);
  EXPECT_EQ(info.steps, 8);
  EXPECT_EQ(info.invalid, 0);
  EXPECT_TRUE(info.index_aligned);
  EXPECT_TRUE(info.closed_by_index);
  EXPECT_FALSE(info.overflowed);
  EXPECT_EQ(a.current_info().points, 0);
  EXPECT_FLOAT_EQ(a.next_angle_rad(), 0.0f);
  // Fill part of the next turn: the complete one is untouched.
  a.add_reading(50, 0);
  a.add_reading(51, 0);
  for (uint16_t k = 0; k < 8; ++k) {
    EXPECT_FLOAT_EQ(a.complete_point(k).range_m, (200 + k) / 1000.0f);
    EXPECT_FLOAT_EQ(a.complete_point(k).angle_rad, k * kStep);
  }
  EXPECT_FLOAT_EQ(a.current_point(1).range_m, 0.051f);
  EXPECT_EQ(a.missed_index_count(), 0);
}

// Tests that status 4 stores an invalid "no return" point at max range and the angle still advances (the
// sketch's lag bug is not reproduced); other statuses are valid as in the sketch.
TEST(Scan, Status4IsNoReturnAndAngleAdvances) {
  core::ScanAssembler<16> a(kConfig);
  a.on_index();
  a.add_reading(300, 0);
  const core::ScanPoint bad = a.add_reading(8190, core::kRangeStatusPhaseFail);
  EXPECT_FALSE(bad.valid);
  EXPECT_FLOAT_EQ(bad.angle_rad, kStep);
  EXPECT_FLOAT_EQ(bad.range_m, 1.2f);
  const core::ScanPoint after = a.add_reading(310, 2);  // signal fail: valid per the sketch's != 4 test
  EXPECT_TRUE(after.valid);
  EXPECT_FLOAT_EQ(after.angle_rad, 2 * kStep);
  EXPECT_EQ(a.current_info().points, 3);
  EXPECT_EQ(a.current_info().invalid, 1);
  EXPECT_FALSE(a.current_point(1).valid);
  EXPECT_TRUE(a.current_point(2).valid);
}

// Tests that ranges above max_range are clamped to it and ranges at or below pass unchanged.
TEST(Scan, ClampsToMaxRange) {
  core::ScanAssembler<16> a(kConfig);
  EXPECT_EQ(a.max_range_mm(), 1200);
  a.on_index();
  EXPECT_FLOAT_EQ(a.add_reading(2000, 0).range_m, 1.2f);
  EXPECT_FLOAT_EQ(a.add_reading(65535, 0).range_m, 1.2f);
  EXPECT_FLOAT_EQ(a.add_reading(1200, 0).range_m, 1.2f);
  EXPECT_FLOAT_EQ(a.add_reading(1199, 0).range_m, 1.199f);
  EXPECT_FLOAT_EQ(a.add_reading(0, 0).range_m, 0.0f);
  EXPECT_TRUE(a.current_point(1).valid);
}

// Tests that readings beyond the capacity are not stored (nothing written past the end), the turn is
// flagged, and the angle keeps advancing.
TEST(Scan, CapacityOverflow) {
  struct Guarded {
    uint32_t before = 0xDEADBEEF;
    core::ScanAssembler<4> a{kConfig};
    uint32_t after = 0xCAFEF00D;
  } g;
  g.a.on_index();
  for (uint16_t k = 0; k < 8; ++k) {
    const core::ScanPoint p = g.a.add_reading(static_cast<uint16_t>(400 + k), 0);
    EXPECT_FLOAT_EQ(p.angle_rad, k * kStep);
  }
  EXPECT_EQ(g.a.current_info().points, 4);
  EXPECT_EQ(g.a.current_info().steps, 8);
  EXPECT_TRUE(g.a.current_info().overflowed);
  g.a.on_index();
  ASSERT_TRUE(g.a.has_complete());
  EXPECT_TRUE(g.a.complete_info().overflowed);
  EXPECT_EQ(g.a.complete_info().points, 4);
  for (uint16_t k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(g.a.complete_point(k).range_m, (400 + k) / 1000.0f);
  EXPECT_FALSE(g.a.complete_point(4).valid);
  EXPECT_EQ(g.before, 0xDEADBEEFu);
  EXPECT_EQ(g.after, 0xCAFEF00Du);
  EXPECT_EQ(g.a.capacity(), 4);
}

// Tests that a full turn of steps without an index closes the turn as a missed index, the next reading is
// at angle 0 of a new unaligned turn, and a late index shortly after re-synchronises the angle.
TEST(Scan, MissedIndex) {
  core::ScanAssembler<16> a(kConfig);
  a.on_index();
  for (uint16_t k = 0; k < 8; ++k) a.add_reading(static_cast<uint16_t>(500 + k), 0);
  EXPECT_FALSE(a.has_complete());
  const core::ScanPoint ninth = a.add_reading(600, 0);  // would be at 2π: no index came
  EXPECT_EQ(a.missed_index_count(), 1);
  ASSERT_TRUE(a.has_complete());
  EXPECT_FALSE(a.complete_info().closed_by_index);
  EXPECT_TRUE(a.complete_info().index_aligned);
  EXPECT_EQ(a.complete_info().points, 8);
  EXPECT_FLOAT_EQ(ninth.angle_rad, 0.0f);
  EXPECT_FALSE(a.current_info().index_aligned);
  EXPECT_EQ(a.current_info().points, 1);
  a.add_reading(601, 0);
  a.on_index();  // one step late: re-sync, the two stub points are dropped
  EXPECT_EQ(a.spurious_index_count(), 0);
  EXPECT_EQ(a.revolutions(), 1u);
  EXPECT_EQ(a.current_info().points, 0);
  EXPECT_TRUE(a.current_info().index_aligned);
  EXPECT_FLOAT_EQ(a.next_angle_rad(), 0.0f);
}

// Tests that without any index the turns are still closed by the wrap, marked unaligned.
TEST(Scan, NoIndexEver) {
  core::ScanAssembler<16> a(kConfig);
  for (uint16_t k = 0; k < 17; ++k) a.add_reading(700, 0);
  EXPECT_EQ(a.missed_index_count(), 2);
  EXPECT_EQ(a.revolutions(), 2u);
  EXPECT_FALSE(a.complete_info().index_aligned);
  EXPECT_FALSE(a.complete_info().closed_by_index);
  EXPECT_EQ(a.current_info().points, 1);
}

// Tests that a second index within half a turn of an index (the other edge of the magnet) is ignored.
TEST(Scan, SecondEdgeIgnored) {
  core::ScanAssembler<16> a(kConfig);
  a.on_index();
  a.add_reading(800, 0);
  a.add_reading(801, 0);
  a.on_index();
  EXPECT_EQ(a.spurious_index_count(), 1);
  EXPECT_EQ(a.current_info().points, 2);
  EXPECT_FLOAT_EQ(a.next_angle_rad(), 2 * kStep);
  EXPECT_FALSE(a.has_complete());
  // At half a turn (4 of 8 steps) an index is accepted as a (short) revolution.
  a.add_reading(802, 0);
  a.add_reading(803, 0);
  a.on_index();
  ASSERT_TRUE(a.has_complete());
  EXPECT_EQ(a.complete_info().points, 4);
}

// Tests the paper's "angle,range," line with the angle at one decimal.
TEST(Scan, ConsoleLine) {
  char buf[32];
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, 12.34f, 340), 9);
  EXPECT_STREQ(buf, "12.3,340,");
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, 0.0f, 0), 6);
  EXPECT_STREQ(buf, "0.0,0,");
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, 359.96f, 8190), 11);
  EXPECT_STREQ(buf, "360.0,8190,");
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, 1.76f, 65535), 10);
  EXPECT_STREQ(buf, "1.8,65535,");
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, -0.04f, 5), 6);
  EXPECT_STREQ(buf, "0.0,5,");
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, -12.26f, 5), 8);
  EXPECT_STREQ(buf, "-12.3,5,");
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, -999999.0f + 0.06f, 65535), 16);
  EXPECT_STREQ(buf, "-999998.9,65535,");
}

// Tests that the formatter never writes past n and writes all or nothing.
TEST(Scan, ConsoleLineTruncationSafety) {
  char buf[16];
  // "12.3,340," needs 10 bytes with the NUL.
  memset(buf, 'x', sizeof buf);
  EXPECT_EQ(core::format_console_line(buf, 10, 12.34f, 340), 9);
  EXPECT_STREQ(buf, "12.3,340,");
  for (size_t n = 1; n < 10; ++n) {
    memset(buf, 'x', sizeof buf);
    EXPECT_EQ(core::format_console_line(buf, n, 12.34f, 340), 0) << n;
    EXPECT_EQ(buf[0], '\0');
    for (size_t i = 1; i < sizeof buf; ++i) EXPECT_EQ(buf[i], 'x') << "n " << n << " byte " << i;
  }
  memset(buf, 'x', sizeof buf);
  EXPECT_EQ(core::format_console_line(buf, 0, 12.34f, 340), 0);
  EXPECT_EQ(buf[0], 'x');
  EXPECT_EQ(core::format_console_line(nullptr, 10, 12.34f, 340), 0);
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, NAN, 1), 0);
  EXPECT_STREQ(buf, "");
  EXPECT_EQ(core::format_console_line(buf, sizeof buf, 1.0e7f, 1), 0);
}

// Tests the formatter against the C library's %.1f on a sweep of angles away from rounding ties.
TEST(Scan, ConsoleLineMatchesPrintf) {
  char ours[32];
  char ref[32];
  for (int k = -3600; k <= 3600; k += 7) {
    const core::real angle = static_cast<core::real>(k) / 10.0f + (k < 0 ? -0.03f : 0.03f);
    const uint16_t range = static_cast<uint16_t>((k + 3600) * 9);
    const int len = core::format_console_line(ours, sizeof ours, angle, range);
    const int ref_len = std::snprintf(ref, sizeof ref, "%.1f,%u,", static_cast<double>(angle), range);
    EXPECT_EQ(len, ref_len);
    EXPECT_STREQ(ours, ref);
  }
}

}  // namespace
