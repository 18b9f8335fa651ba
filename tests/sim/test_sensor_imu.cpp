// Tests of sim/sensor_imu: noise and bias statistics, random walk, saturation, quantisation and
// registers, inclination, faults and determinism.
#include "sim/sensors/sensor_imu.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

namespace {

using Eigen::Vector3d;
constexpr double kG = sim::kStandardGravity_mps2;

struct Stats {
  double mean = 0, std = 0;
};
Stats stats_of(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(s.std / static_cast<double>(v.size() - 1));
  return s;
}

// Collects n samples of one gyro and one accel axis at rest (level).
void collect(sim::Imu& imu, int n, std::vector<double>* gz, std::vector<double>* ax, std::vector<double>* az) {
  sim::ImuTruth truth;
  for (int k = 0; k < n; ++k) {
    ASSERT_TRUE(imu.step(k * 0.01, truth));
    gz->push_back(imu.reading().gyro_radps.z());
    ax->push_back(imu.reading().accel_mps2.x());
    az->push_back(imu.reading().accel_mps2.z());
  }
}

// Tests that the sample mean is truth + bias and the sample std is the configured noise (within 10 %).
TEST(SensorImu, NoiseStdAndBias) {
  sim::ImuParams p;
  p.gyro_noise_std_radps = 0.01;
  p.gyro_bias_radps = Vector3d(0.0, 0.0, 0.02);
  p.accel_noise_std_mps2 = 0.05;
  p.accel_bias_mps2 = Vector3d(0.1, 0.0, -0.2);
  sim::Imu imu(p, 100, 1);
  std::vector<double> gz, ax, az;
  collect(imu, 10000, &gz, &ax, &az);
  const Stats g = stats_of(gz), a = stats_of(ax), z = stats_of(az);
  EXPECT_NEAR(g.std, 0.01, 0.001);
  EXPECT_NEAR(a.std, 0.05, 0.005);
  EXPECT_NEAR(z.std, 0.05, 0.005);
  // Means within 4 standard errors plus half an LSB of quantisation.
  EXPECT_NEAR(g.mean, 0.02, 4.0 * 0.01 / 100.0 + sim::imu_lsb(p.gyro_full_scale_radps));
  EXPECT_NEAR(a.mean, 0.1, 4.0 * 0.05 / 100.0 + sim::imu_lsb(p.accel_full_scale_mps2));
  EXPECT_NEAR(z.mean, kG - 0.2, 4.0 * 0.05 / 100.0 + sim::imu_lsb(p.accel_full_scale_mps2));
}

// Tests that the bias random walk has increments of std σ_rw·√Δt (within 10 %) and that the bias
// wanders while the white noise is off.
TEST(SensorImu, BiasRandomWalkIncrements) {
  sim::ImuParams p;
  p.gyro_noise_std_radps = 0.0;
  p.gyro_bias_random_walk_radps_per_sqrt_s = 0.001;
  sim::Imu imu(p, 5, 2);
  std::vector<double> inc;
  double prev = 0.0;
  for (int k = 0; k < 10001; ++k) {
    imu.step(k * 0.01, sim::ImuTruth{});
    const double b = imu.gyro_bias_radps().x();
    if (k > 0) inc.push_back(b - prev);
    prev = b;
  }
  EXPECT_NEAR(stats_of(inc).std, 0.001 * std::sqrt(0.01), 0.0001 * std::sqrt(0.01));
  EXPECT_NE(imu.gyro_bias_radps().x(), 0.0);
}

// Tests that the turn-on bias is drawn per sensor with the configured std (2000 sensors, within 10 %).
TEST(SensorImu, TurnOnBiasSpread) {
  sim::ImuParams p;
  p.gyro_turn_on_bias_std_radps = 0.05;
  std::vector<double> b;
  for (uint64_t id = 0; id < 2000; ++id) b.push_back(sim::Imu(p, 77, id).gyro_bias_radps().y());
  EXPECT_NEAR(stats_of(b).std, 0.05, 0.005);
}

// Tests the scale factors against the MPU-6050 datasheet: 16384 LSB/g at ±2 g, 131 LSB/(°/s) at ±250 °/s.
TEST(SensorImu, RawScaleFactors) {
  const sim::ImuParams p;
  EXPECT_EQ(sim::imu_to_raw(kG, p.accel_full_scale_mps2), 16384);
  EXPECT_EQ(sim::imu_to_raw(-kG, p.accel_full_scale_mps2), -16384);
  EXPECT_EQ(sim::imu_to_raw(sim::kDegToRad, p.gyro_full_scale_radps), 131);  // 131.07 rounds to 131
  EXPECT_EQ(sim::imu_to_raw(std::nan(""), p.gyro_full_scale_radps), 0);
  EXPECT_EQ(sim::imu_temperature_to_raw(36.53), 0);
  EXPECT_EQ(sim::imu_temperature_to_raw(25.0), -3920);  // (25 − 36.53)·340 = −3920.2
}

// Tests saturation at full scale: beyond ±250 °/s and ±2 g the registers rail and the values clip.
TEST(SensorImu, SaturatesAtFullScale) {
  sim::ImuParams p;
  p.gyro_noise_std_radps = 0.0;
  p.accel_noise_std_mps2 = 0.0;
  sim::Imu imu(p, 1, 1);
  sim::ImuTruth t;
  t.omega_B_radps = Vector3d(10.0, -10.0, 1.0);  // 573 °/s
  t.specific_force_B_mps2 = Vector3d(50.0, -50.0, kG);
  ASSERT_TRUE(imu.step(0.0, t));
  EXPECT_EQ(imu.raw().gyro[0], 32767);
  EXPECT_EQ(imu.raw().gyro[1], -32768);
  EXPECT_EQ(imu.raw().accel[0], 32767);
  EXPECT_EQ(imu.raw().accel[1], -32768);
  EXPECT_NEAR(imu.reading().gyro_radps.x(), p.gyro_full_scale_radps, 2 * sim::imu_lsb(p.gyro_full_scale_radps));
  EXPECT_DOUBLE_EQ(imu.reading().gyro_radps.y(), -p.gyro_full_scale_radps);
  EXPECT_NEAR(imu.reading().gyro_radps.z(), 1.0, sim::imu_lsb(p.gyro_full_scale_radps));
  // Configurable range: at ±2000 °/s the same rate is not saturated.
  p.gyro_full_scale_radps = 2000.0 * sim::kDegToRad;
  p.quantize = false;
  sim::Imu wide(p, 1, 1);
  ASSERT_TRUE(wide.step(0.0, t));
  EXPECT_DOUBLE_EQ(wide.reading().gyro_radps.x(), 10.0);
  EXPECT_DOUBLE_EQ(wide.reading().accel_mps2.x(), 2.0 * kG);  // unquantised, still clipped
}

// Tests that physical → raw → 14 register bytes → raw → physical round-trips within one LSB, and
// the byte order (big-endian, accel, temp, gyro).
TEST(SensorImu, RegistersRoundTripWithinOneLsb) {
  sim::ImuParams p;
  sim::Imu imu(p, 2024, 9);
  sim::ImuTruth t;
  for (int k = 0; k < 200; ++k) {
    const double s = 0.05 * k;
    t.omega_B_radps = Vector3d(std::sin(s), -2.0 * std::cos(s), 0.3 * s - 3.0);
    t.specific_force_B_mps2 = Vector3d(3.0 * std::cos(s), -std::sin(2 * s), kG + std::sin(s));
    t.temperature_c = 20.0 + s;
    ASSERT_TRUE(imu.step(0.01 * k, t));
    const auto bytes = sim::mpu6050_register_bytes(imu.raw());
    const sim::ImuRaw back = sim::imu_raw_from_register_bytes(bytes);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(back.gyro[i], imu.raw().gyro[i]);
      EXPECT_EQ(back.accel[i], imu.raw().accel[i]);
      EXPECT_NEAR(sim::imu_from_raw(back.gyro[i], p.gyro_full_scale_radps), imu.reading().gyro_radps[i],
                  sim::imu_lsb(p.gyro_full_scale_radps));
      // Against the truth: within noise (≤ 5σ) plus one LSB.
      EXPECT_NEAR(sim::imu_from_raw(back.accel[i], p.accel_full_scale_mps2), t.specific_force_B_mps2[i],
                  5 * p.accel_noise_std_mps2 + sim::imu_lsb(p.accel_full_scale_mps2));
    }
    EXPECT_NEAR(back.temperature / 340.0 + 36.53, t.temperature_c, 1.0 / 340.0);
  }
  sim::ImuRaw r;
  r.accel = {0x1234, -2, 0};
  r.temperature = -3920;
  r.gyro = {1, 0, -32768};
  const auto b = sim::mpu6050_register_bytes(r);
  EXPECT_EQ(b[0], 0x12);
  EXPECT_EQ(b[1], 0x34);
  EXPECT_EQ(b[2], 0xFF);
  EXPECT_EQ(b[3], 0xFE);
  EXPECT_EQ(b[6], 0xF0);  // −3920 = 0xF0B0
  EXPECT_EQ(b[7], 0xB0);
  EXPECT_EQ(b[9], 0x01);
  EXPECT_EQ(b[12], 0x80);
  EXPECT_EQ(b[13], 0x00);
}

// Tests inclination from the accelerometer against the angles of a known rotation, and the
// specific force at rest.
TEST(SensorImu, InclinationFromAccelerometer) {
  const Vector3d rest = sim::specific_force_B(Vector3d::Zero(), Eigen::Matrix3d::Identity());
  EXPECT_NEAR(rest.z(), kG, 1e-12);
  for (double roll : {-0.6, -0.1, 0.0, 0.3, 0.8}) {
    for (double pitch : {-0.7, 0.0, 0.2, 0.5}) {
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(1.1, Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(roll, Vector3d::UnitX()))
                                    .toRotationMatrix();
      const sim::Inclination inc = sim::inclination_from_accel(sim::specific_force_B(Vector3d::Zero(), R));
      EXPECT_NEAR(inc.roll_rad, roll, 1e-12);
      EXPECT_NEAR(inc.pitch_rad, pitch, 1e-12);
    }
  }
  // A 20° nose-down slope (positive pitch) as an independent hand check: f_B = g (−sin 20°, 0, cos 20°).
  const double th = 20.0 * sim::kDegToRad;
  const sim::Inclination hand = sim::inclination_from_accel(Vector3d(-kG * std::sin(th), 0.0, kG * std::cos(th)));
  EXPECT_NEAR(hand.pitch_rad, th, 1e-12);
  EXPECT_NEAR(hand.roll_rad, 0.0, 1e-12);
}

// Tests the output rate and the hold between samples.
TEST(SensorImu, RateAndHold) {
  sim::ImuParams p;
  p.rate_hz = 50.0;
  sim::Imu imu(p, 3, 3);
  int n = 0;
  double last_t = -1.0;
  for (int k = 0; k <= 1000; ++k) {
    const bool fresh = imu.step(k * 0.001, sim::ImuTruth{});
    if (fresh) {
      ++n;
      last_t = k * 0.001;
    }
    EXPECT_DOUBLE_EQ(imu.reading().t_s, last_t);
  }
  EXPECT_EQ(n, 51);
}

// Tests faults: a gyro NaN window gives NaN gyro but a normal accelerometer; an accel dropout holds the
// previous accel reading, flagged invalid; a stuck gyro freezes.
TEST(SensorImu, FaultsPerChannelGroup) {
  sim::ImuParams p;
  p.gyro_faults.nan = {{0.1, 0.1}};
  p.gyro_faults.stuck = {{0.3, 0.5}};
  p.accel_faults.dropout = {{0.2, 0.2}};
  sim::Imu imu(p, 8, 8);
  sim::ImuTruth t;
  std::vector<Vector3d> g, a;
  std::vector<bool> av;
  for (int k = 0; k <= 7; ++k) {
    t.omega_B_radps = Vector3d(0.1 * k, 0.0, 0.0);
    t.specific_force_B_mps2 = Vector3d(0.5 * k, 0.0, kG);
    imu.step(0.1 * k, t);
    g.push_back(imu.reading().gyro_radps);
    a.push_back(imu.reading().accel_mps2);
    av.push_back(imu.reading().accel_valid);
    if (k == 1) {
      EXPECT_TRUE(std::isnan(g[1].x()));
      EXPECT_EQ(imu.raw().gyro[0], 0);
      EXPECT_TRUE(imu.gyro_faults() & sim::kFaultNan);
      EXPECT_FALSE(std::isnan(a[1].x()));
    }
  }
  EXPECT_FALSE(av[2]);
  EXPECT_TRUE(av[1] && av[3]);
  EXPECT_EQ(a[2], a[1]);
  EXPECT_NEAR(g[3].x(), 0.2, 0.01);  // frozen at the sample before the window (k = 2)
  EXPECT_EQ(g[4], g[3]);
  EXPECT_EQ(g[5], g[3]);
  EXPECT_NEAR(g[6].x(), 0.6, 0.01);
}

// Tests determinism: same seed → identical readings; different seed → different.
TEST(SensorImu, SeedDeterminism) {
  auto run = [](uint64_t seed) {
    sim::Imu imu(sim::ImuParams{}, seed, 1);
    std::vector<double> out;
    for (int k = 0; k < 100; ++k) {
      imu.step(0.01 * k, sim::ImuTruth{});
      out.push_back(imu.reading().gyro_radps.z());
      out.push_back(imu.reading().accel_mps2.x());
    }
    return out;
  };
  EXPECT_EQ(run(4), run(4));
  EXPECT_NE(run(4), run(5));
}

// Tests that bad parameters are rejected.
TEST(SensorImu, BadParamsRejected) {
  sim::ImuParams p;
  p.accel_full_scale_mps2 = 0.0;
  EXPECT_THROW(sim::Imu(p, 1, 1), std::invalid_argument);
  p = sim::ImuParams{};
  p.gyro_noise_std_radps = -1.0;
  EXPECT_THROW(sim::Imu(p, 1, 1), std::invalid_argument);
  p = sim::ImuParams{};
  p.gyro_faults.spike_probability = 2.0;
  EXPECT_THROW(sim::Imu(p, 1, 1), std::invalid_argument);
}

// Tests, for random in-range values, that raw → physical recovers the value within half an LSB.
RC_GTEST_PROP(SensorImuProp, RawRoundTripHalfLsb, (int32_t micro)) {
  const double fs = 2.0 * kG;
  const double v = std::fmod(micro * 1e-6, fs * 0.999);  // strictly inside ±full scale
  const int16_t raw = sim::imu_to_raw(v, fs);
  RC_ASSERT(std::fabs(sim::imu_from_raw(raw, fs) - v) <= 0.5 * sim::imu_lsb(fs) + 1e-15);
}

}  // namespace
