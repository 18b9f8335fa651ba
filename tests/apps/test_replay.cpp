// Tests of `georover replay` (apps/georover/cmd_replay.cpp, mission_log_report.cpp) as a user runs it: a
// mission's log rebuilds the very report.html the run wrote (byte for byte) and exports the map as the run
// wrote it for map_server, the readings and the hazards as CSV; a run killed with SIGKILL still gives a report
// of what it logged, saying what is missing; what is not a mission's log is one line and exit 2.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

size_t lines(const fs::path& p) {
  std::ifstream f(p);
  size_t n = 0;
  for (std::string l; std::getline(f, l);) ++n;
  return n;
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("georover_test_replay_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Replay, RebuildsTheRunsReportByteForByteAndExportsMapReadingsHazards) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path d = fresh("full");
  const georover_test::CliRunSplit run = georover_test::run_split("mission --duration 200 --json --out " + (d / "run").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const georover_test::CliRunSplit r = georover_test::run_split("replay " + (d / "run" / "log.sqlite").string() + " --json --report " +
                                                                (d / "replay.html").string() + " --export " + (d / "exp").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["notes"].empty()) << j["notes"].dump();
  EXPECT_GT(j["layers"].get<int>(), 0);
  EXPECT_GT(j["hazards"].get<int>(), 0);
  const std::string original = slurp(d / "run" / "report.html"), rebuilt = slurp(d / "replay.html");
  ASSERT_GT(original.size(), 100000u);
  EXPECT_TRUE(original == rebuilt) << "the rebuilt report differs from the run's (" << original.size() << " vs " << rebuilt.size()
                                   << " bytes)";
  EXPECT_EQ(slurp(d / "run" / "map.pgm"), slurp(d / "exp" / "map.pgm"));
  EXPECT_EQ(slurp(d / "run" / "map.yaml"), slurp(d / "exp" / "map.yaml"));
  EXPECT_EQ(lines(d / "exp" / "readings.csv"), lines(d / "run" / "mission_readings.csv"));
  EXPECT_EQ(slurp(d / "exp" / "readings.csv").rfind("t_s,x_m,y_m,", 0), 0u) << "PlotJuggler takes the first column as time";
  EXPECT_EQ(lines(d / "exp" / "hazards.csv"), 1 + j["hazards"].get<size_t>());
}

TEST(Replay, AKilledRunGivesAReportOfWhatItLogged) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path d = fresh("killed");
  const std::string out = (d / "run").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(126);
    execl(GEOROVER_CLI, GEOROVER_CLI, "mission", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Killed once it has logged a few simulated minutes (a map row is logged every 60 s).
  bool logged = false;
  for (int i = 0; i < 400 && !logged; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    logged = lines(d / "run" / "mission_readings.csv") > 1300;
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(logged) << "the mission did not log 130 s in 10 s";
  const georover_test::CliRunSplit r =
      georover_test::run_split("replay " + (d / "run" / "log.sqlite").string() + " --json --report " + (d / "r.html").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const std::string notes = j["notes"].dump();
  EXPECT_NE(notes.find("no summary"), std::string::npos) << notes;
  EXPECT_NE(notes.find("no hazard layers"), std::string::npos) << notes;
  EXPECT_GT(j["readings"].get<int>(), 1000);
  const std::string html = slurp(d / "r.html");
  EXPECT_NE(html.find("the run did not finish"), std::string::npos);
  EXPECT_NE(html.find("report-data"), std::string::npos);
}

TEST(Replay, WhatIsNotAMissionsLogIsOneLineAndExit2) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path d = fresh("bad");
  std::ofstream(d / "text.sqlite") << "not a database at all, just some text that is long enough to be read as a header\n";
  const georover_test::CliRunSplit nav =
      georover_test::run_split("navigate flat_circle --goal 1,0 --json --out " + (d / "nav").string());
  ASSERT_EQ(nav.exit_code, 0) << nav.err;
  struct Case {
    std::string args, err;
  } cases[] = {
      {"replay " + (d / "missing.sqlite").string(), "georover replay: " + (d / "missing.sqlite").string() + ": no such file\n"},
      {"replay " + (d / "text.sqlite").string(), "georover replay: " + (d / "text.sqlite").string() + ": not an SQLite database\n"},
      {"replay " + (d / "nav" / "log.sqlite").string(),
       "georover replay: " + (d / "nav" / "log.sqlite").string() + ": not the log of a georover mission (it has no mission_readings table)\n"},
  };
  for (const Case& c : cases) {
    const georover_test::CliRunSplit r = georover_test::run_split(c.args + " --report " + (d / "x.html").string());
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_EQ(r.err, c.err) << c.args;
    EXPECT_TRUE(r.out.empty());
  }
  EXPECT_FALSE(fs::exists(d / "x.html"));
}

}  // namespace
