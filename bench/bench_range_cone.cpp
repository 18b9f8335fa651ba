// Benchmarks of the range sensor's world query (sim/sensors/range_cone.h): one measurement's cast in
// mine_gallery (walls, pillar, rock, a heightmap floor), the default 64-ray cone against the thin ray
// (fov 0: one ray, the model before the cone), from a pose in the gallery, the beam sweeping.
#include <benchmark/benchmark.h>

#include "sim/sensors/range_cone.h"
#include "sim/scenario/scenario.h"

namespace {

void cone_in_gallery(benchmark::State& state, double fov_rad, int rays) {
  const sim::Scenario s = sim::load_scenario("mine_gallery");
  sim::Vl53l0xParams p = s.sensors.scanner.ranger;
  p.fov_rad = fov_rad;
  p.cone_rays = rays;
  sim::RangeCone cone(p, s.obstacles.get(), s.ground.get());
  const sim::RangerMount m = s.sensors.range_mount;
  const Eigen::Vector3d origin(5.0, 0.2, 0.15 + m.height_m);  // near the pillar, on the 3 % floor
  int k = 0;
  for (auto _ : state) {
    const double yaw = -3.14159 + 0.0314159 * (k++ % 200);  // the 200 steps of a revolution
    const sim::ConeReturn r = cone.cast(origin, sim::RangeCone::sensor_frame(Eigen::Matrix3d::Identity(), yaw, m), 3.0);
    benchmark::DoNotOptimize(r.distance_m);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_RangeThinRay(benchmark::State& state) { cone_in_gallery(state, 0.0, 1); }
BENCHMARK(BM_RangeThinRay);

void BM_RangeCone(benchmark::State& state) { cone_in_gallery(state, 0.4363, static_cast<int>(state.range(0))); }
BENCHMARK(BM_RangeCone)->Arg(64)->Arg(256);

}  // namespace
