// Tests of `georover campaign` (apps/georover/campaign.cpp, cmd_campaign.cpp) as a user runs it: the plan is a
// pure function of the spec (grid order, random draws from the campaign's seed); a campaign's table is the same
// with 1 and 2 workers; killed with SIGKILL and restarted, it skips the runs it has and ends with the same table;
// a bad spec is one line `file:line: key: …` and exit 2; the Wilson interval against hand values.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "apps/georover/campaign.h"
#include "apps/georover/campaign_summary.h"
#include "telemetry/sqlite_reader.h"
#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("georover_test_campaign_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The CSV without its last column (wall_s, the one that differs between two runs of the same campaign).
std::string table_without_wall(const fs::path& csv) {
  std::ifstream f(csv);
  std::string out;
  for (std::string l; std::getline(f, l);) out += l.substr(0, l.rfind(',')) + "\n";
  return out;
}

// The tests' small campaign (tests/data/campaign_circle.toml): 2 friction values x 3 payloads x 2 seeds of 4 s.
const std::string kSpec = [] {
  std::ifstream f(std::string(GEOROVER_SOURCE_DIR) + "/tests/data/campaign_circle.toml");
  std::stringstream t;
  t << f.rdbuf();
  return t.str();
}();

TEST(Campaign, PlanIsTheGridTimesTheSeedsInAFixedOrder) {
  const fs::path d = fresh("plan");
  std::ofstream(d / "spec.toml") << kSpec;
  const georover_cli::CampaignSpec s = georover_cli::load_campaign((d / "spec.toml").string());
  const std::vector<georover_cli::PlannedRun> p = georover_cli::plan_campaign(s);
  ASSERT_EQ(p.size(), 2u * 3u * 2u);
  EXPECT_EQ(p[0].values, (std::vector<double>{0.3, 0.0}));
  EXPECT_EQ(p[0].seed, 1u);
  EXPECT_EQ(p[1].seed, 2u);
  EXPECT_EQ(p[2].values, (std::vector<double>{0.3, 1.5}));
  EXPECT_EQ(p[11].values, (std::vector<double>{0.9, 3.0}));
  const std::string v = georover_cli::campaign_variant("[terrain]\nfriction_coeff = 0.7\n", s, p[3]);
  const toml::table t = toml::parse(v);
  EXPECT_EQ(t["terrain"]["friction_coeff"].value<double>(), 0.3) << v;
  EXPECT_EQ(t["robot"]["payload_kg"].value<double>(), 1.5) << v;
  // Random draws: the same for the same campaign seed, inside the range, different for another seed.
  std::ofstream(d / "random.toml") << "[campaign]\nname = \"r\"\ncommand = \"sim\"\nscenario = \"flat_circle\"\nrandom_count = 5\n"
                                      "random_seed = 7\n[[campaign.parameter]]\nkey = \"terrain.friction_coeff\"\nmin = 0.2\nmax = 0.8\n"
                                      "random = true\n[[campaign.metric]]\njson = \"distance_m\"\n";
  const auto a = georover_cli::plan_campaign(georover_cli::load_campaign((d / "random.toml").string()));
  const auto b = georover_cli::plan_campaign(georover_cli::load_campaign((d / "random.toml").string()));
  ASSERT_EQ(a.size(), 5u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].values, b[i].values);
    EXPECT_GE(a[i].values[0], 0.2);
    EXPECT_LE(a[i].values[0], 0.8);
  }
  EXPECT_NE(a[0].values, a[1].values);
}

TEST(Campaign, TheTableIsTheSameWithOneAndTwoWorkers) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path d = fresh("jobs");
  std::ofstream(d / "spec.toml") << kSpec;
  const auto one = georover_test::run_split("campaign " + (d / "spec.toml").string() + " --jobs 1 --json --out " + (d / "one").string());
  const auto two = georover_test::run_split("campaign " + (d / "spec.toml").string() + " --jobs 2 --json --out " + (d / "two").string());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const nlohmann::json j = nlohmann::json::parse(two.out);
  EXPECT_EQ(j["done"], 12);
  EXPECT_EQ(j["failed"], 0);
  const std::string t1 = table_without_wall(d / "one" / "runs.csv"), t2 = table_without_wall(d / "two" / "runs.csv");
  EXPECT_EQ(t1, t2);
  EXPECT_EQ(t1.rfind("run,seed,terrain_friction_coeff,robot_payload_kg,distance_m,yaw,pass,status,exit_code\n", 0), 0u) << t1;
  // The rule (distance >= 3.2 m): more grip, farther in the 4 s (3.18 m at mu 0.3, 3.24 m at 0.9): some pass, some not.
  EXPECT_GT(j["passed"].get<int>(), 0);
  EXPECT_LT(j["passed"].get<int>(), 12);
}

TEST(Campaign, KilledAndRestartedItSkipsWhatItHasAndEndsWithTheSameTable) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path d = fresh("resume");
  std::string spec = kSpec;
  spec.replace(spec.find("\"4\""), 3, "\"40\"");  // longer runs, to be killed among them
  std::ofstream(d / "spec.toml") << spec;
  const std::string out = (d / "out").string(), sp = (d / "spec.toml").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(126);
    execl(GEOROVER_CLI, GEOROVER_CLI, "campaign", sp.c_str(), "--jobs", "1", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  size_t rows = 0;
  for (int i = 0; i < 600 && rows < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      if (fs::exists(d / "out" / "campaign.sqlite"))
        rows = telemetry::SqliteReader((d / "out" / "campaign.sqlite").string()).query("SELECT run FROM circle").rows.size();
    } catch (const std::exception&) {
    }
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_GE(rows, 3u) << "no runs recorded before the kill";
  const auto again = georover_test::run_split("campaign " + sp + " --jobs 2 --json --out " + out);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json j = nlohmann::json::parse(again.out);
  EXPECT_GE(j["resumed_from"].get<size_t>(), 3u);
  EXPECT_LT(j["resumed_from"].get<size_t>(), 12u);
  EXPECT_EQ(j["done"], 12);
  EXPECT_EQ(j["ran_now"].get<size_t>() + j["resumed_from"].get<size_t>(), 12u);
  const auto whole = georover_test::run_split("campaign " + sp + " --jobs 2 --json --out " + (d / "whole").string());
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_EQ(table_without_wall(d / "out" / "runs.csv"), table_without_wall(d / "whole" / "runs.csv"));
}

TEST(Campaign, ABadSpecIsOneLineFileLineKeyAndExit2) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path d = fresh("bad");
  const std::string head = "[campaign]\nname = \"x\"\ncommand = \"sim\"\nscenario = \"flat_circle\"\n";
  const std::string metric = "[[campaign.metric]]\njson = \"distance_m\"\n";
  struct Case {
    std::string text, expect;
  } cases[] = {
      {"[campaign]\nname = \"x\"\ncommand = \"fly\"\nscenario = \"flat_circle\"\n" + metric, ":3: campaign.command: must be one of sim, navigate, mission"},
      {head + "speed = 3\n" + metric, ":5: campaign.speed: unknown key"},
      {head, ":1: campaign.metric: missing"},
      {head + "[[campaign.parameter]]\nkey = \"terrain.grip\"\nvalues = [1]\n" + metric, ":6: campaign.parameter.key: 'terrain.grip' is not a scenario key"},
      {head + "[[campaign.parameter]]\nkey = \"terrain.friction_coeff\"\nvalues = [0.5, nan]\n" + metric, ":7: campaign.parameter.values: must be finite numbers"},
      {head + "[[campaign.parameter]]\nkey = \"robot.payload_kg\"\nvalues = [5, 2000]\n" + metric,
       ":7: campaign.parameter.values: values 2000 is outside robot.payload_kg's range [0, 1000]"},
      {head + "[[campaign.parameter]]\nkey = \"robot.payload_kg\"\nmin = 1\nmax = 0\ncount = 2\n" + metric, ":8: campaign.parameter.max: must be >= min"},
      {head + "seeds = [5, 1]\n" + metric, ":5: campaign.seeds: must be 0 <= FIRST <= LAST"},
      {head + "options = [\"--seed\", \"3\"]\n" + metric, ":5: campaign.options: --seed is the campaign's to set"},
      {head + metric + "[[campaign.rule]]\nmetric = \"nope\"\nmax = 1\n", ":8: campaign.rule.metric: 'nope' is not a [[campaign.metric]] name"},
      {"[campaign]\nname = \"x\"\ncommand = \"sim\"\nscenario = \"no_such_place\"\n" + metric, ":4: campaign.scenario: 'no_such_place' is neither"},
      {head + "[[campaign.metric]]\njson = \"status\"\n", ":5: campaign.metric.name: 'status' is a column of the table itself"},
      {"[campaign\n", ":1: "},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    const fs::path p = d / ("spec" + std::to_string(i) + ".toml");
    std::ofstream(p) << cases[i].text;
    const auto r = georover_test::run_split("campaign " + p.string() + " --out " + (d / "out").string());
    EXPECT_EQ(r.exit_code, 2) << cases[i].text;
    EXPECT_EQ(r.err.rfind("georover campaign: " + p.string() + cases[i].expect, 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  // Every shipped spec loads.
  for (const auto& e : fs::directory_iterator(fs::path(GEOROVER_SOURCE_DIR) / "campaigns")) {
    if (e.path().extension() != ".toml" || !toml::parse_file(e.path().string()).contains("campaign")) continue;  // a base scenario
    EXPECT_NO_THROW(georover_cli::load_campaign(e.path().string())) << e.path();
  }
  const auto missing = georover_test::run_split("campaign " + (d / "none.toml").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "georover campaign: " + (d / "none.toml").string() + ": no such file\n");
}

// mpirun as Debian's openmpi-bin installs it, for two ranks on any machine (root allowed: CI runs as root). Under
// the ASan preset LeakSanitizer is off for the ranks: OpenMPI 4.1 leaves its own allocations (in libmpi and in
// components it has unloaded) at MPI_Finalize; the campaign's code is leak-checked by the tests without MPI.
std::string mpirun_2() { return "ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -np 2 "; }

TEST(Campaign, UnderMpiTwoRanksShareTheRunsAndRankZeroWritesTheLocalTable) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path d = fresh("mpi");
  std::ofstream(d / "spec.toml") << kSpec;
  const std::string sp = (d / "spec.toml").string();
  const auto local = georover_test::run_split("campaign " + sp + " --jobs 2 --json --out " + (d / "local").string());
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const auto mpi = georover_test::run_through_shell(mpirun_2() + GEOROVER_CLI + " campaign " + sp + " --mpi --json --out " +
                                                    (d / "mpi").string() + " 2>" + (d / "mpi.err").string());
  ASSERT_EQ(mpi.exit_code, 0) << mpi.out;
  const nlohmann::json j = nlohmann::json::parse(mpi.out);  // rank 0 alone prints
  EXPECT_EQ(j["ranks"], 2);
  EXPECT_EQ(j["done"], 12);
  EXPECT_EQ(j["ran_by_rank"], nlohmann::json::array({6, 6}));  // sharded: each rank ran half
  EXPECT_EQ(table_without_wall(d / "local" / "runs.csv"), table_without_wall(d / "mpi" / "runs.csv"));
  const auto cells = [](const fs::path& db) {
    std::vector<std::string> out;  // every cell, exactly (numbers to 17 digits)
    for (const auto& row : telemetry::SqliteReader(db.string())
                               .query("SELECT run, seed, terrain_friction_coeff, robot_payload_kg, distance_m, yaw, pass, status FROM circle ORDER BY run")
                               .rows)
      for (const telemetry::SqliteCell& c : row) {
        char b[40];
        std::snprintf(b, sizeof b, "%.17g", c.number);
        out.push_back(c.type == telemetry::SqliteCell::Type::kText ? c.text : c.type == telemetry::SqliteCell::Type::kNull ? "null" : b);
      }
    return out;
  };
  EXPECT_EQ(cells(d / "local" / "campaign.sqlite"), cells(d / "mpi" / "campaign.sqlite"));
  EXPECT_TRUE(fs::exists(d / "mpi" / "summary.html"));
  // Resumed under MPI: nothing left to run, the same table.
  const auto again = georover_test::run_through_shell(mpirun_2() + GEOROVER_CLI + " campaign " + sp + " --mpi --json --out " +
                                                      (d / "mpi").string() + " 2>/dev/null");
  ASSERT_EQ(again.exit_code, 0);
  const nlohmann::json k = nlohmann::json::parse(again.out);
  EXPECT_EQ(k["resumed_from"], 12);
  EXPECT_EQ(k["ran_now"], 0);
  EXPECT_EQ(table_without_wall(d / "local" / "runs.csv"), table_without_wall(d / "mpi" / "runs.csv"));
  // A bad spec under MPI: exit 2, and its line printed once (by rank 0), not once per rank.
  std::ofstream(d / "bad.toml") << "[campaign]\nname = \"x\"\ncommand = \"fly\"\nscenario = \"flat_circle\"\n";
  const auto bad = georover_test::run_through_shell(mpirun_2() + GEOROVER_CLI + " campaign " + (d / "bad.toml").string() +
                                                    " --mpi 2>&1");
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  const std::string line = "georover campaign: " + (d / "bad.toml").string() + ":3: campaign.command:";
  const size_t first = bad.out.find(line);
  ASSERT_NE(first, std::string::npos) << bad.out;
  EXPECT_EQ(bad.out.find(line, first + 1), std::string::npos) << bad.out;
}

// Tests that an element of an array of tables is swept by its index (terrain.patch[0].friction_coeff), a base
// scenario from a file keeps its heightmap (a relative path, made absolute in the variant), and an index the base
// scenario does not have is the spec's error with its line.
TEST(Campaign, SweepsAnArrayElementOfAFileScenarioWithAHeightmap) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path d = fresh("indexed");
  fs::create_directories(d / "world");
  {
    std::ofstream pgm(d / "world" / "flat.pgm");  // 40 x 40 cells of 0.25 m, all at height 0
    pgm << "P2\n40 40\n255\n";
    for (int i = 0; i < 1600; ++i) pgm << "0 ";
  }
  std::ofstream(d / "world" / "patchy.toml") << R"([scenario]
name = "patchy"
duration_s = 6
[start]
x_m = 1.0
y_m = 5.0
[terrain]
type = "heightmap"
image = "flat.pgm"
cell_m = 0.25
height_max_m = 1.0
[[terrain.patch]]
polygon = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
friction_coeff = 0.4
rolling_resistance_coeff = 0.02
[[drive]]
duration_s = 6
omega_left_radps = 8
omega_right_radps = 8
)";
  std::ofstream(d / "spec.toml") << R"([campaign]
name = "patch"
command = "sim"
scenario = "world/patchy.toml"
[[campaign.parameter]]
key = "terrain.patch[0].friction_coeff"
values = [0.8, 0.01]
[[campaign.metric]]
json = "distance_m"
)";
  const auto r = georover_test::run_split("campaign " + (d / "spec.toml").string() + " --json --out " + (d / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = telemetry::SqliteReader((d / "out" / "campaign.sqlite").string())
                        .query("SELECT terrain_patch_0_friction_coeff, distance_m FROM patch ORDER BY run").rows;
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[0][0].number, 0.8);
  // The patch's friction really reached the runs: on 0.01 (ice) the wheels spin and the rover barely gains speed.
  EXPECT_GT(rows[0][1].number, 2.0);
  EXPECT_LT(rows[1][1].number, 0.6 * rows[0][1].number);
  std::ofstream(d / "bad.toml") << "[campaign]\nname = \"patch\"\ncommand = \"sim\"\nscenario = \"world/patchy.toml\"\n"
                                   "[[campaign.parameter]]\nkey = \"terrain.patch[3].friction_coeff\"\nvalues = [0.5]\n"
                                   "[[campaign.metric]]\njson = \"distance_m\"\n";
  const auto bad = georover_test::run_split("campaign " + (d / "bad.toml").string() + " --out " + (d / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err.rfind("georover campaign: " + (d / "bad.toml").string() + ":6: campaign.parameter.key: terrain.patch[3].friction_coeff: "
                          "the base scenario has no patch[3] (it has 1, counted from 0)", 0), 0u) << bad.err;
  std::ofstream(d / "generic.toml") << "[campaign]\nname = \"patch\"\ncommand = \"sim\"\nscenario = \"world/patchy.toml\"\n"
                                       "[[campaign.parameter]]\nkey = \"terrain.patch[].friction_coeff\"\nvalues = [0.5]\n"
                                       "[[campaign.metric]]\njson = \"distance_m\"\n";
  const auto generic = georover_test::run_split("campaign " + (d / "generic.toml").string() + " --out " + (d / "g").string());
  EXPECT_EQ(generic.exit_code, 2);
  EXPECT_NE(generic.err.find(":6: campaign.parameter.key: 'terrain.patch[].friction_coeff' is inside an array of tables: say which element"),
            std::string::npos) << generic.err;
}

// Tests that the summary's statistics are the hand values: per grid value the Wilson interval of its runs and
// the mean with Student's t interval; a random parameter in equal bins; text metrics counted.
TEST(Campaign, SummaryGroupsRunsByParameterWithIntervals) {
  const fs::path d = fresh("summary");
  std::ofstream(d / "spec.toml") << kSpec;
  const georover_cli::CampaignSpec s = georover_cli::load_campaign((d / "spec.toml").string());
  const std::vector<std::string> cols = {"run", "seed", "terrain_friction_coeff", "robot_payload_kg", "distance_m", "yaw", "pass", "status", "exit_code", "wall_s"};
  // μ 0.3: distances 3, 4, 5 (two pass); μ 0.9: 6, 6, and one run that failed to run (no metrics).
  const std::vector<std::vector<std::string>> rows = {
      {"0", "1", "0.3", "0", "3", "a", "0", "ok", "0", "1"},   {"1", "2", "0.3", "1.5", "4", "a", "1", "ok", "0", "1"},
      {"2", "1", "0.3", "3", "5", "b", "1", "ok", "0", "1"},   {"3", "2", "0.9", "0", "6", "1", "1", "ok", "0", "1"},
      {"4", "1", "0.9", "1.5", "6", "1", "1", "ok", "0", "1"}, {"5", "2", "0.9", "3", "", "", "0", "failed", "1", "1"}};
  const georover_cli::CampaignSummary sum = georover_cli::summarise_campaign(s, cols, rows);
  EXPECT_EQ(sum.runs, 6);
  EXPECT_EQ(sum.passed, 4);
  ASSERT_EQ(sum.parameters.size(), 2u);
  const auto& mu = sum.parameters[0];
  ASSERT_EQ(mu.groups.size(), 2u);
  EXPECT_EQ(mu.groups[0].value, 0.3);
  EXPECT_EQ(mu.groups[0].runs, 3);
  EXPECT_EQ(mu.groups[0].passed, 2);
  EXPECT_EQ(mu.groups[0].rate_lo, georover_cli::wilson_interval(2, 3).first);
  // distances 3, 4, 5: mean 4, s = 1, half-width t(2) · 1/√3 = 4.303 · 0.57735 = 2.4843.
  EXPECT_DOUBLE_EQ(mu.groups[0].metrics[0].mean, 4.0);
  EXPECT_NEAR(mu.groups[0].metrics[0].ci_hi, 6.4843, 1e-3);
  EXPECT_NEAR(mu.groups[0].metrics[0].ci_lo, 1.5157, 1e-3);
  EXPECT_EQ(mu.groups[1].runs, 3);
  EXPECT_EQ(mu.groups[1].metrics[0].n, 2);  // the run that failed has no distance
  EXPECT_DOUBLE_EQ(mu.groups[1].metrics[0].ci_lo, 6.0);
  const auto& payload = sum.parameters[1];
  ASSERT_EQ(payload.groups.size(), 3u);
  EXPECT_EQ(payload.groups[2].runs, 2);
  EXPECT_EQ(payload.groups[2].passed, 1);
  // yaw has text in it: not numeric, counted.
  EXPECT_TRUE(sum.numeric[0]);
  EXPECT_FALSE(sum.numeric[1]);
  ASSERT_EQ(sum.text.size(), 1u);
  EXPECT_EQ(sum.text[0].counts[0], (std::pair<std::string, int>{"a", 2}));
  EXPECT_NEAR(georover_cli::student_t95(1), 12.706, 1e-3);
  EXPECT_NEAR(georover_cli::student_t95(60), 2.000, 2e-3);   // exact 2.0003
  EXPECT_NEAR(georover_cli::student_t95(120), 1.980, 2e-3);  // exact 1.9799
  // A random parameter: √n bins (n = 16: 4) of equal width over [min, max].
  std::string rnd = "[campaign]\nname = \"r\"\ncommand = \"sim\"\nscenario = \"flat_circle\"\nrandom_count = 16\n"
                    "[[campaign.parameter]]\nkey = \"robot.payload_kg\"\nmin = 0.0\nmax = 4.0\nrandom = true\n"
                    "[[campaign.metric]]\njson = \"distance_m\"\n";
  std::ofstream(d / "random.toml") << rnd;
  const georover_cli::CampaignSpec r = georover_cli::load_campaign((d / "random.toml").string());
  std::vector<std::vector<std::string>> rrows;
  for (int i = 0; i < 16; ++i) rrows.push_back({std::to_string(i), "1", std::to_string(0.25 * i + 0.1), std::to_string(i), i % 2 ? "1" : "0", "ok", "0", "1"});
  const auto rs = georover_cli::summarise_campaign(r, {"run", "seed", "robot_payload_kg", "distance_m", "pass", "status", "exit_code", "wall_s"}, rrows);
  ASSERT_EQ(rs.parameters[0].groups.size(), 4u);
  EXPECT_TRUE(rs.parameters[0].binned);
  for (const auto& g : rs.parameters[0].groups) EXPECT_EQ(g.runs, 4);
  EXPECT_DOUBLE_EQ(rs.parameters[0].groups[1].lo, 1.0);
  EXPECT_DOUBLE_EQ(rs.parameters[0].groups[1].metrics[0].mean, 5.5);  // runs 4..7
  const std::string html = georover_cli::campaign_summary_html(s, sum);
  EXPECT_NE(html.find("Passed <b>4 of 6</b>"), std::string::npos);
  EXPECT_EQ(html.find("<script src="), std::string::npos);  // self-contained
}

TEST(Campaign, WilsonIntervalAgainstHandValues) {
  // 18 of 20: p 0.9, 95 % Wilson interval 0.699 … 0.972 (Newcombe 1998's formula, evaluated by hand).
  const auto a = georover_cli::wilson_interval(18, 20);
  EXPECT_NEAR(a.first, 0.6990, 5e-4);
  EXPECT_NEAR(a.second, 0.9721, 5e-4);
  const auto b = georover_cli::wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(b.first, 0.0);
  EXPECT_NEAR(b.second, 0.2775, 5e-4);
  const auto c = georover_cli::wilson_interval(0, 0);
  EXPECT_EQ(c.first, 0.0);
  EXPECT_EQ(c.second, 1.0);
}

}  // namespace
