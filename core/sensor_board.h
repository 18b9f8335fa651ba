#pragma once
/// \file sensor_board.h
/// The sensor board's logic (a second ATmega328P at the companion, core/board_protocol.h): converts its
/// parts' raw readings to the wire's units, runs the seismic trigger on every accelerometer sample, flags
/// dropouts and stuck readings per sensor, sequences the soil/water probe (lower, settle, read, raise) and
/// builds the frames it sends. Portable like the rest of core/: time comes in, bytes go out through a
/// fixed buffer, no heap. The firmware's board layer (or sim/sensors/sensor_board.h) reads the parts and calls step().
#include "core/board_protocol.h"
#include "core/seismic_trigger.h"

namespace core {

/// The board's constant parameters: rates, the analog front ends' calibration, fault timing and the probe's
/// sequence. Units in the names; docs/sensors.md gives each part's datasheet source.
struct SensorBoardParams {
  uint16_t telemetry_period_ms = 100;  ///< BoardTelemetry period at start (ms), 20..10000 (SetRates changes it)
  // ADS1115 at ±4.096 V full scale: 0.125 mV per count.
  real adc_mv_per_count = 0.125f;      ///< ADS1115 LSB (mV)
  // O2 cell through its load resistor and a non-inverting amplifier: V = o2_zero_mv + o2_mv_per_pct · O2.
  real o2_zero_mv = 0.0f;              ///< output at 0 % vol (mV)
  real o2_mv_per_pct = 100.0f;         ///< sensitivity (mV per % vol), > 0
  // H2S cell through a transimpedance amplifier with a bias: V = h2s_zero_mv + h2s_mv_per_ppm · H2S.
  real h2s_zero_mv = 100.0f;           ///< output at 0 ppm (mV)
  real h2s_mv_per_ppm = 20.0f;         ///< sensitivity (mV per ppm), > 0
  int16_t gas_counts_min = 0;          ///< a cell reading below this is a dropout (open input reads ≈ 0 or negative)
  int16_t gas_counts_max = 32000;      ///< a cell reading above this is a dropout (amplifier saturated)
  uint16_t stuck_ms = 10000;           ///< a gas reading bit-identical this long is stuck (ms)
  uint16_t accel_stuck_ms = 1000;      ///< accelerometer samples bit-identical this long are stuck (ms)
  uint16_t accel_timeout_ms = 100;     ///< no valid accelerometer sample this long: dropout (ms)
  uint16_t motion_timeout_ms = 500;    ///< no MotionHint this long: the seismic trigger disarms (ms)
  SeismicTriggerParams seismic;        ///< the trigger (its sample_rate_hz is the accelerometer's rate)
  // The probe: a hobby servo lowers the probe head; its sensors are read during kReading.
  uint16_t probe_lower_ms = 2000;      ///< servo travel down (ms)
  uint16_t probe_settle_ms = 15000;    ///< electrodes settle in the sample (ms): pH and temperature reach 1 %
  uint16_t probe_read_ms = 1000;       ///< readings averaged over this (ms)
  uint16_t probe_raise_ms = 2000;      ///< servo travel up (ms)
  uint16_t probe_sample_period_ms = 100;  ///< one probe reading per this during kReading (ms)
  // Capacitive moisture sensor on the Nano's 10-bit ADC: linear between its dry and wet counts.
  real moisture_dry_counts = 520.0f;   ///< in air (0 %)
  real moisture_wet_counts = 260.0f;   ///< in water (100 %)
  // pH electrode and amplifier: V = ph7_mv − slope(T)·(pH − 7), slope(T) = ph_mv_per_ph_25c·(T + 273.15)/298.15.
  real ph7_mv = 1500.0f;               ///< output at pH 7 (mV)
  real ph_mv_per_ph_25c = 177.5f;      ///< amplified Nernst slope at 25 °C (mV per pH), > 0 (59.16 × 3)
  // Conductivity board: EC(T) = ec_us_cm_per_mv · V, compensated to 25 °C: EC25 = EC(T)/(1 + α(T − 25)).
  real ec_us_cm_per_mv = 1.0f;         ///< (µS/cm per mV), > 0
  real ec_temp_coeff_per_c = 0.02f;    ///< α (1/°C)
  real contact_ec_us_cm = 20.0f;       ///< below this the tip touched no sample (µS/cm)
  real water_moisture_pct = 95.0f;     ///< at or above this the sample is water (%)
};

/// True when p is usable (every period and timing > 0 where needed, sensitivities > 0, the seismic
/// parameters valid, the telemetry period in range).
bool sensor_board_params_valid(const SensorBoardParams& p);

/// What the board's parts gave since the previous step. Each `*_ok` false = the part did not answer.
struct SensorBoardInputs {
  uint32_t now_ms = 0;             ///< board uptime (ms), wraps
  bool accel_new = false;          ///< a new accelerometer sample (at the trigger's rate)
  bool accel_ok = false;
  real accel_mps2[3] = {0, 0, 0};  ///< specific force, body frame (m/s²)
  bool gas_new = false;            ///< new ADS1115 conversions of both cells
  bool o2_ok = false, h2s_ok = false;
  int16_t o2_counts = 0, h2s_counts = 0;  ///< ADS1115 counts (0.125 mV)
  bool power_ok = false;           ///< INA219 answered
  uint16_t battery_mv = 0;         ///< INA219 bus voltage (mV, 4 mV steps)
  int16_t battery_ma = 0;          ///< INA219 current (mA), + = discharging
  bool temperature_ok = false;
  real board_temperature_c = 0;    ///< board temperature (°C)
  bool probe_ok = false;           ///< the probe's sensors answered this step
  uint16_t moisture_counts = 0;    ///< capacitive moisture sensor, 10-bit ADC counts
  real ph_mv = 0, ec_mv = 0;       ///< ADS1115 channels 2 and 3 (mV)
  real probe_temperature_c = 0;    ///< DS18B20 in the probe tip (°C)
};

/// pH from the electrode voltage at temperature T (°C).
real probe_ph(const SensorBoardParams& p, real ph_mv, real temperature_c);
/// Conductivity at 25 °C (µS/cm) from the EC board's voltage at T.
real probe_ec25_us_cm(const SensorBoardParams& p, real ec_mv, real temperature_c);
/// Volumetric moisture (%, clipped to 0..100) from the sensor's counts.
real probe_moisture_pct(const SensorBoardParams& p, uint16_t counts);
/// O2 (% vol) and H2S (ppm) from ADS1115 counts.
real o2_pct_from_counts(const SensorBoardParams& p, int16_t counts);
real h2s_ppm_from_counts(const SensorBoardParams& p, int16_t counts);

/// Bytes of frames waiting to be sent at most (a BoardTelemetry, a ProbeResult and an Ack fit).
constexpr uint8_t kBoardTxBytes = 96;

/// The board: all its state is in the object (no heap); sensor_board.elf's map gives its size on the AVR.
class SensorBoard {
 public:
  /// Starts with p (invalid parameters: the defaults, and kBoardFaultReset latched as always).
  explicit SensorBoard(const SensorBoardParams& p = SensorBoardParams{});
  /// One received byte from the companion (commands are acted on at once, with now_ms of the last step).
  void receive(uint8_t byte);
  /// Runs the board over one step of its loop.
  void step(const SensorBoardInputs& in);
  /// Moves up to cap queued bytes into dst and returns how many.
  size_t take_tx(uint8_t* dst, size_t cap);
  /// The servo's command: true = probe down (the board layer drives the servo from it).
  bool probe_down() const { return probe_state_ != board_proto::ProbeState::kUp && probe_state_ != board_proto::ProbeState::kRaising; }
  board_proto::ProbeState probe_state() const { return probe_state_; }
  const SeismicTrigger& seismic() const { return seismic_; }
  uint16_t faults_active() const { return active_; }
  uint16_t faults_latched() const { return latched_; }
  uint16_t tx_dropped() const { return tx_dropped_; }  ///< frames that did not fit the TX buffer
  uint16_t telemetry_period_ms() const { return period_ms_; }
  const SensorBoardParams& params() const { return p_; }

 private:
  void handle(const board_proto::BoardMessage& m);
  void ack(const board_proto::BoardMessage& m, board_proto::BoardAckResult r);
  void send(board_proto::BoardMessage& m);
  void step_probe(const SensorBoardInputs& in);
  void finish_probe(uint8_t extra_quality);
  bool rover_moving() const;
  void send_telemetry();

  SensorBoardParams p_;
  SeismicTrigger seismic_;
  board_proto::BoardCommandDecoder rx_;
  uint8_t tx_[kBoardTxBytes];
  uint8_t tx_len_ = 0;
  uint8_t seq_ = 0;
  uint16_t tx_dropped_ = 0;
  uint16_t period_ms_ = 100;
  uint32_t now_ms_ = 0, last_telemetry_ms_ = 0;
  bool started_ = false;
  uint16_t active_ = 0, latched_ = board_proto::kBoardFaultReset;
  // Latest readings (wire units).
  uint16_t o2_cpct_ = board_proto::kNotAvailableU16, h2s_dppm_ = board_proto::kNotAvailableU16;
  uint16_t battery_mv_ = board_proto::kNotAvailableU16;
  int16_t battery_ma_ = proto::kNotAvailableI16, temperature_cdeg_c_ = proto::kNotAvailableI16;
  // Stuck detection: the last raw value and since when it has been the same.
  int16_t o2_last_ = 0, h2s_last_ = 0;
  uint32_t o2_same_since_ = 0, h2s_same_since_ = 0, accel_same_since_ = 0, accel_last_ok_ms_ = 0;
  bool o2_seen_ = false, h2s_seen_ = false, accel_seen_ = false;
  uint32_t accel_last_bits_[3] = {0, 0, 0};
  // Accelerometer statistics over the telemetry period.
  real e2_sum_ = 0, e_peak_ = 0, ratio_max_ = 0;
  uint16_t accel_n_ = 0;
  uint32_t last_trigger_ms_ = 0xFFFFFFFFu;
  // Motion hint.
  board_proto::MotionHint hint_ = {proto::kNotAvailableI16, proto::kNotAvailableI16, proto::kNotAvailableI16, 0};
  uint32_t hint_ms_ = 0;
  bool have_hint_ = false;
  // Probe.
  board_proto::ProbeState probe_state_ = board_proto::ProbeState::kUp;
  uint32_t probe_cmd_ms_ = 0, probe_phase_ms_ = 0, probe_last_read_ms_ = 0;
  uint8_t probe_id_ = 0;
  bool probe_sensor_fault_ = false;
  uint16_t probe_n_ = 0;
  real moisture_sum_ = 0, ph_sum_ = 0, ec_sum_ = 0, ptemp_sum_ = 0;
};

}  // namespace core
