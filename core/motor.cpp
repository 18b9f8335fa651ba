#include "core/motor.h"

namespace core {

MotorRates motor_rates(const MotorParams& p, const MotorState& s, real voltage_v, real load_torque_nm) {
  return MotorRates{
      (voltage_v - p.resistance_ohm * s.current_a - p.back_emf_vs_per_rad * s.speed_radps) / p.inductance_h,
      (p.torque_nm_per_a * s.current_a - p.viscous_nms_per_rad * s.speed_radps - load_torque_nm) / p.inertia_kgm2};
}

MotorState motor_step_paper_euler(const MotorParams& p, const MotorState& s, real voltage_v, real dt_s) {
  const MotorRates r = motor_rates(p, s, voltage_v, 0.0f);
  return MotorState{s.current_a + r.di_dt_aps * dt_s, s.speed_radps + r.domega_dt_radps2 * dt_s};
}

MotorState motor_step_rk4(const MotorParams& p, const MotorState& s, real u, real load, real h) {
  const MotorRates k1 = motor_rates(p, s, u, load);
  const MotorRates k2 = motor_rates(p, {s.current_a + 0.5f * h * k1.di_dt_aps, s.speed_radps + 0.5f * h * k1.domega_dt_radps2}, u, load);
  const MotorRates k3 = motor_rates(p, {s.current_a + 0.5f * h * k2.di_dt_aps, s.speed_radps + 0.5f * h * k2.domega_dt_radps2}, u, load);
  const MotorRates k4 = motor_rates(p, {s.current_a + h * k3.di_dt_aps, s.speed_radps + h * k3.domega_dt_radps2}, u, load);
  const real w = h / 6.0f;
  return MotorState{
      s.current_a + w * (k1.di_dt_aps + 2.0f * k2.di_dt_aps + 2.0f * k3.di_dt_aps + k4.di_dt_aps),
      s.speed_radps + w * (k1.domega_dt_radps2 + 2.0f * k2.domega_dt_radps2 + 2.0f * k3.domega_dt_radps2 + k4.domega_dt_radps2)};
}

namespace {

// A 2×2 matrix for the one-off set-up in motor_discretize (`double`: 64-bit on the host, 32-bit on the
// AVR, where it equals real).
struct Mat2 {
  double m[2][2];
};

Mat2 mat_mul(const Mat2& a, const Mat2& b) {
  Mat2 r{};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j];
  return r;
}

// a · scale + diag · I
Mat2 mat_scaled_plus_diag(const Mat2& a, double scale, double diag) {
  Mat2 r{};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) r.m[i][j] = a.m[i][j] * scale + (i == j ? diag : 0.0);
  return r;
}

double abs_d(double x) { return x < 0 ? -x : x; }

}  // namespace

MotorDiscrete motor_discretize(const MotorParams& p, real dt_s) {
  MotorDiscrete d{};
  d.phi[0][0] = 1.0f;
  d.phi[1][1] = 1.0f;
  d.dt_s = dt_s;
  if (!is_finite(dt_s) || !(dt_s > 0)) return d;  // Φ = I, Γ = 0: holds the state

  const Mat2 a{{{-double(p.resistance_ohm) / p.inductance_h, -double(p.back_emf_vs_per_rad) / p.inductance_h},
                {double(p.torque_nm_per_a) / p.inertia_kgm2, -double(p.viscous_nms_per_rad) / p.inertia_kgm2}}};
  // Ψ(h) = ∫₀ʰ e^{Aτ} dτ gives both matrices without a difference of nearly equal numbers:
  // Φ − I = A Ψ and Γ = Ψ Bᵤ with Bᵤ = diag(1/L, −1/J). Scaling and squaring: a Taylor series for
  // Ψ(h/2ⁿ) with ‖A‖ h/2ⁿ ≤ 1/2, then n doublings Ψ(2h) = Ψ(h) (2I + A Ψ(h)). Unlike e^{sh}·cosh(qh),
  // nothing here overflows for a stiff motor or a long step.
  const double row0 = abs_d(a.m[0][0]) + abs_d(a.m[0][1]);
  const double row1 = abs_d(a.m[1][0]) + abs_d(a.m[1][1]);
  const double norm = row0 > row1 ? row0 : row1;  // ‖A‖∞
  double h = dt_s;
  int doublings = 0;
  while (norm * h > 0.5 && doublings < 200) {
    h *= 0.5;
    ++doublings;
  }
  // Σ_{k=0}^{12} (A h)^k / (k+1)!, by Horner; the remainder is below 0.5¹³/14! ≈ 1e-15.
  Mat2 series{{{1.0, 0.0}, {0.0, 1.0}}};
  for (int k = 12; k >= 1; --k) series = mat_scaled_plus_diag(mat_mul(a, series), h / (k + 1), 1.0);
  Mat2 psi = mat_scaled_plus_diag(series, h, 0.0);
  for (int n = 0; n < doublings; ++n) psi = mat_mul(psi, mat_scaled_plus_diag(mat_mul(a, psi), 1.0, 2.0));

  const Mat2 dphi = mat_mul(a, psi);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      d.phi_minus_identity[i][j] = real(dphi.m[i][j]);
      d.phi[i][j] = real(dphi.m[i][j] + (i == j ? 1.0 : 0.0));
    }
    d.gamma[i][0] = real(psi.m[i][0] / p.inductance_h);
    d.gamma[i][1] = real(-psi.m[i][1] / p.inertia_kgm2);
  }
  return d;
}

MotorState motor_step(const MotorDiscrete& d, const MotorState& s, real voltage_v, real load_torque_nm) {
  // Increment form: the change per step is small against the state at a short step, so it is summed
  // separately and added once.
  const real di = d.phi_minus_identity[0][0] * s.current_a + d.phi_minus_identity[0][1] * s.speed_radps +
                  d.gamma[0][0] * voltage_v + d.gamma[0][1] * load_torque_nm;
  const real dw = d.phi_minus_identity[1][0] * s.current_a + d.phi_minus_identity[1][1] * s.speed_radps +
                  d.gamma[1][0] * voltage_v + d.gamma[1][1] * load_torque_nm;
  return MotorState{s.current_a + di, s.speed_radps + dw};
}

real motor_steady_speed_radps(const MotorParams& p, real voltage_v) {
  return p.torque_nm_per_a * voltage_v /
         (p.resistance_ohm * p.viscous_nms_per_rad + p.torque_nm_per_a * p.back_emf_vs_per_rad);
}

real motor_steady_current_a(const MotorParams& p, real voltage_v) {
  return p.viscous_nms_per_rad * motor_steady_speed_radps(p, voltage_v) / p.torque_nm_per_a;
}

real motor_voltage_for_speed_v(const MotorParams& p, real speed_radps) {
  return speed_radps * (p.resistance_ohm * p.viscous_nms_per_rad + p.torque_nm_per_a * p.back_emf_vs_per_rad) /
         p.torque_nm_per_a;
}

}  // namespace core
