#pragma once
/// \file hil_controller.h
/// Hardware in the loop: the real firmware .elf inside simavr, stepped in lock-step with the vehicle
/// simulator as the sim::RobotController of a sim::Simulation (docs/hil.md).
///
/// Per physics step [t0, t0 + dt) of the simulation (1 ms = 16,000 cycles at 16 MHz):
///  1. the board frame's values go to the chip: ADC millivolts on A0..A3, the IMU sample into the emulated
///     MPU-6050, the temperature into the LM75; the encoder edges of both sides (quadrature A/B on D2/D4
///     and D3/D7, at board::edge_time), the Geiger pulses (falling edges on D13, geiger_pulse_s low) and
///     the companion's bytes (UartLink, paced) are scheduled at their cycles;
///  2. the AVR runs until its cycle counter reaches round((t0 + dt)·f); meanwhile STEP rising edges on D11
///     step the scanner (DIR from D12) and, when the index magnet passes, pull D8 low for index_pulse_s;
///     a write of 0x01 to the VL53L0X's SYSRANGE_START measures along the beam at that instant; every
///     byte the firmware sends goes to the companion;
///  3. bridge(side) then decodes the bridge pins from OCR/COM/PORT (hil/pins.h) — the voltages the vehicle
///     integrates over the step.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hil/avr.h"
#include "hil/pins.h"
#include "hil/twi_devices.h"
#include "hil/uart_link.h"
#include "sim/run/runner.h"

namespace hil {

/// Configuration of a HIL run.
struct HilParams {
  std::string firmware;           ///< path of the .elf
  AvrParams avr;                  ///< clock 16 MHz, VCC 5 V
  UartLinkParams link;            ///< 115200 8N1 on the host side
  double index_pulse_s = 0.002;   ///< how long the Hall switch holds D8 low when the magnet passes (s), > 0
  double geiger_pulse_s = 100e-6; ///< low time of one Geiger pulse on D13 (s), > 0
  /// Sample the program counter every this many cycles (0 = off) for profile(). A prime avoids beating
  /// with the firmware's periodic work; sampling costs ~20 % of the run's speed.
  uint32_t profile_interval_cycles = 0;
  /// The emulated VL53L0X's timing (hil::Vl53l0xShotTiming): its part error is drawn uniform in
  /// [ranger_clock_error_min, ranger_clock_error_max] from the seed (set both equal to fix it), every shot
  /// spreads by up to ranger_shot_jitter_s. docs/hil.md gives the reasons for the defaults.
  double ranger_clock_error_min = 0.0, ranger_clock_error_max = 0.10;
  double ranger_shot_jitter_s = 0.001;
  /// The seed of those draws; run_hil sets it to the run's seed. 0 = the scenario's seed.
  uint64_t seed = 0;
};

/// Where the firmware spends its cycles, from program-counter samples.
struct FirmwareProfile {
  uint64_t samples = 0;
  /// Functions (ELF symbols) by share of the samples (0..1), largest first.
  std::vector<std::pair<std::string, double>> functions;
  /// Share of the samples in the main loop's wait for its next slot: asleep (sleep_share), plus micros()
  /// called from main() at the most frequent call site and main()'s own instructions within 64 bytes of
  /// that call's return address (the wait's last µs are spun on micros(): firmware/idle_wait.h).
  /// 1 − wait_share is the busy share.
  double wait_share = 0;
  /// Share of the samples with the core asleep (SLEEP in idle mode, woken by an interrupt), "(sleep)" in
  /// functions.
  double sleep_share = 0;
};

/// What the bridge counted.
struct HilStats {
  uint64_t steps = 0;                 ///< physics steps run
  uint64_t wdr_kicks = 0;             ///< WDR instructions (one per healthy main loop)
  double cycles_per_kick_mean = 0;    ///< mean CPU cycles between successive kicks (the main-loop period)
  uint64_t cycles_per_kick_max = 0;   ///< longest interval between kicks (cycles)
  uint32_t resets = 0;                ///< chip resets (watchdog) during the run
  bool halted = false;                ///< the firmware crashed or stopped; the bridges coast from then on
  uint64_t encoder_edges = 0, geiger_pulses = 0, step_pulses = 0, index_pulses = 0;
  uint64_t uart_to_firmware = 0, uart_from_firmware = 0;
  uint64_t twi_transactions = 0, twi_nacks = 0;
  uint64_t range_measurements = 0;    ///< VL53L0X single-shots started
  uint64_t range_unconfigured = 0;    ///< of these, started before the init sequence was complete
  uint64_t range_without_stop_variable = 0;  ///< started without the stop variable written back first
  uint64_t range_calibrations = 0;    ///< VL53L0X reference calibrations run (2 per init)
};

/// The firmware as a robot controller. Not copyable.
class HilController : public sim::RobotController {
 public:
  /// Loads the firmware (throws FirmwareError, one line) and wires it to the devices. Throws FirmwareError
  /// naming both values when the scenario's robot differs from the parameters flashed in the .elf
  /// (hil/flashed_params.h), or when it has none; std::invalid_argument for bad ranger timing. Encoder,
  /// index and Geiger inputs start at their idle levels at cycle 0.
  HilController(const HilParams& params, const sim::Scenario& scenario);
  ~HilController() override;
  HilController(const HilController&) = delete;
  HilController& operator=(const HilController&) = delete;

  void advance(sim::RoverBoard& board) override;
  core::BridgeOutput bridge(int side) const override { return bridge_[side ? 1 : 0]; }

  const HilStats& stats() const;
  /// The PC profile so far (empty unless profile_interval_cycles > 0).
  FirmwareProfile profile() const;
  Avr& avr() { return *avr_; }
  const Mpu6050Device& imu() const { return mpu_; }
  const Vl53l0xDevice& ranger() const { return *ranger_; }

 private:
  void drive_encoder(int side, bool channel_b, bool level);

  HilParams p_;
  std::unique_ptr<Avr> avr_;
  std::unique_ptr<UartLink> link_;
  std::unique_ptr<Vl53l0xDevice> ranger_;
  Mpu6050Device mpu_;
  Lm75Device lm75_;
  std::unique_ptr<TwiBus> bus_;
  sim::RoverBoard* board_ = nullptr;  // valid during advance()
  bool dir_cw_ = true;
  bool index_low_ = false;
  uint64_t index_release_cycle_ = 0;
  core::BridgeOutput bridge_[2] = {core::BridgeOutput{0, 0, core::BridgeMode::kCoast},
                                   core::BridgeOutput{0, 0, core::BridgeMode::kCoast}};
  std::vector<EncoderEdge> edges_;
  void sample_pc();
  std::map<uint32_t, uint64_t> pc_hist_;         // PC → samples
  std::map<uint32_t, uint64_t> micros_returns_;  // return address → samples in micros() called from main()
  uint32_t micros_lo_ = 0, micros_hi_ = 0, main_lo_ = 0, main_hi_ = 0;
  uint64_t pc_samples_ = 0;
  uint64_t sleep_samples_ = 0;  // samples taken while the core slept
  uint64_t last_kick_ = 0, kick_intervals_ = 0, kicks_seen_ = 0;
  double kick_sum_ = 0;
  mutable HilStats stats_;
};

/// The summary of a HIL run: the simulator's, plus the bridge's measurements.
struct HilRunSummary {
  sim::RunSummary run;
  double real_time_factor = 0;          ///< simulated time / wall time (-)
  double firmware_cycles_per_loop = 0;  ///< mean cycles between watchdog kicks (the loop period in cycles)
  /// The longest loop body the firmware measured itself (telemetry loop_exec_us_max, the largest of the
  /// run) (µs).
  double loop_exec_us_max = 0;
  /// Mean busy cycles per loop, (1 − profile.wait_share) · firmware_cycles_per_loop; 0 without profiling.
  double busy_cycles_per_loop = 0;
  uint64_t frame_errors = 0;            ///< frames the host decoder rejected
  uint64_t telemetry_frames = 0;
  uint64_t robot_rx_errors = 0;         ///< the firmware's decoder errors (its telemetry rx counters, last value)
  HilStats stats;
  FirmwareProfile profile;              ///< with HilParams::profile_interval_cycles > 0
};

/// Runs `scenario` (for options.duration_s or its own duration) with the firmware in the loop.
/// Throws FirmwareError for a missing or unusable .elf.
HilRunSummary run_hil(const sim::Scenario& scenario, const HilParams& params, const sim::RunOptions& options,
                      sim::SimObserver* observer = nullptr);

/// The sum of the decoder error counters of a DecoderCounters (truncated … bad_length; not seq gaps).
uint32_t decoder_errors(const core::proto::DecoderCounters& c);

}  // namespace hil
