// Tests of an interrupted `georover sim` (the real binary, in a child process): SIGINT and SIGTERM end
// the run at a step boundary with the summary written and every log closed (exit 130 / 143); after
// `kill -9` the SQLite log opens, passes integrity_check and holds every sample up to the last
// simulated second, and no CSV ends inside a line. Also the log-size estimate and --log-rate.
#include <fcntl.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A `georover sim` running in a child process, stdout and stderr to files in its folder.
struct Child {
  pid_t pid = -1;
  std::string dir;  // the test's folder; the logs are in dir/log
  std::string log() const { return dir + "/log"; }
};

// `georover ARGS… --out DIR/log` in a child process.
Child start_cli(const std::string& name, std::vector<std::string> args) {
  Child c;
  c.dir = ::testing::TempDir() + "/georover_interrupt_" + name;
  fs::remove_all(c.dir);
  fs::create_directories(c.dir);
  args.insert(args.begin(), "georover");
  args.push_back("--out");
  args.push_back(c.log());
  c.pid = fork();
  if (c.pid == 0) {
    const int out = ::open((c.dir + "/stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open((c.dir + "/stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(err, 2);
    // As in a terminal's foreground job (a test runner may have been started with SIGINT ignored,
    // which georover then respects).
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(GEOROVER_CLI, argv.data());
    _exit(127);
  }
  return c;
}

Child start_sim(const std::string& name, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"sim", "mine_gallery", "--duration", "86400", "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  return start_cli(name, args);
}

// Runs `sql` (one integer or real result) on the database; NaN if it cannot (not there yet, locked).
double query(const std::string& db_path, const std::string& sql, bool read_write = false) {
  sqlite3* db = nullptr;
  double v = NAN;
  if (sqlite3_open_v2(db_path.c_str(), &db, read_write ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW &&
        sqlite3_column_type(st, 0) != SQLITE_NULL)
      v = sqlite3_column_double(st, 0);
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return v;
}

std::string query_text(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::string v;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW &&
        sqlite3_column_text(st, 0))
      v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return v;
}

// Waits (at most 8 s) until the running child's SQLite log holds an event (mine_gallery's first is the
// second drive segment, at 25 s) and so more than 25 s of samples.
bool wait_for_data(const Child& c) {
  const auto deadline = Clock::now() + std::chrono::seconds(8);
  while (Clock::now() < deadline) {
    if (query(c.log() + "/log.sqlite", "SELECT COUNT(*) FROM events") >= 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// How the child ended: its exit code (exited), or the signal that killed it; -1/-1 if it did not end
// within 5 s (it is then killed).
struct Exit {
  int code = -1;    // exit(code), -1 when killed
  int signal = -1;  // the signal that killed it, -1 when it exited
};
Exit wait_exit(const Child& c) {
  const auto deadline = Clock::now() + std::chrono::seconds(5);
  int status = 0;
  while (Clock::now() < deadline) {
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
      Exit e;
      if (WIFEXITED(status)) e.code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
      return e;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(c.pid, SIGKILL);
  waitpid(c.pid, &status, 0);
  return {};
}

// Number of cells of a CSV line (commas outside quotes + 1).
size_t cells(const std::string& line) {
  size_t n = 1;
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"') quoted = !quoted;
    else if (ch == ',' && !quoted) ++n;
  }
  return n;
}

// Checks that a CSV file ends with '\n' and that every line has the header's number of cells; returns
// the number of data rows and the first cell (t_s) of the last one.
std::pair<size_t, double> check_csv(const std::string& path) {
  const std::string text = slurp(path);
  EXPECT_FALSE(text.empty()) << path;
  if (text.empty()) return {0, NAN};
  EXPECT_EQ(text.back(), '\n') << path << " ends inside a line";
  std::stringstream ss(text);
  std::string header, line, last;
  std::getline(ss, header);
  const size_t width = cells(header);
  size_t rows = 0;
  while (std::getline(ss, line)) {
    EXPECT_EQ(cells(line), width) << path << " row " << rows + 1 << ": " << line.substr(0, 80);
    ++rows;
    last = line;
  }
  return {rows, rows ? std::stod(last.substr(0, last.find(','))) : NAN};
}

// Checks what an INT or TERM must leave: the exit code, the summary on stdout and in the database,
// closed files (no WAL left), whole CSV rows, the same samples in the CSV and the database, and the
// drive's segment events in events.csv.
void check_graceful_stop(const Child& c, int signo, const char* name) {
  ASSERT_TRUE(wait_for_data(c)) << slurp(c.dir + "/stderr");
  ASSERT_EQ(kill(c.pid, signo), 0);
  const auto t0 = Clock::now();
  // It exits by itself with 128 + the signal, rather than being killed by it.
  const Exit e = wait_exit(c);
  EXPECT_EQ(e.signal, -1) << "killed by signal " << e.signal;
  EXPECT_EQ(e.code, 128 + signo) << slurp(c.dir + "/stderr");
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 2.0);  // it ends at the next step
  const auto j = nlohmann::json::parse(slurp(c.dir + "/stdout"));
  EXPECT_EQ(j["interrupted"], name);
  EXPECT_GT(j["sim_time_s"].get<double>(), 25.0);
  EXPECT_LT(j["sim_time_s"].get<double>(), 86400.0);
  const std::string db = c.log() + "/log.sqlite";
  EXPECT_FALSE(fs::exists(db + "-wal"));  // closed: one plain SQLite file
  EXPECT_EQ(query_text(db, "PRAGMA integrity_check"), "ok");
  const auto summary = nlohmann::json::parse(query_text(db, "SELECT value FROM run WHERE key = 'summary'"));
  EXPECT_EQ(summary["interrupted"], name);
  const auto [sample_rows, last_t] = check_csv(c.log() + "/samples.csv");
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM samples"), double(sample_rows));
  EXPECT_NEAR(last_t, j["sim_time_s"].get<double>(), 0.021);  // the last sample is at most one log period back
  check_csv(c.log() + "/scan.csv");
  const size_t events = check_csv(c.log() + "/events.csv").first;
  EXPECT_GE(events, 1u);
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM events"), double(events));
}

// Tests that Ctrl-C ends the run at a step boundary, prints the summary, closes the logs, exits 130.
TEST(Interrupt, SigintWritesSummaryAndClosesLogs) { check_graceful_stop(start_sim("int"), SIGINT, "SIGINT"); }

// Tests the same for `kill` (SIGTERM), exit 143.
TEST(Interrupt, SigtermWritesSummaryAndClosesLogs) { check_graceful_stop(start_sim("term"), SIGTERM, "SIGTERM"); }

// Tests that after `kill -9` the SQLite log opens, passes integrity_check and holds every sample up
// to the last simulated second the CSV reached, and that no CSV ends inside a line.
TEST(Interrupt, Sigkill9KeepsCommittedData) {
  const Child c = start_sim("kill");
  ASSERT_TRUE(wait_for_data(c)) << slurp(c.dir + "/stderr");
  std::this_thread::sleep_for(std::chrono::milliseconds(150));  // well inside a commit period
  ASSERT_EQ(kill(c.pid, SIGKILL), 0);
  EXPECT_EQ(wait_exit(c).signal, SIGKILL);
  const std::string db = c.log() + "/log.sqlite";
  EXPECT_EQ(query_text(db, "PRAGMA integrity_check"), "ok");
  const double db_last_t = query(db, "SELECT MAX(t_s) FROM samples", true);
  const auto [rows, csv_last_t] = check_csv(c.log() + "/samples.csv");
  ASSERT_GT(rows, 0u);
  // A commit follows a simulated second since the last one, so the CSV can be a second and one log period
  // (50 Hz) ahead when the kill lands between a row and its commit (seen once: 1.02 s, in the -O1 ASan run).
  EXPECT_GE(db_last_t, csv_last_t - 1.0 - 0.02 - 1e-9) << "the database lags the CSV by more than a simulated second";
  EXPECT_GE(db_last_t, 25.0);
  // Every row up to there, none missing: one per log period (50 Hz) from t = 0.
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM samples", true), std::round(db_last_t * 50.0) + 1.0);
  check_csv(c.log() + "/scan.csv");
  // Events reach the file as they happen, committed with the samples: at least those in the database.
  EXPECT_GE(double(check_csv(c.log() + "/events.csv").first), query(db, "SELECT COUNT(*) FROM events", true));
  EXPECT_GE(check_csv(c.log() + "/events.csv").first, 1u);
}

// Waits (at most `wall_s`) until the running mission's log holds readings up to simulated time t_s.
bool wait_for_mission(const Child& c, double t_s, double wall_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(wall_s);
  while (Clock::now() < deadline) {
    if (query(c.log() + "/log.sqlite", "SELECT MAX(t_s) FROM mission_readings") >= t_s) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// Tests that after `kill -9` during a mission the SQLite log opens, passes integrity_check and holds every
// reading row (10 Hz) up to the last simulated second the CSV reached, with the decisions made until then
// (the mission started after the gas sensors' warm-up at 65 s, and its first goal).
TEST(Interrupt, Sigkill9DuringAMissionKeepsItsLog) {
  const Child c = start_cli("mission_kill", {"mission", "mine_mission", "--json"});
  ASSERT_TRUE(wait_for_mission(c, 90.0, 120.0)) << slurp(c.dir + "/stderr");
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ASSERT_EQ(kill(c.pid, SIGKILL), 0);
  EXPECT_EQ(wait_exit(c).signal, SIGKILL);
  const std::string db = c.log() + "/log.sqlite";
  EXPECT_EQ(query_text(db, "PRAGMA integrity_check"), "ok");
  const double last_t = query(db, "SELECT MAX(t_s) FROM mission_readings", true);
  const auto [rows, csv_last_t] = check_csv(c.log() + "/mission_readings.csv");
  ASSERT_GT(rows, 0u);
  EXPECT_GE(last_t, csv_last_t - 1.0) << "the database lags the CSV by more than a simulated second";
  EXPECT_GE(last_t, 90.0);
  // Every reading row up to there: one per 0.1 s from the first.
  EXPECT_NEAR(query(db, "SELECT COUNT(*) FROM mission_readings", true), std::floor(last_t * 10.0) + 1.0, 1.0);
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM decisions WHERE to_state = 'EXPLORE' AND reason = 'mission started'", true), 1.0);
  EXPECT_GE(query(db, "SELECT COUNT(*) FROM decisions WHERE reason LIKE 'frontier goal%'", true), 1.0);
  EXPECT_GE(query(db, "SELECT COUNT(*) FROM samples", true), 50.0 * 85.0);
  check_csv(c.log() + "/decisions.csv");
}

// Tests that Ctrl-C during a mission ends it with every output written: the summary (status
// "interrupted"), report.html, the map and a closed SQLite log.
TEST(Interrupt, SigintDuringAMissionWritesTheReport) {
  const Child c = start_cli("mission_int", {"mission", "mine_mission", "--json"});
  ASSERT_TRUE(wait_for_mission(c, 80.0, 120.0)) << slurp(c.dir + "/stderr");
  ASSERT_EQ(kill(c.pid, SIGINT), 0);
  const Exit e = wait_exit(c);
  EXPECT_EQ(e.code, 130) << slurp(c.dir + "/stderr");
  const auto j = nlohmann::json::parse(slurp(c.dir + "/stdout"));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["interrupted"], "SIGINT");
  for (const char* f : {"report.html", "map.pgm", "map.yaml", "hazards.csv", "probe_samples.csv", "decisions.csv"})
    EXPECT_TRUE(fs::exists(c.log() + "/" + f)) << f;
  const std::string db = c.log() + "/log.sqlite";
  EXPECT_FALSE(fs::exists(db + "-wal"));
  EXPECT_EQ(query_text(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(nlohmann::json::parse(query_text(db, "SELECT value FROM run WHERE key = 'summary'"))["status"], "interrupted");
  EXPECT_GE(query(db, "SELECT COUNT(*) FROM map"), 1.0);
}

// Tests that the run states its estimated log size (stderr line and JSON), and that it is within
// ±30 % of what a short run really writes, for two scenarios and two log rates.
TEST(LogSize, EstimateMatchesWhatIsWritten) {
  struct Case {
    const char* scenario;
    const char* rate;
  };
  for (const Case& k : {Case{"mine_gallery", "50"}, Case{"flat_circle", "50"}, Case{"mine_gallery", "200"}}) {
    const std::string dir = ::testing::TempDir() + "/georover_logsize_" + k.scenario + k.rate;
    fs::remove_all(dir);
    const auto r = georover_test::run(std::string("sim ") + k.scenario + " --duration 30 --json --log-rate " + k.rate +
                                      " --out " + dir);
    ASSERT_EQ(r.exit_code, 0);
    const auto j = nlohmann::json::parse(r.out);
    double real = 0;
    for (const char* f : {"samples.csv", "scan.csv", "events.csv", "log.sqlite"}) real += double(fs::file_size(dir + "/" + f));
    const double est = j["estimated_log_bytes"].get<double>();
    EXPECT_NEAR(est / real, 1.0, 0.3) << k.scenario << " at " << k.rate << " Hz: estimated " << est << " B, wrote " << real;
  }
  const auto e = georover_test::run("sim flat_circle --duration 2 --out " + ::testing::TempDir() + "/georover_logsize_line", true);
  EXPECT_NE(e.out.find("georover sim: logging 50 Hz for 2 s: about "), std::string::npos) << e.out;
}

// Tests that --log-rate overrides the scenario's rate, and is range-checked like the scenario key.
TEST(LogSize, LogRateOverridesTheScenario) {
  const std::string dir = ::testing::TempDir() + "/georover_lograte";
  fs::remove_all(dir);
  ASSERT_EQ(georover_test::run("sim flat_circle --duration 4 --log-rate 10 --out " + dir).exit_code, 0);
  EXPECT_EQ(check_csv(dir + "/samples.csv").first, 41u);  // t = 0, 0.1, …, 4.0
  const auto zero = georover_test::run("sim flat_circle --duration 1 --no-log --log-rate 0", true);
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_NE(zero.out.find("--log-rate"), std::string::npos) << zero.out;
  EXPECT_EQ(georover_test::run("sim flat_circle --duration 1 --no-log --log-rate 2000").exit_code, 2);
}

}  // namespace
