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

MotorDiscrete motor_discretize(const MotorParams& p, real dt_s) {
  // Set-up runs once, so it uses `double` (64-bit on the host, 32-bit on the AVR, where it equals real).
  const double a11 = -double(p.resistance_ohm) / p.inductance_h;
  const double a12 = -double(p.back_emf_vs_per_rad) / p.inductance_h;
  const double a21 = double(p.torque_nm_per_a) / p.inertia_kgm2;
  const double a22 = -double(p.viscous_nms_per_rad) / p.inertia_kgm2;
  const double h = dt_s;
  // e^{Ah} for a 2×2 matrix: e^{sh} [c I + S (A − sI)], s = tr/2, q² = s² − det.
  const double s = 0.5 * (a11 + a22);
  const double det = a11 * a22 - a12 * a21;
  const double q2 = s * s - det;
  double c, sh_over_q;
  if (q2 > 1e-12) {
    const double q = sqrt(q2);
    c = cosh(q * h);
    sh_over_q = sinh(q * h) / q;
  } else if (q2 < -1e-12) {
    const double q = sqrt(-q2);
    c = cos(q * h);
    sh_over_q = sin(q * h) / q;
  } else {
    c = 1.0;
    sh_over_q = h;
  }
  const double e = exp(s * h);
  const double f11 = e * (c + sh_over_q * (a11 - s));
  const double f12 = e * sh_over_q * a12;
  const double f21 = e * sh_over_q * a21;
  const double f22 = e * (c + sh_over_q * (a22 - s));
  // Γ = A⁻¹ (Φ − I) Bᵤ with Bᵤ = diag(1/L, −1/J).
  const double g11 = f11 - 1.0, g22 = f22 - 1.0;
  const double m11 = (a22 * g11 - a12 * f21) / det;
  const double m12 = (a22 * f12 - a12 * g22) / det;
  const double m21 = (-a21 * g11 + a11 * f21) / det;
  const double m22 = (-a21 * f12 + a11 * g22) / det;
  MotorDiscrete d{};
  d.phi[0][0] = real(f11);
  d.phi[0][1] = real(f12);
  d.phi[1][0] = real(f21);
  d.phi[1][1] = real(f22);
  d.gamma[0][0] = real(m11 / p.inductance_h);
  d.gamma[1][0] = real(m21 / p.inductance_h);
  d.gamma[0][1] = real(-m12 / p.inertia_kgm2);
  d.gamma[1][1] = real(-m22 / p.inertia_kgm2);
  d.dt_s = dt_s;
  return d;
}

MotorState motor_step(const MotorDiscrete& d, const MotorState& s, real voltage_v, real load_torque_nm) {
  return MotorState{
      d.phi[0][0] * s.current_a + d.phi[0][1] * s.speed_radps + d.gamma[0][0] * voltage_v + d.gamma[0][1] * load_torque_nm,
      d.phi[1][0] * s.current_a + d.phi[1][1] * s.speed_radps + d.gamma[1][0] * voltage_v + d.gamma[1][1] * load_torque_nm};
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
