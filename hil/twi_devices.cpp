#include "hil/twi_devices.h"

#include <cmath>
#include <stdexcept>

#include "firmware/vl53l0x.h"
#include "hil/avr.h"
#include "sim/run/runner.h"
#include "sim/sensors/sensor_imu.h"

namespace hil {

// --- I2cDevice ------------------------------------------------------------------------------------------

void I2cDevice::start(bool read) {
  first_write_ = !read;
  first_read_ = read;
}

void I2cDevice::write_byte(uint8_t byte) {
  if (first_write_) {
    pointer_ = byte;
    first_write_ = false;
    return;
  }
  write_register(pointer_, byte);
  ++pointer_;
}

uint8_t I2cDevice::read_byte() {
  if (first_read_) {
    begin_read();
    first_read_ = false;
  }
  const uint8_t v = read_register(pointer_);
  ++pointer_;
  return v;
}

// --- VL53L0X -------------------------------------------------------------------------------------------------

namespace {
constexpr uint8_t kSysrangeStart = 0x00, kInterruptClear = 0x0B, kInterruptStatus = 0x13, kRangeStatus = 0x14,
                  kRangeHigh = 0x1E, kRangeLow = 0x1F, kModelId = 0xC0;
}  // namespace

Vl53l0xDevice::Vl53l0xDevice(std::function<double()> now_s, std::function<sim::RangeReading(double)> measure,
                             const Vl53l0xShotTiming& timing)
    : I2cDevice(kAddress), now_s_(std::move(now_s)), measure_(std::move(measure)), timing_(timing), rng_(timing.seed) {
  if (!now_s_ || !measure_) throw std::invalid_argument("hil::Vl53l0xDevice: needs a clock and a measurement");
  if (!(std::abs(timing.clock_error) <= 0.5) || !(timing.shot_jitter_s >= 0 && timing.shot_jitter_s <= 0.01))
    throw std::invalid_argument("hil::Vl53l0xDevice: clock_error must be in [-0.5, 0.5] and shot_jitter_s in [0, 0.01] s");
  // Timing registers at power-up: ST's tuned values with every sequence step on (assumed: the API writes
  // them all before ranging, so a real part's reset values never take part in a measurement).
  regs_[0][0x01] = 0xFF;
  regs_[0][0x46] = 0x25;
  regs_[0][0x50] = 0x06;
  regs_[0][0x51] = 0x00;
  regs_[0][0x52] = 0x96;
  regs_[0][0x70] = 0x04;
  regs_[0][0x71] = 0x01;
  regs_[0][0x72] = 0xFE;
  regs_[0][kModelId] = 0xEE;
  regs_[0][0xC1] = 0xAA;
  regs_[0][0xC2] = 0x10;
  regs_[0][0x84] = 0x11;  // GPIO_HV_MUX_ACTIVE_HIGH at power-up: bit 4 set (active high)
  for (int i = 0; i < 6; ++i) regs_[0][0xB0 + i] = kFactorySpadMap[i];
  regs_[1][0x91] = kStopVariable;
}

uint32_t Vl53l0xDevice::budget_us() const {
  const auto& r = regs_[0];
  return fw::vl53l0x_budget_us(fw::Vl53l0xTimingRegs{r[0x01], r[0x50], r[0x70], r[0x46], static_cast<uint16_t>(r[0x51] << 8 | r[0x52]),
                                                     static_cast<uint16_t>(r[0x71] << 8 | r[0x72])});
}

bool Vl53l0xDevice::configured() const {
  // Sentinels of ST's DefaultTuningSettings (page 0 0x78 = 0x21, 0x7A = 0x0A; page 1 0x8E = 0x01), the
  // reference-SPAD setup (0xB6 = 0xB4) and both reference calibrations.
  return regs_[0][0x78] == 0x21 && regs_[0][0x7A] == 0x0A && regs_[1][0x8E] == 0x01 && regs_[0][0xB6] == 0xB4 &&
         vhv_done_ && phase_done_;
}

uint8_t Vl53l0xDevice::device_status(sim::RangeStatus s) {
  switch (s) {
    case sim::RangeStatus::kValid: return 11;
    case sim::RangeStatus::kSigmaFail: return 7;
    case sim::RangeStatus::kSignalFail: return 5;
    case sim::RangeStatus::kMinRangeFail: return 10;
    case sim::RangeStatus::kPhaseFail: return 4;
    case sim::RangeStatus::kHardwareFail: return 1;
  }
  return 4;
}

bool Vl53l0xDevice::done() const {
  if (calibrating_) return now_s_() + 1e-12 >= done_at_s_;
  return measuring_ && result_.valid && now_s_() + 1e-12 >= done_at_s_;
}

uint8_t Vl53l0xDevice::read_register(uint8_t reg) {
  if (reg == 0xFF) return page_;
  if (page_ == 7 && reg == 0x83) return nvm_ready_ ? 0x10 : regs_[7][0x83];
  if (page_ == 7 && reg == 0x92) return nvm_ready_ ? kSpadInfo : 0x00;
  if (page_ != 0) return regs_[page_][reg];
  const bool d = done() && !calibrating_;
  switch (reg) {
    case kSysrangeStart: return 0;  // the start bit clears as soon as the measurement has begun
    case kInterruptStatus: return done() ? 0x04 : 0x00;
    case kRangeStatus: return d ? static_cast<uint8_t>(device_status(result_.status) << 3) : 0;
    case kRangeHigh: return d ? static_cast<uint8_t>(result_.range_mm >> 8) : 0;
    case kRangeLow: return d ? static_cast<uint8_t>(result_.range_mm & 0xFF) : 0;
    default: return regs_[0][reg];
  }
}

void Vl53l0xDevice::write_register(uint8_t reg, uint8_t value) {
  if (reg == 0xFF) {
    page_ = value & 0x07;
    return;
  }
  if (page_ != 0) {
    if (page_ == 1 && reg == 0x91 && value == kStopVariable) stop_restored_ = true;
    if (page_ == 7 && reg == 0x83 && value == 0x00 && regs_[7][0x94] == 0x6B) nvm_ready_ = true;
    if (page_ == 7 && reg == 0x81 && value == 0x00) nvm_ready_ = false;
    regs_[page_][reg] = value;
    return;
  }
  if (reg == kSysrangeStart) {
    if (!(value & 0x01)) return;
    const double t = now_s_();
    const uint8_t sequence = regs_[0][0x01];
    if (sequence == 0x01 || sequence == 0x02) {  // VL53L0X_perform_single_ref_calibration
      (sequence == 0x01 ? vhv_done_ : phase_done_) = true;
      calibrating_ = true;
      measuring_ = false;
      done_at_s_ = t + 0.001;
      ++calibrations_;
      return;
    }
    calibrating_ = false;
    if (!configured()) ++unconfigured_starts_;
    if (!stop_restored_) ++no_stop_starts_;
    stop_restored_ = false;
    result_ = measure_(t);
    last_shot_s_ = budget_us() * 1e-6 * (1.0 + timing_.clock_error) +
                   std::uniform_real_distribution<double>(0.0, timing_.shot_jitter_s)(rng_);
    done_at_s_ = t + last_shot_s_;
    measuring_ = true;
    ++starts_;
    return;
  }
  if (reg == kInterruptClear) {
    if (value & 0x01) measuring_ = calibrating_ = false;
    return;
  }
  if (reg == kModelId || reg == 0xC1 || reg == 0xC2) return;  // read-only identification
  regs_[0][reg] = value;
}

// --- MPU-6050 ------------------------------------------------------------------------------------------------

Mpu6050Device::Mpu6050Device() : I2cDevice(kAddress) { reset(); }

void Mpu6050Device::reset() {
  regs_.fill(0);
  regs_[0x6B] = 0x40;  // PWR_MGMT_1: SLEEP
  regs_[0x75] = 0x68;  // WHO_AM_I
}

void Mpu6050Device::set_sample(const std::array<double, 3>& a, const std::array<double, 3>& g, double temperature_c,
                               bool valid) {
  accel_ = a;
  gyro_ = g;
  temperature_c_ = temperature_c;
  set_present(valid);
}

double Mpu6050Device::accel_full_scale_mps2() const {
  return 2.0 * sim::kStandardGravity_mps2 * static_cast<double>(1 << ((regs_[0x1C] >> 3) & 3));
}

double Mpu6050Device::gyro_full_scale_radps() const {
  return 250.0 * sim::kDegToRad * static_cast<double>(1 << ((regs_[0x1B] >> 3) & 3));
}

std::array<uint8_t, 14> Mpu6050Device::data_bytes() const {
  sim::ImuRaw raw;
  if (!sleeping()) {
    for (int i = 0; i < 3; ++i) {
      raw.accel[i] = sim::imu_to_raw(accel_[i], accel_full_scale_mps2());
      raw.gyro[i] = sim::imu_to_raw(gyro_[i], gyro_full_scale_radps());
    }
    raw.temperature = sim::imu_temperature_to_raw(temperature_c_);
  }
  return sim::mpu6050_register_bytes(raw);
}

uint8_t Mpu6050Device::read_register(uint8_t reg) {
  if (reg >= sim::kMpu6050AccelXoutH && reg < sim::kMpu6050AccelXoutH + 14) return latched_[reg - sim::kMpu6050AccelXoutH];
  return regs_[reg];
}

void Mpu6050Device::write_register(uint8_t reg, uint8_t value) {
  if (reg == 0x75) return;  // read-only
  if (reg == 0x6B && (value & 0x80)) {
    reset();
    return;
  }
  regs_[reg] = value;
}

// --- LM75 -------------------------------------------------------------------------------------------------------

uint16_t Lm75Device::temperature_register(double t) { return sim::board::lm75_register(t); }

double Lm75Device::celsius_from_register(uint16_t reg) { return static_cast<int16_t>(reg) / 256.0; }

void Lm75Device::set_temperature(double t, bool valid) {
  regs_[0] = temperature_register(t);
  set_present(valid);
}

void Lm75Device::start(bool read) {
  I2cDevice::start(read);
  byte_index_ = 0;
}

uint8_t Lm75Device::read_byte() {
  const uint16_t r = regs_[pointer_ & 3];
  const uint8_t v = byte_index_ == 0 ? static_cast<uint8_t>(r >> 8) : static_cast<uint8_t>(r & 0xFF);
  byte_index_ ^= 1;
  return v;
}

uint8_t Lm75Device::read_register(uint8_t reg) { return static_cast<uint8_t>(regs_[reg & 3] >> 8); }

void Lm75Device::write_byte(uint8_t byte) {
  if (first_write_) {
    pointer_ = static_cast<uint8_t>(byte & 3);
    first_write_ = false;
    byte_index_ = 0;
    return;
  }
  // No auto-increment on the LM75: configuration is one byte, THYST/TOS two (MSB first); the temperature
  // register is read-only.
  write_register(pointer_, byte);
  byte_index_ ^= 1;
}

void Lm75Device::write_register(uint8_t reg, uint8_t value) {
  const int r = reg & 3;
  if (r == 1) regs_[1] = value;
  if (r >= 2)
    regs_[r] = static_cast<uint16_t>(byte_index_ == 0 ? (value << 8) | (regs_[r] & 0xFF) : (regs_[r] & 0xFF00) | value);
}

// --- bus ------------------------------------------------------------------------------------------------------

TwiBus::TwiBus(std::function<void(uint32_t)> reply) : reply_(std::move(reply)) {
  if (!reply_) throw std::invalid_argument("hil::TwiBus: needs a reply function");
}

void TwiBus::attach(I2cDevice* d) {
  for (const I2cDevice* e : devices_)
    if (e->address() == d->address()) throw std::invalid_argument("hil::TwiBus: two devices at one address");
  devices_.push_back(d);
}

void TwiBus::on_message(uint32_t message) {
  const uint8_t msg = static_cast<uint8_t>((message >> 8) & 0xFF);
  const uint8_t addr = static_cast<uint8_t>((message >> 16) & 0xFF);
  const uint8_t data = static_cast<uint8_t>((message >> 24) & 0xFF);
  if (msg & Avr::kTwiStop) {
    if (selected_) selected_->stop();
    selected_ = nullptr;
  }
  if (msg & Avr::kTwiStart) {
    selected_ = nullptr;
    for (I2cDevice* d : devices_) {
      if (d->address() == (addr >> 1) && d->present()) {
        selected_ = d;
        selected_addr_byte_ = addr;
        break;
      }
    }
    if (selected_) {
      ++transactions_;
      selected_->start((addr & 1) != 0);
      reply_(Avr::twi_message(Avr::kTwiAck, addr, 1));
    } else {
      ++nacks_;
    }
    return;
  }
  if (!selected_) return;
  if (msg & Avr::kTwiWrite) {
    reply_(Avr::twi_message(Avr::kTwiAck, selected_addr_byte_, 1));
    selected_->write_byte(data);
  }
  if (msg & Avr::kTwiRead) {
    reply_(Avr::twi_message(Avr::kTwiRead, selected_addr_byte_, selected_->read_byte()));
  }
}

}  // namespace hil
