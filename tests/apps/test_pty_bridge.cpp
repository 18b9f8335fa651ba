// Tests the real-port code path against the real firmware's bytes, without hardware (issue 12 §1):
// `georover hil flat_circle --pty` puts the firmware .elf, running in simavr with the simulated rover at
// wall-clock pace, behind a pseudo-terminal; this test opens the printed path with companion::SerialPort
// (termios, as /dev/ttyACM0) and drives it through companion::run_over_port with a small companion built on
// companion::RobotLink: AUTO, then a 0.15 m/s twist for 2 s, which the wheels must reach. Then it closes the port and opens it again (a replug) and
// the robot is heard again. Bounded: 20 s of wall clock at most.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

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

// Starts `georover hil SCENARIO --pty --duration D` and returns its pid and the port it prints (and the sensor
// board's, when board_path is given and the scenario has one).
pid_t start_bridge(const std::string& scenario, const std::string& duration_s, const fs::path& err, std::string* port_path,
                   std::string* board_path = nullptr, const std::vector<std::string>& extra = {}) {
  fs::remove(err);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string e = err.string();
    if (!freopen(e.c_str(), "w", stderr) || !freopen("/dev/null", "w", stdout)) _exit(126);
    std::vector<const char*> argv = {GEOROVER_CLI, "hil", scenario.c_str(), "--pty", "--duration", duration_s.c_str()};
    for (const std::string& x : extra) argv.push_back(x.c_str());
    argv.push_back(nullptr);
    execv(GEOROVER_CLI, const_cast<char* const*>(argv.data()));
    _exit(127);
  }
  for (int i = 0; i < 200 && (port_path->empty() || (board_path && board_path->empty())) && pid > 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    std::ifstream f(err.string());
    std::stringstream s;
    s << f.rdbuf();
    std::smatch m;
    const std::string text = s.str();
    if (std::regex_search(text, m, std::regex("rover's serial port is (/dev/pts/[0-9]+)"))) *port_path = m[1];
    if (board_path && std::regex_search(text, m, std::regex("sensor board's serial port is (/dev/pts/[0-9]+)"))) *board_path = m[1];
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

// Tests the main job on a real robot's ports: `mission --port --board-port` on the two ptys of `hil --pty`
// (the firmware in simavr and the simulated sensor board, at wall-clock pace) starts the mission, explores and
// gets every board quantity, with the truth-based figures null. The rubble room with the gas heaters' warm-up
// set to 0 s so that the rover drives within 40 s; bounded: 40 s of mission, 60 s of bridge.
TEST(PtyBridge, MissionOverTheRobotAndBoardPortsExploresWithEveryBoardQuantity) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path dir = fs::temp_directory_path() / "georover_test_pty_mission";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ifstream in(fs::path(GEOROVER_SOURCE_DIR) / "scenarios" / "rubble_room.toml");
    std::stringstream text;
    text << in.rdbuf();
    std::ofstream(dir / "room.toml") << text.str()
                                     << "\n[sensors.methane]\nwarmup_s = 0.0\n[sensors.co]\nwarmup_s = 0.0\n"
                                        "[sensors.h2s]\nwarmup_s = 0.0\n";
  }
  std::string port_path, board_path;
  const pid_t pid = start_bridge((dir / "room.toml").string(), "70", dir / "bridge.err", &port_path, &board_path);
  ASSERT_GT(pid, 0);
  ASSERT_FALSE(port_path.empty()) << "no port printed";
  ASSERT_FALSE(board_path.empty()) << "no sensor board port printed";
  const georover_test::CliRunSplit r = georover_test::run_split("mission " + (dir / "room.toml").string() + " --port " + port_path +
                                                                " --board-port " + board_path + " --duration 40 --json --out " +
                                                                (dir / "out").string());
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["controller"], "port");
  EXPECT_EQ(j["status"], "time_limit") << j["reason"];
  EXPECT_EQ(j["link"]["end"], "duration_limit");
  EXPECT_EQ(j["link"]["link_losses"], 0);
  // The ports open while both devices are talking: the frame each was sending at that moment arrives cut
  // (seen once in CI: 1 robot frame error); any other would be a fault of the relay or the runner.
  EXPECT_LE(j["frame_errors"].get<int>(), 1);
  EXPECT_LE(j["board_frame_errors"].get<int>(), 1);
  for (const char* k : {"coverage", "collisions", "home_error_m", "pose_error_max_m", "distance_m", "link_bytes_corrupted"})
    EXPECT_TRUE(j[k].is_null()) << k << ": " << j[k];
  // The board at 10 Hz for ~40 s.
  EXPECT_GT(j["board"]["telemetry"].get<int>(), 300);
  bool started = false;
  for (const auto& d : j["decisions"]) started |= d["reason"].get<std::string>().find("mission started") != std::string::npos;
  EXPECT_TRUE(started) << j["decisions"].dump();
  EXPECT_GE(j["goals_given"].get<int>(), 1);
  // Every board quantity reached the mission, and the rover drove (its own estimate: there is no truth).
  std::ifstream csv((dir / "out" / "mission_readings.csv").string());
  std::string header, line, last;
  std::getline(csv, header);
  double path_m = 0, px = NAN, py = NAN;
  while (std::getline(csv, line)) {
    double t, x, y;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &t, &x, &y) == 3) {
      if (std::isfinite(px)) path_m += std::hypot(x - px, y - py);
      px = x, py = y;
    }
    last = line;
  }
  EXPECT_GT(path_m, 0.5) << "the rover did not drive";
  std::vector<std::string> names, values;
  for (std::stringstream h(header); std::getline(h, line, ',');) names.push_back(line);
  for (std::stringstream v(last); std::getline(v, line, ',');) values.push_back(line);
  values.resize(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "true_x_m" || names[i] == "true_y_m" || names[i] == "pose_error_m" || names[i] == "coverage")
      EXPECT_TRUE(values[i].empty()) << names[i] << " = " << values[i] << " on a real robot";
    else
      EXPECT_FALSE(values[i].empty()) << names[i] << " missing in the last row: " << last;
  }
}

// Tests `calibrate --port` on the pty of `hil --pty`: the whole pattern (~69 s of wall clock) driven over the
// port fits the same chi as the in-process HIL run within 1 % (measured: 1.688 over the port, 1.696 in process,
// the simulator's truth 1.687), writes the file, and reports no truth.
TEST(PtyBridge, CalibrateOverThePortFitsTheSameChiAsTheInProcessRunWithin1Percent) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path dir = fs::temp_directory_path() / "georover_test_pty_calibrate";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string port_path;
  const pid_t pid = start_bridge("flat_circle", "100", dir / "bridge.err", &port_path);
  ASSERT_GT(pid, 0);
  ASSERT_FALSE(port_path.empty()) << "no port printed";
  const georover_test::CliRunSplit over = georover_test::run_split("calibrate flat_circle --json --port " + port_path + " --out " +
                                                                   (dir / "port.toml").string());
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_EQ(over.exit_code, 0) << over.err;
  const nlohmann::json j = nlohmann::json::parse(over.out);
  EXPECT_EQ(j["status"], "done");
  EXPECT_EQ(j["controller"], "port");
  EXPECT_TRUE(j["truth"].is_null());
  EXPECT_EQ(j["link"]["link_losses"], 0);
  EXPECT_TRUE(fs::exists(dir / "port.toml"));
  const georover_test::CliRunSplit inproc = georover_test::run_split("calibrate flat_circle --json --controller hil --out " +
                                                                     (dir / "proc.toml").string());
  ASSERT_EQ(inproc.exit_code, 0) << inproc.err;
  const nlohmann::json k = nlohmann::json::parse(inproc.out);
  const double chi_port = j["chi"].get<double>(), chi_proc = k["chi"].get<double>();
  std::printf("chi over the port %.4f, in process %.4f, truth %.4f\n", chi_port, chi_proc, k["truth"]["chi"].get<double>());
  EXPECT_NEAR(chi_port, chi_proc, 0.01 * chi_proc);
  // The scenario's gyro has no bias: both fits find none within 3 sigma of theirs.
  EXPECT_LT(std::fabs(j["gyro_bias_radps"].get<double>()), 3 * j["gyro_bias_sigma_radps"].get<double>() + 1e-4);
}

// Tests `georover teleop --port` against the firmware in simavr behind `hil --pty`, with its keyboard a pipe:
// three ↑ (0.15 m/s), 4 s of driving, SPACE (the emergency stop), then q. The robot drove at 0.15 m/s, and a
// Telemetry said HOLD within 200 ms of the key (measured: 25 ms, one telemetry period).
TEST(PtyBridge, TeleopDrivesFromTheKeyboardAndTheEmergencyStopHoldsWithin200ms) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path dir = fs::temp_directory_path() / "georover_test_pty_teleop";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string port_path;
  const pid_t bridge = start_bridge("flat_circle", "30", dir / "bridge.err", &port_path);
  ASSERT_GT(bridge, 0);
  ASSERT_FALSE(port_path.empty()) << "no port printed";
  int keys[2];
  ASSERT_EQ(::pipe(keys), 0);
  const std::string out = (dir / "teleop.json").string(), err = (dir / "teleop.err").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(keys[0], STDIN_FILENO);
    ::close(keys[0]);
    ::close(keys[1]);
    if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(126);
    execl(GEOROVER_CLI, GEOROVER_CLI, "teleop", "--port", port_path.c_str(), "--json", "--duration", "20",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  ::close(keys[0]);
  const auto press = [&](const char* bytes) { ASSERT_EQ(::write(keys[1], bytes, strlen(bytes)), ssize_t(strlen(bytes))); };
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  press("\x1b[A\x1b[A\x1b[A");
  std::this_thread::sleep_for(std::chrono::milliseconds(4000));
  press(" ");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  press("q");
  ::close(keys[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::kill(bridge, SIGINT);
  int bstatus = 0;
  ::waitpid(bridge, &bstatus, 0);
  ASSERT_TRUE(WIFEXITED(status));
  std::ifstream f(out);
  std::stringstream text;
  text << f.rdbuf();
  ASSERT_EQ(WEXITSTATUS(status), 0) << text.str();
  const nlohmann::json j = nlohmann::json::parse(text.str());
  EXPECT_EQ(j["end"], "stopped");
  EXPECT_EQ(j["final_mode"], "HOLD");
  EXPECT_EQ(j["frame_errors"], 0);
  EXPECT_EQ(j["keys"], 5);
  ASSERT_EQ(j["estops"].size(), 1u) << j.dump();
  const nlohmann::json& e = j["estops"][0];
  std::printf("speed at the e-stop %.3f m/s; HOLD seen %.0f ms after the key\n", e["speed_at_key_mps"].get<double>(),
              e["latency_ms"].get<double>());
  EXPECT_NEAR(e["speed_at_key_mps"].get<double>(), 0.15, 0.02);
  EXPECT_LT(e["latency_ms"].get<double>(), 200.0);
}

// Tests issue 12's "unplug and replug survived" on a whole run: `hil --pty --link NAME --unplug-at 14` pulls
// the rover's cable out while `navigate --port NAME` drives to its goal (the initial scan ends at ~10 s), for
// 2 s; the firmware holds on the lost commands, the port comes back under the same name (as udev's
// /dev/ttyACM0 does), the companion reopens it, logs both, and reaches the goal.
TEST(PtyBridge, NavigateSurvivesAnUnplugWhileDriving) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const fs::path dir = fs::temp_directory_path() / "georover_test_pty_unplug";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string link = (dir / "ttyACM0").string();
  std::string port_path;
  const pid_t pid = start_bridge("flat_circle", "90", dir / "bridge.err", &port_path, nullptr,
                                 {"--link", link, "--unplug-at", "14", "--unplug-for", "2"});
  ASSERT_GT(pid, 0);
  ASSERT_FALSE(port_path.empty()) << "no port printed";
  ASSERT_TRUE(fs::is_symlink(link));
  const georover_test::CliRunSplit r = georover_test::run_split("navigate flat_circle --goal 2,0.5 --goal-timeout 60 --json --port " +
                                                                link + " --out " + (dir / "out").string());
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "done");
  EXPECT_EQ(j["goals"][0]["status"], "reached") << j["goals"][0].dump();
  EXPECT_EQ(j["link"]["link_losses"], 1) << j["link"].dump();
  EXPECT_EQ(j["link"]["reconnects"], 1) << j["link"].dump();
  std::ifstream bridge_err((dir / "bridge.err").string());
  std::stringstream b;
  b << bridge_err.rdbuf();
  EXPECT_NE(b.str().find("unplugged for 2.0 s"), std::string::npos) << b.str();
  EXPECT_NE(b.str().find("plugged in again"), std::string::npos) << b.str();
  EXPECT_FALSE(fs::exists(link)) << "the bridge left its link behind";
}

TEST(PtyBridge, NavigateOnAMissingPortIsOneLineAndExit2) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  const georover_test::CliRunSplit r = georover_test::run_split("navigate flat_circle --goal 1,0 --port /dev/georover-no-such-port");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "georover navigate: --port: /dev/georover-no-such-port: open: No such file or directory\n");
  EXPECT_TRUE(r.out.empty());
}

TEST(PtyBridge, MissionAndCalibrateOnAMissingPortAreOneLineAndExit2) {
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built";
  struct Case {
    const char *args, *err;
  } cases[] = {
      {"mission --port /dev/georover-no-such-port", "georover mission: --port: /dev/georover-no-such-port: open: No such file or directory\n"},
      {"mission --board-port /dev/ptmx", "georover mission: --board-port: needs --port (the simulator has its own sensor board)\n"},
      {"mission --port /dev/ptmx --board-port /dev/georover-no-board",
       "georover mission: --board-port: /dev/georover-no-board: open: No such file or directory\n"},
      {"mission --port /dev/ptmx --baud 300", nullptr},
      {"calibrate flat_circle --port /dev/georover-no-such-port",
       "georover calibrate: --port: /dev/georover-no-such-port: open: No such file or directory\n"},
      {"calibrate flat_circle --port /dev/ptmx --baud nan", nullptr},
      {"hil flat_circle --unplug-at 3", "georover hil: --unplug-at: needs --pty\n"},
      {"hil flat_circle --link /tmp/georover-rover", "georover hil: --link: needs --pty\n"},
  };
  for (const Case& c : cases) {
    const georover_test::CliRunSplit r = georover_test::run_split(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    if (c.err)
      EXPECT_EQ(r.err, c.err) << c.args;
    else
      EXPECT_NE(r.err.find("--baud"), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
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
