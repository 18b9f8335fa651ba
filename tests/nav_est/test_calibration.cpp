#include "nav/calibration.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/kinematics.h"
#include "sim/world/ground.h"
#include "sim/run/speed_loop.h"
#include "sim/vehicle/vehicle.h"
#include "synthetic.h"

namespace {

using nav::Calibration;
using nav::CalibrationError;
using nav::CalibrationSample;
using nav_test::DriveConfig;
using nav_test::Segment;

// Spins and circles both ways with stops between them: the calibration pattern.
std::vector<Segment> pattern() {
  return {{2.0, 0, 0},   {6.0, -5, 5}, {1.0, 0, 0}, {6.0, 5, -5}, {1.0, 0, 0},
          {10.0, 6, 10}, {1.0, 0, 0},  {10.0, 10, 6}, {2.0, 0, 0}};
}

std::vector<CalibrationSample> to_samples(const nav_test::Drive& d, bool heading, double heading_noise_rad,
                                          unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  std::vector<CalibrationSample> out;
  for (size_t i = 0; i < d.inputs.size(); ++i) {
    CalibrationSample s;
    s.dt_s = d.inputs[i].dt_s;
    s.wheel_delta_rad = d.inputs[i].wheel_delta_rad;
    s.gyro_z_radps = d.inputs[i].gyro_z_radps;
    if (heading) s.heading_rad = std::remainder(d.truth[i].yaw_rad + heading_noise_rad * n01(rng), 2 * M_PI);
    out.push_back(s);
  }
  return out;
}

// Tests that the fit recovers a known χ and gyro bias from the noisy, quantised pattern (χ within 1 %,
// bias within 0.5 mrad/s) and that its stated 1-σ uncertainties cover the error at 4 σ.
TEST(Calibration, RecoversKnownParametersFromNoisyData) {
  for (const double chi_true : {1.45, 1.65, 1.9}) {
    DriveConfig c;
    c.chi_true = chi_true;
    c.gyro_bias_radps = -0.013;
    c.gyro_noise_radps = 0.01;
    c.seed = 11;
    const auto d = nav_test::make_drive(pattern(), c);
    const Calibration cal = nav::fit_calibration(to_samples(d, false, 0, 1), nav::CalibrationFitOptions{});
    EXPECT_NEAR(cal.chi, chi_true, 0.01 * chi_true) << chi_true;
    EXPECT_NEAR(cal.gyro_bias_radps, -0.013, 5e-4);
    EXPECT_LT(std::abs(cal.chi - chi_true), 4 * cal.chi_sigma + 0.005) << cal.chi_sigma;
    EXPECT_LT(std::abs(cal.gyro_bias_radps + 0.013), 4 * cal.gyro_bias_sigma_radps + 1e-4);
    EXPECT_LT(cal.rms_residual_radps, 0.01);  // 1 s windows average the gyro noise and the quantisation
    EXPECT_EQ(cal.samples, static_cast<int64_t>(d.inputs.size()));
  }
}

// Tests that an external heading pins χ down even with a poor gyro (0.2 rad/s noise: χ within 0.5 % with
// the heading, not without it), and that gyro glitches (every 200th reading +2 rad/s) are rejected.
TEST(Calibration, ExternalHeadingAndOutliers) {
  DriveConfig c;
  c.gyro_bias_radps = 0.004;
  c.gyro_noise_radps = 0.2;
  const auto noisy = nav_test::make_drive(pattern(), c);
  nav::CalibrationFitOptions opt;
  opt.gyro_noise_radps = 0.2;
  const Calibration h = nav::fit_calibration(to_samples(noisy, true, 0.005, 3), opt);
  EXPECT_NEAR(h.chi, 1.65, 0.005 * 1.65);
  const Calibration g_only = nav::fit_calibration(to_samples(noisy, false, 0, 3), opt);
  EXPECT_GT(g_only.chi_sigma, 3 * h.chi_sigma);
  c.gyro_noise_radps = 0.003;
  const auto d = nav_test::make_drive(pattern(), c);
  auto g = to_samples(d, false, 0, 3);
  for (size_t i = 0; i < g.size(); i += 200) g[i].gyro_z_radps += 2.0;
  const Calibration o = nav::fit_calibration(g, nav::CalibrationFitOptions{});
  EXPECT_NEAR(o.chi, 1.65, 0.01);
  EXPECT_NEAR(o.gyro_bias_radps, 0.004, 5e-4);
}

// Tests that a pattern turning only one way, or too short, is refused with a message saying why.
TEST(Calibration, RefusesInsufficientPatterns) {
  const auto left_only = nav_test::make_drive({{2.0, 0, 0}, {10.0, 6, 10}}, DriveConfig{});
  try {
    nav::fit_calibration(to_samples(left_only, false, 0, 1), nav::CalibrationFitOptions{});
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("both ways"), std::string::npos) << e.what();
  }
  const auto short_run = nav_test::make_drive({{0.5, 5, -5}}, DriveConfig{});
  EXPECT_THROW(nav::fit_calibration(to_samples(short_run, false, 0, 1), nav::CalibrationFitOptions{}),
               CalibrationError);
}

// Tests that a written calibration file reads back to the same numbers and configures the filter.
TEST(Calibration, FileRoundTrip) {
  Calibration c;
  c.chi = 1.6321;
  c.gyro_bias_radps = -0.0021;
  c.chi_sigma = 0.003;
  c.gyro_bias_sigma_radps = 2e-5;
  c.rms_residual_radps = 0.006;
  c.samples = 1234;
  const auto path = std::filesystem::temp_directory_path() / ("georover_test_calibration_" + std::to_string(::getpid()) + ".toml");
  nav::write_calibration(path.string(), c);
  const Calibration r = nav::read_calibration(path.string());
  std::filesystem::remove(path);
  EXPECT_DOUBLE_EQ(r.chi, 1.6321);
  EXPECT_DOUBLE_EQ(r.gyro_bias_radps, -0.0021);
  EXPECT_DOUBLE_EQ(r.chi_sigma, 0.003);
  EXPECT_EQ(r.samples, 1234);
  nav::EkfParams p;
  nav::apply_calibration(r, p);
  EXPECT_DOUBLE_EQ(p.slip.chi, 1.6321);
  EXPECT_DOUBLE_EQ(p.initial_bias_radps, -0.0021);
  EXPECT_TRUE(nav::validate(p).empty());
}

std::string error_of(const std::string& text) {
  try {
    nav::parse_calibration(text, "cal.toml");
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "";
}

// Tests that every bad number is refused with the file, line, key and range: NaN, infinities, out of range,
// wrong type, unknown keys, a missing key, a syntax error, a missing file.
TEST(Calibration, FileErrorsNameFileLineKeyAndRange) {
  const std::string head = "[calibration]\nwheel_radius_m = 0.075\ntrack_m = 0.24\n";
  EXPECT_EQ(error_of(head + "chi = nan\ngyro_bias_radps = 0\n"),
            "cal.toml:4: calibration.chi: must be a number in [0.5, 5] (got nan)");
  EXPECT_EQ(error_of(head + "chi = inf\ngyro_bias_radps = 0\n"),
            "cal.toml:4: calibration.chi: must be a number in [0.5, 5] (got inf)");
  EXPECT_EQ(error_of(head + "chi = 1.6\ngyro_bias_radps = 3\n"),
            "cal.toml:5: calibration.gyro_bias_radps: must be a number in [-1, 1] rad/s (got 3)");
  EXPECT_EQ(error_of(head + "chi = \"1.6\"\ngyro_bias_radps = 0\n"),
            "cal.toml:4: calibration.chi: must be a number in [0.5, 5]");
  EXPECT_EQ(error_of(head + "chi = 1.6\ngyro_bias = 0\n"), "cal.toml:5: calibration.gyro_bias: unknown key");
  EXPECT_EQ(error_of(head + "chi = 1.6\n"),
            "cal.toml:1: calibration.gyro_bias_radps: required key is missing (must be a number in [-1, 1] rad/s)");
  EXPECT_EQ(error_of(head + "chi = 1.6\ngyro_bias_radps = 0\n[fit]\nsamples = -3\n"),
            "cal.toml:7: fit.samples: must be a whole number in [0, 1000000000000] (got -3)");
  EXPECT_EQ(error_of(head + "chi = 1.6\ngyro_bias_radps = 0\nicr_offset_y_m = 0.5\n"),
            "cal.toml:6: calibration.icr_offset_y_m: must lie inside (-0.192, 0.192) m (got 0.5)");
  EXPECT_EQ(error_of(head + "chi = 1.6\ngyro_bias_radps = 0\n[extra]\n"), "cal.toml:6: extra: unknown key");
  EXPECT_NE(error_of("[calibration\n").find("cal.toml:1: "), std::string::npos);
  try {
    nav::read_calibration("/nonexistent/dir/cal.toml");
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/cal.toml:0: cannot be read");
  }
}

}  // namespace

// --- The calibration on the physics simulator's vehicle ---------------------------------------------------

namespace {

// Tests that the pattern driven by the simulated vehicle (per-side speed loops, μ = 0.8) gives a χ between
// the spin's 1.694 and the slower circles' values (docs/vehicle-model.md §6: 1.65–1.69 at these speeds)
// and the gyro bias to 1 mrad/s, from quantised encoders (mean of each side's two wheels, 180 counts per
// turn) and a gyro with 5 mrad/s noise.
TEST(CalibrationOnVehicle, FitsChiAndBiasFromTheSimulatedPattern) {
  const sim::PlaneGround ground(0.8, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, ground);
  sim::SpeedLoop loop;
  std::mt19937 rng(21);
  std::normal_distribution<double> n01(0, 1);
  const double rad_per_count = 2 * M_PI / 180, bias = -0.007;
  std::vector<CalibrationSample> samples;
  long prev[2] = {0, 0};
  int ms = 0;
  for (const Segment& seg : pattern()) {
    const int steps = static_cast<int>(std::lround(seg.duration_s / 1e-3));
    for (int k = 0; k < steps; ++k, ++ms) {
      v.step(loop.update(sim::side_setpoints(seg.left_radps, seg.right_radps), v.state(), 1e-3));
      if (ms % 50 != 49) continue;
      const auto& s = v.state();
      CalibrationSample c;
      c.dt_s = 0.05;
      const double ang[2] = {0.5 * (s.wheel_angle_rad[core::kFrontLeft] + s.wheel_angle_rad[core::kRearLeft]),
                             0.5 * (s.wheel_angle_rad[core::kFrontRight] + s.wheel_angle_rad[core::kRearRight])};
      for (int j = 0; j < 2; ++j) {
        const long n = std::lround(std::floor(ang[j] / rad_per_count));
        c.wheel_delta_rad[static_cast<size_t>(j)] = (n - prev[j]) * rad_per_count;
        prev[j] = n;
      }
      c.gyro_z_radps = s.omega_radps + bias + 0.005 * n01(rng);
      samples.push_back(c);
    }
  }
  const Calibration cal = nav::fit_calibration(samples, nav::CalibrationFitOptions{});
  std::printf("simulated pattern: chi %.4f ± %.4f, bias %.5f ± %.5f rad/s, rms %.4f rad/s\n", cal.chi, cal.chi_sigma,
              cal.gyro_bias_radps, cal.gyro_bias_sigma_radps, cal.rms_residual_radps);
  EXPECT_GT(cal.chi, 1.6);
  EXPECT_LT(cal.chi, 1.7);
  EXPECT_NEAR(cal.gyro_bias_radps, bias, 1e-3);
}

}  // namespace
