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

const char* kSpec = R"([campaign]
name = "circle"
command = "sim"
scenario = "flat_circle"
options = ["--duration", "4"]
seeds = [1, 2]

[[campaign.parameter]]
key = "terrain.friction_coeff"
values = [0.3, 0.9]

[[campaign.parameter]]
key = "robot.payload_kg"
min = 0.0
max = 3.0
count = 3

[[campaign.metric]]
json = "distance_m"

[[campaign.metric]]
name = "yaw"
json = "final_pose.yaw_rad"

[[campaign.rule]]
metric = "distance_m"
min = 3.2
)";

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
    if (e.path().extension() != ".toml" || e.path().filename() == "climb.toml") continue;
    EXPECT_NO_THROW(georover_cli::load_campaign(e.path().string())) << e.path();
  }
  const auto missing = georover_test::run_split("campaign " + (d / "none.toml").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "georover campaign: " + (d / "none.toml").string() + ": no such file\n");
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
