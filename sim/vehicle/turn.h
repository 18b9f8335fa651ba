#pragma once
/// \file turn.h
/// Steady-turn measurement of the simulated robot: drive with fixed left/right wheel-speed setpoints, let
/// the turn settle, then fit a circle to the chassis-centre path and estimate the ICRs (Mandow et al.
/// 2007): y_left = (v_x − R ω_L)/ω, y_right = (v_x − R ω_R)/ω, x_v = −v_y/ω and the ICR coefficient
/// χ = (y_left − y_right)/C = R(ω_R − ω_L)/(C ω), from the measured (not commanded) wheel speeds.
/// Used by `georover reproduce` (slip_deviation row) and for the README's radius curve.
#include <vector>

#include "sim/run/speed_loop.h"
#include "sim/vehicle/vehicle.h"

namespace sim {

/// A circle fitted to points (m).
struct CircleFit {
  double center_x_m = 0.0;
  double center_y_m = 0.0;
  double radius_m = 0.0;
  double rms_m = 0.0;  ///< root-mean-square geometric residual (m)
  bool ok = false;     ///< false for fewer than 3 points or collinear points
};

/// Least-squares circle through points (x_i, y_i): algebraic (Kåsa) fit, refined by Gauss–Newton on the
/// geometric distances. x and y must have the same size (else ok = false).
CircleFit fit_circle(const std::vector<double>& x_m, const std::vector<double>& y_m);

/// Options of measure_turn().
struct TurnOptions {
  double dt_s = kVehicleDefaultDt_s;  ///< physics and control step (s), > 0
  double sample_period_s = 0.01;      ///< path sampling for the circle fit (s), ≥ dt_s
  SpeedLoopConfig speed_loop;         ///< wheel-speed controller (per wheel by default)
  double soc = 1.0;                   ///< initial state of charge (-)
};

/// Result of measure_turn(). Means are over the measurement window.
struct TurnMeasurement {
  double setpoint_left_radps = 0.0, setpoint_right_radps = 0.0;  ///< commanded side speeds (rad/s)
  double wheel_left_radps = 0.0, wheel_right_radps = 0.0;        ///< measured mean side speeds (rad/s)
  /// The ideal differential-drive radius of the commanded speeds, C (ω_R + ω_L) / (2 (ω_R − ω_L)) (m);
  /// infinite for equal speeds.
  double kinematic_radius_m = 0.0;
  double radius_m = 0.0;  ///< radius of the circle fitted to the chassis-centre path (m)
  double fit_rms_m = 0.0;  ///< residual of that fit (m): small when the turn is steady
  double vx_mps = 0.0, vy_mps = 0.0, omega_radps = 0.0;  ///< mean body twist
  double chi = 0.0;  ///< ICR coefficient χ (-); NaN when ω ≈ 0
  double icr_y_left_m = 0.0, icr_y_right_m = 0.0, icr_x_v_m = 0.0;  ///< ICR estimates (m), body frame
  double lateral_accel_mps2 = 0.0;  ///< mean v_x ω (m/s²)
  /// Largest distance of the path (from the start, settling included) from the kinematic circle that
  /// starts at the same pose (m): the "slip-induced lateral deviation" of the paper's table.
  double max_lateral_deviation_m = 0.0;
  double duration_s = 0.0;  ///< settle + measure (s)
  bool tipped_over = false;
  /// The whole chassis-centre path (settling included), every sample_period_s: time (s), X, Y (m).
  std::vector<double> path_t_s, path_x_m, path_y_m;
  /// The true yaw rate ω_z of the chassis at the same samples (rad/s).
  std::vector<double> path_yaw_rate_radps;
};

/// Starts the vehicle at rest at the origin, heading +x, drives side setpoints (ω_L, ω_R) (rad/s) with a
/// SpeedLoop for settle_s, then measures for measure_s. Throws std::invalid_argument for invalid params,
/// non-finite setpoints, settle_s < 0 or measure_s ≤ 0.
TurnMeasurement measure_turn(const VehicleParams& params, const Ground& ground, double omega_left_radps,
                             double omega_right_radps, double settle_s, double measure_s,
                             const TurnOptions& options = TurnOptions{});

}  // namespace sim
