// georover hil — run a scenario with the real firmware .elf inside simavr in the loop (docs/hil.md).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "apps/georover/controller_arg.h"
#include "apps/georover/stop_signals.h"
#include "apps/georover/options.h"
#include "apps/georover/port_arg.h"
#include "apps/georover/progress.h"
#include "apps/georover/scenario_arg.h"
#include "hil/flashed_params.h"
#include "hil/hil_controller.h"
#include "sim/run/pty_relay.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace georover_cli {
namespace {

struct HilArgs {
  std::string scenario;
  std::string firmware;
  std::optional<double> duration_s;  // empty: the scenario's
  std::optional<uint64_t> seed;       // empty: the scenario's
  bool json = false;
  bool profile = false;
  bool pty = false;
  std::string link;                    // --pty: a symbolic link kept at the robot's pty
  std::optional<double> unplug_at_s;   // --pty: pull the robot's cable out at this simulated time
  double unplug_for_s = 2.0;           // ... for this long
};

// `hil --pty`: the firmware's serial port on a pseudo-terminal, at wall-clock pace, until the duration or
// Ctrl-C. The companion is whatever program opens the printed path.
int run_pty_bridge(const sim::Scenario& sc, const hil::HilParams& hp, uint64_t seed, double duration_s, bool json,
                   const HilArgs& a) {
  hil::HilParams p = hp;
  p.seed = seed;
  hil::HilController ctl(p, sc);
  std::unique_ptr<sim::PtyRelay> relay;
  try {
    relay = std::make_unique<sim::PtyRelay>(sc.sensor_board.enabled);
    if (!a.link.empty()) relay->set_link(a.link);
  } catch (const std::runtime_error& e) {
    std::cerr << "georover hil: " << e.what() << "\n";
    return kExitFailure;
  }
  sim::Simulation simulation(sc, seed, &ctl, relay.get());
  std::fprintf(stderr, "georover hil: the simulated rover's serial port is %s (the firmware %s in simavr, at wall-clock pace; Ctrl-C ends)\n",
               relay->port_path().c_str(), hp.firmware.c_str());
  if (!relay->board_port_path().empty())
    std::fprintf(stderr, "georover hil: the simulated sensor board's serial port is %s\n", relay->board_port_path().c_str());
  if (!relay->link_path().empty()) std::fprintf(stderr, "georover hil: %s links to it\n", relay->link_path().c_str());
  std::fflush(stderr);
  const StopSignals stop_signals;
  std::string io_error;
  sim::RunOptions opt;
  opt.duration_s = duration_s;
  opt.override_seed = true;
  opt.seed = seed;
  opt.stop_requested = [&] { return StopSignals::signal() != 0 || !io_error.empty(); };
  const auto wall0 = std::chrono::steady_clock::now();
  double t_s = 0;
  int unplugs = 0;
  opt.on_step = [&] {
    t_s += sc.step_s;
    if (a.unplug_at_s && unplugs == 0 && t_s >= *a.unplug_at_s) {
      relay->unplug();
      ++unplugs;
      std::fprintf(stderr, "georover hil: %.2f s: the rover's cable is unplugged for %.1f s\n", t_s, a.unplug_for_s);
    } else if (unplugs == 1 && !relay->plugged() && t_s >= *a.unplug_at_s + a.unplug_for_s) {
      try {
        relay->replug();
        std::fprintf(stderr, "georover hil: %.2f s: plugged in again: the simulated rover's serial port is %s\n", t_s,
                     relay->port_path().c_str());
      } catch (const std::runtime_error& e) {
        io_error = e.what();
      }
    }
    pace_to_wall_clock(wall0, t_s);  // the simulated time never runs ahead of the wall clock (a real robot's is the clock's)
  };
  const sim::RunSummary s = simulation.run(opt, nullptr);
  if (!io_error.empty()) {
    std::cerr << "georover hil: " << io_error << "\n";
    return kExitFailure;
  }
  nlohmann::json j;
  j["unplugs"] = unplugs;
  j["port"] = relay->port_path();
  j["sim_time_s"] = s.sim_time_s;
  j["wall_s"] = s.wall_s;
  j["bytes_to_client"] = relay->bytes_to_client();
  j["bytes_from_client"] = relay->bytes_from_client();
  j["bytes_dropped"] = relay->bytes_dropped();
  if (!relay->board_port_path().empty())
    j["board"] = {{"port", relay->board_port_path()}, {"bytes_to_client", relay->board_bytes_to_client()},
                  {"bytes_from_client", relay->board_bytes_from_client()}, {"bytes_dropped", relay->board_bytes_dropped()}};
  j["collisions"] = s.collisions;
  j["firmware_resets"] = ctl.stats().resets;
  j["firmware_halted"] = ctl.stats().halted;
  if (json)
    std::cout << j.dump(2) << "\n";
  else
    std::printf("pty bridge %s: %.1f s simulated in %.1f s wall; %llu bytes to the client, %llu from it, %llu dropped\n",
                relay->port_path().c_str(), s.sim_time_s, s.wall_s, static_cast<unsigned long long>(relay->bytes_to_client()),
                static_cast<unsigned long long>(relay->bytes_from_client()), static_cast<unsigned long long>(relay->bytes_dropped()));
  return ctl.stats().halted ? kExitFailure : kExitOk;
}

}  // namespace

void register_hil(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<HilArgs>();
  auto* cmd = app.add_subcommand("hil", "Run a scenario with the firmware .elf in simavr in the loop (hardware in the loop)");
  cmd->add_option("scenario", a->scenario, "Scenario file, or the name of an embedded one")->required();
  const std::string def = default_firmware();
  cmd->add_option("--firmware", a->firmware,
                  "Firmware .elf" + (def.empty() ? std::string(" (required: this build has no firmware target)")
                                                 : std::string("; default: ") + def));
  add_number(*cmd, "--duration", &a->duration_s, scenario_key_spec("scenario.duration_s"),
             "Simulated time (s); default: the scenario's");
  add_integer(*cmd, "--seed", &a->seed, scenario_key_spec("scenario.seed"), "Seed of the sensor noise; default: the scenario's");
  cmd->add_flag("--json", a->json, "Print the summary as JSON");
  cmd->add_flag("--pty", a->pty,
                "Put the firmware's serial port on a pseudo-terminal (its path is printed) at wall-clock pace, instead of the "
                "scenario's scripted drive: a companion opens it as it opens a real Uno's port (e.g. navigate --port); "
                "runs until --duration (default 86400 s) or Ctrl-C. With [sensor_board] enabled the sensor board's port "
                "is a second pseudo-terminal (mission --board-port)");
  cmd->add_option("--link", a->link,
                  "With --pty: keep a symbolic link at this path to the robot's pty (as udev keeps /dev/ttyACM0), so a "
                  "client reopens the same name after --unplug-at");
  add_number(*cmd, "--unplug-at", &a->unplug_at_s, NumericSpec{0, 86400, false, false, false, "s"},
             "With --pty: pull the robot's cable out at this simulated time: its pty closes (the client's reads fail) and "
             "a new one opens --unplug-for later (use --link for a name that stays)");
  add_number(*cmd, "--unplug-for", &a->unplug_for_s, NumericSpec{0.1, 3600, false, false, false, "s"},
             "With --unplug-at: how long the cable stays out (s); default 2");
  cmd->add_flag("--profile", a->profile,
                "Sample the firmware's program counter (every 97 cycles) and report where its cycles go");
  cmd->callback([a, exit_code] {
    sim::Scenario sc;
    try {
      sc = load_scenario_arg(a->scenario, "georover hil");
    } catch (const sim::ScenarioError& e) {
      std::cerr << "georover hil: " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    hil::HilParams hp;
    hp.firmware = a->firmware.empty() ? default_firmware() : a->firmware;
    if (a->profile) hp.profile_interval_cycles = 97;
    if (hp.firmware.empty()) {
      std::cerr << "georover hil: no firmware given (--firmware PATH) and this build has no firmware target\n";
      *exit_code = kExitBadInput;
      return;
    }
    // The robot's parameters are flashed: the scenario must describe the same robot (one line per
    // difference, naming both values), and the scenario's robot must be one a controller can run.
    std::vector<std::string> errors = sim::controller_param_errors(sc);
    try {
      hil::Avr probe(hp.firmware);  // a bad file fails here, before anything is printed
      if (errors.empty()) errors = hil::flashed_param_mismatches(sc, hil::read_flashed_params(probe), "the firmware " + hp.firmware);
    } catch (const hil::FirmwareError& e) {
      std::cerr << "georover hil: " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    if (!errors.empty()) {
      for (const std::string& e : errors) std::cerr << "georover hil: " << e << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    if (!a->pty && (!a->link.empty() || a->unplug_at_s)) {
      std::cerr << "georover hil: " << (a->link.empty() ? "--unplug-at" : "--link") << ": needs --pty\n";
      *exit_code = kExitBadInput;
      return;
    }
    if (a->pty) {
      *exit_code = run_pty_bridge(sc, hp, a->seed.value_or(sc.seed), a->duration_s.value_or(86400.0), a->json, *a);
      return;
    }
    sim::RunOptions opt;
    opt.duration_s = a->duration_s.value_or(-1);  // -1: the scenario's
    opt.override_seed = true;
    opt.seed = a->seed.value_or(sc.seed);
    const bool tty = isatty(STDERR_FILENO) && !a->json;
    ProgressBar bar(tty ? stderr : nullptr);
    if (tty) opt.progress = [&bar](double t_s, double total_s) { bar.update(t_s, total_s); };
    const StopSignals stop_signals;
    opt.stop_requested = [] { return StopSignals::signal() != 0; };
    hil::HilRunSummary r;
    try {
      r = hil::run_hil(sc, hp, opt);
    } catch (const hil::FirmwareError& e) {
      bar.cancel();
      std::cerr << "georover hil: " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    bar.finish(r.run.sim_time_s);
    const sim::RunSummary& s = r.run;
    nlohmann::json j = sim_summary_json(s);
    const int stopped_by = StopSignals::signal();
    j["interrupted"] = stopped_by == SIGINT ? nlohmann::json("SIGINT") : stopped_by == SIGTERM ? nlohmann::json("SIGTERM") : nlohmann::json(nullptr);
    j["scenario"] = sc.name;
    j["seed"] = opt.seed;
    j["controller"] = "hil";
    j["firmware"] = hp.firmware;
    j["real_time_factor"] = r.real_time_factor;
    j["firmware_cycles_per_loop"] = r.firmware_cycles_per_loop;
    j["firmware_loop_exec_us_max"] = r.loop_exec_us_max;
    if (a->profile) {
      j["firmware_busy_cycles_per_loop"] = r.busy_cycles_per_loop;
      j["firmware_wait_share"] = r.profile.wait_share;
      j["firmware_sleep_share"] = r.profile.sleep_share;
      nlohmann::json fns = nlohmann::json::array();
      for (size_t i = 0; i < r.profile.functions.size() && i < 20; ++i)
        fns.push_back({{"function", r.profile.functions[i].first}, {"share", r.profile.functions[i].second}});
      j["firmware_profile"] = fns;
    }
    j["frame_errors"] = r.frame_errors;
    j["telemetry_frames"] = r.telemetry_frames;
    j["robot_rx_errors"] = r.robot_rx_errors;
    j["watchdog_kicks"] = r.stats.wdr_kicks;
    j["firmware_resets"] = r.stats.resets;
    j["firmware_halted"] = r.stats.halted;
    if (a->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("scenario %s (%s), seed %llu, firmware %s\n", sc.name.c_str(), sc.source.c_str(),
                  static_cast<unsigned long long>(opt.seed), hp.firmware.c_str());
      std::printf("  simulated %.2f s in %.3f s wall (%.2fx real time, %llu steps)\n", s.sim_time_s, s.wall_s,
                  r.real_time_factor, static_cast<unsigned long long>(s.steps));
      std::printf("  firmware        %.0f cycles per main loop (between watchdog kicks); longest loop body %.0f us\n",
                  r.firmware_cycles_per_loop, r.loop_exec_us_max);
      if (a->profile) {
        std::printf("  profile         busy %.0f cycles per loop (%.1f %% of the time outside the wait for the next slot); "
                    "%llu samples\n",
                    r.busy_cycles_per_loop, 100.0 * (1.0 - r.profile.wait_share), static_cast<unsigned long long>(r.profile.samples));
        for (size_t i = 0; i < r.profile.functions.size() && i < 12; ++i)
          std::printf("    %5.1f %%  %s\n", 100.0 * r.profile.functions[i].second, r.profile.functions[i].first.c_str());
      }
      std::printf("  serial          %llu telemetry frames, %llu frame errors at the host, %llu at the robot\n",
                  static_cast<unsigned long long>(r.telemetry_frames), static_cast<unsigned long long>(r.frame_errors),
                  static_cast<unsigned long long>(r.robot_rx_errors));
      std::printf("  final pose      x %.3f m, y %.3f m, yaw %.3f rad; distance %.2f m\n", s.final_x_m, s.final_y_m,
                  s.final_yaw_rad, s.distance_m);
      std::printf("  stability       max tilt %.1f deg, %s\n", s.max_tilt_deg, s.tipped_over ? "TIPPED OVER" : "upright");
      std::printf("  sensors         %llu Geiger pulses, %llu scan points\n", static_cast<unsigned long long>(s.geiger_pulses),
                  static_cast<unsigned long long>(s.scan_points));
      if (r.stats.resets || r.stats.halted)
        std::printf("  WARNING         firmware resets %u%s\n", r.stats.resets, r.stats.halted ? ", halted" : "");
    }
    *exit_code = r.stats.halted ? kExitFailure : (stopped_by ? 128 + stopped_by : kExitOk);  // 130 SIGINT, 143 SIGTERM
  });
}

}  // namespace georover_cli
