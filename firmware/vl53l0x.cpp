#include "firmware/vl53l0x.h"

#include "firmware/board_pins.h"
#include "firmware/config.h"
#include "firmware/i2c_bus.h"

namespace fw {
namespace {

constexpr uint8_t kRegSysrangeStart = 0x00;
constexpr uint8_t kRegInterruptConfigGpio = 0x0A;
constexpr uint8_t kRegInterruptClear = 0x0B;
constexpr uint8_t kRegResultInterruptStatus = 0x13;
constexpr uint8_t kRegResultRangeStatus = 0x14;
constexpr uint8_t kRegResultRangeMm = 0x1E;
constexpr uint8_t kRegI2cMode = 0x88;
constexpr uint8_t kRegVhvConfigPad = 0x89;
constexpr uint8_t kRegModelId = 0xC0;
constexpr uint8_t kModelId = 0xEE;

}  // namespace

bool Vl53l0x::init() {
  const uint8_t a = kI2cAddrVl53l0x;
  uint8_t v = 0;
  busy_ = false;
  fails_ = 0;
  present_ = i2c::read_reg(a, kRegModelId, &v) && v == kModelId &&
             i2c::read_reg(a, kRegVhvConfigPad, &v) && i2c::write_reg(a, kRegVhvConfigPad, v | 0x01) &&
             i2c::write_reg(a, kRegI2cMode, 0x00) && i2c::write_reg(a, kRegInterruptConfigGpio, 0x04) &&
             i2c::write_reg(a, kRegInterruptClear, 0x01);
  return present_;
}

bool Vl53l0x::start(uint16_t now_ms) {
  if (!present_) {
    if (static_cast<uint16_t>(now_ms - probed_ms_) < kSensorRetryMs) return false;
    probed_ms_ = now_ms;
    if (!init()) return false;
  }
  // A measurement still in flight (abandoned by the caller's new step) is simply restarted.
  busy_ = i2c::write_reg(kI2cAddrVl53l0x, kRegInterruptClear, 0x01) &&
          i2c::write_reg(kI2cAddrVl53l0x, kRegSysrangeStart, 0x01);
  if (!busy_) failed(now_ms);
  started_ms_ = now_ms;
  return busy_;
}

void Vl53l0x::failed(uint16_t now_ms) {
  busy_ = false;
  if (++fails_ >= kSensorFailLimit) {  // not a dropped transaction: treat as absent, probe once a second
    present_ = false;
    probed_ms_ = now_ms;
  }
}

Vl53l0x::Poll Vl53l0x::poll(uint16_t now_ms) {
  if (!busy_) return Poll::kIdle;
  const uint8_t a = kI2cAddrVl53l0x;
  uint8_t v = 0;
  // A failed status read (a dropped transaction) is retried next loop, like "not done yet".
  const bool read = i2c::read_reg(a, kRegResultInterruptStatus, &v);
  if (!read || (v & 0x07) == 0) {
    if (static_cast<uint16_t>(now_ms - started_ms_) < kRangeAbandonMs) return Poll::kBusy;
    failed(now_ms);  // never finished
    return Poll::kFailed;
  }
  uint8_t status = 0;
  uint8_t mm[2] = {0, 0};
  const bool ok = i2c::read_reg(a, kRegResultRangeStatus, &status) &&
                  i2c::read_regs(a, kRegResultRangeMm, mm, 2) && i2c::write_reg(a, kRegInterruptClear, 0x01);
  if (!ok) {
    failed(now_ms);
    return Poll::kFailed;
  }
  busy_ = false;
  fails_ = 0;
  range_mm_ = static_cast<uint16_t>(i2c::be16(mm));
  range_status_ = vl53l0x_range_status(status, range_mm_);
  return Poll::kDone;
}

}  // namespace fw

// Compile-time checks of the status mapping (every firmware build runs them).
static_assert(fw::vl53l0x_range_status(11 << 3, 500) == 0, "device status 11 is a valid range");
static_assert(fw::vl53l0x_range_status((11 << 3) | 0x07, 500) == 0, "bits 0..2 of 0x14 are not the status");
static_assert(fw::vl53l0x_range_status(4 << 3, 500) == 4, "device status 4 is not valid");
static_assert(fw::vl53l0x_range_status(0, 500) == 4, "device status 0 is not valid");
static_assert(fw::vl53l0x_range_status(11 << 3, 8190) == 4, "8190 mm is the no-target code");
static_assert(fw::vl53l0x_range_status(11 << 3, 8191) == 4, "8191 mm is the no-target code");
