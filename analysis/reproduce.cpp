#include "analysis/reproduce.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/kinematics.h"
#include "sim/world/ground.h"
#include "telemetry/svg_plot.h"

namespace analysis {
namespace {

std::string num(double v, const char* unit, int precision = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g %s", precision, v, unit);
  return buf;
}

bool close_rel(double a, double b, double rel) { return std::fabs(a - b) <= rel * std::fabs(b); }

ReproRow numeric_row(const char* metric, double paper, const char* paper_text, double ours, const char* unit,
                     double rel_tol, std::string note) {
  ReproRow r;
  r.metric = metric;
  r.paper_value = paper;
  r.paper_text = paper_text;
  r.ours_value = ours;
  r.ours_text = num(ours, unit, 5);
  r.unit = unit;
  r.agrees = close_rel(ours, paper, rel_tol);
  r.note = std::move(note);
  return r;
}

ReproRow pending_row(const char* metric, const char* paper_text, std::string note) {
  ReproRow r;
  r.metric = metric;
  r.paper_text = paper_text;
  r.ours_text = "pending";
  r.note = std::move(note);
  return r;
}

PathTrace analytic_circle(double v, double w, double duration_s, double dt_s) {
  PathTrace p;
  for (double t = 0; t <= duration_s + 1e-9; t += dt_s) {
    const core::Pose2 q = core::circle_pose(static_cast<core::real>(v), static_cast<core::real>(w), static_cast<core::real>(t));
    p.t_s.push_back(t), p.x_m.push_back(q.x_m), p.y_m.push_back(q.y_m), p.yaw_rad.push_back(q.yaw_rad);
  }
  return p;
}

PathTrace integrated_circle(const core::BodyTwist& tw, double duration_s, double dt_s) {
  PathTrace p;
  core::Pose2 q{0, 0, 0};
  const size_t n = static_cast<size_t>(std::llround(duration_s / dt_s));
  for (size_t k = 0; k <= n; ++k) {
    p.t_s.push_back(double(k) * dt_s), p.x_m.push_back(q.x_m), p.y_m.push_back(q.y_m), p.yaw_rad.push_back(q.yaw_rad);
    q = core::integrate_exact(q, tw, static_cast<core::real>(dt_s));
  }
  return p;
}

std::string seconds(double t_s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", t_s);
  return buf;
}

// The yaw_stability row: the paper's wheel-speed step (ωL, ωR from rest) through the per-side PI loop the
// turn rows use, its voltage limited to ±supply_v, on the skid-steer simulator (flat ground, μ 0.8); the
// vehicle's true yaw rate ω_z(t) over 10 s, its steady value the mean of the last 5 s.
ReproRow yaw_stability_row(const ReproduceOptions& o, sim::TurnMeasurement* run, YawRateMetrics* metrics) {
  sim::VehicleParams vp;
  vp.robot = o.robot;
  const sim::PlaneGround ground(0.8, 0.02);
  sim::TurnOptions topt;
  topt.speed_loop.mode = sim::SpeedLoopMode::kPerSide;
  topt.speed_loop.limit_to_bus = false;
  topt.speed_loop.pid.output_min = static_cast<core::real>(-o.supply_v);
  topt.speed_loop.pid.output_max = static_cast<core::real>(o.supply_v);
  *run = sim::measure_turn(vp, ground, o.omega_left_radps, o.omega_right_radps, 5.0, 5.0, topt);
  *metrics = yaw_rate_metrics(run->path_t_s, run->path_yaw_rate_radps, run->omega_radps);
  const YawRateMetrics& m = *metrics;
  ReproRow r;
  r.metric = "yaw_stability";
  r.paper_text = "Stable (no oscillation in w(t))";
  r.unit = "crossings";
  char head[320];
  std::snprintf(head, sizeof head,
                "Skid-steer simulator: the section 4.3 step wL = %.3g, wR = %.3g rad/s from rest through the PI loop "
                "per side (limited to +-%.3g V), flat ground mu 0.8; true yaw rate w_z(t) over 10 s, steady value "
                "the mean of the last 5 s. ",
                o.omega_left_radps, o.omega_right_radps, o.supply_v);
  char body[480];
  if (!m.moves || run->tipped_over) {
    const bool drives = std::fabs(run->vx_mps) >= 1e-3;
    r.ours_text = run->tipped_over ? "tipped over" : (drives ? "does not turn" : "does not move");
    r.agrees = false;
    std::snprintf(body, sizeof body,
                  "The vehicle %s (steady w_z %.3g rad/s, v_x %.3g m/s, wheels %.3g / %.3g rad/s): there is no yaw "
                  "response to judge, so the row cannot agree with the paper.",
                  run->tipped_over ? "tipped over"
                  : drives         ? "drives straight at this supply: both sides saturate at the same speed"
                                   : "does not move at this supply",
                  m.steady_radps, run->vx_mps, run->wheel_left_radps, run->wheel_right_radps);
  } else {
    r.ours_value = m.crossings;
    const bool settles = m.settling_5pct_s >= 0.0;
    const bool stable = settles && m.overshoot_pct <= 10.0 && m.crossings <= 1;
    r.agrees = stable;
    char text[128];
    std::snprintf(text, sizeof text, "%s, overshoot %.1f%%, %d crossing%s, settles in %s",
                  stable ? "stable" : (m.crossings >= 2 ? "oscillates" : "not stable"), m.overshoot_pct, m.crossings,
                  m.crossings == 1 ? "" : "s", settles ? seconds(m.settling_5pct_s).c_str() : "never");
    r.ours_text = text;
    std::snprintf(body, sizeof body,
                  "Steady w_z %.4g rad/s (kinematic R(wR - wL)/C = %.4g), peak %.4g rad/s: overshoot %.2f%%, %d "
                  "crossing(s) of the steady value (counted outside a +-2%% band), inside +-5%% from %s. Rule: "
                  "stable when it settles into +-5%%, overshoots <= 10%% and crosses at most once.",
                  m.steady_radps,
                  double(o.robot.wheel_radius_m) * (o.omega_right_radps - o.omega_left_radps) / double(o.robot.track_m),
                  m.peak_radps, m.overshoot_pct, m.crossings,
                  settles ? seconds(m.settling_5pct_s).c_str() : "never (in 10 s)");
  }
  r.note = std::string(head) + body;
  return r;
}

}  // namespace

YawRateMetrics yaw_rate_metrics(const std::vector<double>& t, const std::vector<double>& w, double steady) {
  YawRateMetrics m;
  m.steady_radps = steady;
  m.moves = std::isfinite(steady) && std::fabs(steady) >= 1e-3;
  const size_t n = std::min(t.size(), w.size());
  if (!m.moves || n == 0) return m;
  const double sign = steady > 0 ? 1.0 : -1.0, mag = std::fabs(steady);
  int side = -1;  // from rest: below the band
  long last_outside = -1;
  m.peak_radps = w[0];
  for (size_t k = 0; k < n; ++k) {
    const double d = sign * (w[k] - steady) / mag;  // relative deviation, positive beyond steady
    if (sign * w[k] > sign * m.peak_radps) m.peak_radps = w[k];
    const int now = d > 0.02 ? 1 : (d < -0.02 ? -1 : side);
    if (now != side) ++m.crossings;
    side = now;
    if (!(std::fabs(d) <= 0.05)) last_outside = static_cast<long>(k);
  }
  m.overshoot_pct = std::fmax(0.0, (sign * m.peak_radps - mag) / mag * 100.0);
  if (last_outside < 0) {
    m.settling_5pct_s = t[0];
  } else if (static_cast<size_t>(last_outside) + 1 < n) {
    m.settling_5pct_s = t[static_cast<size_t>(last_outside) + 1];
  }
  return m;
}

ReproduceResult reproduce(const ReproduceOptions& o) {
  ReproduceResult res;
  const core::RobotParams& rp = o.robot;
  const core::DriveGeometry g{rp.wheel_radius_m, rp.track_m};
  const core::WheelSpeeds w{static_cast<core::real>(o.omega_left_radps), static_cast<core::real>(o.omega_right_radps)};
  const core::BodyTwist tw = core::diff_drive_forward(g, w);
  const core::TurnRadius tr = core::turning_radius(tw.vx_mps, tw.omega_radps);

  char wheels[96];
  std::snprintf(wheels, sizeof wheels, "R = %.3g m, C = %.3g m, wL = %.3g, wR = %.3g rad/s", double(rp.wheel_radius_m),
                double(rp.track_m), o.omega_left_radps, o.omega_right_radps);
  res.rows.push_back(numeric_row("linear_velocity", 0.825, "0.825 m/s", tw.vx_mps, "m/s", 1e-5,
                                 std::string("core::diff_drive_forward, v = R(wR + wL)/2 with ") + wheels));
  res.rows.push_back(numeric_row("angular_velocity", 0.625, "0.625 rad/s", tw.omega_radps, "rad/s", 1e-5,
                                 std::string("core::diff_drive_forward, w = R(wR - wL)/C with ") + wheels));
  res.rows.push_back(numeric_row(
      "turning_radius", 1.32, "1.32 m", tr.radius_m, "m", 1e-5,
      "core::turning_radius, Rt = v/w; ideal no-slip kinematics (the skid-steer radius is in slip_deviation)"));

  // Motor speed step: §5.1 motor, §4.4 gains.
  ClosedLoopConfig loop;
  loop.motor = rp.motor;
  loop.target_radps = o.target_radps;
  loop.supply_v = o.supply_v;
  loop.dt_s = o.control_dt_s;
  loop.duration_s = 10.0;
  res.closed_loop_paper = simulate_closed_loop(loop);
  res.paper_metrics = step_metrics(res.closed_loop_paper, o.target_radps);
  const StepMetrics& pm = res.paper_metrics;
  res.open_loop_paper = simulate_open_loop(rp.motor, 2.5, 0.01, 10.0, MotorIntegrator::kPaperEuler);

  TuneConfig tc;
  tc.loop = loop;
  tc.max_overshoot_pct = o.max_overshoot_pct;
  res.tune = tune_motor_pid(tc);
  ClosedLoopConfig tuned = loop;
  tuned.gains = res.tune.gains;
  res.closed_loop_tuned = simulate_closed_loop(tuned);
  const std::optional<double> bound = min_t95_at_full_voltage_s(rp.motor, o.target_radps, o.supply_v);
  res.full_voltage = simulate_open_loop(rp.motor, o.supply_v, 1e-3, 10.0, MotorIntegrator::kExact);
  const std::optional<double> u_for_paper = voltage_needed_for_t95_v(rp.motor, o.target_radps, 0.2);

  {
    // Values that may not exist are written out as words, never as a sentinel number.
    const std::string bound_text = bound ? "t95 = " + num(*bound, "s", 3) : std::string("95% is never reached");
    char volts_text[64] = "more than any voltage";
    if (u_for_paper) std::snprintf(volts_text, sizeof volts_text, ">= %.0f V", *u_for_paper);
    char tuned[200];
    if (res.tune.feasible)
      std::snprintf(tuned, sizeof tuned, "Kp %.4g, Ki %.4g, Kd %.4g give t95 = %.3g s, overshoot %.2f%%",
                    double(res.tune.gains.kp), double(res.tune.gains.ki), double(res.tune.gains.kd),
                    *res.tune.metrics.t95_s, res.tune.metrics.overshoot_pct);
    else
      std::snprintf(tuned, sizeof tuned, "none qualify (%.150s)", res.tune.infeasible_reason.c_str());
    char note[800];
    std::snprintf(note, sizeof note,
                  "Closed loop: section 5.1 motor, section 4.4 gains (Kp 0.5, Ki 0.1, Kd 0.05), step to %.3g rad/s, "
                  "PID every %.3g ms saturated to +-%.3g V, exact motor step. Physical lower bound at full %.3g V: "
                  "%s; reaching 95%% in 0.2 s needs %s. Tuned gains (georover tune motor, "
                  "overshoot <= %.3g%%): %s.",
                  o.target_radps, o.control_dt_s * 1e3, o.supply_v, o.supply_v, bound_text.c_str(), volts_text,
                  o.max_overshoot_pct, tuned);
    ReproRow r;
    r.metric = "speed_response_time";
    r.paper_value = 0.2;
    r.paper_text = "0.2 s";
    r.unit = "s";
    if (pm.t95_s) {
      r.ours_value = *pm.t95_s;
      r.ours_text = num(*pm.t95_s, "s");
      r.agrees = close_rel(*pm.t95_s, 0.2, 0.10);
    } else {
      r.ours_text = "not reached in 10 s";
      r.agrees = false;
    }
    r.note = note;
    res.rows.push_back(r);
  }
  {
    char note[512];
    // Dominant (slow) time constant of the motor: the smaller-magnitude root of L J s² + (L B + R J) s + (R B + Kt Ke).
    const double a = double(rp.motor.inductance_h) * rp.motor.inertia_kgm2;
    const double b = double(rp.motor.inductance_h) * rp.motor.viscous_nms_per_rad + double(rp.motor.resistance_ohm) * rp.motor.inertia_kgm2;
    const double c = double(rp.motor.resistance_ohm) * rp.motor.viscous_nms_per_rad + double(rp.motor.torque_nm_per_a) * rp.motor.back_emf_vs_per_rad;
    const double disc = b * b - 4 * a * c;
    const double slow_root = disc >= 0 ? (-b + std::sqrt(disc)) / (2 * a) : -b / (2 * a);
    const std::string settle = pm.settling_2pct_s ? "inside the 2% band from " + num(*pm.settling_2pct_s, "s")
                                                       : std::string("not yet inside the 2% band after 10 s");
    std::snprintf(note, sizeof note,
                  "(target - w)/target at the end of the 10 s run of section 5.1 with the section 4.4 gains; overshoot "
                  "%.2f%%, %s. Open loop at 2.5 V (paper Euler, dt 0.01 s) reaches %.3g of the %.4g "
                  "rad/s steady state Kt U/(R B + Kt Ke) in 10 s: its slow pole has tau = %.3g s.",
                  pm.overshoot_pct, settle.c_str(), res.open_loop_paper.speed_radps.back(),
                  double(core::motor_steady_speed_radps(rp.motor, 2.5f)), -1.0 / slow_root);
    ReproRow r;
    r.metric = "steady_state_error";
    r.paper_value = 3.0;
    r.paper_text = "< 3%";
    r.unit = "%";
    r.ours_value = pm.final_error_pct;
    r.ours_text = num(pm.final_error_pct, "%");
    r.agrees = std::fabs(pm.final_error_pct) < 3.0;
    r.note = note;
    res.rows.push_back(r);
  }
  if (o.with_simulator) {
    res.rows.push_back(yaw_stability_row(o, &res.yaw_step, &res.yaw_metrics));
  } else {
    res.rows.push_back(pending_row("yaw_stability", "Stable (no oscillation in w(t))", "not computed (--no-sim)"));
  }
  if (o.with_simulator) {
    // The same wheel speeds on the skid-steer simulator: Table 1 geometry, default gearmotors, flat dry
    // ground (mu 0.8), one PI loop per side as the firmware runs it.
    sim::VehicleParams vp;
    vp.robot = rp;
    const sim::PlaneGround ground(0.8, 0.02);
    sim::TurnOptions topt;
    topt.speed_loop.mode = sim::SpeedLoopMode::kPerSide;
    const sim::TurnMeasurement tm = sim::measure_turn(vp, ground, o.omega_left_radps, o.omega_right_radps, 5.0, 15.0, topt);
    res.turn = tm;
    res.circle_simulated.t_s = tm.path_t_s;
    res.circle_simulated.x_m = tm.path_x_m;
    res.circle_simulated.y_m = tm.path_y_m;
    ReproRow r;
    r.metric = "slip_deviation";
    r.paper_text = "Negligible (preliminary)";
    r.unit = "m";
    r.ours_value = tm.max_lateral_deviation_m;
    r.ours_text = num(tm.max_lateral_deviation_m, "m");
    r.agrees = tm.max_lateral_deviation_m < 0.05;  // "negligible": within 5 cm of the kinematic path
    char note[640];
    std::snprintf(note, sizeof note,
                  "Skid-steer simulator (sim::measure_turn): Table 1 robot, 12 V 50:1 gearmotors, flat ground mu 0.8, "
                  "isotropic Coulomb contact, PI loop per side; wL = %.3g, wR = %.3g rad/s for %.3g s. The path "
                  "leaves the kinematic 1.32 m circle by up to %.3g m: the fitted radius is %.4g m (ICR coefficient "
                  "chi = %.3g; ICRs y_l = %.3g m, y_r = %.3g m, x_v = %.3g m), because turning a four-wheel "
                  "skid-steer scrubs its wheels sideways. Lateral acceleration %.3g m/s^2.",
                  o.omega_left_radps, o.omega_right_radps, tm.duration_s, tm.max_lateral_deviation_m, tm.radius_m,
                  tm.chi, tm.icr_y_left_m, tm.icr_y_right_m, tm.icr_x_v_m, tm.lateral_accel_mps2);
    r.note = note;
    res.rows.push_back(r);
    // The curve: the same wheel-speed ratio at several speeds.
    for (double k : {0.1, 0.25, 0.5, 0.75, 1.0, 1.25}) {  // 1.5× would ask 18 rad/s of a 19.6 rad/s motor
      SweepPoint p;
      p.speed_scale = k;
      p.turn = sim::measure_turn(vp, ground, k * o.omega_left_radps, k * o.omega_right_radps, 5.0 / std::sqrt(k), 10.0 / k, topt);
      p.turn.path_t_s.clear(), p.turn.path_x_m.clear(), p.turn.path_y_m.clear();
      res.sweep.push_back(p);
    }
  } else {
    res.rows.push_back(pending_row("slip_deviation", "Negligible (preliminary)", "not computed (--no-sim)"));
  }
  if (o.with_simulator) {
    res.avoidance = run_avoidance_trial(AvoidanceTrial{});
    const AvoidanceResult& a = res.avoidance;
    ReproRow r;
    r.metric = "obstacle_avoidance";
    r.paper_text = "Demonstrated";
    r.unit = "m";
    const bool ok = !a.collided && a.passed && a.rejoin_after_m >= 0 && std::fabs(a.final_cross_track_m) < 0.05;
    r.ours_value = a.min_clearance_m;
    r.ours_text = ok ? "bypassed, clearance " + num(a.min_clearance_m, "m", 2) : (a.collided ? "collided" : "failed");
    r.agrees = ok;
    // rejoin_after_m < 0 means it never came back: say so rather than print the sentinel.
    const std::string rejoin = a.rejoin_after_m >= 0 ? "back within 5 cm of the line " + num(a.rejoin_after_m, "m", 3) + " past the boulder"
                                                     : std::string("never back within 5 cm of the line");
    char note[640];
    std::snprintf(note, sizeof note,
                  "Skid-steer simulator: straight line at 0.3 m/s towards a 0.3 m boulder 4 m ahead; a VL53L0X swept "
                  "+-%.0f deg by the stepper (35 ms per 1.8 deg step) feeds core::ReactiveAvoider, pose from wheel "
                  "odometry + gyro. %d bypass(es), %d range readings; closest chassis-boulder distance %.3g m, largest "
                  "deviation from the line %.3g m, %s, final cross-track error %.3g m, odometry error at the end %.3g m.",
                  AvoidanceTrial{}.sweep_half_angle_rad * 180 / 3.14159265358979, a.bypasses, a.range_readings,
                  a.min_clearance_m, a.max_cross_track_m, rejoin.c_str(), a.final_cross_track_m, a.odometry_error_m);
    r.note = note;
    res.rows.push_back(r);
  } else {
    res.rows.push_back(pending_row("obstacle_avoidance", "Demonstrated", "not computed (--no-sim)"));
  }

  const double lap_s = std::fabs(tw.omega_radps) > 1e-6 ? 2.0 * 3.14159265358979 / std::fabs(tw.omega_radps) : 10.0;
  res.circle_analytic = analytic_circle(tw.vx_mps, tw.omega_radps, lap_s, 0.01);
  res.circle_integrated = integrated_circle(tw, lap_s, 0.01);
  return res;
}

std::vector<std::string> write_reproduction_files(const ReproduceResult& r, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
  std::vector<std::string> written;
  auto path = [&](const char* name) { return (fs::path(dir) / name).string(); };
  auto csv_motor = [&](const Trace& t, const char* name) {
    telemetry::write_csv(path(name), {"t_s", "current_a", "speed_radps", "voltage_v"},
                         {&t.t_s, &t.current_a, &t.speed_radps, &t.voltage_v});
    written.push_back(path(name));
  };
  csv_motor(r.open_loop_paper, "motor_open_loop_2v5.csv");
  csv_motor(r.closed_loop_paper, "motor_pid_paper_gains.csv");
  csv_motor(r.closed_loop_tuned, "motor_pid_tuned_gains.csv");
  csv_motor(r.full_voltage, "motor_full_voltage.csv");

  telemetry::Plot current{"Motor current i(t) (Figs 9, 11)", "t (s)", "i (A)", {}, false, 720, 440};
  current.series.push_back({"open loop, U = 2.5 V (paper Euler)", r.open_loop_paper.t_s, r.open_loop_paper.current_a});
  current.series.push_back({"PID, paper gains", r.closed_loop_paper.t_s, r.closed_loop_paper.current_a});
  current.series.push_back({"PID, tuned gains", r.closed_loop_tuned.t_s, r.closed_loop_tuned.current_a});
  telemetry::write_svg(current, path("motor_current.svg"));
  written.push_back(path("motor_current.svg"));

  telemetry::Plot speed{"Motor speed w(t) (Fig 12)", "t (s)", "w (rad/s)", {}, false, 720, 440};
  speed.series.push_back({"open loop, U = 2.5 V (paper Euler)", r.open_loop_paper.t_s, r.open_loop_paper.speed_radps});
  speed.series.push_back({"PID, paper gains", r.closed_loop_paper.t_s, r.closed_loop_paper.speed_radps});
  speed.series.push_back({"PID, tuned gains", r.closed_loop_tuned.t_s, r.closed_loop_tuned.speed_radps});
  {
    telemetry::Series target{"target", {}, {}, "#777", true};
    target.x = {r.closed_loop_paper.t_s.front(), r.closed_loop_paper.t_s.back()};
    target.y = {r.paper_metrics.target_radps, r.paper_metrics.target_radps};
    speed.series.push_back(target);
  }
  telemetry::write_svg(speed, path("motor_speed.svg"));
  written.push_back(path("motor_speed.svg"));

  telemetry::write_csv(path("circle.csv"), {"t_s", "x_analytic_m", "y_analytic_m", "x_integrated_m", "y_integrated_m"},
                       {&r.circle_analytic.t_s, &r.circle_analytic.x_m, &r.circle_analytic.y_m,
                        &r.circle_integrated.x_m, &r.circle_integrated.y_m});
  written.push_back(path("circle.csv"));
  if (!r.circle_simulated.x_m.empty()) {
    telemetry::write_csv(path("circle_simulated.csv"), {"t_s", "x_m", "y_m"},
                         {&r.circle_simulated.t_s, &r.circle_simulated.x_m, &r.circle_simulated.y_m});
    written.push_back(path("circle_simulated.csv"));
  }
  if (!r.avoidance.x_m.empty()) {
    telemetry::write_csv(path("avoidance.csv"), {"t_s", "x_m", "y_m"}, {&r.avoidance.t_s, &r.avoidance.x_m, &r.avoidance.y_m});
    written.push_back(path("avoidance.csv"));
    telemetry::Plot av{"Obstacle avoidance (section 4.13): path past a 0.3 m boulder", "X (m)", "Y (m)", {}, true, 720, 360};
    av.series.push_back({"rover path (truth)", r.avoidance.x_m, r.avoidance.y_m});
    telemetry::Series boulder{"boulder", {}, {}, "#8c564b", false};
    const AvoidanceTrial trial;
    for (int k = 0; k <= 48; ++k) {
      const double a = 2 * 3.14159265358979 * k / 48;
      boulder.x.push_back(trial.obstacle_x_m + trial.obstacle_radius_m * std::cos(a));
      boulder.y.push_back(trial.obstacle_y_m + trial.obstacle_radius_m * std::sin(a));
    }
    av.series.push_back(boulder);
    telemetry::write_svg(av, path("avoidance.svg"));
    written.push_back(path("avoidance.svg"));
  }
  if (!r.sweep.empty()) {
    std::vector<double> scale, v, radius, chi, xv, ay;
    for (const auto& p : r.sweep) {
      scale.push_back(p.speed_scale), v.push_back(p.turn.vx_mps), radius.push_back(p.turn.radius_m);
      chi.push_back(p.turn.chi), xv.push_back(p.turn.icr_x_v_m), ay.push_back(p.turn.lateral_accel_mps2);
    }
    telemetry::write_csv(path("turn_sweep.csv"), {"speed_scale", "vx_mps", "radius_m", "chi", "icr_x_v_m", "lateral_accel_mps2"},
                         {&scale, &v, &radius, &chi, &xv, &ay});
    written.push_back(path("turn_sweep.csv"));
    telemetry::Plot sweep{"Turning radius vs speed (wR/wL = 1.2)", "forward speed vx (m/s)", "radius (m)", {}, false, 720, 440};
    sweep.series.push_back({"skid-steer simulator", v, radius});
    std::vector<double> kin(v.size(), r.sweep.front().turn.kinematic_radius_m);
    sweep.series.push_back({"kinematic v/w", v, kin, "#777", true});
    telemetry::write_svg(sweep, path("turn_radius_vs_speed.svg"));
    written.push_back(path("turn_radius_vs_speed.svg"));
  }
  if (!r.yaw_step.path_yaw_rate_radps.empty()) {
    telemetry::write_csv(path("yaw_rate_step.csv"), {"t_s", "yaw_rate_radps"},
                         {&r.yaw_step.path_t_s, &r.yaw_step.path_yaw_rate_radps});
    written.push_back(path("yaw_rate_step.csv"));
    telemetry::Plot yaw{"Yaw rate w_z(t) after the wheel-speed step (yaw_stability)", "t (s)", "w_z (rad/s)", {}, false, 720, 440};
    yaw.series.push_back({"vehicle simulator (truth)", r.yaw_step.path_t_s, r.yaw_step.path_yaw_rate_radps});
    const std::vector<double> span{r.yaw_step.path_t_s.front(), r.yaw_step.path_t_s.back()};
    const double w = r.yaw_metrics.steady_radps;
    yaw.series.push_back({"steady value", span, {w, w}, "#777", true});
    yaw.series.push_back({"+5 %", span, {1.05 * w, 1.05 * w}, "#bbb", true});
    yaw.series.push_back({"-5 %", span, {0.95 * w, 0.95 * w}, "#bbb", true});
    telemetry::write_svg(yaw, path("yaw_rate_step.svg"));
    written.push_back(path("yaw_rate_step.svg"));
  }
  telemetry::Plot circle{"Circular trajectory (section 4.5)", "X (m)", "Y (m)", {}, true, 560, 560};
  circle.series.push_back({"analytic R sin wt, R(1 - cos wt)", r.circle_analytic.x_m, r.circle_analytic.y_m});
  circle.series.push_back({"integrate_exact, 10 ms steps", r.circle_integrated.x_m, r.circle_integrated.y_m, "", true});
  if (!r.circle_simulated.x_m.empty())
    circle.series.push_back({"vehicle simulator (with slip)", r.circle_simulated.x_m, r.circle_simulated.y_m});
  telemetry::write_svg(circle, path("circle.svg"));
  written.push_back(path("circle.svg"));
  return written;
}

}  // namespace analysis
