// Tests of the emulated I2C devices (hil/twi_devices.h): register semantics on their own, then over the
// TWI bus with the test firmware's polled TWI master (repeated starts, burst reads, NACKs).
#include "hil/twi_devices.h"

#include <gtest/gtest.h>

#include <iterator>

#include <cmath>

#include "firmware/lm75.h"
#include "firmware/mpu6050.h"
#include "firmware/vl53l0x.h"
#include "sim/run/runner.h"
#include "sim/sensors/sensor_imu.h"
#include "tests/hil/testfw.h"

namespace {

using hil_test::TestRig;

// A register read through the pointer protocol: write the pointer, read n bytes.
std::vector<uint8_t> read_regs(hil::I2cDevice& d, uint8_t reg, int n) {
  d.start(false);
  d.write_byte(reg);
  d.start(true);
  std::vector<uint8_t> out;
  for (int i = 0; i < n; ++i) out.push_back(d.read_byte());
  d.stop();
  return out;
}

void write_reg(hil::I2cDevice& d, uint8_t reg, uint8_t v) {
  d.start(false);
  d.write_byte(reg);
  d.write_byte(v);
  d.stop();
}

struct RangerFixture {
  double now = 0;
  double measured_at = -1;
  sim::RangeReading next;
  hil::Vl53l0xDevice dev{[this] { return now; },
                         [this](double t) {
                           measured_at = t;
                           return next;
                         }};
};

// Tests the VL53L0X single shot: model id, not done before one timing budget, done after it with status
// 11 << 3 and the big-endian range, cleared by SYSTEM_INTERRUPT_CLEAR. The budget at power-up (ST's tuned
// registers, every step on), by ST's arithmetic: macro periods 53,384 ns (pre-range VCSEL 14 PCLKs) and
// 38,131 ns (final range, 10 PCLKs); MSRC 38 MCLKs = 2,029 µs, pre-range 151 = 8,061 µs, final range
// 509 − 151 = 358 MCLKs = 13,651 µs; 1,910 + 960 + (2,029 + 590) + 2·(2,029 + 690) + (8,061 + 660) +
// (13,651 + 550) = 33,849 µs.
TEST(Vl53l0xDevice, SingleShotCompletesOneBudgetLater) {
  RangerFixture f;
  EXPECT_EQ(read_regs(f.dev, 0xC0, 1)[0], 0xEE);
  EXPECT_EQ(f.dev.budget_us(), 33849u);
  f.next.valid = true;
  f.next.status = sim::RangeStatus::kValid;
  f.next.range_mm = 1234;
  f.now = 1.000;
  write_reg(f.dev, 0x00, 0x01);
  EXPECT_DOUBLE_EQ(f.measured_at, 1.000);
  f.now = 1.0338;
  EXPECT_EQ(read_regs(f.dev, 0x13, 1)[0] & 0x07, 0);
  f.now = 1.03385;
  EXPECT_NE(read_regs(f.dev, 0x13, 1)[0] & 0x07, 0);
  EXPECT_EQ(read_regs(f.dev, 0x14, 1)[0], 11 << 3);
  const auto mm = read_regs(f.dev, 0x1E, 2);
  EXPECT_EQ(mm[0] << 8 | mm[1], 1234);
  write_reg(f.dev, 0x0B, 0x01);
  EXPECT_EQ(read_regs(f.dev, 0x13, 1)[0], 0);
}

// Tests the shot length against the sequence and timeout registers: MSRC and TCC off (0x01 = 0xE8)
// without a new final-range timeout shortens the shot to 1,910 + 960 + 2·(2,029 + 690) + (8,061 + 660) +
// (13,651 + 550) = 31,230 µs; the API's recomputation keeps the tuned 33,849 µs budget by a final-range
// timeout of 33,849 − 17,579 = 16,270 µs = 427 MCLKs + 151 (pre-range) = 578, encoded 0x0290 (144·2² + 1 =
// 577 MCLKs), which gives 577 − 151 = 426 MCLKs = 16,244 µs: 33,823 µs. The firmware's constants give
// the same register. Then the part's timing error and the per-shot spread.
TEST(Vl53l0xDevice, ShotLengthFollowsTheTimingRegisters) {
  RangerFixture f;
  write_reg(f.dev, 0x01, 0xE8);
  EXPECT_EQ(f.dev.budget_us(), 31230u);
  constexpr fw::Vl53l0xTimingRegs kRun{0xE8, 0x06, 0x04, 0x25, 0x0096, 0x01FE};
  EXPECT_EQ(fw::vl53l0x_final_range_timeout_reg(kRun, 33849), 0x0290);
  write_reg(f.dev, 0x71, 0x02);
  write_reg(f.dev, 0x72, 0x90);
  EXPECT_EQ(f.dev.budget_us(), 33823u);
  f.next.valid = true;
  write_reg(f.dev, 0x00, 0x01);
  EXPECT_NEAR(f.dev.last_shot_s(), 0.033823, 1e-9);

  sim::RangeReading ok;
  ok.valid = true;
  hil::Vl53l0xShotTiming timing;
  timing.clock_error = 0.05;
  timing.shot_jitter_s = 0.002;
  timing.seed = 3;
  double now = 0;
  hil::Vl53l0xDevice slow([&] { return now; }, [&](double) { return ok; }, timing);
  double lo = 1, hi = 0;
  for (int i = 0; i < 200; ++i) {
    write_reg(slow, 0x00, 0x01);
    lo = std::fmin(lo, slow.last_shot_s());
    hi = std::fmax(hi, slow.last_shot_s());
  }
  EXPECT_GE(lo, 0.033849 * 1.05);
  EXPECT_LE(hi, 0.033849 * 1.05 + 0.002);
  EXPECT_GT(hi - lo, 0.0018) << "the shots spread over the jitter";
  timing.clock_error = 0.6;
  EXPECT_THROW(hil::Vl53l0xDevice([&] { return now; }, [&](double) { return ok; }, timing), std::invalid_argument);
}

// Tests that no target reads as device status 4 with 8190 mm, which the firmware maps to RangeStatus 4,
// and that a dropout (no valid result) never completes.
TEST(Vl53l0xDevice, NoTargetAndDropout) {
  RangerFixture f;
  f.next.valid = true;
  f.next.status = sim::RangeStatus::kPhaseFail;
  f.next.range_mm = sim::kVl53l0xOutOfRangeMm;
  write_reg(f.dev, 0x00, 0x01);
  f.now = 0.05;
  const uint8_t st = read_regs(f.dev, 0x14, 1)[0];
  const auto mm = read_regs(f.dev, 0x1E, 2);
  EXPECT_EQ(st >> 3, 4);
  EXPECT_EQ(mm[0] << 8 | mm[1], 8190);
  EXPECT_EQ(fw::vl53l0x_range_status(st, static_cast<uint16_t>(mm[0] << 8 | mm[1])), 4);
  f.next.valid = false;
  write_reg(f.dev, 0x0B, 0x01);
  write_reg(f.dev, 0x00, 0x01);
  f.now = 10.0;
  EXPECT_EQ(read_regs(f.dev, 0x13, 1)[0], 0);
}

// Tests the VL53L0X's page register and init state: a page-1 write to 0x00 starts nothing; page 1 0x91
// holds the stop variable; the page-7 NVM handshake gives the SPAD info; calibrations (sequence 0x01 /
// 0x02) are not measurements; a measurement before ST's tuning, the reference SPADs and both calibrations
// counts as unconfigured, one without the stop variable written back as such.
TEST(Vl53l0xDevice, PagesNvmHandshakeAndInitState) {
  RangerFixture f;
  f.next.valid = true;
  f.next.status = sim::RangeStatus::kValid;
  f.next.range_mm = 700;
  write_reg(f.dev, 0xFF, 0x01);
  write_reg(f.dev, 0x00, 0x01);
  EXPECT_EQ(f.dev.measurements(), 0u);
  EXPECT_EQ(read_regs(f.dev, 0x91, 1)[0], hil::Vl53l0xDevice::kStopVariable);
  write_reg(f.dev, 0xFF, 0x07);
  EXPECT_EQ(read_regs(f.dev, 0x83, 1)[0], 0);
  write_reg(f.dev, 0x94, 0x6B);
  write_reg(f.dev, 0x83, 0x00);
  EXPECT_NE(read_regs(f.dev, 0x83, 1)[0], 0);
  EXPECT_EQ(read_regs(f.dev, 0x92, 1)[0], hil::Vl53l0xDevice::kSpadInfo);
  write_reg(f.dev, 0x81, 0x00);
  EXPECT_EQ(read_regs(f.dev, 0x92, 1)[0], 0);
  write_reg(f.dev, 0xFF, 0x00);
  EXPECT_EQ(read_regs(f.dev, 0xB0, 6), std::vector<uint8_t>(std::begin(hil::Vl53l0xDevice::kFactorySpadMap),
                                                            std::end(hil::Vl53l0xDevice::kFactorySpadMap)));
  // Unconfigured, no stop variable.
  write_reg(f.dev, 0x00, 0x01);
  EXPECT_EQ(f.dev.measurements(), 1u);
  EXPECT_EQ(f.dev.unconfigured_measurements(), 1u);
  EXPECT_EQ(f.dev.measurements_without_stop_variable(), 1u);
  write_reg(f.dev, 0x0B, 0x01);
  // The sentinels of the init, then the two calibrations.
  write_reg(f.dev, 0x78, 0x21);
  write_reg(f.dev, 0x7A, 0x0A);
  write_reg(f.dev, 0xB6, 0xB4);
  write_reg(f.dev, 0xFF, 0x01);
  write_reg(f.dev, 0x8E, 0x01);
  write_reg(f.dev, 0xFF, 0x00);
  EXPECT_FALSE(f.dev.configured());
  for (const uint8_t seq : {uint8_t{0x01}, uint8_t{0x02}}) {
    write_reg(f.dev, 0x01, seq);
    write_reg(f.dev, 0x00, seq == 0x01 ? 0x41 : 0x01);
    EXPECT_EQ(read_regs(f.dev, 0x13, 1)[0] & 0x07, 0);
    f.now += 0.001;
    EXPECT_NE(read_regs(f.dev, 0x13, 1)[0] & 0x07, 0);
    write_reg(f.dev, 0x0B, 0x01);
    write_reg(f.dev, 0x00, 0x00);
  }
  EXPECT_EQ(f.dev.calibrations(), 2u);
  EXPECT_EQ(f.dev.measurements(), 1u);
  EXPECT_TRUE(f.dev.configured());
  write_reg(f.dev, 0x01, 0xE8);
  write_reg(f.dev, 0xFF, 0x01);
  write_reg(f.dev, 0x91, hil::Vl53l0xDevice::kStopVariable);
  write_reg(f.dev, 0xFF, 0x00);
  write_reg(f.dev, 0x00, 0x01);
  EXPECT_EQ(f.dev.measurements(), 2u);
  EXPECT_EQ(f.dev.unconfigured_measurements(), 1u);
  EXPECT_EQ(f.dev.measurements_without_stop_variable(), 1u);
  f.now += 0.033;
  const auto mm = read_regs(f.dev, 0x1E, 2);
  EXPECT_EQ(mm[0] << 8 | mm[1], 700);
}

// Tests that for every sensor-model status the firmware's decoding of the emulated registers gives what
// the in-process controller is fed (sim::board::firmware_range_status).
TEST(Vl53l0xDevice, FirmwareDecodingMatchesTheInProcessMapping) {
  const sim::RangeStatus all[] = {sim::RangeStatus::kValid, sim::RangeStatus::kSigmaFail, sim::RangeStatus::kSignalFail,
                                  sim::RangeStatus::kMinRangeFail, sim::RangeStatus::kPhaseFail, sim::RangeStatus::kHardwareFail};
  for (sim::RangeStatus s : all) {
    for (uint16_t mm : {uint16_t{30}, uint16_t{1500}, uint16_t{8190}}) {
      const uint8_t reg = static_cast<uint8_t>(hil::Vl53l0xDevice::device_status(s) << 3);
      EXPECT_EQ(fw::vl53l0x_range_status(reg, mm), sim::board::firmware_range_status(s, mm)) << int(s) << " " << mm;
    }
  }
}

// Tests the MPU-6050: WHO_AM_I, asleep (zeros) after reset, the 14-byte burst after waking in the datasheet
// order and scale, the full-scale bits, and the firmware's conversion back to SI units.
TEST(Mpu6050Device, BurstReadScalesAndFullScaleBits) {
  hil::Mpu6050Device d;
  EXPECT_EQ(read_regs(d, 0x75, 1)[0], 0x68);
  d.set_sample({1.0, -2.0, 9.80665}, {0.1, -0.2, 0.5}, 30.0, true);
  for (uint8_t b : read_regs(d, 0x3B, 14)) EXPECT_EQ(b, 0) << "asleep";
  write_reg(d, 0x6B, 0x00);
  const auto raw = read_regs(d, 0x3B, 14);
  std::array<uint8_t, 14> bytes;
  std::copy(raw.begin(), raw.end(), bytes.begin());
  const sim::ImuRaw r = sim::imu_raw_from_register_bytes(bytes);
  EXPECT_EQ(r.accel[2], 16384);  // 1 g at ±2 g
  EXPECT_EQ(r.accel[0], static_cast<int16_t>(std::lround(1.0 / 9.80665 * 16384)));
  EXPECT_EQ(r.gyro[2], static_cast<int16_t>(std::lround(0.5 / (250.0 * M_PI / 180.0) * 32768)));
  EXPECT_EQ(r.temperature, static_cast<int16_t>(std::lround((30.0 - 36.53) * 340)));
  // The in-process controller converts the registers as firmware/mpu6050.cpp does (its scales are in
  // firmware/mpu6050.h: 16384 LSB per g, 131 LSB per °/s).
  EXPECT_FLOAT_EQ(sim::board::mpu_accel_mps2(r.accel[2]), r.accel[2] * (9.80665f / fw::kMpuAccelLsbPerG));
  EXPECT_NEAR(sim::board::mpu_accel_mps2(r.accel[0]), 1.0, 1e-3);
  EXPECT_FLOAT_EQ(sim::board::mpu_gyro_radps(r.gyro[2]), r.gyro[2] * (3.14159265358979f / 180.0f / fw::kMpuGyroLsbPerDps));
  EXPECT_NEAR(sim::board::mpu_gyro_radps(r.gyro[2]), 0.5, 0.5 * 0.001);  // 131 vs 32768/250 = 131.07 LSB: 0.05 %
  EXPECT_EQ(sim::board::mpu_accel_raw(1.0), r.accel[0]);
  // ±8 g (AFS_SEL 2) and ±1000 °/s (FS_SEL 2): a quarter of the counts.
  write_reg(d, 0x1C, 2 << 3);
  write_reg(d, 0x1B, 2 << 3);
  const auto raw8 = read_regs(d, 0x3B, 14);
  EXPECT_EQ(static_cast<int16_t>(raw8[4] << 8 | raw8[5]), 4096);
  EXPECT_NEAR(static_cast<int16_t>(raw8[12] << 8 | raw8[13]), r.gyro[2] / 4.0, 1.0);
  // DEVICE_RESET: asleep again, ranges back to ±2 g.
  write_reg(d, 0x6B, 0x80);
  EXPECT_TRUE(d.sleeping());
  EXPECT_DOUBLE_EQ(d.accel_full_scale_mps2(), 2.0 * 9.80665);
}

// Tests the LM75 register: 0.5 °C steps truncated towards −∞, two's complement, and the firmware's decoding.
TEST(Lm75Device, TemperatureRegister) {
  struct Case {
    double t;
    uint16_t reg;
    float fw;
  } cases[] = {{25.0, 0x1900, 25.0f}, {25.7, 0x1980, 25.5f}, {-0.2, 0xFF80, -0.5f}, {-25.0, 0xE700, -25.0f},
               {200.0, 0x7D00, 125.0f}, {-80.0, 0xC900, -55.0f}};
  for (const Case& c : cases) {
    EXPECT_EQ(hil::Lm75Device::temperature_register(c.t), c.reg) << c.t;
    EXPECT_EQ(sim::board::lm75_register(c.t), c.reg) << c.t;
    EXPECT_FLOAT_EQ(fw::lm75_celsius(static_cast<uint8_t>(c.reg >> 8), static_cast<uint8_t>(c.reg)), c.fw);
    EXPECT_FLOAT_EQ(sim::board::lm75_celsius(c.reg), c.fw);
  }
  hil::Lm75Device d;
  d.set_temperature(21.6, true);
  const auto b = read_regs(d, 0x00, 2);
  EXPECT_EQ(b[0], 21);
  EXPECT_EQ(b[1], 0x80);
}

// Tests the devices on the bus with the test firmware's TWI master: repeated-start reads, writes, burst
// reads with auto-increment, and a NACK for an absent address and for a device without a valid reading.
TEST(TwiBus, TalksToTheTestFirmware) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  TestRig rig(fw);
  double now = 0;
  hil::Vl53l0xDevice ranger([&] { return rig.avr->time_s(); },
                            [&](double t) {
                              now = t;
                              sim::RangeReading r;
                              r.valid = true;
                              r.status = sim::RangeStatus::kValid;
                              r.range_mm = 777;
                              return r;
                            });
  hil::Mpu6050Device mpu;
  hil::Lm75Device lm75;
  mpu.set_sample({0, 0, 9.80665}, {0, 0, 0.25}, 25, true);
  lm75.set_temperature(-3.2, true);
  hil::TwiBus bus([&](uint32_t m) { rig.avr->twi_reply(m); });
  bus.attach(&ranger);
  bus.attach(&mpu);
  bus.attach(&lm75);
  rig.avr->on_twi_output([&](uint32_t m) { bus.on_message(m); });
  rig.run_ms(1);

  auto t = rig.transact({'T', 0x68, 0x75, 1}, 3);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[1], 0) << "TWI status";
  EXPECT_EQ(t[2], 0x68);
  t = rig.transact({'U', 0x68, 0x6B, 0x00}, 2);
  EXPECT_EQ(t[1], 0);
  t = rig.transact({'T', 0x68, 0x3B, 14}, 16);
  ASSERT_EQ(t.size(), 16u);
  EXPECT_EQ(t[1], 0);
  EXPECT_EQ(t[6] << 8 | t[7], 16384) << "accel z, bytes 4..5 of the burst";
  EXPECT_EQ(static_cast<int16_t>(t[14] << 8 | t[15]), sim::imu_to_raw(0.25, 250.0 * M_PI / 180.0));
  t = rig.transact({'T', 0x48, 0x00, 2}, 4);
  EXPECT_EQ(t[1], 0);
  EXPECT_FLOAT_EQ(fw::lm75_celsius(t[2], t[3]), -3.5f);
  // VL53L0X: start, poll until done (the host decides the time), read and clear.
  t = rig.transact({'T', 0x29, 0xC0, 1}, 3);
  EXPECT_EQ(t[2], 0xEE);
  t = rig.transact({'U', 0x29, 0x00, 0x01}, 2);
  EXPECT_EQ(t[1], 0);
  const double started = now;
  EXPECT_GT(started, 0.0);
  t = rig.transact({'T', 0x29, 0x13, 1}, 3);
  EXPECT_EQ(t[2] & 7, 0) << "not done right after the start";
  rig.run_ms(34);
  t = rig.transact({'T', 0x29, 0x13, 1}, 3);
  EXPECT_NE(t[2] & 7, 0);
  t = rig.transact({'T', 0x29, 0x1E, 2}, 4);
  EXPECT_EQ(t[2] << 8 | t[3], 777);
  // NACKs: nobody at 0x50; the MPU without a valid sample.
  t = rig.transact({'N', 0x50}, 2);
  EXPECT_EQ(t[1], 0x20) << "SLA+W not acknowledged";
  mpu.set_sample({0, 0, 0}, {0, 0, 0}, 25, false);
  t = rig.transact({'T', 0x68, 0x75, 1}, 3);
  EXPECT_EQ(t[1], 0x20);
  EXPECT_GE(bus.nacks(), 2u);
  EXPECT_GT(bus.transactions(), 10u);
}

// Tests that a transaction takes its time on the bus at the bit rate the firmware set (TWBR = 12, 400 kHz:
// one SCL period = 16 + 2·12 = 40 cycles): a 14-byte register read is SLA+W, the register, a repeated
// START (one period), SLA+R and 14 data bytes, 9 periods per byte: 17·9 + 1 = 154 periods = 6,160 cycles
// from the SLA+W to the STOP, plus the test firmware's own time per step. simavr's own model (1 µs = 16
// cycles per bit, nothing for the repeated START and the SLA+W) takes 16·9·16 = 2,304 cycles.
TEST(TwiBus, TransactionsTakeTheirBusTimeAtTheBitRate) {
  HIL_REQUIRE_TEST_FIRMWARE(fw);
  uint64_t took[2] = {0, 0};
  for (const bool bit_rate : {true, false}) {
    hil::AvrParams ap;
    ap.twi_bit_rate_timing = bit_rate;
    TestRig rig(fw, ap);
    hil::Mpu6050Device mpu;
    hil::TwiBus bus([&](uint32_t m) { rig.avr->twi_reply(m); });
    bus.attach(&mpu);
    uint64_t first = 0, stop = 0;
    rig.avr->on_twi_output([&](uint32_t m) {
      const uint8_t msg = static_cast<uint8_t>(m >> 8);
      if ((msg & hil::Avr::kTwiStart) && first == 0) first = rig.avr->cycle();
      if (msg & hil::Avr::kTwiStop) stop = rig.avr->cycle();
      bus.on_message(m);
    });
    rig.run_ms(1);
    const auto t = rig.transact({'T', 0x68, 0x3B, 14}, 16);
    ASSERT_EQ(t.size(), 16u);
    EXPECT_EQ(t[1], 0) << "TWI status";
    ASSERT_GT(stop, first);
    took[bit_rate ? 0 : 1] = stop - first;
    if (bit_rate) {
      EXPECT_EQ(rig.avr->twi_scl_cycles(), 40u);
    }
  }
  EXPECT_GE(took[0], 154u * 40u);
  EXPECT_LT(took[0], 154u * 40u + 18u * 150u) << "the firmware's own time: under 150 cycles a step";
  EXPECT_GE(took[1], 16u * 9u * 16u);
  EXPECT_LT(took[1], 154u * 40u) << "simavr's own bus is faster than a real one";
  std::printf("14-byte read, SLA+W to STOP: %llu cycles at the bit rate, %llu with simavr's timing\n",
              static_cast<unsigned long long>(took[0]), static_cast<unsigned long long>(took[1]));
}

}  // namespace
