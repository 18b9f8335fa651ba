// Benchmark of whole `georover mission` runs in process: the mission companion (navigation, frontiers, hazard
// survey, executive, sensor board) with the in-process controller and the simulator, from the start to DONE.
// Counters: simulated seconds, and the wall time that rate gives for a 30-minute simulated mission.
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "apps/georover/cmd_mission.h"
#include "mission/mission_companion.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace {

void run_mission(benchmark::State& state, const char* name) {
  const sim::Scenario sc = sim::load_scenario(name);
  const mission::MissionParams p = georover_cli::mission_params_for(sc);
  double sim_s = 0, wall_s = 0;
  for (auto _ : state) {
    mission::MissionCompanion comp(p, sim::robot_config(sc));
    sim::CoreLoopController ctl(sim::core_loop_params(sc));
    sim::Simulation simulation(sc, sc.seed, &ctl, &comp);
    sim::RunOptions o;
    o.duration_s = 3600.0;
    o.stop_requested = [&] { return comp.finished(); };
    const auto t0 = std::chrono::steady_clock::now();
    const sim::RunSummary s = simulation.run(o, nullptr);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim_s += s.sim_time_s;
  }
  state.counters["sim_s"] = sim_s / double(state.iterations());
  state.counters["wall_per_30min_s"] = wall_s / sim_s * 1800.0;
}

void BM_MissionRubbleRoom(benchmark::State& state) { run_mission(state, "rubble_room"); }
BENCHMARK(BM_MissionRubbleRoom)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_MissionGalleryLoop(benchmark::State& state) { run_mission(state, "gallery_loop"); }
BENCHMARK(BM_MissionGalleryLoop)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_MissionMineMission(benchmark::State& state) { run_mission(state, "mine_mission"); }
BENCHMARK(BM_MissionMineMission)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_MissionHillside(benchmark::State& state) { run_mission(state, "hillside"); }
BENCHMARK(BM_MissionHillside)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
