// Benchmarks of the host simulator's vehicle dynamics: one full physics step (ground queries and plane
// fit, loads and force-angle margin, battery, four motors, contact forces, the implicit 3×3 solve, pose),
// alone and with the host speed loop, on a PlaneGround.
#include <benchmark/benchmark.h>

#include "sim/run/speed_loop.h"
#include "sim/vehicle/stability.h"
#include "sim/vehicle/vehicle.h"

namespace {

// One 1 kHz vehicle step in a steady skid turn (all contacts slipping), fixed voltages.
void BM_VehicleStep(benchmark::State& state) {
  const sim::PlaneGround ground(0.8, 0.02, 0.05, -0.02);
  sim::Vehicle v(sim::VehicleParams{}, ground);
  sim::VehicleInput in;
  in.voltage_v = {6.0, 6.0, 9.0, 9.0};
  for (int k = 0; k < 2000; ++k) v.step(in);  // into the steady turn
  for (auto _ : state) {
    v.step(in, 1e-3);
    benchmark::DoNotOptimize(v.state().x_m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VehicleStep);

// The same step with the per-side wheel-speed loop computing the voltages (a scripted drive).
void BM_VehicleStepWithSpeedLoop(benchmark::State& state) {
  const sim::PlaneGround ground(0.8, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, ground);
  sim::SpeedLoop loop;
  const sim::WheelSpeedSetpoints sp = sim::side_setpoints(10.0, 12.0);
  for (int k = 0; k < 2000; ++k) v.step(loop.update(sp, v.state(), 1e-3));
  for (auto _ : state) {
    v.step(loop.update(sp, v.state(), 1e-3), 1e-3);
    benchmark::DoNotOptimize(v.state().x_m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VehicleStepWithSpeedLoop);

// The force-angle margin alone (four atan2 calls on precomputed edges).
void BM_ForceAngleMargin(benchmark::State& state) {
  const sim::RectForceAngle fa(sim::SupportGeometry{0.10, 0.12, 0.0, 0.0, 0.12});
  Eigen::Vector3d f(3.0, -20.0, -140.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f);
    const sim::ForceAngleMargin m = fa.evaluate(f);
    benchmark::DoNotOptimize(m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ForceAngleMargin);

}  // namespace
