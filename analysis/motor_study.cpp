#include "analysis/motor_study.h"

#include <algorithm>
#include <cmath>

namespace analysis {

StepMetrics step_metrics(const Trace& tr, double target) {
  StepMetrics m;
  m.target_radps = target;
  const size_t n = tr.t_s.size();
  if (n == 0 || !(target > 0)) return m;
  double t10 = -1, t90 = -1;
  double max_speed = tr.speed_radps[0];
  bool above = tr.speed_radps[0] > target;
  size_t last_outside = 0;
  bool ever_outside = false;
  for (size_t k = 0; k < n; ++k) {
    const double w = tr.speed_radps[k];
    if (t10 < 0 && w >= 0.10 * target) t10 = tr.t_s[k];
    if (t90 < 0 && w >= 0.90 * target) t90 = tr.t_s[k];
    if (m.t95_s < 0 && w >= 0.95 * target) m.t95_s = tr.t_s[k];
    max_speed = std::max(max_speed, w);
    const bool now_above = w > target;
    if (now_above != above) ++m.target_crossings;
    above = now_above;
    if (std::fabs(w - target) > 0.02 * target) {
      last_outside = k;
      ever_outside = true;
    }
    m.peak_current_a = std::max(m.peak_current_a, std::fabs(tr.current_a[k]));
  }
  if (t10 >= 0 && t90 >= 0) m.rise_10_90_s = t90 - t10;
  if (!ever_outside) m.settling_2pct_s = tr.t_s[0];
  else if (last_outside + 1 < n) m.settling_2pct_s = tr.t_s[last_outside + 1];
  m.overshoot_pct = std::max(0.0, (max_speed - target) / target * 100.0);
  m.final_speed_radps = tr.speed_radps[n - 1];
  m.final_error_pct = (target - m.final_speed_radps) / target * 100.0;
  return m;
}

namespace {
void record(Trace& tr, double t, const core::MotorState& s, double u) {
  tr.t_s.push_back(t);
  tr.speed_radps.push_back(s.speed_radps);
  tr.current_a.push_back(s.current_a);
  tr.voltage_v.push_back(u);
}
size_t step_count(double duration_s, double dt_s) { return static_cast<size_t>(std::llround(duration_s / dt_s)); }
}  // namespace

Trace simulate_open_loop(const core::MotorParams& motor, double voltage_v, double dt_s, double duration_s,
                         MotorIntegrator integrator) {
  Trace tr;
  const size_t n = step_count(duration_s, dt_s);
  const core::MotorDiscrete d = core::motor_discretize(motor, static_cast<core::real>(dt_s));
  core::MotorState s{0, 0};
  const auto u = static_cast<core::real>(voltage_v);
  record(tr, 0.0, s, voltage_v);
  for (size_t k = 1; k <= n; ++k) {
    s = integrator == MotorIntegrator::kPaperEuler
            ? core::motor_step_paper_euler(motor, s, u, static_cast<core::real>(dt_s))
            : core::motor_step(d, s, u, 0.0f);
    record(tr, double(k) * dt_s, s, voltage_v);
  }
  return tr;
}

Trace simulate_closed_loop(const ClosedLoopConfig& c) {
  Trace tr;
  const size_t n = step_count(c.duration_s, c.dt_s);
  const auto supply = static_cast<core::real>(c.supply_v);
  core::PidConfig pc{c.gains, -supply, supply, static_cast<core::real>(c.derivative_filter_tau_s)};
  core::Pid pid(pc);
  const core::MotorDiscrete d = core::motor_discretize(c.motor, static_cast<core::real>(c.dt_s));
  core::MotorState s{0, 0};
  const auto target = static_cast<core::real>(c.target_radps);
  const auto dt = static_cast<core::real>(c.dt_s);
  tr.t_s.reserve(n + 1);
  tr.speed_radps.reserve(n + 1);
  tr.current_a.reserve(n + 1);
  tr.voltage_v.reserve(n + 1);
  record(tr, 0.0, s, 0.0);
  for (size_t k = 1; k <= n; ++k) {
    const core::real u = core::saturate_voltage(pid.update(target, s.speed_radps, dt), supply);
    s = core::motor_step(d, s, u, 0.0f);
    record(tr, double(k) * c.dt_s, s, u);
  }
  return tr;
}

namespace {
// Time at which the full-voltage response reaches `level` (rad/s), by exact stepping and a linear
// interpolation inside the crossing step; −1 if not reached within `horizon_s`.
double time_to_reach_s(const core::MotorParams& motor, double voltage_v, double level, double horizon_s) {
  const double dt = 1e-3;  // float Φ loses the slow mode's precision for much smaller steps
  const core::MotorDiscrete d = core::motor_discretize(motor, static_cast<core::real>(dt));
  core::MotorState s{0, 0};
  const size_t n = step_count(horizon_s, dt);
  for (size_t k = 1; k <= n; ++k) {
    const core::MotorState next = core::motor_step(d, s, static_cast<core::real>(voltage_v), 0.0f);
    if (next.speed_radps >= level) {
      const double frac = (level - s.speed_radps) / (double(next.speed_radps) - s.speed_radps);
      return (double(k - 1) + frac) * dt;
    }
    s = next;
  }
  return -1;
}
}  // namespace

double min_t95_at_full_voltage_s(const core::MotorParams& motor, double target_radps, double supply_v) {
  const double level = 0.95 * target_radps;
  if (level >= core::motor_steady_speed_radps(motor, static_cast<core::real>(supply_v))) return -1;
  return time_to_reach_s(motor, supply_v, level, 600.0);
}

double voltage_needed_for_t95_v(const core::MotorParams& motor, double target_radps, double t95_s) {
  // The model is linear: ω(t) at voltage U is U·ω₁(t) with ω₁ the response to 1 V.
  const double dt = 1e-4;
  const core::MotorDiscrete d = core::motor_discretize(motor, static_cast<core::real>(dt));
  core::MotorState s{0, 0};
  const size_t n = step_count(t95_s, dt);
  for (size_t k = 0; k < n; ++k) s = core::motor_step(d, s, 1.0f, 0.0f);
  return s.speed_radps > 0 ? 0.95 * target_radps / s.speed_radps : -1;
}

}  // namespace analysis
