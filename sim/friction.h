#pragma once
/// \file friction.h
/// Wheel–ground contact forces of the skid-steer model: Coulomb friction on the combined slip velocity of
/// the contact point with a smooth sign near zero (Kozłowski & Pazderski 2004 write F = μN·sgn(v) and
/// smooth the sign), optionally anisotropic (lateral μ differs from longitudinal μ), and rolling
/// resistance as a torque on the wheel. Pure functions; see docs/vehicle-model.md for the derivation.
///
/// Slip velocity of a contact: s = (s_x, s_y) = velocity of the wheel's contact point relative to the
/// ground, in the body frame: s_x = v_x,i − R ω_i (longitudinal), s_y = v_y,i (lateral). The force on the
/// vehicle opposes it:
///     F = −N · (μ_x s_x, μ_y s_y) / sqrt(s_x² + s_y² + ε²),   μ_x = μ, μ_y = lateral_ratio · μ.
/// For |s| ≫ ε this is Coulomb friction bounded by the friction ellipse (F_x/μ_x N)² + (F_y/μ_y N)² ≤ 1;
/// for |s| ≪ ε it is viscous with slope μN/ε.
#include <cmath>
#include <string>

namespace sim {

/// Constant parameters of the contact model.
struct FrictionParams {
  /// Regularisation velocity ε of the smooth sign (m/s), > 0. The force reaches 71% of μN at |s| = ε and
  /// 98% at 5ε. Smaller is closer to ideal Coulomb friction but makes a held robot on a slope creep more
  /// slowly only in proportion (creep speed = ε·r/√(1 − r²), r = tan θ/μ); see creep_speed_mps().
  double regularisation_mps = 0.001;
  /// Lateral-to-longitudinal friction ratio μ_y/μ_x (-), > 0. 1 = isotropic (rubber on rock or
  /// concrete); ≪ 1 approximates the ideal differential drive (free lateral rolling).
  double lateral_ratio = 1.0;
  /// Regularisation speed of the sign of the wheel rim speed R ω used by rolling resistance (m/s), > 0.
  double rolling_regularisation_mps = 0.01;
};

/// "" when every field is finite and positive, otherwise a message naming the first bad field.
std::string validate(const FrictionParams& p);

/// Smooth sign v / sqrt(v² + ε²) (-): odd, in (−1, 1), slope 1/ε at 0. Precondition: ε > 0.
inline double smooth_sign(double v, double eps) { return v / std::sqrt(v * v + eps * eps); }

/// A planar force in the body frame (N).
struct Force2 {
  double x_n;
  double y_n;
};

/// Contact force on the vehicle (N, body frame) for friction coefficient μ (-, ≥ 0), normal load N
/// (N, ≥ 0; a lifted wheel has 0), anisotropy μ_y/μ_x, regularisation ε (m/s, > 0) and slip velocity
/// (s_x, s_y) (m/s). Returns zero force for N ≤ 0.
Force2 contact_force(double mu, double normal_n, double lateral_ratio, double eps_mps, double slip_x_mps,
                     double slip_y_mps);

/// The contact force written as F = −D ∘ s with slip-dependent damping D = N (μ_x, μ_y)/sqrt(|s|²+ε²)
/// (N·s/m). The vehicle integrator freezes D over one step and takes s at the end of the step, which
/// makes the stiff friction unconditionally stable (docs/vehicle-model.md, "Integrator").
struct ContactDamping {
  double x_nspm;
  double y_nspm;
};

/// D for the same arguments as contact_force(); zero for N ≤ 0.
inline ContactDamping contact_damping(double mu, double normal_n, double lateral_ratio, double eps_mps,
                                      double slip_x_mps, double slip_y_mps) {
  if (!(normal_n > 0.0)) return ContactDamping{0.0, 0.0};
  const double k =
      mu * normal_n / std::sqrt(slip_x_mps * slip_x_mps + slip_y_mps * slip_y_mps + eps_mps * eps_mps);
  return ContactDamping{k, k * lateral_ratio};
}

/// Rolling-resistance torque on the wheel (N·m), opposing its rotation:
/// τ_rr = C_rr N R · smooth_sign(R ω, ε_r). C_rr (-) and N (N) ≥ 0, R (m) > 0, ε_r (m/s) > 0.
double rolling_resistance_torque_nm(double crr, double normal_n, double wheel_radius_m, double wheel_speed_radps,
                                    double eps_mps);

/// τ_rr written as c_r ω: c_r = C_rr N R² / sqrt((Rω)² + ε_r²) (N·m·s/rad), frozen over a step like D.
inline double rolling_damping_nms(double crr, double normal_n, double wheel_radius_m, double wheel_speed_radps,
                                  double eps_mps) {
  if (!(normal_n > 0.0)) return 0.0;
  const double rim = wheel_radius_m * wheel_speed_radps;
  return crr * normal_n * wheel_radius_m * wheel_radius_m / std::sqrt(rim * rim + eps_mps * eps_mps);
}

/// Steady creep speed (m/s) at which the regularised friction carries a tangential load F that is a
/// fraction r = F/(μN) of its Coulomb limit: s = ε r / sqrt(1 − r²). Returns +infinity for r ≥ 1 (the
/// contact slides) and 0 for r ≤ 0. Example: a braked robot on a slope θ has r = tan θ / μ.
double creep_speed_mps(double load_ratio, double eps_mps);

}  // namespace sim
