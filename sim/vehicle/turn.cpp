#include "sim/vehicle/turn.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sim {

CircleFit fit_circle(const std::vector<double>& xs, const std::vector<double>& ys) {
  CircleFit out;
  const size_t n = xs.size();
  if (n < 3 || ys.size() != n) return out;
  // Centre the data for conditioning.
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) {
    mx += xs[i];
    my += ys[i];
  }
  mx /= double(n);
  my /= double(n);
  // Kåsa: x² + y² + D x + E y + F = 0 in the least-squares sense.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const double x = xs[i] - mx, y = ys[i] - my;
    const Eigen::Vector3d row(x, y, 1.0);
    ata += row * row.transpose();
    atb -= row * (x * x + y * y);
  }
  Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success) return out;
  const Eigen::Vector3d def = ldlt.solve(atb);
  double cx = -0.5 * def(0), cy = -0.5 * def(1);
  double r2 = cx * cx + cy * cy - def(2);
  if (!std::isfinite(r2) || r2 <= 0.0 || !std::isfinite(cx) || !std::isfinite(cy)) return out;
  double r = std::sqrt(r2);
  // Gauss–Newton on the geometric residuals ‖p − c‖ − r.
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < n; ++i) {
      const double dx = xs[i] - mx - cx, dy = ys[i] - my - cy;
      const double d = std::hypot(dx, dy);
      if (!(d > 0.0)) continue;
      const Eigen::Vector3d jrow(-dx / d, -dy / d, -1.0);
      const double res = d - r;
      jtj += jrow * jrow.transpose();
      jtr += jrow * res;
    }
    const Eigen::Vector3d step = jtj.ldlt().solve(-jtr);
    if (!step.allFinite()) break;
    cx += step(0);
    cy += step(1);
    r += step(2);
    if (step.norm() < 1e-12 * (1.0 + r)) break;
  }
  double ss = 0;
  for (size_t i = 0; i < n; ++i) {
    const double res = std::hypot(xs[i] - mx - cx, ys[i] - my - cy) - r;
    ss += res * res;
  }
  out.center_x_m = cx + mx;
  out.center_y_m = cy + my;
  out.radius_m = std::fabs(r);
  out.rms_m = std::sqrt(ss / double(n));
  out.ok = std::isfinite(out.radius_m);
  return out;
}

TurnMeasurement measure_turn(const VehicleParams& params, const Ground& ground, double omega_left,
                             double omega_right, double settle_s, double measure_s, const TurnOptions& opt) {
  if (!std::isfinite(omega_left) || !std::isfinite(omega_right))
    throw std::invalid_argument("measure_turn: wheel-speed setpoints must be finite");
  if (!(settle_s >= 0.0) || !(measure_s > 0.0) || !std::isfinite(settle_s + measure_s))
    throw std::invalid_argument("measure_turn: need settle_s >= 0 and measure_s > 0");
  if (!(opt.dt_s > 0.0) || !std::isfinite(opt.dt_s)) throw std::invalid_argument("measure_turn: dt_s must be > 0");
  Vehicle vehicle(params, ground, 0.0, 0.0, 0.0, opt.soc);
  SpeedLoop loop(opt.speed_loop);
  const WheelSpeedSetpoints sp = side_setpoints(omega_left, omega_right);

  TurnMeasurement m;
  m.setpoint_left_radps = omega_left;
  m.setpoint_right_radps = omega_right;
  const double r_w = params.robot.wheel_radius_m, c = params.robot.track_m;
  const double v_kin = 0.5 * r_w * (omega_left + omega_right);
  const double w_kin = r_w * (omega_right - omega_left) / c;
  m.kinematic_radius_m = w_kin != 0.0 ? v_kin / w_kin : std::numeric_limits<double>::infinity();
  // Kinematic circle from the start pose (origin, heading +x): centre (0, R_kin).
  const double kin_r = m.kinematic_radius_m;

  const long settle_steps = std::lround(settle_s / opt.dt_s);
  const long measure_steps = std::max(1L, std::lround(measure_s / opt.dt_s));
  const long sample_every = std::max(1L, std::lround(opt.sample_period_s / opt.dt_s));
  std::vector<double> px, py;
  px.reserve(size_t(measure_steps / sample_every + 2));
  py.reserve(px.capacity());
  double sum_vx = 0, sum_vy = 0, sum_w = 0, sum_wl = 0, sum_wr = 0, sum_ay = 0;
  double max_dev = 0;
  for (long k = 0; k < settle_steps + measure_steps; ++k) {
    vehicle.step(loop.update(sp, vehicle.state(), opt.dt_s), opt.dt_s);
    const VehicleState& s = vehicle.state();
    const double dev = std::isfinite(kin_r) ? std::fabs(std::hypot(s.x_m, s.y_m - kin_r) - std::fabs(kin_r))
                                            : std::fabs(s.y_m);
    if (dev > max_dev) max_dev = dev;
    if (k % sample_every == 0) {
      m.path_t_s.push_back(s.time_s);
      m.path_x_m.push_back(s.x_m);
      m.path_y_m.push_back(s.y_m);
      m.path_yaw_rate_radps.push_back(s.omega_radps);
    }
    if (k < settle_steps) continue;
    sum_vx += s.vx_mps;
    sum_vy += s.vy_mps;
    sum_w += s.omega_radps;
    sum_wl += 0.5 * (s.wheel_speed_radps[0] + s.wheel_speed_radps[1]);
    sum_wr += 0.5 * (s.wheel_speed_radps[2] + s.wheel_speed_radps[3]);
    sum_ay += s.vx_mps * s.omega_radps;
    if ((k - settle_steps) % sample_every == 0) {
      px.push_back(s.x_m);
      py.push_back(s.y_m);
    }
  }
  const double n = double(measure_steps);
  m.vx_mps = sum_vx / n;
  m.vy_mps = sum_vy / n;
  m.omega_radps = sum_w / n;
  m.wheel_left_radps = sum_wl / n;
  m.wheel_right_radps = sum_wr / n;
  m.lateral_accel_mps2 = sum_ay / n;
  m.max_lateral_deviation_m = max_dev;
  m.duration_s = double(settle_steps + measure_steps) * opt.dt_s;
  m.tipped_over = vehicle.state().tipped_over;
  const CircleFit fit = fit_circle(px, py);
  m.radius_m = fit.ok ? fit.radius_m : std::numeric_limits<double>::infinity();
  m.fit_rms_m = fit.ok ? fit.rms_m : std::numeric_limits<double>::quiet_NaN();
  if (std::fabs(m.omega_radps) > 1e-9) {
    m.icr_y_left_m = (m.vx_mps - r_w * m.wheel_left_radps) / m.omega_radps;
    m.icr_y_right_m = (m.vx_mps - r_w * m.wheel_right_radps) / m.omega_radps;
    m.icr_x_v_m = -m.vy_mps / m.omega_radps;
    m.chi = (m.icr_y_left_m - m.icr_y_right_m) / c;
  } else {
    m.icr_y_left_m = m.icr_y_right_m = m.icr_x_v_m = m.chi = std::numeric_limits<double>::quiet_NaN();
  }
  return m;
}

}  // namespace sim
