// Tests the real-port code path against the real firmware's bytes, without hardware (issue 12 §1):
// `georover hil flat_circle --pty` puts the firmware .elf, running in simavr with the simulated rover at
// wall-clock pace, behind a pseudo-terminal; this test opens the printed path with companion::SerialPort
// (termios, as /dev/ttyACM0) and drives it through companion::run_over_port with a small companion built on
// companion::RobotLink: AUTO, then a 0.15 m/s twist for 2 s, which the wheels must reach. Then it closes the port and opens it again (a replug) and
// the robot is heard again. Bounded: 20 s of wall clock at most.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "companion/port_runner.h"
#include "companion/robot_link.h"
#include "companion/serial_port.h"
#include "sim/scenario/scenario.h"
#include "sim/run/runner.h"
#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

// Drives the rover: AUTO, then 0.15 m/s ahead; records what the telemetry says.
struct DriveCompanion : companion::Companion {
  companion::RobotLink link;
  std::vector<uint8_t> tx;
  double last_cmd_s = -1, first_state_s = -1;
  double max_speed_mps = 0;
  std::vector<std::pair<double, double>> speeds;  // (t, body speed) in AUTO
  bool saw_auto = false;
  explicit DriveCompanion(const companion::RobotConfig& c) : link(c) {}
  void receive(uint8_t b, double t) override {
    if (link.receive(b, t) == companion::LinkEvent::kTelemetry) {
      if (first_state_s < 0) first_state_s = t;
      if (link.state().mode == core::proto::Mode::kAuto) {
        saw_auto = true;
        max_speed_mps = std::max(max_speed_mps, link.state().body_speed_mps);
        speeds.emplace_back(t, link.state().body_speed_mps);
      }
    }
  }
  void advance(double t) override {
    if (!link.has_state() || t - last_cmd_s < 0.1) return;
    last_cmd_s = t;
    if (link.state().mode != core::proto::Mode::kAuto)
      link.encode(companion::RobotCommand::set_mode(core::proto::Mode::kAuto), tx);
    else
      link.encode(companion::RobotCommand::twist(0.15, 0.0), tx);
  }
  void take_tx(std::vector<uint8_t>& out) override {
    out.insert(out.end(), tx.begin(), tx.end());
    tx.clear();
  }
};

// Starts `georover hil SCENARIO --pty --duration D` and returns its pid and the port it prints.
pid_t start_bridge(const std::string& scenario, const std::string& duration_s, const fs::path& err, std::string* port_path) {
  fs::remove(err);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string e = err.string();
    if (!freopen(e.c_str(), "w", stderr) || !freopen("/dev/null", "w", stdout)) _exit(126);
    execl(GEOROVER_CLI, GEOROVER_CLI, "hil", scenario.c_str(), "--pty", "--duration", duration_s.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200 && port_path->empty() && pid > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    std::ifstream f(err.string());
    std::stringstream s;
    s << f.rdbuf();
    std::smatch m;
    const std::string text = s.str();
    if (std::regex_search(text, m, std::regex("serial port is (/dev/pts/[0-9]+)"))) *port_path = m[1];
  }
  return pid;
}

double est_path_m(const fs::path& csv) {
  std::ifstream f(csv.string());
  std::string line;
  std::getline(f, line);
  double len = 0, px = NAN, py = NAN;
  while (std::getline(f, line)) {
    double t, x, y;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &x, &y) != 3) continue;
    if (std::isfinite(px)) len += std::hypot(x - px, y - py);
    px = x, py = y;
  }
  return len;
}

// Tests issue 12's acceptance of the real-port path: `navigate --port` on the pty of `hil --pty` (the
// firmware in simavr at wall-clock pace) reaches the goal, and its estimated path agrees with the in-process
// HIL run's within 2 % (measured: 1.988 m and 1.987 m); the truth-based figures are null, not faked.
TEST(PtyBridge, NavigateOverThePortAgreesWithTheInProcessRunWithin2PercentOfThePath) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  std::string port_path;
  const pid_t pid = start_bridge("flat_circle", "80", fs::temp_directory_path() / "georover_test_pty_nav.err", &port_path);
  ASSERT_GT(pid, 0);
  ASSERT_FALSE(port_path.empty()) << "no port printed";
  const fs::path d_port = fs::temp_directory_path() / "georover_test_pty_nav_port";
  const fs::path d_proc = fs::temp_directory_path() / "georover_test_pty_nav_proc";
  fs::remove_all(d_port);
  fs::remove_all(d_proc);
  const georover_test::CliRunSplit over = georover_test::run_split(
      "navigate flat_circle --goal 2,0.5 --goal-timeout 60 --json --port " + port_path + " --out " + d_port.string());
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_EQ(over.exit_code, 0) << over.err;
  const nlohmann::json j = nlohmann::json::parse(over.out);
  EXPECT_EQ(j["status"], "done");
  EXPECT_EQ(j["controller"], "port");
  EXPECT_EQ(j["goals"][0]["status"], "reached") << j["goals"][0].dump();
  EXPECT_TRUE(j["goals"][0]["error_m"].is_null());
  EXPECT_TRUE(j["collisions"].is_null());
  EXPECT_TRUE(j["pose_error_max_m"].is_null());
  EXPECT_EQ(j["link"]["link_losses"], 0);
  const georover_test::CliRunSplit inproc = georover_test::run_split(
      "navigate flat_circle --goal 2,0.5 --goal-timeout 60 --json --controller hil --out " + d_proc.string());
  ASSERT_EQ(inproc.exit_code, 0) << inproc.err;
  const double l_port = est_path_m(d_port / "est_pose.csv"), l_proc = est_path_m(d_proc / "est_pose.csv");
  std::printf("estimated path: over the port %.3f m, in process %.3f m\n", l_port, l_proc);
  ASSERT_GT(l_proc, 1.0);
  EXPECT_NEAR(l_port, l_proc, 0.02 * l_proc);
}

TEST(PtyBridge, NavigateOnAMissingPortIsOneLineAndExit2) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const georover_test::CliRunSplit r = georover_test::run_split("navigate flat_circle --goal 1,0 --port /dev/georover-no-such-port");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "georover navigate: --port: /dev/georover-no-such-port: open: No such file or directory\n");
  EXPECT_TRUE(r.out.empty());
}

TEST(PtyBridge, RealPortCodeDrivesTheFirmwareInSimavrAndSurvivesAReplug) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  std::string port_path;
  const pid_t pid = start_bridge("flat_circle", "20", fs::temp_directory_path() / "georover_test_pty_bridge.err", &port_path);
  ASSERT_GT(pid, 0);
  ASSERT_FALSE(port_path.empty()) << "no port printed";

  const sim::Scenario sc = sim::load_scenario("flat_circle");
  DriveCompanion comp(sim::robot_config(sc));
  {
    companion::SerialPort port(port_path, 115200);
    companion::PortRunParams pp;
    pp.first_telemetry_timeout_s = 5;
    const auto t0 = std::chrono::steady_clock::now();
    const companion::PortRunResult r = companion::run_over_port(
        comp, port, pp, [&](double t) { return (comp.first_state_s >= 0 && t - comp.first_state_s > 2.0) || t > 8; }, nullptr);
    EXPECT_EQ(r.end, companion::PortRunEnd::kStopped) << r.message;
    std::printf("first run: %.2f s wall, %llu telemetry frames, %llu bytes in, %llu out, max speed %.3f m/s\n", r.wall_s,
                static_cast<unsigned long long>(r.telemetry_frames), static_cast<unsigned long long>(r.bytes_rx),
                static_cast<unsigned long long>(r.bytes_tx), comp.max_speed_mps);
    EXPECT_GT(r.telemetry_frames, 5u);
    EXPECT_TRUE(comp.saw_auto);
    // The mean speed of the last 0.5 s: the twist held (the firmware's own PID gains: no SetPidGains sent).
    double sum = 0;
    int n = 0;
    for (const auto& [t, v] : comp.speeds)
      if (t > comp.speeds.back().first - 0.5) sum += v, ++n;
    ASSERT_GT(n, 3);
    EXPECT_NEAR(sum / n, 0.15, 0.02) << "the firmware did not drive the 0.15 m/s twist (max " << comp.max_speed_mps << ")";
    EXPECT_EQ(comp.link.health().frame_errors, 0u);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 9.0);
  }
  // Replug: the port closed; open it again and the robot is heard again (it held on the link's loss).
  {
    companion::SerialPort port(port_path, 115200);
    DriveCompanion again(sim::robot_config(sc));
    companion::PortRunParams pp;
    pp.first_telemetry_timeout_s = 3;
    const companion::PortRunResult r =
        companion::run_over_port(again, port, pp, [&](double) { return again.link.has_state(); }, nullptr);
    EXPECT_EQ(r.end, companion::PortRunEnd::kStopped) << r.message;
    EXPECT_TRUE(again.link.has_state());
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
