// Benchmarks of the cross-check (docs/vehicle-model.md §12): one physics step of the planar model and of the MuJoCo
// model of the same robot, each with the same per-wheel speed loop, in the same steady 10/12 rad/s turn on μ 0.8.
#include <benchmark/benchmark.h>

#include "crosscheck/mujoco_model.h"
#include "sim/run/speed_loop.h"
#include "sim/vehicle/vehicle.h"

namespace {

// One 1 ms planar step with the per-wheel speed loop, no rolling resistance (as in the cross-check).
void BM_CrosscheckPlanarStep(benchmark::State& state) {
  const sim::PlaneGround ground(0.8, 0.0);
  sim::Vehicle v(sim::VehicleParams{}, ground);
  sim::SpeedLoop loop(crosscheck::MujocoOptions::per_wheel_loop());
  const sim::WheelSpeedSetpoints sp = sim::side_setpoints(10.0, 12.0);
  for (int k = 0; k < 5000; ++k) v.step(loop.update(sp, v.state(), 1e-3), 1e-3);  // into the steady turn
  for (auto _ : state) {
    v.step(loop.update(sp, v.state(), 1e-3), 1e-3);
    benchmark::DoNotOptimize(v.state().x_m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CrosscheckPlanarStep);

// One 1 ms MuJoCo step (speed loop, motor torques, mj_step with four sphere contacts, implicit integrator).
void BM_CrosscheckMujocoStep(benchmark::State& state) {
  crosscheck::MujocoRobot robot(sim::VehicleParams{}, crosscheck::MujocoOptions{});
  robot.set_wheel_setpoints({10.0, 10.0, 12.0, 12.0});
  for (int k = 0; k < 5000; ++k) robot.step();
  for (auto _ : state) {
    robot.step();
    benchmark::DoNotOptimize(robot.x_m());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CrosscheckMujocoStep);

}  // namespace
