#pragma once
/// \file sensor_board.h
/// The simulated sensor board: its parts modelled with sim's sensor models — the O2 cell (O2Sensor), an
/// electrochemical H2S cell (the same first-order cell model with its own range, lag and noise), both read
/// by an ADS1115; a 100 Hz accelerometer (sim::Imu with MPU-6050 noise) fed the rover's specific force and
/// the ground's shaking; an INA219 on the battery; the soil/water probe (servo travel, electrodes that
/// settle first-order to the sample site's values, sensor noise) — driving core::SensorBoard, the board's
/// portable logic, at every accelerometer sample. Bytes go both ways at the board's baud rate.
#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/sensor_board.h"
#include "sim/world/fields.h"
#include "sim/sensors/sensor_common.h"
#include "sim/sensors/sensor_gas.h"
#include "sim/sensors/sensor_imu.h"

namespace sim {

/// The simulated board's parts.
struct SimSensorBoardParams {
  core::SensorBoardParams board;   ///< the board's own logic (telemetry period, calibrations, probe times)
  double baud = 115200.0;          ///< USB serial bit rate (bit/s), 10 bits per byte, > 0
  ImuParams accel;                 ///< the accelerometer (rate = the seismic trigger's rate)
  O2Params o2;                     ///< the O2 cell (sim/sensors/sensor_gas.h defaults)
  O2Params h2s = h2s_cell_params();  ///< the H2S cell (ppm in the O2 model's % fields)
  double gas_adc_noise_mv = 0.5;   ///< white noise at the ADS1115 input (mV), ≥ 0 (a few LSB)
  double ina219_current_noise_a = 0.002;  ///< INA219 current noise (A), ≥ 0
  double board_temperature_resolution_c = 0.0625;  ///< the board's temperature sensor LSB (°C), > 0
  // The probe.
  double probe_reach_m = 0.3;      ///< the probe reaches this far beyond a site's edge (m), ≥ 0
  double servo_travel_s = 1.5;     ///< the servo lowers/raises the probe in this time (s), > 0
  double ph_tau_s = 3.0;           ///< pH electrode time constant in the sample (s), > 0
  double temperature_tau_s = 4.0;  ///< DS18B20 in the probe tip (s), > 0
  double moisture_tau_s = 0.5;     ///< capacitive moisture sensor (s), > 0
  double ec_tau_s = 0.5;           ///< conductivity cell (s), > 0
  double ph_noise = 0.02;          ///< pH noise per reading (pH), ≥ 0
  double moisture_noise_pct = 0.5; ///< moisture noise per reading (%), ≥ 0
  double ec_noise_rel = 0.01;      ///< conductivity noise per reading (relative), ≥ 0
  double probe_temperature_noise_c = 0.05;  ///< (°C), ≥ 0
  /// Electrochemical H2S cell (e.g. an Alphasense H2S-A4 class cell): 0–100 ppm, T90 ≈ 30 s (τ = 13 s),
  /// 0.1 ppm resolution and noise, read at 1 Hz.
  static O2Params h2s_cell_params();
};

/// Throws std::invalid_argument naming the field for a parameter out of range.
void validate(const SimSensorBoardParams& p);

/// What the board's parts see at one instant (truth from the simulator).
struct SensorBoardTruth {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();  ///< where the board and probe are (m)
  Eigen::Vector3d specific_force_B_mps2 = Eigen::Vector3d(0, 0, kStandardGravity_mps2);  ///< incl. ground shaking
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();
  double oxygen_vol_pct = 20.9;
  double h2s_ppm = 0.0;
  double temperature_c = 20.0;     ///< air temperature (°C)
  double bus_voltage_v = 12.8;     ///< battery terminal voltage (V)
  double bus_current_a = 0.0;      ///< battery current (A), + = discharging
};

/// The simulated board.
class SimSensorBoard {
 public:
  /// fields: the sample sites the probe can reach (not owned; must outlive the board). Validates p.
  SimSensorBoard(const SimSensorBoardParams& p, const Fields* fields, uint64_t scenario_seed);
  /// A byte from the companion, sent at sent_s (it arrives one byte time after the line is free).
  void downlink(uint8_t byte, double sent_s);
  /// Advances to t_s (non-decreasing): the parts sample, the board's loop runs at every accelerometer
  /// sample up to t_s, and what it sends goes on the line.
  void step(double t_s, const SensorBoardTruth& truth);
  /// The next byte fully received by the companion at or before until_s; false if none.
  bool take_uplink(double until_s, uint8_t* byte, double* received_s);
  const core::SensorBoard& board() const { return board_; }
  /// Whether the probe head is in a sample now (down, on a site) — truth, for tests.
  bool probe_in_sample() const { return in_sample_; }
  /// The probe's position: 0 = up, 1 = down (truth).
  double probe_position() const { return probe_pos_; }
  const SimSensorBoardParams& params() const { return p_; }

 private:
  void run_loop(double t_s, const SensorBoardTruth& truth);
  SimSensorBoardParams p_;
  const Fields* fields_;
  core::SensorBoard board_;
  Imu accel_;
  O2Sensor o2_, h2s_;
  SensorRandom noise_;
  double byte_s_;
  std::deque<std::pair<double, uint8_t>> rx_;  // arrival time, byte (to the board)
  double rx_line_free_s_ = 0;
  std::deque<std::pair<double, uint8_t>> tx_;  // arrival time at the companion, byte
  double tx_line_free_s_ = 0;
  double last_t_s_ = 0;
  bool gas_new_ = false;
  // Probe physics: servo position and the sensing elements' states.
  double probe_pos_ = 0;
  bool in_sample_ = false;
  double ph_ = 7.0, moisture_ = 0, ec_ = 0, ptemp_ = 20.0;
  bool probe_started_ = false;
};

}  // namespace sim
