// georover teleop — a person drives the robot from the keyboard over its serial port (companion::TeleopCompanion),
// with a live status line and an emergency-stop key; the keyboard is stdin (raw mode on a terminal; a pipe's bytes
// are keys too, so a script can drive it).
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "apps/georover/options.h"
#include "apps/georover/scenario_arg.h"
#include "apps/georover/stop_signals.h"
#include "apps/georover/port_arg.h"
#include "companion/teleop.h"
#include "core/protocol.h"
#include "sim/run/core_loop_controller.h"
#include "sim/scenario/scenario.h"

namespace georover_cli {
namespace {

struct TeleopArgs {
  std::string scenario = "flat_circle";
  std::string port;
  int baud = 115200;
  std::optional<double> max_speed_mps, max_yaw_rate_radps, speed_step_mps, yaw_rate_step_radps, duration_s;
  bool json = false;
};

// The terminal in raw mode (no line buffering, no echo; signals still work) for the life of this object.
class RawTerminal {
 public:
  RawTerminal() {
    if (!isatty(STDIN_FILENO) || tcgetattr(STDIN_FILENO, &old_) != 0) return;
    termios raw = old_;
    raw.c_lflag &= ~tcflag_t(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    active_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active_) tcsetattr(STDIN_FILENO, TCSANOW, &old_);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

 private:
  termios old_{};
  bool active_ = false;
};

}  // namespace

void register_teleop(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<TeleopArgs>();
  auto* cmd = app.add_subcommand(
      "teleop",
      "Drive the robot from the keyboard over its serial port: arrows or w/x/a/d change the twist, s stops, space or e is "
      "the EMERGENCY STOP (HOLD), r resumes, c clears latched faults, q quits (HOLD first)");
  cmd->add_option("scenario", a->scenario,
                  "Scenario file or embedded name describing the robot (geometry, encoder, PID gains); default flat_circle "
                  "(the paper's Table 1 robot)");
  add_port_options(*cmd, &a->port, &a->baud, "The robot's serial port (e.g. /dev/ttyACM0, or the path `georover hil --pty` prints)")
      ->required();
  add_number(*cmd, "--max-speed", &a->max_speed_mps, NumericSpec{0.01, 2, false, false, false, "m/s"},
             "Largest forward/backward speed the keys reach (m/s); default 0.3");
  add_number(*cmd, "--max-yaw-rate", &a->max_yaw_rate_radps, NumericSpec{0.05, 5, false, false, false, "rad/s"},
             "Largest yaw rate the keys reach (rad/s); default 1.0");
  add_number(*cmd, "--speed-step", &a->speed_step_mps, NumericSpec{0.01, 2, false, false, false, "m/s"},
             "Speed change per key press (m/s); default 0.05");
  add_number(*cmd, "--yaw-rate-step", &a->yaw_rate_step_radps, NumericSpec{0.01, 5, false, false, false, "rad/s"},
             "Yaw-rate change per key press (rad/s); default 0.2");
  add_number(*cmd, "--duration", &a->duration_s, NumericSpec{1, 86400, false, false, false, "s"},
             "Wall-clock limit (s): then HOLD and quit; default none (86400)");
  cmd->add_flag("--json", a->json, "Print a summary as JSON at the end (no status line)");
  cmd->callback([a, exit_code] {
    const char* who = "georover teleop";
    sim::Scenario sc;
    try {
      sc = load_scenario_arg(a->scenario, who);
    } catch (const sim::ScenarioError& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    companion::TeleopParams tp;
    if (a->max_speed_mps) tp.max_speed_mps = *a->max_speed_mps;
    if (a->max_yaw_rate_radps) tp.max_yaw_rate_radps = *a->max_yaw_rate_radps;
    tp.speed_step_mps = a->speed_step_mps.value_or(std::fmin(tp.speed_step_mps, tp.max_speed_mps));
    tp.yaw_rate_step_radps = a->yaw_rate_step_radps.value_or(std::fmin(tp.yaw_rate_step_radps, tp.max_yaw_rate_radps));
    tp.kp = sc.speed_loop.pid.gains.kp;
    tp.ki = sc.speed_loop.pid.gains.ki;
    tp.kd = sc.speed_loop.pid.gains.kd;
    std::unique_ptr<companion::TeleopCompanion> comp;
    try {
      comp = std::make_unique<companion::TeleopCompanion>(tp, sim::robot_config(sc));
    } catch (const std::invalid_argument& e) {
      // The step options against the limits: name the option.
      const std::string m = e.what();
      const char* opt = m.rfind("speed_step", 0) == 0 ? "--speed-step" : m.rfind("yaw_rate_step", 0) == 0 ? "--yaw-rate-step" : "";
      std::cerr << who << ": " << (*opt ? std::string(opt) + ": must not exceed its maximum (--max-speed / --max-yaw-rate)" : m)
                << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    const std::unique_ptr<companion::SerialPort> port = open_port_arg(a->port, a->baud, who, "--port", exit_code);
    if (!port) return;
    const bool status_line = !a->json;
    if (status_line)
      std::fprintf(stderr,
                   "georover teleop on %s: arrows or w/x/a/d drive, s stops, SPACE or e = EMERGENCY STOP, r resumes, "
                   "c clears faults, q quits\n",
                   a->port.c_str());
    const RawTerminal raw;
    const StopSignals stop_signals;
    companion::KeyDecoder keys;
    bool stdin_open = true, drawn = false;
    double next_draw_s = 0;
    companion::PortRunParams pp;
    pp.max_duration_s = a->duration_s.value_or(86400.0) + 1.5;  // + the HOLD on the way out
    bool deadline_quit = false;
    const auto stop = [&](double t) {
      // The keyboard: whatever is there now.
      while (stdin_open) {
        pollfd pf{STDIN_FILENO, POLLIN, 0};
        if (::poll(&pf, 1, 0) <= 0 || !(pf.revents & (POLLIN | POLLHUP))) break;
        uint8_t buf[64];
        const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
        if (n <= 0) {
          stdin_open = false;  // end of input: quit, as q
          if (!comp->quitting()) comp->key(companion::TeleopKey::kQuit, t);
          break;
        }
        for (ssize_t i = 0; i < n; ++i) comp->key(keys.feed(buf[i]), t);
      }
      if (!deadline_quit && !comp->quitting() && (StopSignals::signal() != 0 || (a->duration_s && t >= *a->duration_s))) {
        deadline_quit = true;
        comp->key(companion::TeleopKey::kQuit, t);
      }
      if (status_line && t >= next_draw_s && comp->link().has_state()) {
        next_draw_s = t + 0.2;
        const companion::RobotState& s = comp->link().state();
        std::fprintf(stderr,
                     "\r  %-6s %s| cmd %+5.2f m/s %+5.2f rad/s | robot %+5.2f m/s %+5.2f rad/s | wheels %+5.1f %+5.1f rad/s | "
                     "tilt %4.1f deg | faults 0x%04x | %llu frames, %llu errors   ",
                     companion::mode_name(s.mode), comp->estopped() ? "E-STOP " : "", comp->speed_mps(), comp->yaw_rate_radps(),
                     s.body_speed_mps, s.body_yaw_rate_radps, s.wheel_speed_radps[0], s.wheel_speed_radps[1],
                     std::isfinite(s.tilt_rad) ? s.tilt_rad * 180.0 / 3.14159265358979 : 0.0, unsigned(s.faults_latched),
                     static_cast<unsigned long long>(comp->link().health().telemetry_frames),
                     static_cast<unsigned long long>(comp->link().health().frame_errors));
        drawn = true;
      }
      return comp->finished();
    };
    const companion::PortRunResult r =
        companion::run_over_port(*comp, *port, pp, stop, [&](double, const char* kind, const std::string& detail) {
          if (status_line) {
            std::fprintf(stderr, "%s  %s: %s\n", drawn ? "\n" : "", kind, detail.c_str());
            drawn = false;
          }
        });
    if (drawn) std::fprintf(stderr, "\n");
    const bool link_failed = r.end == companion::PortRunEnd::kNoTelemetry || r.end == companion::PortRunEnd::kLinkLost;
    nlohmann::json j;
    j["port"] = a->port;
    j["end"] = companion::to_string(r.end);
    j["message"] = r.message;
    j["wall_s"] = r.wall_s;
    j["keys"] = comp->keys();
    j["telemetry_frames"] = r.telemetry_frames;
    j["frame_errors"] = comp->link().health().frame_errors;
    j["link_losses"] = r.link_losses;
    j["reconnects"] = r.reconnects;
    j["max_measured_speed_mps"] = comp->max_measured_speed_mps();
    j["final_mode"] = comp->link().has_state() ? nlohmann::json(companion::mode_name(comp->link().state().mode)) : nlohmann::json(nullptr);
    nlohmann::json je = nlohmann::json::array();
    for (const auto& e : comp->estops())
      je.push_back({{"key_s", e.key_s},
                    {"speed_at_key_mps", std::isfinite(e.speed_at_key_mps) ? nlohmann::json(e.speed_at_key_mps) : nlohmann::json(nullptr)},
                    {"hold_seen_s", e.hold_seen_s >= 0 ? nlohmann::json(e.hold_seen_s) : nlohmann::json(nullptr)},
                    {"latency_ms", e.hold_seen_s >= 0 ? nlohmann::json(1e3 * (e.hold_seen_s - e.key_s)) : nlohmann::json(nullptr)}});
    j["estops"] = je;
    if (a->json) std::cout << j.dump(2) << "\n";
    else if (link_failed) std::fprintf(stderr, "%s: %s\n", who, r.message.c_str());
    else
      std::fprintf(stderr, "%s: %s after %.1f s; robot last seen in %s\n", who, comp->finished() ? "quit" : companion::to_string(r.end),
                   r.wall_s, j["final_mode"].is_null() ? "no state" : j["final_mode"].get<std::string>().c_str());
    std::fflush(stdout);
    *exit_code = link_failed ? kExitFailure : StopSignals::signal() ? 128 + StopSignals::signal() : kExitOk;
  });
}

}  // namespace georover_cli
