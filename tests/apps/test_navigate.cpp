// Tests of `georover navigate` (apps/georover/cmd_navigate.cpp, nav/navigate.cpp) as a user runs it (the CLI
// binary), plus the companion's goal handling driven directly in the simulator. Every run is bounded in
// simulated time (--goal-timeout, the companion's own time limits) and uses the scenario's seed, so each is
// one deterministic run; the acceptance figures (goal error from the simulator's truth, collisions,
// tip-over) are those of issue 10 §5.
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "apps/georover/cmd_navigate.h"
#include "nav/calibration.h"
#include "nav/navigate.h"
#include "telemetry/sqlite_reader.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"
#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

#define REQUIRE_CLI() \
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built: " << GEOROVER_CLI

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("georover_test_navigate_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

nlohmann::json navigate_json(const std::string& args) {
  const georover_test::CliRunSplit r = georover_test::run_split("navigate " + args + " --json --no-log");
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  if (r.exit_code != 0) return nlohmann::json::object();
  return nlohmann::json::parse(r.out);
}

void expect_safe(const nlohmann::json& j) {
  EXPECT_EQ(j["collisions"].get<int>(), 0);
  EXPECT_FALSE(j["tipped_over"].get<bool>());
  EXPECT_EQ(j["status"], "done");
}

void expect_reached(const nlohmann::json& g, double tolerance_m = 0.3) {
  EXPECT_EQ(g["status"], "reached") << g.dump();
  ASSERT_TRUE(g["error_m"].is_number()) << g.dump();
  EXPECT_LT(g["error_m"].get<double>(), tolerance_m) << g.dump();
}

// Tests, on the pillar maze (0.6 m passages, a dead end, pillars; the direct line blocked by walls), that a
// goal inside a pillar is reported unreachable once the rover has seen the pillar, within bounded time and
// without touching it, and that the next goal — in the second bay, through the first 0.6 m passage — is
// reached within 0.3 m of the truth with no collision.
TEST(NavigateAcceptance, PillarMazeGoalInAPillarIsUnreachableAndTheNextBayIsReached) {
  REQUIRE_CLI();
  const nlohmann::json j = navigate_json("pillar_maze --goal 2,7 --goal 4.5,6 --goal-timeout 600");
  ASSERT_TRUE(j.contains("goals"));
  expect_safe(j);
  const nlohmann::json& pillar = j["goals"][0];
  EXPECT_EQ(pillar["status"], "unreachable") << pillar.dump();
  EXPECT_LT(pillar["time_s"].get<double>(), 200.0) << "an unreachable goal must be decided in bounded time";
  expect_reached(j["goals"][1]);
}

// Tests the pillar maze on seed 7, where the rover meets the first wall's 0.6 m passage at 0.49 rad to it:
// stopped by the safety check at the wall's end, it must turn in place towards the path and pass. Before the
// turn (NavigateParams::safety_turn_min_rad) it crept on, stopped, backed off and came back seven times, and
// gave the reachable second goal up as unreachable.
TEST(NavigateAcceptance, PillarMazePassageMetObliquelyIsPassed) {
  REQUIRE_CLI();
  const nlohmann::json j = navigate_json("pillar_maze --goal 2,7 --goal 4.5,6 --goal-timeout 600 --seed 7");
  ASSERT_TRUE(j.contains("goals"));
  expect_safe(j);
  EXPECT_EQ(j["goals"][0]["status"], "unreachable");
  expect_reached(j["goals"][1]);
}

// Tests, in the mine gallery (a 3 m drift on a 3 % grade, mud, a pillar, fallen rock, a side chamber), that
// the rover reaches the chamber 15 m up the drift within 0.3 m of the truth, without a collision.
// Disabled before the skid-turn slide model and the point-to-line scan matching (nav-robust): seeds 1–10 then
// reached it 0.227–0.481 m from the truth, 5 of 10 within 0.3 m (seed 7, the scenario's: 0.308 m).
TEST(NavigateAcceptance, MineGalleryChamber) {
  REQUIRE_CLI();
  const nlohmann::json j = navigate_json("mine_gallery --goal 16,2.6 --goal-timeout 600");
  ASSERT_TRUE(j.contains("goals"));
  expect_safe(j);
  expect_reached(j["goals"][0]);
}

// Then on to the face, 26 m from the start. Disabled before the skid-turn slide model and the point-to-line
// scan matching (nav-robust): the face was reached 0.36 m from the truth (0/20 seeds within 0.3 m); now the
// scenario's seed is within 0.3 m, and 16 of seeds 1–20 (README table).
TEST(NavigateAcceptance, MineGalleryChamberThenFace) {
  REQUIRE_CLI();
  const nlohmann::json j = navigate_json("mine_gallery --goal 16,2.6 --goal 27,0 --goal-timeout 600");
  ASSERT_TRUE(j.contains("goals"));
  expect_safe(j);
  expect_reached(j["goals"][0]);
  expect_reached(j["goals"][1]);
}

// Tests, on the mountain slope (15 % hillside, loose scree, a payload high and to the left), that two goals
// up and across the hillside are reached in turn within 0.3 m of the truth, without a collision or a
// tip-over; the tilt stays below the firmware's 30° limit.
TEST(NavigateAcceptance, MountainSlopeHillsideGoals) {
  REQUIRE_CLI();
  const nlohmann::json j = navigate_json("mountain_slope --goal 4,3 --goal 7,4 --goal-timeout 600");
  ASSERT_TRUE(j.contains("goals"));
  expect_safe(j);
  expect_reached(j["goals"][0]);
  expect_reached(j["goals"][1]);
  EXPECT_LT(j["max_tilt_deg"].get<double>(), 30.0);
}

// Tests that a goal beyond the ridge (its 31° flank lies across the direct line and across the whole terrain)
// is reported unreachable within bounded time, not chased, on the scenario's seed and on seed 1 — where the
// rover, its right side lifted on the flank, spun that side's wheels for 200 s without moving and its estimate
// walked 7 m away until the wheels' yaw was checked against the gyro's (NavigateParams::slip_window_s): the
// slip is detected, the wheels' translation taken back, and the estimate stays within 1 m of the truth.
TEST(NavigateAcceptance, MountainSlopeGoalBeyondTheRidgeIsUnreachable) {
  REQUIRE_CLI();
  for (const char* seed : {"", " --seed 1"}) {
    const fs::path d = temp_dir(std::string("ridge") + (*seed ? "1" : ""));
    const georover_test::CliRunSplit r = georover_test::run_split(
        std::string("navigate mountain_slope --goal 4,3 --goal 16,0 --goal-timeout 600 --json --out ") + d.string() + seed);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    expect_safe(j);
    expect_reached(j["goals"][0]);
    EXPECT_EQ(j["goals"][1]["status"], "unreachable") << seed << " " << j["goals"][1].dump();
    EXPECT_LT(j["goals"][1]["time_s"].get<double>(), 400.0) << seed;
    EXPECT_LT(j["pose_error_max_m"].get<double>(), 1.0) << seed;
    if (*seed) {
      const auto slips = telemetry::SqliteReader((d / "log.sqlite").string()).query("SELECT detail FROM nav_events WHERE kind = 'slip'").rows;
      EXPECT_GE(slips.size(), 1u) << "seed 1 spins a lifted wheel on the flank";
    }
  }
}

// Tests that a goal the rover cannot reach in the time given is reported "timeout" at that time, not chased.
TEST(Navigate, GoalTimeoutIsReported) {
  REQUIRE_CLI();
  const nlohmann::json j = navigate_json("mine_gallery --goal 27,0 --goal-timeout 30");
  ASSERT_TRUE(j.contains("goals"));
  EXPECT_EQ(j["goals"][0]["status"], "timeout");
  EXPECT_NEAR(j["goals"][0]["time_s"].get<double>(), 30.0, 0.2);
  EXPECT_LT(j["sim_time_s"].get<double>(), 60.0);
  EXPECT_EQ(j["collisions"].get<int>(), 0);
}

// Tests `navigate --controller hil`: the same companion drives the real firmware in simavr (bounded: one
// 2 m goal, 60 s of simulated time at most) and reaches the goal within 0.3 m of the truth.
TEST(Navigate, HilReachesAGoalWithTheFirmwareInTheLoop) {
  REQUIRE_CLI();
  const georover_test::CliRunSplit r =
      georover_test::run_split("navigate flat_circle --goal 2,0.5 --goal-timeout 60 --controller hil --json --no-log");
  if (r.exit_code == 2 && r.err.find("HIL") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  std::printf("navigate in HIL: goal error %.3f m, %.1f s simulated in %.1f s wall\n", j["goals"][0]["error_m"].get<double>(),
              j["sim_time_s"].get<double>(), j["wall_s"].get<double>());
  EXPECT_EQ(j["controller"], "hil");
  expect_safe(j);
  expect_reached(j["goals"][0]);
  EXPECT_EQ(j["frame_errors"].get<int>(), 0);
}

// Tests the --json keys issue 10 §4 asks for.
TEST(Navigate, JsonHasTheDocumentedKeys) {
  REQUIRE_CLI();
  const nlohmann::json j = navigate_json("flat_circle --goal 2,0.5 --goal-timeout 120");
  for (const char* k : {"status", "goals", "sim_time_s", "wall_s", "distance_m", "collisions", "tipped_over",
                        "pose_error_final_m", "pose_error_max_m", "replans"})
    EXPECT_TRUE(j.contains(k)) << k;
  ASSERT_EQ(j["goals"].size(), 1u);
  for (const char* k : {"x_m", "y_m", "status", "time_s", "error_m"}) EXPECT_TRUE(j["goals"][0].contains(k)) << k;
  expect_reached(j["goals"][0]);
  EXPECT_LE(j["pose_error_final_m"].get<double>(), j["pose_error_max_m"].get<double>());
}

// Tests that bad goals are one line on stderr naming --goal and the range, nothing on stdout, exit code 2.
TEST(Navigate, BadGoalsAreOneLineAndExit2) {
  REQUIRE_CLI();
  struct Case {
    const char* goal;
    const char* expected;
  };
  const Case cases[] = {
      {"nan,0", "georover navigate: --goal: X must be a number in [-2, 32] m (got 'nan') (the terrain)\n"},
      {"1,inf", "georover navigate: --goal: Y must be a number in [-4, 8] m (got 'inf') (the terrain)\n"},
      {"40,0", "georover navigate: --goal: X must be a number in [-2, 32] m (got '40') (the terrain)\n"},
      {"1", "georover navigate: --goal: must be X,Y or X,Y,YAW (m, m, rad) (got '1')\n"},
      {"1,2,3,4", "georover navigate: --goal: must be X,Y or X,Y,YAW (m, m, rad) (got '1,2,3,4')\n"},
      {"1,x", "georover navigate: --goal: Y must be a number in [-4, 8] m (got 'x') (the terrain)\n"},
      {"1,1,9", "georover navigate: --goal: YAW must be a number in [-6.2832, 6.2832] rad (got '9')\n"},
  };
  for (const Case& c : cases) {
    const georover_test::CliRunSplit r = georover_test::run_split(std::string("navigate mine_gallery --goal '") + c.goal + "'");
    EXPECT_EQ(r.exit_code, 2) << c.goal;
    EXPECT_EQ(r.out, "") << c.goal;
    EXPECT_EQ(r.err, c.expected) << c.goal;
  }
  // On unbounded ground (a plane) the reach of the map is the range.
  const georover_test::CliRunSplit r = georover_test::run_split("navigate flat_circle --goal 500,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "georover navigate: --goal: X must be a number in [-200, 200] m (got '500') (the reach of the map)\n");
  // Without a goal: CLI11's required-option line.
  EXPECT_EQ(georover_test::run_split("navigate flat_circle").exit_code, 2);
}

// Tests that --calibration is read (its χ and bias drive the run) and that a bad file is exit 2 naming it.
TEST(Navigate, ReadsTheCalibrationFile) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("calibration");
  nav::Calibration c;
  c.chi = 1.69;
  c.gyro_bias_radps = 0.0;
  nav::write_calibration((d / "cal.toml").string(), c);
  const nlohmann::json j = navigate_json("flat_circle --goal 2,0.5 --goal-timeout 120 --calibration " + (d / "cal.toml").string());
  ASSERT_TRUE(j.contains("goals"));
  EXPECT_EQ(j["calibration"], (d / "cal.toml").string());
  EXPECT_NEAR(j["chi_estimated"].get<double>(), 1.69, 1e-9);
  expect_reached(j["goals"][0]);
  std::ofstream((d / "bad.toml").string()) << "chi = \"x\"\n";
  const georover_test::CliRunSplit r =
      georover_test::run_split("navigate flat_circle --goal 2,0 --calibration " + (d / "bad.toml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("georover navigate: --calibration: " + (d / "bad.toml").string(), 0), 0u) << r.err;
}

// Tests the output folder: the map in map_server format, the SQLite log with the estimated pose, plans,
// goals and map snapshots, and the CSVs.
TEST(Navigate, WritesMapLogAndCsvs) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("out");
  const georover_test::CliRunSplit r =
      georover_test::run_split("navigate flat_circle --goal 2,0.5 --goal-timeout 120 --out " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"map.pgm", "map.yaml", "log.sqlite", "est_pose.csv", "plans.csv", "goals.csv", "samples.csv"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  std::ifstream yaml(d / "map.yaml");
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("image: map.pgm"), std::string::npos) << text;
  EXPECT_NE(text.find("resolution: 0.05"), std::string::npos) << text;
  const georover_test::CliRun q = georover_test::run_through_shell(
      "sqlite3 " + (d / "log.sqlite").string() +
      " 'select count(*) from est_pose; select count(*) from plans where status = \"ok\"; select status from goals; "
      "select count(*) from map_snapshots;' 2>&1");
  if (q.exit_code != 0) GTEST_SKIP() << "no sqlite3 shell: " << q.out;
  std::istringstream lines(q.out);
  long est = 0, plans = 0, maps = 0;
  std::string status;
  lines >> est >> plans >> status >> maps;
  EXPECT_GT(est, 100);  // 10 Hz over the run
  EXPECT_GE(plans, 1);
  EXPECT_EQ(status, "reached");
  EXPECT_GE(maps, 1);  // the final map at least
}

// Tests that navigate sets the robot's wheel-speed gains itself: a scenario that says nothing of them
// ([controller] absent, so `controller.send_gains` is false) on µ 0.6 ground with a 3 % grade, the goal
// behind the rover (a half turn in place first). With the firmware's paper gains the turn did not break
// away and every attempt ended "stalled" until the goal was given up as unreachable (docs/protocol.md).
TEST(Navigate, SetsTheWheelSpeedGainsOnAScenarioThatDoesNotAskForThem) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("gains");
  std::ofstream((d / "room.toml").string())
      << "[scenario]\nname = \"room\"\nduration_s = 5\nseed = 3\n[start]\nx_m = 3.0\ny_m = 1.5\nyaw_rad = 0.0\n"
         "[terrain]\ntype = \"plane\"\ngrade_y = 0.03\nfriction_coeff = 0.6\nrolling_resistance_coeff = 0.04\n"
         "[sensors.scanner]\nenabled = true\n"
         "[[obstacle]]\nkind = \"wall\"\nclosed = true\npoints = [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]\n"
         "[[drive]]\nduration_s = 5\nhold = true\n";
  const sim::Scenario sc = sim::load_scenario((d / "room.toml").string());
  ASSERT_FALSE(sc.controller.send_gains);
  EXPECT_TRUE(georover_cli::navigate_params_for(sc, {{1.0, 1.5, NAN}}).send_gains);
  const nlohmann::json j = navigate_json((d / "room.toml").string() + " --goal 1.0,1.5 --goal-timeout 120");
  ASSERT_TRUE(j.contains("goals"));
  expect_safe(j);
  expect_reached(j["goals"][0]);
  EXPECT_EQ(j["backoffs"].get<int>(), 0);
}

// Tests a layout no shipped scenario has: a 9 × 7 m room cut into a Z by two thin walls (x = 3 from the south
// wall, x = 6 from the north wall), a post in the middle bay, a 3 % grade, µ 0.6, the scenario silent on the
// gains. The rover must go round both walls to (8, 1) and back to (1.5, 6) without touching anything. Before
// navigate sent its gains both goals were given up; before a no-return's far free evidence was tapered and
// kept off occupied cells (nav/occupancy_grid.h), the rover crept into the first wall on 6 of seeds 1–10
// (its face, met at about 68° at 1.25–1.45 m, had been cleared by no-returns), and near surfaces seen while
// turning in place faster than the map takes were out of the safety check.
TEST(NavigateAcceptance, UnseenZRoomIsDrivenRoundWithoutTouchingAWall) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("zroom");
  std::ofstream((d / "z.toml").string())
      << "[scenario]\nname = \"zroom\"\nduration_s = 5\nseed = 3\n[start]\nx_m = 1.0\ny_m = 1.0\nyaw_rad = 0.0\n"
         "[terrain]\ntype = \"plane\"\ngrade_y = 0.03\nfriction_coeff = 0.6\nrolling_resistance_coeff = 0.04\n"
         "[sensors.scanner]\nenabled = true\n"
         "[[obstacle]]\nkind = \"wall\"\nclosed = true\npoints = [[0.0, 0.0], [9.0, 0.0], [9.0, 7.0], [0.0, 7.0]]\n"
         "[[obstacle]]\nkind = \"wall\"\npoints = [[3.0, 0.0], [3.0, 4.5]]\n"
         "[[obstacle]]\nkind = \"wall\"\npoints = [[6.0, 7.0], [6.0, 2.5]]\n"
         "[[obstacle]]\nkind = \"circle\"\nx_m = 4.5\ny_m = 5.5\nradius_m = 0.3\n"
         "[[drive]]\nduration_s = 5\nhold = true\n";
  for (const int seed : {1, 4}) {
    SCOPED_TRACE(seed);
    const nlohmann::json j = navigate_json((d / "z.toml").string() + " --goal 8,1 --goal 1.5,6 --goal-timeout 400 --seed " +
                                           std::to_string(seed));
    ASSERT_TRUE(j.contains("goals"));
    expect_safe(j);
    expect_reached(j["goals"][0]);
    expect_reached(j["goals"][1]);
  }
}

// Tests, with the companion driven directly in the simulator, that a goal outside the companion's map is
// unreachable at once (no driving), and that the next goal is then driven to.
TEST(NavigateCompanion, GoalOutsideTheMapIsUnreachableAtOnce) {
  sim::Scenario sc = sim::load_scenario("flat_circle");
  std::vector<nav::NavGoal> goals{{50.0, 0.0, NAN}, {1.5, 0.0, NAN}};
  nav::NavigateParams p = georover_cli::navigate_params_for(sc, {{1.5, 0.0, NAN}});
  p.goal_timeout_s = 120;
  nav::CellXY cell;
  ASSERT_FALSE(p.map.cell_of(50.0, 0.0, cell));
  nav::NavigateCompanion comp(p, sim::robot_config(sc), goals);
  sim::CoreLoopController ctl(sim::core_loop_params(sc));
  sim::Simulation simulation(sc, sc.seed, &ctl, &comp);
  double first_decided_s = -1;
  double moved_by_then_m = 0;
  const double x0 = simulation.vehicle().state().x_m, y0 = simulation.vehicle().state().y_m;
  sim::RunOptions opt;
  opt.duration_s = 200;
  opt.on_step = [&] {
    if (first_decided_s < 0 && comp.goals()[0].end_s >= 0) {
      first_decided_s = comp.goals()[0].end_s;
      moved_by_then_m = std::hypot(simulation.vehicle().state().x_m - x0, simulation.vehicle().state().y_m - y0);
    }
  };
  opt.stop_requested = [&] { return comp.finished(); };
  simulation.run(opt, nullptr);
  EXPECT_EQ(comp.goals()[0].status, nav::GoalStatus::kUnreachable);
  EXPECT_EQ(comp.goals()[0].reason, "outside the map");
  EXPECT_NEAR(comp.goals()[0].end_s, comp.goals()[0].start_s, 1e-9);
  EXPECT_LT(moved_by_then_m, 0.01);
  EXPECT_EQ(comp.goals()[1].status, nav::GoalStatus::kReached);
  EXPECT_TRUE(comp.finished());
}

// Tests the API a mission executive drives: a companion made without goals scans and holds; a goal added
// then is driven to; paused, the rover stands in HOLD (and the goal's clock stops) and goes on when resumed;
// a goal inside a keep-out zone added from outside is unreachable; a cancelled goal says so.
TEST(NavigateCompanion, GoalsAddedLaterPausedKeptOutAndCancelled) {
  sim::Scenario sc = sim::load_scenario("flat_circle");
  nav::NavigateParams p = georover_cli::navigate_params_for(sc, {{1.5, 0.0, NAN}});
  p.goal_timeout_s = 200;
  nav::NavigateCompanion comp(p, sim::robot_config(sc), {});
  sim::CoreLoopController ctl(sim::core_loop_params(sc));
  sim::Simulation simulation(sc, sc.seed, &ctl, &comp);
  const double x0 = simulation.vehicle().state().x_m;
  // The script, one stage after another, run from the simulation's step hook.
  int stage = 0;
  double stage_start_s = 0, x_paused = 0, max_x_keep_out = -1e9;
  bool scanned_in_place = false, held_while_paused = true, paused_goal_active = true;
  sim::RunOptions opt;
  opt.duration_s = 500;
  opt.on_step = [&] {
    const double t = simulation.vehicle().state().time_s, x = simulation.vehicle().state().x_m;
    const auto next = [&] { ++stage, stage_start_s = t; };
    switch (stage) {
      case 0:  // no goals: it scans and holds
        if (comp.finished()) {
          scanned_in_place = std::abs(x - x0) < 0.01 && comp.goals().empty();
          comp.add_goal({1.5, 0.0, NAN});
          next();
        }
        break;
      case 1:  // driving: pause after 3 s
        if (t - stage_start_s >= 3.0) {
          comp.set_paused(true);
          next();
        }
        break;
      case 2:  // paused: after 3 s to stop, it must stand for 5 s
        if (t - stage_start_s >= 3.0 && x_paused == 0) x_paused = x;
        if (t - stage_start_s >= 3.0) held_while_paused &= std::abs(x - x_paused) < 0.005;
        if (t - stage_start_s >= 8.0) {
          paused_goal_active = comp.goals()[0].status == nav::GoalStatus::kActive;
          comp.set_paused(false);
          next();
        }
        break;
      case 3:  // resumed: reaches the goal; then a keep-out zone over the next one
        if (comp.finished()) {
          comp.add_keep_out(nav::Polygon{{{2.6, -0.4}, {3.4, -0.4}, {3.4, 0.4}, {2.6, 0.4}}});
          comp.add_goal({3.0, 0.0, NAN});
          next();
        }
        break;
      case 4:
        max_x_keep_out = std::max(max_x_keep_out, x);
        if (comp.finished()) {
          comp.add_goal({0.5, 0.0, NAN});
          next();
        }
        break;
      case 5:
        if (t - stage_start_s >= 1.0) {
          comp.cancel_goal("the mission changed its mind");
          next();
        }
        break;
      default:
        break;
    }
  };
  opt.stop_requested = [&] { return stage >= 6; };
  simulation.run(opt, nullptr);
  ASSERT_EQ(stage, 6) << "stopped in stage " << stage;
  EXPECT_TRUE(scanned_in_place);
  EXPECT_TRUE(held_while_paused);
  EXPECT_TRUE(paused_goal_active);
  ASSERT_EQ(comp.goals().size(), 3u);
  EXPECT_EQ(comp.goals()[0].status, nav::GoalStatus::kReached) << comp.goals()[0].reason;
  EXPECT_EQ(comp.goals()[1].status, nav::GoalStatus::kUnreachable) << comp.goals()[1].reason;
  EXPECT_LT(max_x_keep_out + 0.5 * sc.vehicle.robot.length_m, 2.6 + 0.05);  // the footprint never entered the zone
  EXPECT_EQ(comp.goals()[2].status, nav::GoalStatus::kCancelled);
  EXPECT_EQ(comp.goals()[2].reason, "the mission changed its mind");
  EXPECT_FALSE(comp.cancel_goal("nothing active"));
  EXPECT_THROW(comp.add_goal({NAN, 0.0, NAN}), std::invalid_argument);
}

// Tests the parameter check: a bad field is named.
TEST(NavigateCompanion, ValidateNamesTheBadField) {
  nav::NavigateParams p = nav::navigate_defaults();
  p.map = nav::make_grid(0, 0, 0.05, 10, 10);
  EXPECT_EQ(nav::validate(p), "");
  p.command_period_s = 0.2;  // slower than 20 Hz
  EXPECT_EQ(nav::validate(p).rfind("command_period_s:", 0), 0u) << nav::validate(p);
  p = nav::navigate_defaults();
  p.map = nav::make_grid(0, 0, 0.05, 10, 10);
  p.goal_timeout_s = NAN;
  EXPECT_EQ(nav::validate(p).rfind("goal_timeout_s:", 0), 0u);
  EXPECT_THROW(nav::NavigateCompanion(p, companion::RobotConfig{0.075, 0.24, 100, 5.0, 1023}, {{1, 1, NAN}}),
               std::invalid_argument);
}

}  // namespace
