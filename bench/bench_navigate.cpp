// Benchmark of a whole `georover navigate` run: the navigation companion (map, scan matching, costmap,
// planner, follower, safety) driving the in-process controller in the simulator, per simulated minute.
#include <benchmark/benchmark.h>

#include "apps/georover/cmd_navigate.h"
#include "nav/navigate.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace {

// The first simulated minute of `navigate mine_gallery --goal 16,2.6 --goal 27,0` (the initial scan, then
// driving up the drift): wall time per simulated minute.
void BM_NavigateMineGalleryMinute(benchmark::State& state) {
  const sim::Scenario sc = sim::load_scenario("mine_gallery");
  const std::vector<nav::NavGoal> goals{{16.0, 2.6, NAN}, {27.0, 0.0, NAN}};
  const nav::NavigateParams p = georover_cli::navigate_params_for(sc, goals);
  for (auto _ : state) {
    nav::NavigateCompanion comp(p, sim::robot_config(sc), goals);
    sim::CoreLoopController ctl(sim::core_loop_params(sc));
    sim::Simulation simulation(sc, sc.seed, &ctl, &comp);
    sim::RunOptions o;
    o.duration_s = 60.0;
    benchmark::DoNotOptimize(simulation.run(o, nullptr));
  }
}
BENCHMARK(BM_NavigateMineGalleryMinute)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
