// georover sim — run a scenario's scripted drive in the simulator; CSV + SQLite logs and a summary.
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "apps/georover/stop_signals.h"
#include "apps/georover/options.h"
#include "apps/georover/progress.h"
#include "apps/georover/scenario_arg.h"
#include "apps/georover/sim_log.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"
#include "telemetry/csv_writer.h"
#include "telemetry/sqlite_log.h"

namespace georover_cli {
namespace {

struct SimArgs {
  std::string scenario;
  std::optional<double> duration_s;  // empty: the scenario's
  std::optional<uint64_t> seed;       // empty: the scenario's
  std::string out_dir;
  bool json = false;
  bool no_log = false;
  std::string controller;  // "" = the scenario's [controller] type
  std::optional<double> log_rate_hz;  // unset: the scenario's scenario.log_rate_hz
};

// Bytes one log row takes on disk, CSV + SQLite together (B). How they were measured: run
// `georover sim NAME --duration 300 --out DIR`, then per table (CSV file size + SQLite's
// `SELECT SUM(pgsize) FROM dbstat WHERE name = 'samples'`) / rows. A sample row's size depends on its
// digits: the shipped scenarios span 690 … 1,045 B with the driver columns (figures in docs/telemetry.md,
// "Log size"); tests/apps/test_interrupt.cpp checks the estimate to ±30 %.
constexpr double kSampleRowBytes = 880.0;
constexpr double kScanRowBytes = 100.0;

// What a run of duration_s will write: samples at the log rate, one scan row per scanner loop.
double estimated_log_bytes(const sim::Scenario& sc, double duration_s) {
  const auto& q = sc.sensors.scanner;
  const double loop_s = 2.0 * q.stepper.step_half_period_s + q.ranger.timing_budget_s + q.loop_overhead_s;
  const double scans_per_s = sc.sensors.scanner_enabled && loop_s > 0 ? 1.0 / loop_s : 0.0;
  return duration_s * (sc.log_rate_hz * kSampleRowBytes + scans_per_s * kScanRowBytes);
}

std::string human_bytes(double b) {
  char buf[32];
  const char* unit[] = {"B", "kB", "MB", "GB", "TB"};
  int k = 0;
  while (b >= 1000.0 && k < 4) b /= 1000.0, ++k;
  std::snprintf(buf, sizeof buf, k == 0 ? "%.0f %s" : "%.3g %s", b, unit[k]);
  return buf;
}

}  // namespace

nlohmann::json sim_summary_json(const sim::RunSummary& s) {
  nlohmann::json j;
  j["sim_time_s"] = s.sim_time_s;
  j["wall_s"] = s.wall_s;
  j["real_time_factor"] = s.wall_s > 0 ? s.sim_time_s / s.wall_s : 0.0;
  j["steps"] = s.steps;
  j["final_pose"] = {{"x_m", s.final_x_m}, {"y_m", s.final_y_m}, {"yaw_rad", s.final_yaw_rad}};
  j["distance_m"] = s.distance_m;
  const auto finite_or_null = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  j["turn"] = {{"radius_m", finite_or_null(s.turn_radius_m)},
               {"fit_rms_m", finite_or_null(s.turn_fit_rms_m)},
               {"yaw_rate_radps", finite_or_null(s.turn_yaw_rate_radps)}};
  j["max_tilt_deg"] = s.max_tilt_deg;
  j["min_stability_margin_nm"] = s.min_stability_margin_nm;
  j["tipped_over"] = s.tipped_over;
  j["tip_over_time_s"] = s.tipped_over ? nlohmann::json(s.tip_over_time_s) : nlohmann::json(nullptr);
  j["collisions"] = s.collisions;
  j["max_methane_ppm"] = s.max_methane_ppm;
  j["max_co_ppm"] = s.max_co_ppm;
  j["max_h2s_ppm"] = s.max_h2s_ppm;
  j["min_oxygen_vol_pct"] = s.min_oxygen_vol_pct;
  j["max_dose_rate_usv_h"] = s.max_dose_rate_usv_h;
  j["max_temperature_c"] = s.max_temperature_c;
  j["geiger_pulses"] = s.geiger_pulses;
  j["scan_points"] = s.scan_points;
  j["seismic_triggers"] = s.seismic_triggers;
  j["sensor_board"] = {{"telemetry", s.board_telemetry},
                       {"probe_results", s.board_probe_results},
                       {"acks", s.board_acks},
                       {"frame_errors", s.board_frame_errors},
                       {"seq_gaps", s.board_seq_gaps},
                       {"seismic_triggers", s.board_seismic_triggers}};
  j["final_soc"] = s.final_soc;
  j["energy_wh"] = s.energy_wh;
  j["driver"] = {{"peak_current_left_a", s.driver_peak_current_a[0]},
                 {"peak_current_right_a", s.driver_peak_current_a[1]},
                 {"peak_junction_c", s.driver_peak_junction_c},
                 {"thermal_shutdowns", s.driver_thermal_shutdowns},
                 {"shutdown_s", s.driver_shutdown_s},
                 {"current_limit_s", s.driver_current_limit_s}};
  return j;
}

void register_sim(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<SimArgs>();
  auto* cmd = app.add_subcommand("sim", "Run a scenario's scripted drive in the vehicle simulator");
  cmd->add_option("scenario", a->scenario, "Scenario file, or the name of an embedded one (flat_circle, mine_gallery, mountain_slope)")
      ->required();
  add_number(*cmd, "--duration", &a->duration_s, scenario_key_spec("scenario.duration_s"),
             "Simulated time (s); default: the scenario's");
  add_integer(*cmd, "--seed", &a->seed, scenario_key_spec("scenario.seed"), "Seed of the sensor noise; default: the scenario's");
  cmd->add_option("--out", a->out_dir, "Log folder (default out/sim/<scenario name>)");
  cmd->add_flag("--no-log", a->no_log, "Write no log files");
  cmd->add_flag("--json", a->json, "Print the summary as JSON");
  cmd->add_option("--controller", a->controller,
                  "What drives the wheels: speed_loop (the host PID follows [[drive]]) or core (core::Controller in "
                  "process, commanded over the serial protocol); default: the scenario's controller.type")
      ->check(CLI::IsMember({"speed_loop", "core"}));
  add_number(*cmd, "--log-rate", &a->log_rate_hz, scenario_key_spec("scenario.log_rate_hz"),
             "Log rate (Hz); default: the scenario's scenario.log_rate_hz");
  cmd->callback([a, exit_code] {
    sim::Scenario sc;
    try {
      sc = load_scenario_arg(a->scenario, "georover sim");
    } catch (const sim::ScenarioError& e) {
      std::cerr << "georover sim: " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    if (a->log_rate_hz) {
      // The same rule as the scenario key's (a log row needs at least one physics step).
      if (*a->log_rate_hz * sc.step_s > 1.0 + 1e-9) {
        std::cerr << "georover sim: --log-rate: " << *a->log_rate_hz << " Hz is more than one row per physics step (1/step_s = "
                  << 1.0 / sc.step_s << " Hz)\n";
        *exit_code = kExitBadInput;
        return;
      }
      sc.log_rate_hz = *a->log_rate_hz;
    }
    if (a->controller == "core") sc.controller.loop = sim::ControllerLoop::kCore;
    if (a->controller == "speed_loop") sc.controller.loop = sim::ControllerLoop::kSpeedLoop;
    const uint64_t seed = a->seed.value_or(sc.seed);
    if (sc.controller.loop == sim::ControllerLoop::kCore) {
      // The in-process controller gets the scenario's robot; one it cannot be given is bad input.
      const std::vector<std::string> errors = sim::controller_param_errors(sc);
      if (!errors.empty()) {
        for (const std::string& e : errors) std::cerr << "georover sim: " << e << "\n";
        *exit_code = kExitBadInput;
        return;
      }
    }
    sim::RunOptions opt;
    opt.duration_s = a->duration_s.value_or(-1);  // -1: the scenario's
    opt.override_seed = true;
    opt.seed = seed;
    const bool tty = isatty(STDERR_FILENO) && !a->json;
    ProgressBar bar(tty ? stderr : nullptr);
    if (tty) opt.progress = [&bar](double t_s, double total_s) { bar.update(t_s, total_s); };
    std::unique_ptr<LogObserver> log;
    const std::string dir = a->out_dir.empty() ? "out/sim/" + sc.name : a->out_dir;
    const double duration_s = a->duration_s.value_or(sc.duration_s);
    const double log_bytes = estimated_log_bytes(sc, duration_s);
    if (!a->no_log) {
      log = std::make_unique<LogObserver>(dir, sc, seed);
      std::fprintf(stderr, "georover sim: logging %g Hz for %g s: about %s into %s\n", sc.log_rate_hz, duration_s,
                   human_bytes(log_bytes).c_str(), dir.c_str());
    }
    const StopSignals stop_signals;
    opt.stop_requested = [] { return StopSignals::signal() != 0; };
    const sim::RunSummary s = sim::run_scenario(sc, opt, log.get());
    bar.finish(s.sim_time_s);
    const int stopped_by = StopSignals::signal();
    nlohmann::json j = sim_summary_json(s);
    j["interrupted"] = stopped_by == SIGINT ? nlohmann::json("SIGINT") : stopped_by == SIGTERM ? nlohmann::json("SIGTERM") : nlohmann::json(nullptr);
    if (log) j["estimated_log_bytes"] = log_bytes;
    j["scenario"] = sc.name;
    j["controller"] = sc.controller.loop == sim::ControllerLoop::kCore ? "core" : "speed_loop";
    j["seed"] = seed;
    if (log) {
      log->finish(j.dump());
      j["files"] = log->files();
    }
    if (a->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("scenario %s (%s), seed %llu\n", sc.name.c_str(), sc.source.c_str(), static_cast<unsigned long long>(seed));
      std::printf("  simulated %.2f s in %.3f s wall (%.0fx real time, %llu steps)\n", s.sim_time_s, s.wall_s,
                  s.wall_s > 0 ? s.sim_time_s / s.wall_s : 0.0, static_cast<unsigned long long>(s.steps));
      std::printf("  final pose      x %.3f m, y %.3f m, yaw %.3f rad; distance %.2f m\n", s.final_x_m, s.final_y_m,
                  s.final_yaw_rad, s.distance_m);
      std::printf("  stability       max tilt %.1f deg, min margin %.2f N·m, %s\n", s.max_tilt_deg,
                  s.min_stability_margin_nm, s.tipped_over ? "TIPPED OVER" : "upright");
      std::printf("  collisions      %d\n", s.collisions);
      std::printf("  environment     CH4 max %.1f ppm, CO max %.1f ppm, O2 min %.2f %%, dose max %.2f uSv/h, T max %.1f C\n",
                  s.max_methane_ppm, s.max_co_ppm, s.min_oxygen_vol_pct, s.max_dose_rate_usv_h, s.max_temperature_c);
      std::printf("  sensors         %llu Geiger pulses, %llu scan points, %llu seismic triggers\n",
                  static_cast<unsigned long long>(s.geiger_pulses), static_cast<unsigned long long>(s.scan_points),
                  static_cast<unsigned long long>(s.seismic_triggers));
      std::printf("  battery         SoC %.3f, %.2f Wh used\n", s.final_soc, s.energy_wh);
      if (log) std::printf("  logs            %s/{samples.csv,scan.csv,events.csv,log.sqlite}\n", dir.c_str());
      if (stopped_by)
        std::printf("  interrupted     by %s at %.2f s of %.2f s; logs closed\n", stopped_by == SIGINT ? "SIGINT" : "SIGTERM",
                    s.sim_time_s, duration_s);
    }
    std::fflush(stdout);
    // As a shell reports a process killed by the signal: 128 + its number (130 SIGINT, 143 SIGTERM).
    *exit_code = stopped_by ? 128 + stopped_by : kExitOk;
  });
}

}  // namespace georover_cli
