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
  /// Static friction (s), ≥ 0; 0 = off, the default (pure regularised Coulomb: a held robot creeps, see
  /// creep_speed_mps). Each contact carries a tangential deflection z (the tread's presliding
  /// displacement, a bristle in the manner of Dahl and LuGre), z' = s, and the law above acts on
  /// s_eff = s + z/τ with τ this time: below the Coulomb limit the deflection grows until it alone
  /// supplies the creep slip, so the contact comes to rest (stiction) with z = τ·creep instead of sliding
  /// on; while sliding z saturates at |z|/τ ≤ kStictionSlipMax·ε along the slip, so the force of a
  /// sliding contact (|s| ≫ ε) is unchanged. The held robot's residual creep decays as e^{−t/τ}.
  double stiction_time_s = 0.0;
};

/// Largest |z|/τ of the static-friction deflection, in units of the regularisation velocity ε (-): the
/// bristle can hold a load up to r = 3/√10 ≈ 0.95 of μN without creep (creep_speed_mps(r) = 3ε).
constexpr double kStictionSlipMax = 3.0;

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
/// (N·s/m). The vehicle integrator takes the force at the END of the step as −D ∘ s⁺ with D fixed
/// during each linear solve, which makes the stiff friction unconditionally stable for any D ≥ 0, and
/// corrects D until it is the damping of s⁺ itself (DampingCorrector below), which bounds the force by
/// the Coulomb limit (docs/vehicle-model.md, "Integrator").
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

/// Corrector for one damping coefficient c > 0 of an implicit step in which a force −c·s⁺ (or a torque
/// −c·ω⁺) acts on the end-of-step velocity, to make c consistent with a regularised Coulomb law: c is
/// right when the consistency ratio t = c·sqrt(|s⁺|² + ε²) / limit is 1 (limit = μN for a contact,
/// C_rr N R² for rolling resistance), i.e. c is the law's own damping at s⁺ and the force is the law's.
///
/// For one contact with everything else fixed, f(x) = log t(e^x) rises with x = log c with a slope
/// σ ∈ [0, 1]: σ ≈ 1 while the contact slides (s⁺ hardly depends on c) or sticks deep inside the cone,
/// σ ≈ 0 on the plateau between (s⁺ is what one step of the maximum force leaves). So the first
/// correction is the fixed point c ← c/t (σ = 1: it approaches the root of a single contact from one
/// side and never crosses it); later ones are secants with σ clipped to [1/64, 1] (σ = 1 when the
/// observed slope is not positive, which only coupling to other corrected coefficients can cause). Once
/// both sides of the root have been seen within the last three calls, a step leaving that bracket is
/// replaced by bisection; older sides are forgotten because coupled coefficients move the root.
/// Steps are limited to a factor e^20. Plain data, no allocation; a default-constructed or reset()
/// corrector starts a new step.
class DampingCorrector {
 public:
  /// Returns the next log c (natural log) from the current iterate: log_c = log c and
  /// log_t = log t(c), both finite. Never fails.
  double next_log(double log_c, double log_t);
  /// Forgets the history (start of a new step).
  void reset() { *this = DampingCorrector{}; }

 private:
  double x_last_ = 0.0, f_last_ = 0.0, x_lo_ = 0.0, x_hi_ = 0.0;
  int age_lo_ = 1 << 20, age_hi_ = 1 << 20;  // calls since a point below / above the root was seen
  bool have_last_ = false;
};

/// Steady creep speed (m/s) at which the regularised friction carries a tangential load F that is a
/// fraction r = F/(μN) of its Coulomb limit: s = ε r / sqrt(1 − r²). Returns +infinity for r ≥ 1 (the
/// contact slides) and 0 for r ≤ 0. Example: a braked robot on a slope θ has r = tan θ / μ.
double creep_speed_mps(double load_ratio, double eps_mps);

}  // namespace sim
