// Benchmarks of the host analyses: a 10 s closed-loop motor step, the gain search, the whole reproduction.
#include <benchmark/benchmark.h>

#include "analysis/reproduce.h"
#include "analysis/tune.h"

namespace {

// One 10 s closed-loop speed step at 1 kHz (10,000 PID + motor steps, traces recorded).
void BM_ClosedLoopStep10s(benchmark::State& state) {
  const analysis::ClosedLoopConfig c;
  for (auto _ : state) benchmark::DoNotOptimize(analysis::simulate_closed_loop(c));
  state.SetItemsProcessed(state.iterations() * 10000);
}
BENCHMARK(BM_ClosedLoopStep10s)->Unit(benchmark::kMillisecond);

// `georover tune motor` with its defaults.
void BM_TuneMotor(benchmark::State& state) {
  const analysis::TuneConfig c;
  for (auto _ : state) benchmark::DoNotOptimize(analysis::tune_motor_pid(c));
}
BENCHMARK(BM_TuneMotor)->Unit(benchmark::kMillisecond);

// `georover reproduce` without writing files.
void BM_Reproduce(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(analysis::reproduce({}));
}
BENCHMARK(BM_Reproduce)->Unit(benchmark::kMillisecond);

}  // namespace
