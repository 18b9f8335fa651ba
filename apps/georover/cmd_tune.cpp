// georover tune motor — PID gains found by simulating the motor's speed step.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "analysis/tune.h"
#include "apps/georover/commands.h"

namespace georover_cli {
namespace {
struct TuneArgs {
  double target_radps = 12.0;
  double supply_v = 12.0;
  double max_overshoot_pct = 2.0;
  double dt_s = 1e-3;
  double duration_s = 10.0;
  int evaluations = 3000;
  bool json = false;
};
}  // namespace

void register_tune(CLI::App& app, int* exit_code) {
  auto* tune = app.add_subcommand("tune", "Search controller gains by simulation");
  tune->require_subcommand(1);
  auto a = std::make_shared<TuneArgs>();
  auto* motor = tune->add_subcommand("motor", "Tune the wheel-speed PID of the section 5.1 motor for the fastest step");
  motor->add_option("--target", a->target_radps, "Step target (rad/s)")->check(CLI::Range(0.01, 1000.0));
  motor->add_option("--supply", a->supply_v, "Supply voltage: the PID output limit (V)")->check(CLI::Range(0.1, 1000.0));
  motor->add_option("--max-overshoot", a->max_overshoot_pct, "Largest allowed overshoot (%)")->check(CLI::Range(0.0, 100.0));
  motor->add_option("--dt", a->dt_s, "Controller period (s)")->check(CLI::Range(1e-5, 0.1));
  motor->add_option("--duration", a->duration_s, "Simulated time per candidate (s)")->check(CLI::Range(0.5, 120.0));
  motor->add_option("--evaluations", a->evaluations, "Simulation budget")->check(CLI::Range(10, 100000));
  motor->add_flag("--json", a->json, "Print JSON");
  motor->callback([a, exit_code] {
    analysis::TuneConfig c;
    c.loop.target_radps = a->target_radps;
    c.loop.supply_v = a->supply_v;
    c.loop.dt_s = a->dt_s;
    c.loop.duration_s = a->duration_s;
    c.max_overshoot_pct = a->max_overshoot_pct;
    c.max_evaluations = a->evaluations;
    const analysis::TuneResult r = analysis::tune_motor_pid(c);
    const auto& m = r.metrics;
    if (a->json) {
      nlohmann::json j;
      j["kp"] = r.gains.kp;
      j["ki"] = r.gains.ki;
      j["kd"] = r.gains.kd;
      j["t95_s"] = m.t95_s >= 0 ? nlohmann::json(m.t95_s) : nlohmann::json(nullptr);
      j["overshoot_pct"] = m.overshoot_pct;
      j["steady_state_error_pct"] = m.final_error_pct;
      j["settling_2pct_s"] = m.settling_2pct_s >= 0 ? nlohmann::json(m.settling_2pct_s) : nlohmann::json(nullptr);
      j["lower_bound_t95_s"] = r.lower_bound_t95_s >= 0 ? nlohmann::json(r.lower_bound_t95_s) : nlohmann::json(nullptr);
      j["paper_gains_t95_s"] = r.start_metrics.t95_s >= 0 ? nlohmann::json(r.start_metrics.t95_s) : nlohmann::json(nullptr);
      j["feasible"] = r.feasible;
      j["evaluations"] = r.evaluations;
      std::cout << j.dump(2) << "\n";
    } else {
      std::printf("motor: section 5.1, step to %.4g rad/s, supply %.4g V, PID every %.4g ms\n", a->target_radps,
                  a->supply_v, a->dt_s * 1e3);
      std::printf("gains              Kp %.5g  Ki %.5g  Kd %.5g%s\n", double(r.gains.kp), double(r.gains.ki),
                  double(r.gains.kd), r.feasible ? "" : "  (no candidate met the limits)");
      std::printf("t95                %.4g s   (paper gains: %.4g s; full-voltage lower bound: %.4g s)\n", m.t95_s,
                  r.start_metrics.t95_s, r.lower_bound_t95_s);
      std::printf("overshoot          %.3g %% (limit %.3g %%)\n", m.overshoot_pct, a->max_overshoot_pct);
      std::printf("steady-state error %.3g %% after %.3g s\n", m.final_error_pct, a->duration_s);
      std::printf("evaluations        %d simulations\n", r.evaluations);
    }
    *exit_code = r.feasible ? kExitOk : kExitFailure;
  });
}

}  // namespace georover_cli
