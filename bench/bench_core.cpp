// Benchmarks of the core models' hot paths: motor + PID step, kinematics, pose integration.
#include <benchmark/benchmark.h>

#include "core/kinematics.h"
#include "core/motor.h"
#include "core/pid.h"
#include "core/pose.h"

namespace {

// One 1 kHz wheel-speed loop iteration: PID update, voltage saturation, exact motor step.
void BM_MotorPidStep(benchmark::State& state) {
  const core::MotorParams motor;
  const core::MotorDiscrete d = core::motor_discretize(motor, 1e-3f);
  core::Pid pid(core::paper_pid_config(12.0f));
  core::MotorState s{0, 0};
  for (auto _ : state) {
    const core::real u = core::saturate_voltage(pid.update(12.0f, s.speed_radps, 1e-3f), 12.0f);
    s = core::motor_step(d, s, u, 0.0f);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MotorPidStep);

// The same loop with the paper's forward-Euler motor step.
void BM_MotorPidStepPaperEuler(benchmark::State& state) {
  const core::MotorParams motor;
  core::Pid pid(core::paper_pid_config(12.0f));
  core::MotorState s{0, 0};
  for (auto _ : state) {
    const core::real u = core::saturate_voltage(pid.update(12.0f, s.speed_radps, 1e-3f), 12.0f);
    s = core::motor_step_paper_euler(motor, s, u, 1e-3f);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MotorPidStepPaperEuler);

// Forward then inverse differential-drive kinematics.
void BM_DiffDriveForwardInverse(benchmark::State& state) {
  const core::DriveGeometry g{0.075f, 0.24f};
  core::WheelSpeeds w{10.0f, 12.0f};
  for (auto _ : state) {
    benchmark::DoNotOptimize(w);
    const core::BodyTwist t = core::diff_drive_forward(g, w);
    const core::WheelSpeeds back = core::diff_drive_inverse(g, t.vx_mps, t.omega_radps);
    benchmark::DoNotOptimize(back);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DiffDriveForwardInverse);

// J(θ) built and applied to four wheel speeds.
void BM_FourWheelJacobian(benchmark::State& state) {
  const core::DriveGeometry g{0.075f, 0.24f};
  const core::real w[4] = {10.0f, 10.0f, 12.0f, 12.0f};
  core::real theta = 0.3f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(theta);
    const core::WorldVelocity q = core::apply(core::four_wheel_jacobian(g, theta), w);
    benchmark::DoNotOptimize(q);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FourWheelJacobian);

// Exact (arc) pose integration of one step.
void BM_PoseIntegrateExact(benchmark::State& state) {
  core::Pose2 p{0, 0, 0};
  const core::BodyTwist t{0.825f, 0.0f, 0.625f};
  for (auto _ : state) {
    p = core::integrate_exact(p, t, 1e-3f);
    benchmark::DoNotOptimize(p);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseIntegrateExact);

}  // namespace
