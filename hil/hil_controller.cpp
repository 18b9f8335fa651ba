#include "hil/hil_controller.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "firmware/board_pins.h"
#include "hil/flashed_params.h"
#include "hil/pins.h"

namespace hil {

namespace {

// Pins the bridge drives (inputs of the firmware) and watches (its outputs), from firmware/board_pins.h.
struct PortBit {
  char port;
  int bit;
};
constexpr PortBit pin(uint8_t uno_pin) { return PortBit{fw::uno_port(uno_pin), fw::uno_bit(uno_pin)}; }
constexpr PortBit kEncA[2] = {pin(fw::kPinLeftEncoderA), pin(fw::kPinRightEncoderA)};
constexpr PortBit kEncB[2] = {pin(fw::kPinLeftEncoderB), pin(fw::kPinRightEncoderB)};
constexpr PortBit kIndex = pin(fw::kPinScanIndex);
constexpr PortBit kGeiger = pin(fw::kPinGeiger);
constexpr PortBit kStep = pin(fw::kPinStepperStep);
constexpr PortBit kDir = pin(fw::kPinStepperDir);
static_assert(fw::kPinThrottle == 14 && fw::kPinSteer == 15 && fw::kPinGasMethane == 16 && fw::kPinGasCo == 17,
              "BoardFrame::adc_mv is A0..A3 = throttle, steer, methane, CO");
static_assert(fw::kI2cAddrVl53l0x == Vl53l0xDevice::kAddress && fw::kI2cAddrMpu6050 == Mpu6050Device::kAddress &&
                  fw::kI2cAddrLm75 == Lm75Device::kAddress,
              "emulated I2C addresses");

}  // namespace

uint32_t decoder_errors(const core::proto::DecoderCounters& c) {
  return static_cast<uint32_t>(c.truncated) + c.crc_errors + c.oversized + c.unknown_type + c.bad_version + c.bad_length;
}

HilController::HilController(const HilParams& p, const sim::Scenario& sc) : p_(p) {
  if (!(p.index_pulse_s > 0) || !(p.geiger_pulse_s > 0))
    throw std::invalid_argument("hil::HilController: index_pulse_s and geiger_pulse_s must be > 0");
  avr_ = std::make_unique<Avr>(p.firmware, p.avr);
  // The robot's parameters are flashed: the scenario must describe that robot.
  const std::vector<std::string> mismatch = flashed_param_mismatches(sc, read_flashed_params(*avr_), "the firmware " + p.firmware);
  if (!mismatch.empty()) {
    std::string all;
    for (const std::string& m : mismatch) all += (all.empty() ? "" : "; ") + m;
    throw FirmwareError(all);
  }
  link_ = std::make_unique<UartLink>(*avr_, p.link);
  link_->on_receive([this](uint8_t b, uint64_t cycle) {
    ++stats_.uart_from_firmware;
    if (board_) board_->uplink(b, static_cast<double>(cycle) / avr_->frequency_hz());
  });
  if (!(p.ranger_clock_error_min <= p.ranger_clock_error_max))
    throw std::invalid_argument("hil::HilController: ranger_clock_error_min must be <= ranger_clock_error_max");
  Vl53l0xShotTiming timing;
  std::mt19937_64 rng(p.seed != 0 ? p.seed : sc.seed);
  timing.clock_error = std::uniform_real_distribution<double>(p.ranger_clock_error_min, p.ranger_clock_error_max)(rng);
  timing.shot_jitter_s = p.ranger_shot_jitter_s;
  timing.seed = rng();
  ranger_ = std::make_unique<Vl53l0xDevice>(
      [this] { return avr_->time_s(); },
      [this](double t) {
        if (!board_) return sim::RangeReading{};
        return board_->measure_range(t);
      },
      timing);
  bus_ = std::make_unique<TwiBus>([this](uint32_t m) { avr_->twi_reply(m); });
  bus_->attach(ranger_.get());
  bus_->attach(&mpu_);
  bus_->attach(&lm75_);
  avr_->on_twi_output([this](uint32_t m) { bus_->on_message(m); });

  // Idle input levels from cycle 0, before the firmware enables its pull-ups and interrupts: encoder
  // position 0 = (A, B) = (0, 0), the index and Geiger lines released (high).
  for (int s = 0; s < 2; ++s) {
    avr_->set_input(kEncA[s].port, kEncA[s].bit, false);
    avr_->set_input(kEncB[s].port, kEncB[s].bit, false);
  }
  avr_->set_input(kIndex.port, kIndex.bit, true);
  avr_->set_input(kGeiger.port, kGeiger.bit, true);

  avr_->watch_output(kDir.port, kDir.bit, [this](bool level) { dir_cw_ = level; });
  avr_->watch_output(kStep.port, kStep.bit, [this](bool level) {
    if (!level || !board_) return;
    ++stats_.step_pulses;
    if (board_->step_pulse(avr_->time_s(), dir_cw_)) {
      ++stats_.index_pulses;
      avr_->set_input(kIndex.port, kIndex.bit, false);
      const uint64_t release = avr_->cycle() + avr_->cycle_at(p_.index_pulse_s);
      index_release_cycle_ = release;
      avr_->schedule(release, [this, release] {
        if (index_release_cycle_ == release) avr_->set_input(kIndex.port, kIndex.bit, true);
      });
    }
  });
  if (p_.profile_interval_cycles > 0) {
    // The address ranges of micros() and main(): from each symbol to the next one.
    const auto& syms = avr_->code_symbols();
    for (size_t i = 0; i + 1 < syms.size(); ++i) {
      if (syms[i].second == "micros") micros_lo_ = syms[i].first, micros_hi_ = syms[i + 1].first;
      if (syms[i].second == "main") main_lo_ = syms[i].first, main_hi_ = syms[i + 1].first;
    }
    avr_->schedule(p_.profile_interval_cycles, [this] { sample_pc(); });
  }
  avr_->on_wdr([this](uint64_t cycle) {
    // The first WDR is the reset code's (the watchdog-disable sequence at start-up); the interval to the
    // second holds setup() (the sensor inits, the VL53L0X's ~17 ms), and the first loops catch up with the
    // fixed-rate schedule. Loop periods are the intervals from the tenth kick on.
    if (++kicks_seen_ > 10) {
      const uint64_t d = cycle - last_kick_;
      kick_sum_ += static_cast<double>(d);
      ++kick_intervals_;
      if (d > stats_.cycles_per_kick_max) stats_.cycles_per_kick_max = d;
    }
    last_kick_ = cycle;
  });
}

HilController::~HilController() = default;

void HilController::sample_pc() {
  const uint32_t pc = avr_->pc();
  ++pc_samples_;
  if (avr_->sleeping()) {
    ++sleep_samples_;  // asleep in the loop's wait (firmware/idle_wait.h)
    avr_->schedule(avr_->cycle() + p_.profile_interval_cycles, [this] { sample_pc(); });
    return;
  }
  ++pc_hist_[pc];
  if (pc >= micros_lo_ && pc < micros_hi_) {
    const uint32_t ret = avr_->top_return_address();
    if (ret >= main_lo_ && ret < main_hi_) ++micros_returns_[ret];
  }
  avr_->schedule(avr_->cycle() + p_.profile_interval_cycles, [this] { sample_pc(); });
}

FirmwareProfile HilController::profile() const {
  FirmwareProfile out;
  out.samples = pc_samples_;
  if (pc_samples_ == 0) return out;
  std::map<std::string, uint64_t> by_fn;
  for (const auto& [pc, n] : pc_hist_) by_fn[avr_->symbol_at(pc)] += n;
  if (sleep_samples_ > 0) by_fn["(sleep)"] += sleep_samples_;
  for (const auto& [fn, n] : by_fn) out.functions.push_back({fn.empty() ? "?" : fn, static_cast<double>(n) / pc_samples_});
  std::sort(out.functions.begin(), out.functions.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  out.sleep_share = static_cast<double>(sleep_samples_) / pc_samples_;
  out.wait_share = out.sleep_share;
  uint32_t site = 0;
  uint64_t site_n = 0;
  for (const auto& [ret, n] : micros_returns_)
    if (n > site_n) site = ret, site_n = n;
  if (site_n > 0) {
    uint64_t wait = site_n + sleep_samples_;
    for (auto it = pc_hist_.lower_bound(site - 4); it != pc_hist_.end() && it->first < site + 64; ++it) wait += it->second;
    out.wait_share = static_cast<double>(wait) / pc_samples_;
  }
  return out;
}

void HilController::drive_encoder(int side, bool channel_b, bool level) {
  const PortBit& pb = channel_b ? kEncB[side] : kEncA[side];
  avr_->set_input(pb.port, pb.bit, level);
}

void HilController::advance(sim::RoverBoard& board) {
  const sim::BoardFrame& f = board.frame();
  board_ = &board;
  ++stats_.steps;
  const uint64_t end = avr_->cycle_at(f.t0_s + f.dt_s);
  if (stats_.halted) {
    board_ = nullptr;
    return;
  }
  for (int ch = 0; ch < 4; ++ch) avr_->set_adc_mv(ch, f.adc_mv[ch]);
  mpu_.set_sample(f.accel_mps2, f.gyro_radps, f.imu_temperature_c, f.imu_valid);
  lm75_.set_temperature(f.temperature_c, f.temperature_valid);
  for (int s = 0; s < 2; ++s) {
    edges_.clear();
    encoder_edges(f.encoder_from[s], f.encoder_to[s], f.t0_s, f.dt_s, edges_);
    for (const EncoderEdge& e : edges_) {
      ++stats_.encoder_edges;
      avr_->schedule(avr_->cycle_at(e.t_s), [this, s, e] { drive_encoder(s, e.channel_b, e.level); });
    }
  }
  for (double t : f.geiger_pulses_s) {
    ++stats_.geiger_pulses;
    const uint64_t c = avr_->cycle_at(t);
    avr_->schedule(c, [this] { avr_->set_input(kGeiger.port, kGeiger.bit, false); });
    avr_->schedule(c + avr_->cycle_at(p_.geiger_pulse_s), [this] { avr_->set_input(kGeiger.port, kGeiger.bit, true); });
  }
  uint8_t b = 0;
  double sent = 0;
  std::vector<uint8_t> bytes;
  while (board.take_downlink(f.t0_s + f.dt_s, &b, &sent)) bytes.push_back(b);
  if (!bytes.empty()) {
    link_->send(bytes.data(), bytes.size());
    stats_.uart_to_firmware += bytes.size();
  }
  if (!avr_->run_until(end)) {
    stats_.halted = true;
    bridge_[0] = bridge_[1] = core::BridgeOutput{0, 0, core::BridgeMode::kCoast};
  } else {
    const auto br = decode_bridges(read_bridge_registers(*avr_));
    bridge_[0] = br[0];
    bridge_[1] = br[1];
  }
  board_ = nullptr;
}

const HilStats& HilController::stats() const {
  stats_.wdr_kicks = avr_->wdr_count();
  stats_.cycles_per_kick_mean = kick_intervals_ ? kick_sum_ / static_cast<double>(kick_intervals_) : 0.0;
  stats_.resets = avr_->resets();
  stats_.twi_transactions = bus_->transactions();
  stats_.twi_nacks = bus_->nacks();
  stats_.range_measurements = ranger_->measurements();
  stats_.range_unconfigured = ranger_->unconfigured_measurements();
  stats_.range_without_stop_variable = ranger_->measurements_without_stop_variable();
  stats_.range_calibrations = ranger_->calibrations();
  return stats_;
}

HilRunSummary run_hil(const sim::Scenario& sc, const HilParams& params, const sim::RunOptions& o, sim::SimObserver* observer) {
  const uint64_t seed = o.override_seed ? o.seed : sc.seed;
  HilParams hp = params;
  if (hp.seed == 0) hp.seed = seed;
  HilController ctl(hp, sc);
  sim::Simulation simulation(sc, seed, &ctl);
  sim::ScriptedCompanion* comp = simulation.companion();
  HilRunSummary out;
  uint64_t seen_telemetry = 0;
  sim::RunOptions run = o;
  run.on_step = [&] {
    if (o.on_step) o.on_step();
    if (comp->telemetry_frames() == seen_telemetry) return;
    seen_telemetry = comp->telemetry_frames();
    out.loop_exec_us_max = std::fmax(out.loop_exec_us_max, comp->telemetry().loop_exec_us_max);
  };
  out.run = simulation.run(run, observer);
  const double wall = out.run.wall_s;
  const double sim_t = out.run.sim_time_s;
  out.real_time_factor = wall > 0 ? sim_t / wall : 0;
  out.stats = ctl.stats();
  out.profile = ctl.profile();
  out.firmware_cycles_per_loop = out.stats.cycles_per_kick_mean;
  if (out.profile.samples > 0) out.busy_cycles_per_loop = (1.0 - out.profile.wait_share) * out.firmware_cycles_per_loop;
  out.frame_errors = comp->frame_errors();
  out.telemetry_frames = comp->telemetry_frames();
  if (comp->telemetry_frames() > 0) out.robot_rx_errors = decoder_errors(comp->telemetry().rx);
  return out;
}

}  // namespace hil
