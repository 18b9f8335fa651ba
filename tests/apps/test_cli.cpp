// Tests of the georover CLI as a user runs it: output shape, exit codes, one-line errors.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <string>
#include <sys/wait.h>

#include "tests/support/cli_run.h"

namespace {

using georover_test::CliRun;
using georover_test::run;

// Tests that reproduce --json has the documented shape.
TEST(Cli, ReproduceJsonShape) {
  const CliRun r = run("reproduce --json");
  ASSERT_EQ(r.exit_code, 0);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("rows"));
  ASSERT_EQ(j["rows"].size(), 8u);
  for (const auto& row : j["rows"])
    for (const char* key : {"metric", "paper", "ours", "unit", "agrees", "note"}) EXPECT_TRUE(row.contains(key)) << key;
  EXPECT_EQ(j["rows"][0]["metric"], "linear_velocity");
  EXPECT_NEAR(j["rows"][0]["ours"].get<double>(), 0.825, 1e-6);
}

// Tests forward kinematics JSON for the paper's wheel speeds.
TEST(Cli, KinematicsForwardJson) {
  const CliRun r = run("kinematics --omega-left 10 --omega-right 12 --json");
  ASSERT_EQ(r.exit_code, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["linear_velocity_mps"].get<double>(), 0.825, 1e-6);
  EXPECT_NEAR(j["angular_velocity_radps"].get<double>(), 0.625, 1e-6);
  EXPECT_NEAR(j["turning_radius_m"].get<double>(), 1.32, 1e-5);
  EXPECT_NEAR(j["omega_left_radps"].get<double>(), 10, 1e-6);
}

// Tests the straight-line (null radius) and spin-in-place (0) cases.
TEST(Cli, KinematicsStraightAndSpin) {
  auto j = nlohmann::json::parse(run("kinematics --omega-left 8 --omega-right 8 --json").out);
  EXPECT_TRUE(j["turning_radius_m"].is_null());
  j = nlohmann::json::parse(run("kinematics --omega-left -5 --omega-right 5 --json").out);
  EXPECT_EQ(j["turning_radius_m"].get<double>(), 0.0);
  EXPECT_NEAR(j["linear_velocity_mps"].get<double>(), 0.0, 1e-9);
}

// Tests inverse kinematics gives back the paper's wheel speeds, and custom geometry is used.
TEST(Cli, KinematicsInverse) {
  auto j = nlohmann::json::parse(run("kinematics --speed 0.825 --yaw-rate 0.625 --json").out);
  EXPECT_NEAR(j["omega_left_radps"].get<double>(), 10.0, 1e-4);
  EXPECT_NEAR(j["omega_right_radps"].get<double>(), 12.0, 1e-4);
  j = nlohmann::json::parse(run("kinematics --speed 1 --yaw-rate 1 --track 0.5 --wheel-radius 0.1 --json").out);
  EXPECT_NEAR(j["omega_left_radps"].get<double>(), (1 - 0.25) / 0.1, 1e-4);
}

// Tests that bad options give one line on stderr and a non-zero exit code.
TEST(Cli, BadOptionsFailWithOneLine) {
  for (const char* args : {"kinematics --omega-left 10", "kinematics --omega-left x --omega-right 1",
                           "kinematics --omega-left 1 --omega-right 1 --speed 1 --yaw-rate 1",
                           "kinematics --track -1 --omega-left 1 --omega-right 1", "kinematics",
                           "reproduce --target -3", "tune motor --supply 0", "no-such-command"}) {
    const CliRun r = run(args, true);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ": " << r.out;
  }
}

// Tests that every subcommand has --help.
TEST(Cli, HelpOnEverySubcommand) {
  for (const char* sub : {"reproduce", "kinematics", "tune motor", "sim"}) {
    const CliRun r = run(std::string(sub) + " --help");
    EXPECT_EQ(r.exit_code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << sub;
  }
}

// Tests that tune motor --json reports gains and the bound.
TEST(Cli, TuneMotorJson) {
  const CliRun r = run("tune motor --json --evaluations 200");
  ASSERT_EQ(r.exit_code, 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"kp", "ki", "kd", "t95_s", "overshoot_pct", "steady_state_error_pct", "lower_bound_t95_s"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GE(j["t95_s"].get<double>(), 0.99 * j["lower_bound_t95_s"].get<double>());
}

// Tests sim --json on an embedded scenario: the documented keys, and the logs it wrote.
TEST(Cli, SimJsonAndLogs) {
  const std::string dir = ::testing::TempDir() + "/georover_cli_sim";
  const CliRun r = run("sim flat_circle --duration 2 --json --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"sim_time_s", "wall_s", "steps", "final_pose", "distance_m", "max_tilt_deg", "tipped_over",
                          "collisions"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(j["steps"].get<int>(), 2000);
  for (const char* key : {"x_m", "y_m", "yaw_rad"}) EXPECT_TRUE(j["final_pose"].contains(key)) << key;
  std::ifstream csv(dir + "/samples.csv");
  int lines = 0;
  for (std::string s; std::getline(csv, s);) ++lines;
  EXPECT_EQ(lines, 1 + 1 + 100);  // header, initial state, 50 Hz for 2 s
  std::ifstream db(dir + "/log.sqlite", std::ios::binary);
  char magic[16] = {};
  db.read(magic, 15);
  EXPECT_EQ(std::string(magic), "SQLite format 3");
}

// Tests that a malformed scenario is one line naming file, line and key, with exit code 2.
TEST(Cli, SimBadScenarioFailsWithPosition) {
  const std::string path = ::testing::TempDir() + "/georover_bad.toml";
  {
    std::ofstream f(path);
    f << "[scenario]\nname = \"x\"\n[robot]\nmas_kg = 3\n";
  }
  const CliRun r = run("sim " + path + " --no-log", true);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "georover sim: " + path + ":4: robot.mas_kg: unknown key (did you mean 'mass_kg'?)\n");
  const CliRun missing = run("sim /no/such/file.toml", true);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(std::count(missing.out.begin(), missing.out.end(), '\n'), 1);
}

// Tests scenario check / show / keys.
TEST(Cli, ScenarioSubcommands) {
  EXPECT_EQ(run("scenario check mine_gallery").exit_code, 0);
  const CliRun show = run("scenario show flat_circle");
  EXPECT_NE(show.out.find("omega_right_radps = 12"), std::string::npos);
  EXPECT_EQ(run("scenario show nope").exit_code, 2);
  EXPECT_NE(run("scenario keys").out.find("`robot.mass_kg`"), std::string::npos);
}

}  // namespace
