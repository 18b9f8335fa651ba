#pragma once
/// \file crosscheck.h
/// Cross-check of the planar vehicle model (sim::Vehicle) against MuJoCo (mujoco_model.h) on the same robot,
/// driven by the same wheel-speed commands through the same per-wheel speed loop: steady turns (radius and
/// yaw rate over speeds and wheel-speed ratios, one side stopped, pivot), braking distance, the grade at
/// which the held robot slides, the cross-slope angle at which it tips with an off-centre CoG, and the
/// steps per second of both. docs/vehicle-model.md section 12 has the measured table.
///
/// Both models get the same ground: a uniform plane with the scenario's friction μ and no rolling resistance
/// (MuJoCo's condim-3 contacts have none), and the same drive (motor, gearbox, speed-loop gains). The planar
/// model additionally has its battery (the MuJoCo drive gets the full battery's open-circuit bus).
#include <cmath>
#include <string>
#include <vector>

#include "crosscheck/mujoco_model.h"
#include "sim/vehicle/vehicle.h"

namespace crosscheck {

/// What to run and with which numerical constants.
struct CrosscheckConfig {
  bool quick = false;            ///< a small size for CI: fewer rows, shorter runs, coarser bisections
  double planar_dt_s = 1e-3;     ///< planar step (s), > 0
  /// Planar friction regularisation ε (m/s); ≤ 0 = the scenario's FrictionParams::regularisation_mps. Default
  /// 1e-5 m/s, chosen by convergence: with the CoG 40 mm forward the front axle nearly sticks laterally and the
  /// low-speed radius is 1.4127 / 1.3329 / 1.3249 m at ε = 1 / 0.1 / 0.01 mm/s against the ε → 0 limit 1.3239 m
  /// of the quasi-static solution (docs/vehicle-model.md §12); the scenario default 1 mm/s is 6.7 % off there.
  double planar_eps_mps = 1e-5;
  double mujoco_dt_s = 1e-3;     ///< MuJoCo step (s), > 0
  double mujoco_solref_s = 0.02; ///< MuJoCo contact solref time constant (s), ≥ 2 mujoco_dt_s
  /// Turns: time before the measurement window (s). MuJoCo's low-speed turns need ~10 s: at small slip its soft
  /// friction is viscous, and the speed loop's integral settles against that damping with a time constant of ~1.5 s.
  double settle_s = 12.0;
  double measure_s = 15.0;       ///< turns: measurement window (s)
  int bisection_steps = 14;      ///< slide and tip angles: halvings of the [0°, 60°] bracket
  /// Slide criterion: the held robot "slides" when its speed grows by more than this over the second second
  /// after it is put on the slope (m/s²). Steady creep of a regularised or soft contact does not count.
  double slide_accel_mps2 = 0.01;
  double brake_speed_mps = 0.5;  ///< braking: initial speed (m/s)
  double tip_payload_kg = 3.0;   ///< tip-over: payload (kg)
  double tip_cog_offset_y_m = -0.05;  ///< tip-over: CoG of robot + payload, right (downhill) of the centre (m)
  bool convergence = true;       ///< also run the dt / ε / spring convergence studies
  /// The wheel-speed loop of both models (the scenario's gains); its mode is forced to per wheel, so that every
  /// wheel follows its setpoint in both.
  sim::SpeedLoopConfig speed_loop = MujocoOptions::per_wheel_loop();
};

/// "" when valid, else a message naming the first bad field and its range.
std::string validate(const CrosscheckConfig& c);

/// One compared quantity.
struct CrosscheckRow {
  std::string experiment;  ///< e.g. "turn 10/12 rad/s: radius"
  std::string unit;        ///< "m", "rad/s", "mm", "deg", "steps/s"
  double planar = 0.0;
  double mujoco = 0.0;
  double analytic = 0.0;   ///< NaN when there is no closed form
  /// Planar − MuJoCo: relative (%) when diff_unit is "%", the ratio planar/MuJoCo when "x", absolute (in `unit`)
  /// otherwise.
  double diff = 0.0;
  std::string diff_unit;   ///< "%", "x" or the unit
  double goal = 0.0;       ///< |diff| ≤ goal passes; NaN = no goal (informational row)
  bool pass = true;
  std::string note;        ///< short remark (e.g. "MuJoCo wheels hop while sliding")
};

/// One convergence study point.
struct ConvergencePoint {
  std::string study;     ///< "planar eps", "planar dt", "mujoco dt", "mujoco spring"
  double parameter = 0;  ///< the varied value (in parameter_unit)
  std::string parameter_unit;
  std::string quantity;  ///< e.g. "radius 10/12 (m)"
  double value = 0;
};

/// The whole result.
struct CrosscheckReport {
  std::string scenario;
  double friction_coeff = 0;
  double planar_eps_mps = 0;
  double planar_dt_s = 0, mujoco_dt_s = 0, mujoco_solref_s = 0;
  bool quick = false;
  std::vector<CrosscheckRow> rows;
  std::vector<ConvergencePoint> convergence;
  double wall_s = 0;  ///< time the whole cross-check took (s)
};

/// Runs every experiment on both models. `params` is the scenario's robot, `friction_coeff` its ground's μ.
/// Throws std::invalid_argument for an invalid config or params (also for anisotropic friction, lateral_ratio ≠ 1,
/// which the MuJoCo model cannot represent), std::runtime_error if MuJoCo fails to load.
CrosscheckReport run_crosscheck(const sim::VehicleParams& params, double friction_coeff, const CrosscheckConfig& config,
                                const std::string& scenario_name = "");

/// The report as markdown: the comparison table, then the convergence studies.
std::string to_markdown(const CrosscheckReport& report);

// --- the single experiments (used by run_crosscheck and the tests) ------------------------------------------

/// The planar model of one experiment: robot, uniform plane of μ (no rolling resistance), step, speed loop.
struct PlanarSetup {
  sim::VehicleParams params;
  double friction_coeff = 0.8;  ///< μ (-)
  double dt_s = 1e-3;           ///< step (s)
  sim::SpeedLoopConfig speed_loop = MujocoOptions::per_wheel_loop();
};
/// The MuJoCo model of one experiment (its options carry μ, the step and the same speed loop).
struct MujocoSetup {
  sim::VehicleParams params;
  MujocoOptions options;
};

/// A steady turn measured on one model.
struct TurnResult {
  double radius_m = 0;        ///< circle fitted to the chassis-centre path over the window (m)
  double yaw_rate_radps = 0;  ///< mean yaw rate over the window (rad/s)
  double chi = 0;             ///< ICR coefficient R (ω_R − ω_L)/(C ω) from the measured wheel speeds (-)
  /// MuJoCo only: share of the window's steps in which some wheel had no contact (-); 0 for the planar model.
  double contact_loss_fraction = 0;
  long steps = 0;             ///< physics steps taken
  double wall_s = 0;          ///< wall time of the run (s)
};

/// Planar model: sim::measure_turn (per-wheel speed loops) with setpoints (ω_L, ω_R) (rad/s).
TurnResult planar_turn(const PlanarSetup& setup, double omega_left_radps, double omega_right_radps, double settle_s,
                       double measure_s);
/// MuJoCo model: the same setpoints and window, the circle fitted by sim::fit_circle to 10 ms samples.
TurnResult mujoco_turn(const MujocoSetup& setup, double omega_left_radps, double omega_right_radps, double settle_s,
                       double measure_s);

/// Braking distance (m): drive straight at speed_mps for 2 s, then command wheel speed 0 and measure the travel
/// until the body is below 1 mm/s (at most 3 s).
double planar_braking_distance_m(const PlanarSetup& setup, double speed_mps);
double mujoco_braking_distance_m(const MujocoSetup& setup, double speed_mps);

/// Whether the robot, wheel speeds commanded to 0, stays on a uniform slope of angle_rad: nose uphill
/// (`cross` false) or left side uphill (`cross` true). It fails to stay when its speed grows by more than
/// accel_mps2 over [1.5 s, 2.5 s], or when it tips (planar: the force-angle margin latches; MuJoCo: chassis
/// tilt from the plane > 20°). MuJoCo's gravity is turned onto the slope over the first second.
bool planar_stays(const PlanarSetup& setup, double angle_rad, bool cross, double accel_mps2);
bool mujoco_stays(const MujocoSetup& setup, double angle_rad, bool cross, double accel_mps2);

/// The largest angle in [0°, 60°] at which `stays` holds, by bisection (steps halvings) (rad). `stays(0)` must
/// hold and `stays(60°)` must not, else NaN.
template <class Stays>
double bisect_angle_rad(Stays&& stays, int steps) {
  double lo = 0.0, hi = 60.0 * M_PI / 180.0;
  if (!stays(lo) || stays(hi)) return std::nan("");
  for (int i = 0; i < steps; ++i) {
    const double mid = 0.5 * (lo + hi);
    (stays(mid) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The low-speed (no inertia) steady turn of the planar contact law solved directly: force and moment balance of
/// the four regularised Coulomb contacts with the loads N_i = (W/4)(1 + x_i x_c/a² + y_i y_c/b²) of docs §5,
/// wheels exactly at (ω_L, ω_R), by Newton's method. Independent of sim::Vehicle's integrator; NaN radius for a
/// pivot. Requires every load > 0.
struct QuasiStaticTurn {
  double radius_m = 0;        ///< chassis-centre path radius |v|/ω (m)
  double yaw_rate_radps = 0;  ///< ω (rad/s)
  bool converged = false;
};
QuasiStaticTurn quasi_static_turn(const sim::VehicleParams& params, double friction_coeff, double omega_left_radps,
                                  double omega_right_radps, double eps_mps);

/// Steps per second of each model (speed loop included) on the same 10/12 rad/s turn, `steps` steps each.
double planar_steps_per_s(const PlanarSetup& setup, long steps);
double mujoco_steps_per_s(const MujocoSetup& setup, long steps);

}  // namespace crosscheck
