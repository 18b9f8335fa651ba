#include "crosscheck/crosscheck.h"

#include <mujoco/mujoco.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sim/run/speed_loop.h"
#include "sim/vehicle/battery.h"
#include "sim/vehicle/turn.h"
#include "sim/world/ground.h"

namespace crosscheck {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = M_PI / 180.0;
constexpr double kTipTilt_rad = 20.0 * kDeg;  // MuJoCo: a chassis this far off the plane has tipped

std::string fmt(double v, int prec) {
  if (std::isnan(v)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The planar and MuJoCo robots in one experiment, from the scenario's robot and μ.
struct Models {
  PlanarSetup planar;
  MujocoSetup mujoco;
};

Models make_models(const sim::VehicleParams& params, double mu, const CrosscheckConfig& c) {
  Models m;
  m.planar.params = params;
  if (c.planar_eps_mps > 0.0) m.planar.params.friction.regularisation_mps = c.planar_eps_mps;
  m.planar.friction_coeff = mu;
  m.planar.dt_s = c.planar_dt_s;
  m.mujoco.params = params;
  m.mujoco.options.friction_coeff = mu;
  m.mujoco.options.timestep_s = c.mujoco_dt_s;
  m.mujoco.options.solref_timeconst_s = c.mujoco_solref_s;
  sim::SpeedLoopConfig loop = c.speed_loop;
  loop.mode = sim::SpeedLoopMode::kPerWheel;
  m.planar.speed_loop = loop;
  m.mujoco.options.speed_loop = loop;
  // The planar drive starts from a full battery: give the MuJoCo drive its open-circuit bus.
  m.mujoco.options.bus_voltage_v = sim::battery_ocv_v(params.battery, 1.0);
  return m;
}

// Steps the planar vehicle with a per-wheel speed loop; `each` is called after every step.
template <class Each>
void run_planar(sim::Vehicle& v, sim::SpeedLoop& loop, const sim::WheelSpeedSetpoints& sp, double duration_s,
                double dt_s, Each&& each) {
  const long n = std::lround(duration_s / dt_s);
  for (long k = 0; k < n; ++k) {
    v.step(loop.update(sp, v.state(), dt_s), dt_s);
    each(v.state());
  }
}

}  // namespace

std::string validate(const CrosscheckConfig& c) {
  auto bad = [](double v, double lo, double hi) { return !std::isfinite(v) || v < lo || v > hi; };
  if (bad(c.planar_dt_s, 1e-5, 0.01)) return "planar_dt_s must be in [1e-5, 0.01] s";
  if (!std::isfinite(c.planar_eps_mps) || c.planar_eps_mps > 1.0) return "planar_eps_mps must be <= 1 m/s";
  if (bad(c.mujoco_dt_s, 1e-5, 0.005)) return "mujoco_dt_s must be in [1e-5, 0.005] s";
  if (bad(c.mujoco_solref_s, 2.0 * c.mujoco_dt_s, 1.0)) return "mujoco_solref_s must be in [2 mujoco_dt_s, 1] s";
  if (bad(c.settle_s, 0.5, 1000.0)) return "settle_s must be in [0.5, 1000] s";
  if (bad(c.measure_s, 0.5, 1000.0)) return "measure_s must be in [0.5, 1000] s";
  if (c.bisection_steps < 1 || c.bisection_steps > 40) return "bisection_steps must be in [1, 40]";
  if (bad(c.slide_accel_mps2, 1e-5, 1.0)) return "slide_accel_mps2 must be in [1e-5, 1] m/s^2";
  if (bad(c.brake_speed_mps, 0.01, 1.4)) return "brake_speed_mps must be in [0.01, 1.4] m/s";
  if (bad(c.tip_payload_kg, 0.0, 100.0)) return "tip_payload_kg must be in [0, 100] kg";
  if (bad(c.tip_cog_offset_y_m, -0.2, 0.2)) return "tip_cog_offset_y_m must be in [-0.2, 0.2] m";
  return "";
}

// --- turns ----------------------------------------------------------------------------------------------------

TurnResult planar_turn(const PlanarSetup& s, double wl, double wr, double settle_s, double measure_s) {
  const sim::PlaneGround ground(s.friction_coeff, 0.0);
  sim::TurnOptions opt;
  opt.dt_s = s.dt_s;
  opt.speed_loop = s.speed_loop;
  const auto t0 = Clock::now();
  const sim::TurnMeasurement m = sim::measure_turn(s.params, ground, wl, wr, settle_s, measure_s, opt);
  TurnResult r;
  r.wall_s = seconds_since(t0);
  r.radius_m = m.radius_m;
  r.yaw_rate_radps = m.omega_radps;
  r.chi = m.chi;
  r.steps = std::lround(m.duration_s / s.dt_s);
  return r;
}

TurnResult mujoco_turn(const MujocoSetup& s, double wl, double wr, double settle_s, double measure_s) {
  MujocoRobot robot(s.params, s.options);
  robot.set_wheel_setpoints({wl, wl, wr, wr});
  const double dt = s.options.timestep_s;
  const long settle_steps = std::lround(settle_s / dt), measure_steps = std::max(1L, std::lround(measure_s / dt));
  const long sample_every = std::max(1L, std::lround(0.01 / dt));
  std::vector<double> xs, ys;
  xs.reserve(size_t(measure_steps / sample_every + 2));
  ys.reserve(xs.capacity());
  double sum_wl = 0, sum_wr = 0, yaw0 = 0, t0_s = 0;
  long lost = 0;
  const auto t0 = Clock::now();
  for (long k = 0; k < settle_steps + measure_steps; ++k) {
    robot.step();
    if (k + 1 == settle_steps || (settle_steps == 0 && k == 0)) {
      yaw0 = robot.yaw_rad();
      t0_s = robot.time_s();
    }
    if (k < settle_steps) continue;
    sum_wl += 0.5 * (robot.wheel_speed_radps(0) + robot.wheel_speed_radps(1));
    sum_wr += 0.5 * (robot.wheel_speed_radps(2) + robot.wheel_speed_radps(3));
    if (robot.contact_count() < 4) ++lost;
    if ((k - settle_steps) % sample_every == 0) {
      xs.push_back(robot.x_m());
      ys.push_back(robot.y_m());
    }
  }
  TurnResult r;
  r.wall_s = seconds_since(t0);
  r.steps = settle_steps + measure_steps;
  const sim::CircleFit fit = sim::fit_circle(xs, ys);
  r.radius_m = fit.ok ? fit.radius_m : std::numeric_limits<double>::infinity();
  r.yaw_rate_radps = (robot.yaw_rad() - yaw0) / (robot.time_s() - t0_s);
  const double n = double(measure_steps);
  r.contact_loss_fraction = double(lost) / n;
  const double rw = double(s.params.robot.wheel_radius_m), c = double(s.params.robot.track_m);
  r.chi = std::fabs(r.yaw_rate_radps) > 1e-9 ? rw * (sum_wr / n - sum_wl / n) / (c * r.yaw_rate_radps) : kNaN;
  return r;
}

// --- braking ----------------------------------------------------------------------------------------------------

double planar_braking_distance_m(const PlanarSetup& s, double speed_mps) {
  const sim::PlaneGround ground(s.friction_coeff, 0.0);
  sim::Vehicle v(s.params, ground);
  sim::SpeedLoop loop(s.speed_loop);
  const double w = speed_mps / double(s.params.robot.wheel_radius_m);
  run_planar(v, loop, sim::side_setpoints(w, w), 2.0, s.dt_s, [](const sim::VehicleState&) {});
  const double x0 = v.state().x_m, y0 = v.state().y_m;
  const long n = std::lround(3.0 / s.dt_s);
  for (long k = 0; k < n; ++k) {
    v.step(loop.update(sim::side_setpoints(0.0, 0.0), v.state(), s.dt_s), s.dt_s);
    if (std::hypot(v.state().vx_mps, v.state().vy_mps) < 1e-3) break;
  }
  return std::hypot(v.state().x_m - x0, v.state().y_m - y0);
}

double mujoco_braking_distance_m(const MujocoSetup& s, double speed_mps) {
  MujocoRobot robot(s.params, s.options);
  const double w = speed_mps / double(s.params.robot.wheel_radius_m);
  robot.set_wheel_setpoints({w, w, w, w});
  while (robot.time_s() < 2.0 - 0.5 * s.options.timestep_s) robot.step();
  const double x0 = robot.x_m(), y0 = robot.y_m();
  robot.set_wheel_setpoints({0.0, 0.0, 0.0, 0.0});
  const long n = std::lround(3.0 / s.options.timestep_s);
  for (long k = 0; k < n; ++k) {
    robot.step();
    if (std::hypot(robot.vx_world_mps(), robot.vy_world_mps()) < 1e-3) break;
  }
  return std::hypot(robot.x_m() - x0, robot.y_m() - y0);
}

// --- slopes -------------------------------------------------------------------------------------------------

bool planar_stays(const PlanarSetup& s, double angle_rad, bool cross, double accel_mps2) {
  const double grade = std::tan(angle_rad);
  const sim::PlaneGround ground(s.friction_coeff, 0.0, cross ? 0.0 : grade, cross ? grade : 0.0);
  sim::Vehicle v(s.params, ground);
  sim::SpeedLoop loop(s.speed_loop);
  const sim::WheelSpeedSetpoints zero = sim::side_setpoints(0.0, 0.0);
  run_planar(v, loop, zero, 1.5, s.dt_s, [](const sim::VehicleState&) {});
  const double v1 = std::hypot(v.state().vx_mps, v.state().vy_mps);
  run_planar(v, loop, zero, 1.0, s.dt_s, [](const sim::VehicleState&) {});
  const double v2 = std::hypot(v.state().vx_mps, v.state().vy_mps);
  if (v.state().tipped_over) return false;
  return (v2 - v1) / 1.0 <= accel_mps2;
}

bool mujoco_stays(const MujocoSetup& s, double angle_rad, bool cross, double accel_mps2) {
  MujocoRobot robot(s.params, s.options);
  robot.set_wheel_setpoints({0.0, 0.0, 0.0, 0.0});
  const double dt = s.options.timestep_s;
  bool tipped = false;
  double v1 = 0.0;
  const long n = std::lround(2.5 / dt), ramp = std::lround(1.0 / dt), mark = std::lround(1.5 / dt);
  for (long k = 0; k < n; ++k) {
    // Gravity turns onto the slope over the first second (quasi-static: no dynamic tipping).
    const double a = angle_rad * std::min(1.0, double(k) / double(ramp));
    robot.set_grades(cross ? 0.0 : std::tan(a), cross ? std::tan(a) : 0.0);
    robot.step();
    if (robot.tilt_rad() > kTipTilt_rad) tipped = true;
    if (k + 1 == mark) v1 = std::hypot(robot.vx_world_mps(), robot.vy_world_mps());
  }
  const double v2 = std::hypot(robot.vx_world_mps(), robot.vy_world_mps());
  if (tipped) return false;
  return (v2 - v1) / 1.0 <= accel_mps2;
}

// --- quasi-static turn --------------------------------------------------------------------------------------

QuasiStaticTurn quasi_static_turn(const sim::VehicleParams& p, double mu, double wl, double wr, double eps) {
  const auto& r = p.robot;
  const double a = 0.5 * double(r.axle_base_m), b = 0.5 * double(r.track_m), rw = double(r.wheel_radius_m);
  const double lambda = p.friction.lateral_ratio;
  const double weight = (double(r.mass_kg) + p.payload_mass_kg) * 9.80665;
  const double xs[4] = {a, -a, a, -a}, ys[4] = {b, b, -b, -b}, ws[4] = {wl, wl, wr, wr};
  double n[4];
  for (int i = 0; i < 4; ++i) {
    n[i] = 0.25 * weight * (1.0 + xs[i] * p.cog_offset_x_m / (a * a) + ys[i] * p.cog_offset_y_m / (b * b));
    if (!(n[i] > 0.0)) return QuasiStaticTurn{kNaN, kNaN, false};
  }
  // Residual: net force (x, y) and moment about the chassis centre of the four contacts at twist u = (v_x, v_y, ω),
  // for regularisation e.
  auto residual = [&](const double u[3], double e, double f[3]) {
    f[0] = f[1] = f[2] = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double sx = u[0] - u[2] * ys[i] - rw * ws[i], sy = u[1] + u[2] * xs[i];
      const double k = mu * n[i] / std::sqrt(sx * sx + sy * sy + e * e);
      const double fx = -k * sx, fy = -k * lambda * sy;
      f[0] += fx;
      f[1] += fy;
      f[2] += xs[i] * fy - ys[i] * fx;
    }
  };
  auto norm = [](const double f[3]) { return std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]); };
  auto det = [](const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  // Damped Newton from u at regularisation e; true when the residual is below 1e-10 W.
  auto newton = [&](double u[3], double e) {
    for (int it = 0; it < 300; ++it) {
      double f[3], jac[3][3];
      residual(u, e, f);
      if (norm(f) < 1e-10 * weight) return true;
      for (int k = 0; k < 3; ++k) {
        double up[3] = {u[0], u[1], u[2]}, fp[3];
        const double h = 1e-10 + 1e-7 * std::fabs(u[k]);
        up[k] += h;
        residual(up, e, fp);
        for (int i = 0; i < 3; ++i) jac[i][k] = (fp[i] - f[i]) / h;
      }
      const double d = det(jac);
      if (!(std::fabs(d) > 0.0)) return false;
      double step[3];
      for (int k = 0; k < 3; ++k) {  // Cramer's rule
        double m[3][3];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) m[i][j] = j == k ? -f[i] : jac[i][j];
        step[k] = det(m) / d;
      }
      double lam = 1.0, trial[3], ft[3];
      for (;;) {  // backtracking on |f|
        for (int k = 0; k < 3; ++k) trial[k] = u[k] + lam * step[k];
        residual(trial, e, ft);
        if (norm(ft) < norm(f) || lam < 1e-12) break;
        lam *= 0.5;
      }
      for (int k = 0; k < 3; ++k) u[k] = trial[k];
    }
    return false;
  };
  // Continuation in ε: the law is nearly non-smooth for small ε, so each decade starts from the previous solution.
  double u[3] = {0.5 * rw * (wl + wr), 0.0, rw * (wr - wl) / (2.0 * b * (1.0 + lambda * (a / b) * (a / b)))};
  QuasiStaticTurn out;
  double e = std::max(eps, 1e-2);
  for (;;) {
    out.converged = newton(u, e);
    if (!out.converged || e <= eps) break;
    e = std::max(eps, 0.1 * e);
  }
  if (!out.converged) return QuasiStaticTurn{kNaN, kNaN, false};
  out.yaw_rate_radps = u[2];
  out.radius_m = wl == -wr ? kNaN : std::hypot(u[0], u[1]) / std::fabs(u[2]);
  return out;
}

// --- speed -------------------------------------------------------------------------------------------------

double planar_steps_per_s(const PlanarSetup& s, long steps) {
  const sim::PlaneGround ground(s.friction_coeff, 0.0);
  sim::Vehicle v(s.params, ground);
  sim::SpeedLoop loop(s.speed_loop);
  const sim::WheelSpeedSetpoints sp = sim::side_setpoints(10.0, 12.0);
  const auto t0 = Clock::now();
  for (long k = 0; k < steps; ++k) v.step(loop.update(sp, v.state(), s.dt_s), s.dt_s);
  const double wall = seconds_since(t0);
  return double(steps) / wall;
}

double mujoco_steps_per_s(const MujocoSetup& s, long steps) {
  MujocoRobot robot(s.params, s.options);
  robot.set_wheel_setpoints({10.0, 10.0, 12.0, 12.0});
  const auto t0 = Clock::now();
  for (long k = 0; k < steps; ++k) robot.step();
  const double wall = seconds_since(t0);
  return double(steps) / wall;
}

// --- the whole cross-check ---------------------------------------------------------------------------------

namespace {

CrosscheckRow relative_row(const std::string& name, const std::string& unit, double planar, double mujoco,
                           double analytic, double goal_pct, const std::string& note = "") {
  CrosscheckRow r;
  r.experiment = name;
  r.unit = unit;
  r.planar = planar;
  r.mujoco = mujoco;
  r.analytic = analytic;
  r.diff = 100.0 * (planar - mujoco) / mujoco;
  r.diff_unit = "%";
  r.goal = goal_pct;
  r.pass = std::isnan(goal_pct) || (std::isfinite(r.diff) && std::fabs(r.diff) <= goal_pct);
  r.note = note;
  return r;
}

CrosscheckRow absolute_row(const std::string& name, const std::string& unit, double planar, double mujoco,
                           double analytic, double goal, const std::string& note = "") {
  CrosscheckRow r = relative_row(name, unit, planar, mujoco, analytic, kNaN, note);
  r.diff = planar - mujoco;
  r.diff_unit = unit;
  r.goal = goal;
  r.pass = std::isnan(goal) || (std::isfinite(r.diff) && std::fabs(r.diff) <= goal);
  return r;
}

}  // namespace

CrosscheckReport run_crosscheck(const sim::VehicleParams& params, double mu, const CrosscheckConfig& c,
                                const std::string& scenario_name) {
  const std::string bad = validate(c);
  if (!bad.empty()) throw std::invalid_argument("crosscheck: " + bad);
  const std::string bad_params = sim::validate(params);
  if (!bad_params.empty()) throw std::invalid_argument("crosscheck: " + bad_params);
  if (!(mu > 0.0) || !std::isfinite(mu)) throw std::invalid_argument("crosscheck: friction coefficient must be > 0");
  if (params.friction.lateral_ratio != 1.0)
    throw std::invalid_argument("crosscheck: friction.lateral_ratio must be 1 (the MuJoCo model's friction is isotropic), got " +
                                fmt(params.friction.lateral_ratio, 4));
  const auto t_start = Clock::now();
  const Models m = make_models(params, mu, c);
  CrosscheckReport rep;
  rep.scenario = scenario_name;
  rep.friction_coeff = mu;
  rep.planar_eps_mps = m.planar.params.friction.regularisation_mps;
  rep.planar_dt_s = c.planar_dt_s;
  rep.mujoco_dt_s = c.mujoco_dt_s;
  rep.mujoco_solref_s = c.mujoco_solref_s;
  rep.quick = c.quick;

  const auto& robot = params.robot;
  const double a = 0.5 * double(robot.axle_base_m), b = 0.5 * double(robot.track_m);
  const double chi0 = 1.0 + params.friction.lateral_ratio * (a / b) * (a / b);  // docs §6, low speed

  // Steady turns: (label, ω_L, ω_R, whether the CoG is moved, and where to). Analytic: the quasi-static turn (no
  // inertia: exact only as v ω → 0) of the same contact law at ε → 0 (1e-7 m/s), i.e. ideal Coulomb friction.
  struct TurnCase {
    const char* label;
    double wl, wr;
    bool move_cog;
    double cog_x_m, cog_y_m;  // CoG of robot + payload (m), replacing the scenario's, when move_cog
  };
  const std::vector<TurnCase> all_turns{
      {"turn 2.5/3 rad/s (x0.25)", 2.5, 3.0, false, 0.0, 0.0},
      {"turn 2.5/3 rad/s, CoG 40 mm forward", 2.5, 3.0, true, 0.04, 0.0},
      {"turn 2.5/3 rad/s, CoG 40 mm left", 2.5, 3.0, true, 0.0, 0.04},
      {"turn 5/6 rad/s (x0.5)", 5.0, 6.0, false, 0.0, 0.0},
      {"turn 10/12 rad/s (x1.0)", 10.0, 12.0, false, 0.0, 0.0},
      {"turn 8.5/9.5 rad/s (diff 1)", 8.5, 9.5, false, 0.0, 0.0},
      {"turn 7/11 rad/s (diff 4)", 7.0, 11.0, false, 0.0, 0.0},
      {"one side stopped 0/10 rad/s", 0.0, 10.0, false, 0.0, 0.0},
      {"pivot -10/10 rad/s", -10.0, 10.0, false, 0.0, 0.0}};
  // Quick: the low-speed turn, centred and with the CoG forward.
  const std::vector<TurnCase> turns(all_turns.begin(), c.quick ? all_turns.begin() + 2 : all_turns.end());
  for (const TurnCase& t : turns) {
    Models mt = m;
    if (t.move_cog) {
      for (sim::VehicleParams* p : {&mt.planar.params, &mt.mujoco.params}) {
        p->cog_offset_x_m = t.cog_x_m;
        p->cog_offset_y_m = t.cog_y_m;
      }
    }
    const TurnResult p = planar_turn(mt.planar, t.wl, t.wr, c.settle_s, c.measure_s);
    const TurnResult q = mujoco_turn(mt.mujoco, t.wl, t.wr, c.settle_s, c.measure_s);
    const QuasiStaticTurn an = quasi_static_turn(mt.planar.params, mu, t.wl, t.wr, 1e-7);
    const bool pivot = t.wl == -t.wr;
    if (!pivot)
      rep.rows.push_back(relative_row(std::string(t.label) + ": radius", "m", p.radius_m, q.radius_m, an.radius_m, 2.0));
    const std::string hop = q.contact_loss_fraction > 0.0
                                ? "MuJoCo: a wheel off the ground in " + fmt(100.0 * q.contact_loss_fraction, 1) +
                                      " % of the steps"
                                : "";
    rep.rows.push_back(relative_row(std::string(t.label) + ": yaw rate", "rad/s", p.yaw_rate_radps, q.yaw_rate_radps,
                                    an.yaw_rate_radps, 2.0, hop));
    // χ₀ = 1 + λ(a/b)² holds for equal wheel loads only (a centred CoG).
    const bool centred = params.cog_offset_x_m == 0.0 && params.cog_offset_y_m == 0.0;
    if (!t.move_cog) rep.rows.push_back(relative_row(std::string(t.label) + ": chi", "-", p.chi, q.chi, centred ? chi0 : kNaN, kNaN));
  }

  // Braking distance (no goal in the issue; the locked-wheel v²/(2μg) is only a lower bound here, since the
  // speed loop, not a brake, stops the wheels).
  {
    const double dp = planar_braking_distance_m(m.planar, c.brake_speed_mps);
    const double dm = mujoco_braking_distance_m(m.mujoco, c.brake_speed_mps);
    const double g = m.mujoco.options.gravity_mps2;
    rep.rows.push_back(relative_row("braking from " + fmt(c.brake_speed_mps, 2) + " m/s, setpoint 0", "mm", 1e3 * dp,
                                    1e3 * dm, 1e3 * c.brake_speed_mps * c.brake_speed_mps / (2.0 * mu * g), kNaN,
                                    "analytic = locked wheels from the start"));
  }

  // Slide grade: nose uphill, wheels commanded to 0.
  {
    const double ap = bisect_angle_rad(
        [&](double th) { return planar_stays(m.planar, th, false, c.slide_accel_mps2); }, c.bisection_steps);
    const double am = bisect_angle_rad(
        [&](double th) { return mujoco_stays(m.mujoco, th, false, c.slide_accel_mps2); }, c.bisection_steps);
    // Whichever comes first: sliding at atan μ, or tipping back over the rear axle at atan((a + x_c)/h).
    const double tip_back = std::atan((a + params.cog_offset_x_m) / double(robot.cog_height_m));
    rep.rows.push_back(absolute_row("slide grade, nose uphill", "deg", ap / kDeg, am / kDeg,
                                    std::min(std::atan(mu), tip_back) / kDeg, 1.0,
                                    std::atan(mu) <= tip_back ? "analytic atan(mu): it slides"
                                                              : "analytic atan((a + x_c)/h): it tips back first"));
  }

  // Tip-over: cross slope, left side up, CoG offset downhill (right).
  {
    Models tip = m;
    for (sim::VehicleParams* p : {&tip.planar.params, &tip.mujoco.params}) {
      p->payload_mass_kg = c.tip_payload_kg;
      p->cog_offset_y_m = c.tip_cog_offset_y_m;
    }
    const double h = double(robot.cog_height_m);
    const double analytic = std::atan((b + c.tip_cog_offset_y_m) / h);  // y_c* = −b + h tan θ (docs §5)
    const double ap = bisect_angle_rad(
        [&](double th) { return planar_stays(tip.planar, th, true, c.slide_accel_mps2); }, c.bisection_steps);
    const double am = bisect_angle_rad(
        [&](double th) { return mujoco_stays(tip.mujoco, th, true, c.slide_accel_mps2); }, c.bisection_steps);
    rep.rows.push_back(absolute_row("tip-over cross slope, CoG " + fmt(1e3 * c.tip_cog_offset_y_m, 0) + " mm, +" +
                                        fmt(c.tip_payload_kg, 1) + " kg",
                                    "deg", ap / kDeg, am / kDeg, analytic / kDeg, 1.0, "analytic atan((b + y_c)/h)"));
  }

  // Steps per second, same turn, same run.
  {
    const long n = c.quick ? 20000 : 200000;
    const double sp = planar_steps_per_s(m.planar, n);
    const double sm = mujoco_steps_per_s(m.mujoco, n);
    CrosscheckRow r = relative_row("steps per second (10/12 turn, speed loop incl.)", "steps/s", sp, sm, kNaN, kNaN,
                                   "diff = planar / MuJoCo");
    r.diff = sp / sm;
    r.diff_unit = "x";
    rep.rows.push_back(r);
  }

  if (c.convergence && !c.quick) {
    // Planar: ε and dt at the 10/12 turn; MuJoCo: dt and the wheel spring at the 10/12 turn and the tip angle.
    auto add = [&](const char* study, double par, const char* unit, const char* qty, double value) {
      rep.convergence.push_back(ConvergencePoint{study, par, unit, qty, value});
    };
    for (double eps : {16e-3, 1e-3, 1e-5}) {
      PlanarSetup ps = m.planar;
      ps.params.friction.regularisation_mps = eps;
      const TurnResult t = planar_turn(ps, 10.0, 12.0, c.settle_s, c.measure_s);
      add("planar eps", 1e3 * eps, "mm/s", "radius 10/12 (m)", t.radius_m);
      add("planar eps", 1e3 * eps, "mm/s", "yaw rate 10/12 (rad/s)", t.yaw_rate_radps);
      const TurnResult t4 = planar_turn(ps, 7.0, 11.0, c.settle_s, c.measure_s);
      add("planar eps", 1e3 * eps, "mm/s", "radius 7/11 (m)", t4.radius_m);
      add("planar eps", 1e3 * eps, "mm/s", "braking distance (mm)", 1e3 * planar_braking_distance_m(ps, c.brake_speed_mps));
    }
    for (double eps : {1e-3, 1e-4, 1e-5, 1e-6}) {
      PlanarSetup ps = m.planar;
      ps.params.friction.regularisation_mps = eps;
      ps.params.cog_offset_x_m = 0.04;
      ps.params.cog_offset_y_m = 0.0;
      add("planar eps", 1e3 * eps, "mm/s", "radius 2.5/3, CoG 40 mm forward (m)",
          planar_turn(ps, 2.5, 3.0, c.settle_s, c.measure_s).radius_m);
      add("planar eps", 1e3 * eps, "mm/s", "same, quasi-static solution (m)",
          quasi_static_turn(ps.params, mu, 2.5, 3.0, eps).radius_m);
    }
    for (int it : {0, 5, 10, 50}) {
      MujocoSetup ms = m.mujoco;
      ms.options.noslip_iterations = it;
      add("mujoco noslip", it, "iterations", "chi 2.5/3 (-)", mujoco_turn(ms, 2.5, 3.0, c.settle_s, c.measure_s).chi);
      MujocoSetup mf = ms;
      mf.params.cog_offset_x_m = 0.04;
      mf.params.cog_offset_y_m = 0.0;
      add("mujoco noslip", it, "iterations", "radius 2.5/3, CoG 40 mm forward (m)",
          mujoco_turn(mf, 2.5, 3.0, c.settle_s, c.measure_s).radius_m);
      add("mujoco noslip", it, "iterations", "braking distance (mm)", 1e3 * mujoco_braking_distance_m(ms, c.brake_speed_mps));
      add("mujoco noslip", it, "iterations", "pivot yaw rate (rad/s)",
          mujoco_turn(ms, -10.0, 10.0, c.settle_s, c.measure_s).yaw_rate_radps);
    }
    for (double dt : {2e-3, 1e-3, 5e-4, 2.5e-4}) {
      PlanarSetup ps = m.planar;
      ps.dt_s = dt;
      add("planar dt", 1e3 * dt, "ms", "radius 10/12 (m)", planar_turn(ps, 10.0, 12.0, c.settle_s, c.measure_s).radius_m);
      add("planar dt", 1e3 * dt, "ms", "braking distance (mm)", 1e3 * planar_braking_distance_m(ps, c.brake_speed_mps));
    }
    Models tip = m;
    for (sim::VehicleParams* p : {&tip.planar.params, &tip.mujoco.params}) {
      p->payload_mass_kg = c.tip_payload_kg;
      p->cog_offset_y_m = c.tip_cog_offset_y_m;
    }
    for (double dt : {2e-3, 1e-3, 5e-4, 2.5e-4}) {
      MujocoSetup ms = m.mujoco;
      ms.options.timestep_s = dt;
      const TurnResult t = mujoco_turn(ms, 10.0, 12.0, c.settle_s, c.measure_s);
      add("mujoco dt", 1e3 * dt, "ms", "radius 10/12 (m)", t.radius_m);
      add("mujoco dt", 1e3 * dt, "ms", "yaw rate 10/12 (rad/s)", t.yaw_rate_radps);
      add("mujoco dt", 1e3 * dt, "ms", "braking distance (mm)", 1e3 * mujoco_braking_distance_m(ms, c.brake_speed_mps));
      MujocoSetup mt = tip.mujoco;
      mt.options.timestep_s = dt;
      add("mujoco dt", 1e3 * dt, "ms", "tip angle (deg)",
          bisect_angle_rad([&](double th) { return mujoco_stays(mt, th, true, c.slide_accel_mps2); }, c.bisection_steps) /
              kDeg);
    }
    for (double tc : {0.04, 0.02, 0.01, 0.005}) {
      // Contact stiffness: the static penetration (∝ tc²) shortens the rolling radius (the contact point is the
      // midpoint of the penetration), which scales the yaw rate at fixed wheel speeds.
      MujocoSetup ms = m.mujoco;
      ms.options.solref_timeconst_s = tc;
      ms.options.timestep_s = std::min(ms.options.timestep_s, 0.5 * tc);
      const TurnResult t = mujoco_turn(ms, 2.5, 3.0, c.settle_s, c.measure_s);
      add("mujoco solref", 1e3 * tc, "ms", "yaw rate 2.5/3 (rad/s)", t.yaw_rate_radps);
      add("mujoco solref", 1e3 * tc, "ms", "chi 2.5/3 (-)", t.chi);
      add("mujoco solref", 1e3 * tc, "ms", "pivot yaw rate (rad/s)", mujoco_turn(ms, -10.0, 10.0, c.settle_s, c.measure_s).yaw_rate_radps);
    }
    for (double k : {5e3, 15e3, 50e3, 150e3}) {
      MujocoSetup ms = m.mujoco;
      ms.options.spring_stiffness_npm = k;
      add("mujoco spring", 1e-3 * k, "kN/m", "radius 10/12 (m)", mujoco_turn(ms, 10.0, 12.0, c.settle_s, c.measure_s).radius_m);
      MujocoSetup mt = tip.mujoco;
      mt.options.spring_stiffness_npm = k;
      add("mujoco spring", 1e-3 * k, "kN/m", "tip angle (deg)",
          bisect_angle_rad([&](double th) { return mujoco_stays(mt, th, true, c.slide_accel_mps2); }, c.bisection_steps) /
              kDeg);
    }
  }
  rep.wall_s = seconds_since(t_start);
  return rep;
}

std::string to_markdown(const CrosscheckReport& rep) {
  std::ostringstream o;
  o << "Cross-check of the planar model against MuJoCo " << mjVERSION_HEADER / 100 << "." << (mjVERSION_HEADER / 10) % 10
    << "." << mjVERSION_HEADER % 10 << ", scenario " << (rep.scenario.empty() ? "-" : rep.scenario) << ": mu "
    << fmt(rep.friction_coeff, 3) << ", planar eps " << fmt(1e3 * rep.planar_eps_mps, 3) << " mm/s, planar dt "
    << fmt(1e3 * rep.planar_dt_s, 3) << " ms, MuJoCo dt " << fmt(1e3 * rep.mujoco_dt_s, 3) << " ms, MuJoCo solref "
    << fmt(1e3 * rep.mujoco_solref_s, 3) << " ms"
    << (rep.quick ? " (quick)" : "") << "; " << fmt(rep.wall_s, 1) << " s wall.\n\n"
    << "| experiment | unit | planar | MuJoCo | analytic | diff | goal | pass | note |\n"
    << "|---|---|---|---|---|---|---|---|---|\n";
  for (const CrosscheckRow& r : rep.rows) {
    const int prec = r.unit == "steps/s" ? 0 : r.unit == "mm" || r.unit == "deg" ? 2 : 4;
    const bool rel = r.diff_unit == "%", ratio = r.diff_unit == "x";
    o << "| " << r.experiment << " | " << r.unit << " | " << fmt(r.planar, prec) << " | " << fmt(r.mujoco, prec) << " | "
      << fmt(r.analytic, prec) << " | "
      << (ratio ? fmt(r.diff, 1) + " x" : (r.diff >= 0 ? "+" : "") + fmt(r.diff, 2) + (rel ? " %" : " " + r.unit))
      << " | " << (std::isnan(r.goal) ? std::string("—") : fmt(r.goal, 0) + (rel ? " %" : " " + r.unit)) << " | "
      << (std::isnan(r.goal) ? "—" : r.pass ? "yes" : "**no**") << " | " << r.note << " |\n";
  }
  if (!rep.convergence.empty()) {
    o << "\nConvergence (each value is one run; the other constants as above):\n\n"
      << "| study | parameter | quantity | value |\n|---|---|---|---|\n";
    for (const ConvergencePoint& p : rep.convergence)
      o << "| " << p.study << " | " << fmt(p.parameter, 3) << " " << p.parameter_unit << " | " << p.quantity << " | "
        << fmt(p.value, 6) << " |\n";
  }
  return o.str();
}

}  // namespace crosscheck
