// Benchmarks of whole scenario runs: the full pipeline (drive → speed loop → vehicle → contacts → every
// sensor) without and with log records delivered to an observer.
#include <benchmark/benchmark.h>

#include "sim/run/runner.h"

namespace {

struct CountingObserver final : sim::SimObserver {
  size_t rows = 0;
  void on_sample(const sim::SimSample&) override { ++rows; }
  void on_scan(const sim::ScanRecord&) override { ++rows; }
};

// 10 s of the mine gallery (walls, pillars, plume, radiation, every sensor) at 1 kHz.
void BM_ScenarioMineGallery10s(benchmark::State& state) {
  const sim::Scenario s = sim::load_scenario("mine_gallery");
  sim::RunOptions o;
  o.duration_s = 10.0;
  CountingObserver obs;
  for (auto _ : state) benchmark::DoNotOptimize(sim::run_scenario(s, o, &obs));
  state.SetItemsProcessed(state.iterations() * 10000);  // physics steps
}
BENCHMARK(BM_ScenarioMineGallery10s)->Unit(benchmark::kMillisecond);

// 10 s of the flat circle (plane ground, no obstacles, no sources).
void BM_ScenarioFlatCircle10s(benchmark::State& state) {
  const sim::Scenario s = sim::load_scenario("flat_circle");
  sim::RunOptions o;
  o.duration_s = 10.0;
  for (auto _ : state) benchmark::DoNotOptimize(sim::run_scenario(s, o, nullptr));
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_ScenarioFlatCircle10s)->Unit(benchmark::kMillisecond);

}  // namespace
