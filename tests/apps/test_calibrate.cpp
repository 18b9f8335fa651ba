// Tests of `georover calibrate` (apps/georover/cmd_calibrate.cpp) as a user runs it (the CLI binary).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/kinematics.h"
#include "nav/calibration.h"
#include "nav/calibration_run.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"
#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

#define REQUIRE_CLI() \
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built: " << GEOROVER_CLI

const char* kBiasScenario =
    "[scenario]\nname = \"cal_bias\"\nduration_s = 1\nseed = 5\n[controller]\nsend_gains = true\n"
    "[terrain]\ntype = \"plane\"\nfriction_coeff = 0.8\n[sensors.imu]\ngyro_bias_z_radps = 0.02\n"
    "[sensors.scanner]\nenabled = true\n";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("georover_test_calibrate_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The simulator's χ over the same run, measured here from the truth (the calibration companion in the loop
// of the in-process controller, as the command runs it with the same seed): per physics step, the yaw
// increment against the ideal one of the true wheel angles (mean of each side's two wheels), over the steps
// whose gyro readings the fit uses; χ = Σu² / Σu·Δψ.
double truth_chi(const sim::Scenario& sc) {
  sim::CoreLoopController ctl(sim::core_loop_params(sc));
  nav::CalibrationRunParams p;
  p.command_period_s = sc.controller.command_period_s;
  p.send_gains = sc.controller.send_gains;
  p.kp = sc.speed_loop.pid.gains.kp;
  p.ki = sc.speed_loop.pid.gains.ki;
  p.kd = sc.speed_loop.pid.gains.kd;
  const companion::RobotConfig robot = sim::robot_config(sc);
  nav::CalibrationCompanion comp(p, robot);
  sim::Simulation s(sc, sc.seed, &ctl, &comp);
  auto u_of = [&](const sim::VehicleState& v) {
    return robot.wheel_radius_m *
           (0.5 * (v.wheel_angle_rad[core::kFrontRight] + v.wheel_angle_rad[core::kRearRight]) -
            0.5 * (v.wheel_angle_rad[core::kFrontLeft] + v.wheel_angle_rad[core::kRearLeft])) /
           robot.track_m;
  };
  double su2 = 0, supsi = 0, u_prev = u_of(s.vehicle().state()), yaw_prev = s.vehicle().state().yaw_rad;
  for (int k = 0; k < 200000 && !comp.finished(); ++k) {
    s.step(nullptr);
    const double u = u_of(s.vehicle().state()), yaw = s.vehicle().state().yaw_rad;
    if (comp.gyro_in_fit()) {
      su2 += (u - u_prev) * (u - u_prev);
      supsi += (u - u_prev) * (yaw - yaw_prev);
    }
    u_prev = u, yaw_prev = yaw;
  }
  EXPECT_EQ(comp.result().status, nav::CalibrationStatus::kDone) << comp.result().message;
  return su2 / supsi;
}

// Tests that the command on a plane scenario recovers the χ the simulator's physics gives (measured here from
// the truth, not a constant) within 0.5 % and the 0.02 rad/s gyro bias the scenario injects within
// 0.5 mrad/s, that --json gives the fitted values with their 1-σ and the residual, and that the file it
// writes loads back through nav::read_calibration with the same values.
TEST(Calibrate, RecoversTheSimulatorsChiAndTheInjectedGyroBias) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("fit");
  { std::ofstream(d / "cal_bias.toml") << kBiasScenario; }
  const std::string out = (d / "cal.toml").string();
  const georover_test::CliRunSplit r = georover_test::run_split("calibrate " + (d / "cal_bias.toml").string() +
                                                                " --json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const double chi_truth = truth_chi(sim::load_scenario_text(kBiasScenario, "cal_bias.toml"));
  std::printf("calibrate: chi %.4f ± %.4f (truth measured here %.4f, the command's %.4f), bias %.5f ± %.5f rad/s, "
              "rms %.5f rad/s\n",
              j["chi"].get<double>(), j["chi_sigma"].get<double>(), chi_truth, j["truth"]["chi"].get<double>(),
              j["gyro_bias_radps"].get<double>(), j["gyro_bias_sigma_radps"].get<double>(),
              j["rms_residual_radps"].get<double>());
  EXPECT_EQ(j["status"], "done");
  EXPECT_GT(chi_truth, 1.5);
  EXPECT_NEAR(j["chi"].get<double>(), chi_truth, 0.005 * chi_truth);
  EXPECT_NEAR(j["truth"]["chi"].get<double>(), chi_truth, 0.002 * chi_truth);
  EXPECT_NEAR(j["gyro_bias_radps"].get<double>(), 0.02, 5e-4);
  EXPECT_DOUBLE_EQ(j["truth"]["gyro_bias_radps"].get<double>(), 0.02);
  EXPECT_GT(j["chi_sigma"].get<double>(), 0.0);
  EXPECT_GT(j["gyro_bias_sigma_radps"].get<double>(), 0.0);
  EXPECT_GT(j["rms_residual_radps"].get<double>(), 0.0);
  EXPECT_EQ(j["truth"]["collisions"], 0);
  EXPECT_EQ(j["file"], out);
  const nav::Calibration c = nav::read_calibration(out);
  EXPECT_NEAR(c.chi, j["chi"].get<double>(), 1e-8);
  EXPECT_NEAR(c.gyro_bias_radps, j["gyro_bias_radps"].get<double>(), 1e-9);
  EXPECT_NEAR(c.chi_sigma, j["chi_sigma"].get<double>(), 1e-9);
  fs::remove_all(d);
}

// Tests that without --out the file is calibration.toml in the current folder, and the text output names
// the fitted values with their 1-σ and the residual.
TEST(Calibrate, WritesCalibrationTomlInTheCurrentFolderByDefault) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("default");
  const georover_test::CliRunSplit r = georover_test::run_split("calibrate flat_circle", d.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("chi "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("+-"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fit residual"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(d / "calibration.toml"));
  const nav::Calibration c = nav::read_calibration((d / "calibration.toml").string());
  EXPECT_GT(c.chi, 1.5);
  EXPECT_LT(c.chi, 1.8);
  fs::remove_all(d);
}

// Tests that bad options and arguments are one line on stderr, nothing on stdout, exit 2, and no file.
TEST(Calibrate, BadOptionsExit2) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("bad");
  for (const char* args : {"calibrate flat_circle --seed nan", "calibrate flat_circle --seed -1",
                           "calibrate flat_circle --seed 1e400", "calibrate flat_circle --controller speed_loop",
                           "calibrate flat_circle --firmware x.elf", "calibrate no_such_scenario",
                           "calibrate flat_circle --out ''", "calibrate"}) {
    const georover_test::CliRunSplit r = georover_test::run_split(args, d.string());
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("georover", 0), 0u) << args << ": " << r.err;
  }
  EXPECT_EQ(georover_test::run_split("calibrate flat_circle --seed nan", d.string()).err,
            "georover calibrate: --seed: must be an integer in [0, 9000000000000000000] (got 'nan')\n");
  EXPECT_FALSE(fs::exists(d / "calibration.toml"));
  fs::remove_all(d);
}

// Tests that a place too cramped for the pattern is refused before the rover moves: exit 3, one line saying
// where the scan saw something, nothing on stdout, no file.
TEST(Calibrate, ACrampedPlaceIsExit3AndNothingMoves) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("cramped");
  {
    std::ofstream(d / "cramped.toml") << "[scenario]\nname = \"cramped\"\nseed = 2\n[controller]\nsend_gains = true\n"
                                         "[[obstacle]]\nkind = \"circle\"\nx_m = 0.7\ny_m = 0.3\nradius_m = 0.15\n";
  }
  const georover_test::CliRunSplit r =
      georover_test::run_split("calibrate cramped.toml --out cal.toml", d.string());
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("area_blocked"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing moved"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "cal.toml"));
  fs::remove_all(d);
}

}  // namespace
