#pragma once
/// \file sensor_imu.h
/// A 6-axis MEMS IMU modelled on the MPU-6050: gyroscope (rad/s) with bias, white noise and an optional
/// bias random walk; accelerometer (m/s², specific force in the body frame B) with bias and noise;
/// full-scale saturation and 16-bit quantisation; the raw register block for I2C emulation; the
/// inclination (roll, pitch) an accelerometer gives at rest. See docs/sensors.md.
#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/types.h"
#include "sim/sensors/sensor_common.h"

namespace sim {

/// Standard gravity (m/s²), as the MPU-6050 datasheet's "g" (core/types.h).
using core::kStandardGravity_mps2;
constexpr double kDegToRad = 0.017453292519943295769;

/// Specific force in body frame B from the true acceleration of the sensor in world frame W (z up):
/// f_B = R_WBᵀ (a_W − g_W) with g_W = (0, 0, −g). At rest and level it is (0, 0, +g).
Eigen::Vector3d specific_force_B(const Eigen::Vector3d& accel_W_mps2, const Eigen::Matrix3d& R_WB);

/// Roll and pitch (rad) an accelerometer implies if the specific force is gravity alone.
struct Inclination {
  double roll_rad = 0.0;   ///< rotation about body x, positive right side down (REP 103)
  double pitch_rad = 0.0;  ///< rotation about body y, positive nose down (REP 103)
};
/// roll = atan2(f_y, f_z), pitch = atan2(−f_x, √(f_y² + f_z²)) (ZYX Euler angles of R_WB when f_B is
/// pure gravity). Exact at rest; wrong while the robot accelerates. A zero vector gives (0, 0); NaN
/// input gives NaN.
Inclination inclination_from_accel(const Eigen::Vector3d& f_B_mps2);

/// The truth the IMU sees at its mounting point (frame B, REP 103).
struct ImuTruth {
  Eigen::Vector3d omega_B_radps = Eigen::Vector3d::Zero();  ///< angular velocity of B in B (rad/s)
  /// Specific force in B (m/s²): acceleration minus gravity, see specific_force_B().
  Eigen::Vector3d specific_force_B_mps2 = Eigen::Vector3d(0.0, 0.0, kStandardGravity_mps2);
  double temperature_c = 25.0;  ///< die temperature (°C), for the temperature register only
};

/// IMU parameters. Defaults: MPU-6050 at ±250 °/s and ±2 g, noise from its datasheet's noise
/// densities over a ~44 Hz low-pass, zero bias (a scenario sets biases).
struct ImuParams {
  double rate_hz = 100.0;  ///< output data rate (Hz), > 0
  // Gyroscope
  double gyro_full_scale_radps = 250.0 * kDegToRad;  ///< ±full scale (rad/s), > 0
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();  ///< constant bias (rad/s)
  /// Std of an extra bias drawn once at start-up per axis, from the seed (rad/s), ≥ 0.
  double gyro_turn_on_bias_std_radps = 0.0;
  /// White noise std per sample (rad/s), ≥ 0. Default 0.005 °/s/√Hz × √44 Hz.
  double gyro_noise_std_radps = 0.033 * kDegToRad;
  /// Bias random walk: each sample the bias takes a N(0, (σ_rw)² Δt) step (rad/s/√s), ≥ 0.
  double gyro_bias_random_walk_radps_per_sqrt_s = 0.0;
  // Accelerometer
  double accel_full_scale_mps2 = 2.0 * kStandardGravity_mps2;  ///< ±full scale (m/s²), > 0
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();    ///< constant bias (m/s²)
  /// White noise std per sample (m/s²), ≥ 0. Default 400 µg/√Hz × √44 Hz.
  double accel_noise_std_mps2 = 400e-6 * kStandardGravity_mps2 * 6.633;
  /// Round outputs to the 16-bit LSB like the real registers (saturating at −FS and +FS − 1 LSB); when
  /// false, outputs are only clipped to ±full scale. raw() is quantised either way.
  bool quantize = true;
  /// Faults of the gyro channels (rad/s) and of the accelerometer channels (m/s²): they are separate
  /// configs because spike and drift magnitudes have different units. A bus failure of the whole chip
  /// is both configured alike.
  FaultConfig gyro_faults;
  FaultConfig accel_faults;
};

/// Throws std::invalid_argument naming the field if a parameter is out of range.
void validate(const ImuParams& p);

/// One IMU reading as the consumer sees it (values held between samples).
struct ImuReading {
  double t_s = 0.0;  ///< sample time (s)
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();  ///< angular rate (rad/s)
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  ///< specific force (m/s²)
  bool gyro_valid = false;   ///< false before the first sample and during gyro dropout
  bool accel_valid = false;  ///< false before the first sample and during accelerometer dropout
};

/// The 16-bit signed register values, in the MPU-6050's order.
struct ImuRaw {
  std::array<int16_t, 3> accel{};  ///< ACCEL_XOUT..ZOUT (LSB)
  int16_t temperature = 0;         ///< TEMP_OUT (LSB): T = raw/340 + 36.53 °C
  std::array<int16_t, 3> gyro{};   ///< GYRO_XOUT..ZOUT (LSB)
};

/// LSB of a ±full_scale 16-bit channel: full_scale / 32768 (units per count). full_scale > 0.
inline double imu_lsb(double full_scale) { return full_scale / 32768.0; }
/// Physical value → raw count: round(value / lsb), saturated to [−32768, 32767]. NaN gives 0 (a real
/// chip cannot output NaN; 0 is what the register holds if the conversion never ran).
int16_t imu_to_raw(double value, double full_scale);
/// Raw count → physical value: raw · lsb.
inline double imu_from_raw(int16_t raw, double full_scale) { return raw * imu_lsb(full_scale); }
/// Die temperature → TEMP_OUT: round((T − 36.53) · 340), saturated; NaN gives 0.
int16_t imu_temperature_to_raw(double temperature_c);

/// The 14 bytes the chip returns for a burst read from ACCEL_XOUT_H (0x3B) to GYRO_ZOUT_L (0x48):
/// accel x, y, z, temperature, gyro x, y, z, each big-endian (high byte first).
std::array<uint8_t, 14> mpu6050_register_bytes(const ImuRaw& raw);
/// Inverse of mpu6050_register_bytes().
ImuRaw imu_raw_from_register_bytes(const std::array<uint8_t, 14>& bytes);
/// First register of the burst, ACCEL_XOUT_H.
constexpr uint8_t kMpu6050AccelXoutH = 0x3B;

/// The IMU. The runner calls step(t, truth) every physics step; true when a new sample is available
/// (every 1/rate_hz); reading() and raw() hold it until the next one.
class Imu {
 public:
  /// Validates p (throws std::invalid_argument). Generators from sensor_seed(scenario_seed, sensor_id, ...).
  Imu(const ImuParams& p, uint64_t scenario_seed, uint64_t sensor_id);
  /// Advances to t_s (non-decreasing; throws otherwise). Non-finite truth propagates as NaN outputs.
  bool step(double t_s, const ImuTruth& truth);
  const ImuReading& reading() const { return reading_; }  ///< last reading (physical units)
  const ImuRaw& raw() const { return raw_; }              ///< last reading as register values
  FaultFlags gyro_faults() const { return gyro_faults_active_; }    ///< for logs
  FaultFlags accel_faults() const { return accel_faults_active_; }  ///< for logs
  /// Current gyro bias, constant + turn-on + random walk (rad/s) (truth, for logs and tests).
  const Eigen::Vector3d& gyro_bias_radps() const { return gyro_bias_; }
  const ImuParams& params() const { return p_; }

 private:
  ImuParams p_;
  SampleClock clock_;
  SensorRandom noise_;
  FaultInjector gyro_fault_;
  FaultInjector accel_fault_;
  FaultFlags gyro_faults_active_ = kFaultNone;
  FaultFlags accel_faults_active_ = kFaultNone;
  Eigen::Vector3d gyro_bias_;
  ImuReading reading_;
  ImuRaw raw_;
};

}  // namespace sim
