// georover crosscheck — the planar vehicle model against MuJoCo on the scenario's robot (docs/vehicle-model.md §12).
#ifdef GEOROVER_HAVE_MUJOCO
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "apps/georover/commands.h"
#include "apps/georover/options.h"
#include "apps/georover/scenario_arg.h"
#include "crosscheck/crosscheck.h"
#include "sim/scenario/scenario.h"

namespace georover_cli {
namespace {

struct CrosscheckArgs {
  std::string scenario;
  bool json = false;
  bool quick = false;
  bool no_convergence = false;
  std::string out_md;
  std::optional<double> mujoco_dt_s, mujoco_solref_s, planar_dt_s, epsilon_mps, settle_s, measure_s;
};

// A number for JSON: null when not finite (NaN analytic values, infinite radii).
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

void register_crosscheck(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<CrosscheckArgs>();
  auto* cmd = app.add_subcommand(
      "crosscheck", "Compare the planar vehicle model with a MuJoCo model of the scenario's robot (turns, braking, "
                    "slide and tip-over angles, steps/s)");
  cmd->add_option("scenario", a->scenario, "Scenario file, or the name of an embedded one (its robot and ground mu)")
      ->required();
  cmd->add_flag("--json", a->json, "Print the rows as JSON: {experiment, planar, mujoco, analytic, unit, diff, goal, pass}");
  cmd->add_flag("--quick", a->quick, "A small size for CI (two low-speed turns, coarse bisections, no convergence studies)");
  cmd->add_flag("--no-convergence", a->no_convergence, "Skip the dt / epsilon / noslip / solref / spring convergence studies");
  cmd->add_option("--out", a->out_md, "Also write the markdown table to this file");
  add_number(*cmd, "--mujoco-dt", &a->mujoco_dt_s, {1e-5, 0.005, false, false, false, "s"}, "MuJoCo step (s); default 0.001");
  add_number(*cmd, "--mujoco-solref", &a->mujoco_solref_s, {0.002, 1.0, false, false, false, "s"},
             "MuJoCo contact solref time constant (s), at least 2 MuJoCo steps; default 0.02");
  add_number(*cmd, "--planar-dt", &a->planar_dt_s, {1e-5, 0.01, false, false, false, "s"}, "Planar step (s); default 0.001");
  add_number(*cmd, "--epsilon", &a->epsilon_mps, {1e-6, 1.0, false, false, false, "m/s"},
             "Planar friction regularisation velocity (m/s); default 1e-5, chosen by convergence (docs/vehicle-model.md §12), not the scenario's friction.regularisation_mps");
  add_number(*cmd, "--settle", &a->settle_s, {0.5, 1000.0, false, false, false, "s"}, "Turns: settling time (s); default 12 (--quick 10)");
  add_number(*cmd, "--measure", &a->measure_s, {0.5, 1000.0, false, false, false, "s"}, "Turns: measurement window (s); default 15 (--quick 4)");
  cmd->callback([a, exit_code] {
    sim::Scenario sc;
    try {
      sc = load_scenario_arg(a->scenario, "georover crosscheck");
    } catch (const sim::ScenarioError& e) {
      std::cerr << "georover crosscheck: " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    crosscheck::CrosscheckConfig c;
    c.quick = a->quick;
    if (a->quick) {
      c.settle_s = 10.0;
      c.measure_s = 4.0;
      c.bisection_steps = 8;
      c.convergence = false;
    }
    if (a->no_convergence) c.convergence = false;
    if (a->mujoco_dt_s) c.mujoco_dt_s = *a->mujoco_dt_s;
    if (a->mujoco_solref_s) c.mujoco_solref_s = *a->mujoco_solref_s;
    if (a->planar_dt_s) c.planar_dt_s = *a->planar_dt_s;
    if (a->epsilon_mps) c.planar_eps_mps = *a->epsilon_mps;
    if (a->settle_s) c.settle_s = *a->settle_s;
    if (a->measure_s) c.measure_s = *a->measure_s;
    c.speed_loop = sc.speed_loop;  // the scenario's gains; run_crosscheck makes it per wheel
    // The ground's μ under the start pose (a heightmap's friction map may vary; the cross-check is on a plane).
    const double mu = sc.ground->at(sc.start_x_m, sc.start_y_m).friction_coeff;
    crosscheck::CrosscheckReport rep;
    try {
      rep = crosscheck::run_crosscheck(sc.vehicle, mu, c, sc.name);
    } catch (const std::invalid_argument& e) {
      std::cerr << "georover crosscheck: " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    } catch (const std::runtime_error& e) {
      std::cerr << "georover crosscheck: " << e.what() << "\n";
      *exit_code = kExitFailure;
      return;
    }
    const std::string md = crosscheck::to_markdown(rep);
    if (!a->out_md.empty()) {
      std::ofstream f(a->out_md);
      f << md;
      if (!f) {
        std::cerr << "georover crosscheck: cannot write " << a->out_md << "\n";
        *exit_code = kExitFailure;
        return;
      }
    }
    bool all_pass = true;
    for (const auto& r : rep.rows) all_pass = all_pass && r.pass;
    if (a->json) {
      nlohmann::json j;
      j["scenario"] = rep.scenario;
      j["friction_coeff"] = rep.friction_coeff;
      j["planar_eps_mps"] = rep.planar_eps_mps;
      j["planar_dt_s"] = rep.planar_dt_s;
      j["mujoco_dt_s"] = rep.mujoco_dt_s;
      j["mujoco_solref_s"] = rep.mujoco_solref_s;
      j["quick"] = rep.quick;
      j["wall_s"] = rep.wall_s;
      j["all_pass"] = all_pass;
      j["rows"] = nlohmann::json::array();
      for (const auto& r : rep.rows)
        j["rows"].push_back({{"experiment", r.experiment}, {"planar", num(r.planar)}, {"mujoco", num(r.mujoco)},
                             {"analytic", num(r.analytic)}, {"unit", r.unit}, {"diff", num(r.diff)},
                             {"diff_unit", r.diff_unit}, {"goal", num(r.goal)}, {"pass", r.pass}, {"note", r.note}});
      j["convergence"] = nlohmann::json::array();
      for (const auto& p : rep.convergence)
        j["convergence"].push_back({{"study", p.study}, {"parameter", p.parameter}, {"parameter_unit", p.parameter_unit},
                                    {"quantity", p.quantity}, {"value", num(p.value)}});
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << md;
    }
    // The table is the result; a missed goal is reported in it (pass column), not as a failed run.
    *exit_code = kExitOk;
  });
}

}  // namespace georover_cli
#endif  // GEOROVER_HAVE_MUJOCO
