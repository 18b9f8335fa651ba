// Tests of the georover CLI as a user runs it: output shape, exit codes, one-line errors.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <sys/wait.h>

#include "apps/georover/commands.h"
#include "core/protocol.h"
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

// Tests what the README promises for a bad option: one line on stderr, nothing on stdout, exit code 2.
TEST(Cli, BadOptionsFailWithOneLineAndExitCode2) {
  for (const char* args : {"kinematics --omega-left 10", "kinematics --omega-left x --omega-right 1",
                           "kinematics --omega-left 1 --omega-right 1 --speed 1 --yaw-rate 1",
                           "kinematics --track -1 --omega-left 1 --omega-right 1", "kinematics",
                           "kinematics --omega-left 1 --omega-right nan", "reproduce --target -3",
                           "reproduce --target nan", "tune motor --supply 0", "tune motor --dt nan",
                           "sim flat_circle --duration nan", "sim flat_circle --duration -5",
                           "sim flat_circle --seed 99999999999999999999999", "sim flat_circle --seed -1",
                           "sim flat_circle --controller nope", "sim", "tune", "scenario", "no-such-command",
                           "--no-such-option"}) {
    const georover_test::CliRunSplit r = georover_test::run_split(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("georover", 0), 0u) << args << ": " << r.err;
  }
  // The line names the subcommand, the option and its range.
  EXPECT_EQ(georover_test::run_split("sim flat_circle --duration nan").err,
            "georover sim: --duration: must be a number in [0.001, 86400] s (got 'nan')\n");
  EXPECT_EQ(georover_test::run_split("tune motor --dt nan").err,
            "georover tune motor: --dt: must be a number in [1e-05, 0.1] s (got 'nan')\n");
  EXPECT_EQ(georover_test::run_split("sim flat_circle --seed 99999999999999999999999").err,
            "georover sim: --seed: must be an integer in [0, 9000000000000000000] (got '99999999999999999999999')\n");
}

// Tests that an infeasible request says why in one line on stderr, exit code 3, and prints no sentinel values.
TEST(Cli, InfeasibleTuneSaysWhyWithExitCode3) {
  for (const char* args : {"tune motor --supply 0.1", "tune motor --supply 0.1 --json", "tune motor --duration 0.5"}) {
    const georover_test::CliRunSplit r = georover_test::run_split(args);
    EXPECT_EQ(r.exit_code, 3) << args;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("georover tune motor: infeasible: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find("-1"), std::string::npos) << r.err;
  }
  EXPECT_NE(georover_test::run_split("tune motor --supply 0.1").err.find("needs a supply above 1.368 V"),
            std::string::npos);
}

// Tests that reproduce with a supply that cannot reach the target writes "not reached", never -1.
TEST(Cli, ReproduceUnreachableTargetHasNoSentinel) {
  const georover_test::CliRunSplit r = georover_test::run_split("reproduce --supply 0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& row : j["rows"]) {
    if (row["metric"] != "speed_response_time") continue;
    EXPECT_TRUE(row["ours"].is_string());
    EXPECT_EQ(row["ours_text"], "not reached in 10 s");
    EXPECT_EQ(row["agrees"], false);
    EXPECT_EQ(row["note"].get<std::string>().find("-1 "), std::string::npos) << row["note"];
  }
}

// Tests --version: project version, git revision (or "unknown") and the protocol version, exit code 0.
TEST(Cli, Version) {
  const georover_test::CliRunSplit r = georover_test::run_split("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, georover_cli::version_text() + "\n");
  // "georover 0.1.0 (git 1a2b3c4d5e) protocol v2", "-dirty" after the hash when the tree had changes.
  const std::regex shape(R"(georover \d+\.\d+\.\d+ \(git ([0-9a-f]{7,40}(-dirty)?|unknown)\) protocol v\d+\n)");
  EXPECT_TRUE(std::regex_match(r.out, shape)) << r.out;
  EXPECT_NE(r.out.find("protocol v" + std::to_string(int(core::proto::kProtocolVersion))), std::string::npos);
}

// Tests kinematics of a robot at rest: no radius (not "infinite"), and JSON null.
TEST(Cli, KinematicsStopped) {
  const CliRun r = run("kinematics --omega-left 0 --omega-right 0");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("turning radius Rt  none (stopped)"), std::string::npos) << r.out;
  EXPECT_TRUE(nlohmann::json::parse(run("kinematics --omega-left 0 --omega-right 0 --json").out)["turning_radius_m"].is_null());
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
  for (const char* key : {"kp", "ki", "kd", "t95_s", "overshoot_pct", "steady_state_error_pct", "lower_bound_t95_s",
                          "paper_gains_t95_s", "settling_2pct_s", "feasible"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GE(j["t95_s"].get<double>(), 0.99 * j["lower_bound_t95_s"].get<double>());
  EXPECT_TRUE(j["feasible"].get<bool>());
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

// Tests that sim --json reports the H-bridge drivers (sim/vehicle/bridge_driver.h): the peak output current of each
// side, within the 5 A limit with core::Controller in the loop, the hottest junction and the limit and
// shutdown counters.
TEST(Cli, SimJsonReportsTheDrivers) {
  // flat_circle with the driver model switched on ([driver] enabled = true; the default is the ideal bridge).
  const std::string file = ::testing::TempDir() + "/georover_flat_circle_driver.toml";
  const CliRun show = run("scenario show flat_circle");
  ASSERT_EQ(show.exit_code, 0);
  {
    std::ofstream f(file);
    f << show.out << "\n[driver]\nenabled = true\n";
  }
  const CliRun r = run("sim " + file + " --duration 2 --controller core --json --no-log");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("driver")) << r.out;
  const auto& d = j["driver"];
  for (const char* key : {"peak_current_left_a", "peak_current_right_a", "peak_junction_c", "thermal_shutdowns",
                          "shutdown_s", "current_limit_s"})
    EXPECT_TRUE(d.contains(key)) << key;
  for (const char* key : {"peak_current_left_a", "peak_current_right_a"}) {
    EXPECT_GT(d[key].get<double>(), 1.0) << key;
    EXPECT_LE(d[key].get<double>(), 5.0 * 1.01) << key;
  }
  EXPECT_GT(d["peak_junction_c"].get<double>(), 15.0);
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

// Tests scenario list --json: one object per embedded scenario with name, description, source and duration.
TEST(Cli, ScenarioListJson) {
  const georover_test::CliRunSplit r = georover_test::run_split("scenario list --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  std::vector<std::string> names;
  for (const auto& s : j) {
    for (const char* key : {"name", "description", "source", "duration_s"}) EXPECT_TRUE(s.contains(key)) << key;
    names.push_back(s["name"]);
    EXPECT_EQ(s["source"], "<embedded>/" + s["name"].get<std::string>() + ".toml");
  }
  EXPECT_EQ(names, (std::vector<std::string>{"closed_course", "flat_circle", "gallery_loop", "hillside", "mine_gallery",
                                              "mine_mission", "mountain_slope", "pillar_maze", "rubble_room"}));
}

// Tests scenario check --json for a good file and for a bad one (exit 2, the error's parts, and the one line).
TEST(Cli, ScenarioCheckJson) {
  georover_test::CliRunSplit r = georover_test::run_split("scenario check flat_circle --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ok"], true);
  EXPECT_EQ(j["name"], "flat_circle");
  EXPECT_EQ(j["file"], "<embedded>/flat_circle.toml");
  EXPECT_TRUE(j.contains("duration_s") && j.contains("drive_segments"));
  const std::string path = ::testing::TempDir() + "/georover_check_bad.toml";
  {
    std::ofstream f(path);
    f << "[scenario]\nname = \"x\"\n[robot]\nmas_kg = 3\n";
  }
  r = georover_test::run_split("scenario check " + path + " --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, path + ":4: robot.mas_kg: unknown key (did you mean 'mass_kg'?)\n");
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["error"]["file"], path);
  EXPECT_EQ(j["error"]["line"], 4);
  EXPECT_EQ(j["error"]["key"], "robot.mas_kg");
  EXPECT_EQ(j["error"]["message"], "unknown key (did you mean 'mass_kg'?)");
  r = georover_test::run_split("scenario check /no/such/file.toml --json");
  EXPECT_EQ(r.exit_code, 2);
  j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["error"]["line"].is_null());
  EXPECT_TRUE(j["error"]["key"].is_null());
}

// Tests that a file in the current folder named like an embedded scenario gets a note saying which one is
// used, and that the note tells the truth (the loaded source).
TEST(Cli, ScenarioNameCollisionSaysWhichIsUsed) {
  const std::string dir = ::testing::TempDir() + "/georover_collision";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/mine_gallery.toml");
    f << "[scenario]\nname = \"mine\"\nduration_s = 0.01\n";
  }
  // The bare name still runs the embedded scenario; the file is mentioned.
  georover_test::CliRunSplit r = georover_test::run_split("scenario check mine_gallery", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("<embedded>/mine_gallery.toml: ok"), std::string::npos) << r.out;
  EXPECT_EQ(r.err,
            "georover scenario check: note: using the embedded scenario 'mine_gallery', not the file "
            "./mine_gallery.toml (give ./mine_gallery.toml to use the file)\n");
  // The name with .toml is the file.
  r = georover_test::run_split("sim mine_gallery.toml --no-log --json", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["scenario"], "mine");
  EXPECT_EQ(r.err, "georover sim: note: using the file ./mine_gallery.toml, not the embedded scenario 'mine_gallery'\n");
  // No note without a collision.
  r = georover_test::run_split("scenario check flat_circle", dir);
  EXPECT_EQ(r.err, "");
  // A file named exactly like the embedded scenario is what a bare name runs; show still prints the embedded one.
  const std::string bare = ::testing::TempDir() + "/georover_collision_bare";
  std::filesystem::create_directories(bare);
  {
    std::ofstream f(bare + "/flat_circle");
    f << "[scenario]\nname = \"mine\"\nduration_s = 0.01\n";
  }
  r = georover_test::run_split("scenario check flat_circle", bare);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("flat_circle: ok (mine,", 0), 0u) << r.out;
  EXPECT_EQ(r.err, "georover scenario check: note: using the file ./flat_circle, not the embedded scenario 'flat_circle'\n");
  r = georover_test::run_split("scenario show flat_circle", bare);
  EXPECT_NE(r.out.find("omega_right_radps = 12"), std::string::npos);
  EXPECT_EQ(r.err,
            "georover scenario show: note: printing the embedded scenario 'flat_circle'; `georover sim flat_circle` "
            "would run the file ./flat_circle\n");
}

}  // namespace
