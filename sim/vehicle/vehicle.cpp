#include "sim/vehicle/vehicle.h"

#include <cmath>
#include <stdexcept>


namespace sim {
namespace {

// Limits the step-to-step growth factor used to extrapolate a slip magnitude (see Vehicle::step).
double clamp_growth(double r) { return r < 0.5 ? 0.5 : (r > 2.0 ? 2.0 : r); }

constexpr double kG = core::kStandardGravity_mps2;  // standard gravity (m/s²)

bool finite(double x) { return std::isfinite(x); }

// Solves the 3×3 system A x = r by Cramer's rule (A is well conditioned: mass matrix / dt plus positive
// damping plus a skew-symmetric gyroscopic part).
void solve3(const double a[3][3], const double r[3], double x[3]) {
  const double c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
  const double c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
  const double c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
  const double det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
  const double inv = 1.0 / det;
  const double c10 = a[0][2] * a[2][1] - a[0][1] * a[2][2];
  const double c11 = a[0][0] * a[2][2] - a[0][2] * a[2][0];
  const double c12 = a[0][1] * a[2][0] - a[0][0] * a[2][1];
  const double c20 = a[0][1] * a[1][2] - a[0][2] * a[1][1];
  const double c21 = a[0][2] * a[1][0] - a[0][0] * a[1][2];
  const double c22 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  // x = adj(A) r / det, adj(A)[i][j] = cofactor[j][i].
  x[0] = (c00 * r[0] + c10 * r[1] + c20 * r[2]) * inv;
  x[1] = (c01 * r[0] + c11 * r[1] + c21 * r[2]) * inv;
  x[2] = (c02 * r[0] + c12 * r[1] + c22 * r[2]) * inv;
}

SupportGeometry support_geometry(const VehicleParams& p) {
  return SupportGeometry{0.5 * double(p.robot.axle_base_m), 0.5 * double(p.robot.track_m), p.cog_offset_x_m,
                         p.cog_offset_y_m, double(p.robot.cog_height_m)};
}

}  // namespace

std::string validate(const VehicleParams& p) {
  const core::ParamError e = core::validate(p.robot);
  // robot.motor is not used by the simulator, so its own errors are not reported here.
  if (e != core::ParamError::kOk && e < core::ParamError::kMotorResistance)
    return std::string("robot.") + core::param_error_name(e) + " is invalid";
  std::string m = validate(p.drivetrain);
  if (!m.empty()) return m;
  m = validate(p.friction);
  if (!m.empty()) return m;
  m = validate(p.battery);
  if (!m.empty()) return m;
  if (!finite(p.payload_mass_kg) || p.payload_mass_kg < 0) return "payload_mass_kg must be finite and >= 0";
  if (!finite(p.cog_offset_x_m) || std::fabs(p.cog_offset_x_m) > 0.5 * p.robot.length_m)
    return "cog_offset_x_m must be finite and within the chassis length";
  if (!finite(p.cog_offset_y_m) || std::fabs(p.cog_offset_y_m) > 0.5 * p.robot.width_m)
    return "cog_offset_y_m must be finite and within the chassis width";
  if (!finite(p.yaw_inertia_kgm2) || p.yaw_inertia_kgm2 < 0) return "yaw_inertia_kgm2 must be finite and >= 0";
  if (!finite(p.load_transfer_tau_s) || p.load_transfer_tau_s < 0)
    return "load_transfer_tau_s must be finite and >= 0";
  if (!(p.contact_tolerance > 0.0 && p.contact_tolerance < 1.0)) return "contact_tolerance must be in (0, 1)";
  if (p.contact_max_iterations < 0) return "contact_max_iterations must be >= 0";
  return "";
}

double roll_rad(const VehicleState& s) {
  // y_B,z / n_z = g_left / sqrt(1 + g_fwd²) (docs/vehicle-model.md, "Contact plane").
  return std::atan(s.grade_left / std::sqrt(1.0 + s.grade_forward * s.grade_forward));
}

double pitch_rad(const VehicleState& s) { return -std::atan(s.grade_forward); }

Eigen::Matrix3d rotation_WB(const VehicleState& s) {
  const double gf = s.grade_forward, gl = s.grade_left;
  const double kx = 1.0 / std::sqrt(1.0 + gf * gf), kn = 1.0 / std::sqrt(1.0 + gf * gf + gl * gl);
  Eigen::Matrix3d r_yaw_b;  // body axes in the yaw-aligned frame
  r_yaw_b.col(0) << kx, 0.0, kx * gf;
  r_yaw_b.col(1) << -kn * kx * gf * gl, kn * kx * (1.0 + gf * gf), kn * kx * gl;
  r_yaw_b.col(2) << -kn * gf, -kn * gl, kn;
  Eigen::Matrix3d r_w_yaw;
  r_w_yaw << s.cos_yaw, -s.sin_yaw, 0.0, s.sin_yaw, s.cos_yaw, 0.0, 0.0, 0.0, 1.0;
  return r_w_yaw * r_yaw_b;
}

Vehicle::Vehicle(const VehicleParams& params, const Ground& ground, double x_m, double y_m, double yaw_rad,
                 double soc)
    : p_(params), ground_(&ground), force_angle_(support_geometry(params)) {
  const std::string err = validate(params);
  if (!err.empty()) throw std::invalid_argument("VehicleParams: " + err);
  support_ = support_geometry(params);
  mass_ = double(p_.robot.mass_kg) + p_.payload_mass_kg;
  inertia_ = p_.yaw_inertia_kgm2 > 0 ? p_.yaw_inertia_kgm2
                                     : mass_ * (double(p_.robot.length_m) * p_.robot.length_m +
                                                double(p_.robot.width_m) * p_.robot.width_m) / 12.0;
  wheel_r_ = p_.robot.wheel_radius_m;
  gear_ = p_.drivetrain.motor.gear_ratio;
  rho_ = wheel_r_ / gear_;
  wheel_inertia_ = sim::wheel_side_inertia_kgm2(p_.drivetrain);
  wheel_positions(support_.half_axle_base_m, support_.half_track_m, wx_, wy_);
  disc_ = drivetrain_discretize(p_.drivetrain, kVehicleDefaultDt_s);
  reset(x_m, y_m, yaw_rad, soc);
}

void Vehicle::set_yaw(double yaw_rad) {
  s_.yaw_rad = yaw_rad;
  s_.cos_yaw = std::cos(yaw_rad);
  s_.sin_yaw = std::sin(yaw_rad);
}

void Vehicle::set_state(const VehicleState& state) {
  s_ = state;
  set_yaw(state.yaw_rad);
}

void Vehicle::resolve_contact(const Eigen::Vector2d& normal_W, double depth_m) {
  VehicleState& v = s_;
  v.x_m += normal_W.x() * depth_m;
  v.y_m += normal_W.y() * depth_m;
  Eigen::Vector2d vw(v.cos_yaw * v.vx_mps - v.sin_yaw * v.vy_mps, v.sin_yaw * v.vx_mps + v.cos_yaw * v.vy_mps);
  const double vn = vw.dot(normal_W);
  if (vn < 0) vw -= vn * normal_W;
  v.vx_mps = v.cos_yaw * vw.x() + v.sin_yaw * vw.y();
  v.vy_mps = -v.sin_yaw * vw.x() + v.cos_yaw * vw.y();
}

void Vehicle::reset(double x_m, double y_m, double yaw_rad, double soc) {
  if (!finite(x_m) || !finite(y_m) || !finite(yaw_rad)) throw std::invalid_argument("Vehicle::reset: non-finite pose");
  if (!(soc >= 0.0 && soc <= 1.0)) throw std::invalid_argument("Vehicle::reset: soc must be in [0, 1]");
  s_ = VehicleState{};
  for (int i = 0; i < 4; ++i) prev_slip_[i] = prev_rim_[i] = 0.0;
  s_.x_m = x_m;
  s_.y_m = y_m;
  s_.soc = soc;
  set_yaw(yaw_rad);
  sense_ground();
  update_loads_and_margin();
  s_.bus_voltage_v = battery_bus_voltage_v(p_.battery, soc, 0.0);
  s_.bus_current_a = p_.battery.quiescent_current_a;
  s_.specific_force_B_mps2 = {{-g_plane_[0], -g_plane_[1], -g_plane_[2]}};
}

void Vehicle::sense_ground() {
  const double c = s_.cos_yaw, sn = s_.sin_yaw;
  double z[4];
  for (int i = 0; i < 4; ++i) {
    const GroundContact gc = ground_->at(s_.x_m + c * wx_[i] - sn * wy_[i], s_.y_m + sn * wx_[i] + c * wy_[i]);
    z[i] = gc.height_m;
    s_.mu[i] = gc.friction_coeff;
    crr_[i] = gc.rolling_resistance_coeff;
  }
  // Least-squares plane z = z0 + g_f x + g_l y through the four contacts (x, y in the yaw frame).
  const double a = support_.half_axle_base_m, b = support_.half_track_m;
  const double gf = ((z[0] + z[2]) - (z[1] + z[3])) / (4.0 * a);
  const double gl = ((z[0] + z[1]) - (z[2] + z[3])) / (4.0 * b);
  s_.z_m = 0.25 * (z[0] + z[1] + z[2] + z[3]);
  s_.grade_forward = gf;
  s_.grade_left = gl;
  // Body axes: x_B = kx (1, 0, g_f), n = kn (−g_f, −g_l, 1), y_B = n × x_B = kn kx (−g_f g_l, 1 + g_f², g_l).
  plane_kx_ = 1.0 / std::sqrt(1.0 + gf * gf);
  plane_kn_ = 1.0 / std::sqrt(1.0 + gf * gf + gl * gl);
  g_plane_[0] = -kG * gf * plane_kx_;
  g_plane_[1] = -kG * plane_kn_ * plane_kx_ * gl;
  g_plane_[2] = -kG * plane_kn_;
}

void Vehicle::update_loads_and_margin() {
  const Eigen::Vector3d f_r(mass_ * (g_plane_[0] - s_.cog_accel_filtered_mps2[0]),
                            mass_ * (g_plane_[1] - s_.cog_accel_filtered_mps2[1]), mass_ * g_plane_[2]);
  const SupportLoads loads = support_loads(support_, f_r);
  s_.normal_n = loads.normal_n;
  s_.lifted_wheel = loads.lifted_wheel;
  const ForceAngleMargin m = force_angle_.evaluate(f_r);
  s_.stability_margin_nm = m.margin_nm;
  s_.stability_angle_rad = m.min_angle_rad;
  s_.critical_edge = m.critical_edge;
}

double Vehicle::kinetic_energy_j() const {
  const double xc = p_.cog_offset_x_m, yc = p_.cog_offset_y_m;
  const double vcx = s_.vx_mps - s_.omega_radps * yc, vcy = s_.vy_mps + s_.omega_radps * xc;
  double e = 0.5 * mass_ * (vcx * vcx + vcy * vcy) + 0.5 * inertia_ * s_.omega_radps * s_.omega_radps;
  for (int i = 0; i < 4; ++i) e += 0.5 * wheel_inertia_ * s_.wheel_speed_radps[i] * s_.wheel_speed_radps[i];
  return e;
}

void Vehicle::step(const VehicleInput& in, double dt) {
  if (!(dt > 0.0) || !finite(dt)) throw std::invalid_argument("Vehicle::step: dt_s must be finite and > 0");
  if (dt != disc_.dt_s) disc_ = drivetrain_discretize(p_.drivetrain, dt);
  s_.time_s += dt;
  if (s_.tipped_over) return;

  // 1. Ground under the wheels, plane, gravity in the plane frame, loads and tip-over margin.
  sense_ground();
  update_loads_and_margin();
  if (s_.stability_margin_nm < 0.0) {
    // Tipped: latch, stop driving and freeze the pose.
    s_.tipped_over = true;
    s_.vx_mps = s_.vy_mps = s_.omega_radps = s_.omega_dot_radps2 = 0.0;
    s_.wheel_speed_radps = {};
    s_.motor_current_a = {};
    s_.motor_voltage_v = {};
    s_.force_x_n = {};
    s_.force_y_n = {};
    s_.slip_x_mps = {};
    s_.slip_y_mps = {};
    s_.stiction_x_m = {};
    s_.stiction_y_m = {};
    s_.motor_power_w = 0.0;
    s_.contact_solves = 0;
    return;
  }

  // 2. Bus voltage from the previous step's motor power, and saturated terminal voltages.
  bool collapsed = false;
  const double v_bus = battery_bus_voltage_v(p_.battery, s_.soc, s_.motor_power_w, &collapsed);
  s_.bus_voltage_v = v_bus;
  s_.battery_collapsed = collapsed;

  const double vx = s_.vx_mps, vy = s_.vy_mps, w = s_.omega_radps;
  const double xc = p_.cog_offset_x_m, yc = p_.cog_offset_y_m;
  const double m = mass_;
  const double inv_dt = 1.0 / dt;
  const double g = gear_, rho = rho_;
  const double eps = p_.friction.regularisation_mps, lat = p_.friction.lateral_ratio;
  const double eps_r = p_.friction.rolling_regularisation_mps;
  const DrivetrainDiscrete& d = disc_;
  // Static friction: the law acts on s_eff = s⁺ (1 + dt/τ) + z/τ (z the deflection at the start of the
  // step, z⁺ = z + dt s⁺), so a fixed damping kc gives the force −kc s_eff = −kc' s⁺ + c0 with
  // kc' = kc (1 + dt/τ) and c0 = −kc z/τ: still linear in the unknowns for each solve.
  const double tau_s = p_.friction.stiction_time_s;
  const double inv_tau = tau_s > 0.0 ? 1.0 / tau_s : 0.0;
  const double k_eff = 1.0 + dt * inv_tau;
  double zx[4], zy[4];
  for (int i = 0; i < 4; ++i) {
    zx[i] = tau_s > 0.0 ? s_.stiction_x_m[i] * inv_tau : 0.0;  // z/τ (m/s)
    zy[i] = tau_s > 0.0 ? s_.stiction_y_m[i] * inv_tau : 0.0;
  }

  // 3. Per wheel: saturated voltage, the motor's free response over the step (no load torque), the
  //    Coulomb limits μN and C_rr N R², and first guesses of the contact damping kc = μN/|s⁺|_ε and the
  //    rolling damping cr = C_rr N R²/|Rω⁺|_εr. The guesses extrapolate |s|_ε and |Rω|_εr geometrically
  //    from the last two steps (growth factor limited to [1/2, 2]), which makes a smoothly accelerating
  //    or sliding contact consistent at the first solve; the iteration below corrects them anyway.
  double u[4], free_speed[4], mun[4], rrl[4], kc[4], cr[4];
  for (int i = 0; i < 4; ++i) {
    double cmd = in.voltage_v[i];
    if (!finite(cmd)) cmd = 0.0;
    cmd = cmd > v_bus ? v_bus : (cmd < -v_bus ? -v_bus : cmd);
    u[i] = in.hold[i] ? 0.0 : cmd;
    const double wi = s_.wheel_speed_radps[i];
    const double n = s_.normal_n[i] > 0.0 ? s_.normal_n[i] : 0.0;
    mun[i] = s_.mu[i] * n;
    rrl[i] = in.hold[i] ? 0.0 : crr_[i] * n * wheel_r_ * wheel_r_;
    const double sx = vx - w * wy_[i] - wheel_r_ * wi;
    const double sy = vy + w * wx_[i];
    const double rim = wheel_r_ * wi;
    const double sn = std::sqrt(sx * sx + sy * sy + eps * eps), rn = std::sqrt(rim * rim + eps_r * eps_r);
    double sp = prev_slip_[i] > 0.0 ? sn * clamp_growth(sn / prev_slip_[i]) : sn;
    double rp = prev_rim_[i] > 0.0 ? rn * clamp_growth(rn / prev_rim_[i]) : rn;
    prev_slip_[i] = sn;
    prev_rim_[i] = rn;
    sp = sp < eps ? eps : sp;  // |s|_ε ≥ ε
    rp = rp < eps_r ? eps_r : rp;
    kc[i] = mun[i] / sp;  // contact damping D = kc (1, λ)
    cr[i] = rrl[i] / rp;
    free_speed[i] = in.hold[i] ? 0.0
                               : d.phi[1][0] * s_.motor_current_a[i] + d.phi[1][1] * g * wi + d.gamma[1][0] * u[i];
  }

  // 4. Body operator without contacts: M/dt − C (C the gyroscopic skew term with ω frozen), and M u/dt + Q_g.
  const double ic = inertia_ + m * (xc * xc + yc * yc);
  const double mw = m * w;
  const double a0[3][3] = {{m * inv_dt, -mw, -m * yc * inv_dt - mw * xc},
                           {mw, m * inv_dt, m * xc * inv_dt - mw * yc},
                           {-m * yc * inv_dt + mw * xc, m * xc * inv_dt + mw * yc, ic * inv_dt}};
  const double gx = m * g_plane_[0], gy = m * g_plane_[1];
  const double r0[3] = {m * inv_dt * (vx - yc * w) + gx, m * inv_dt * (vy + xc * w) + gy,
                        inv_dt * (-m * yc * vx + m * xc * vy + ic * w) + xc * gy - yc * gx};

  // 5. Implicit contact solve. For fixed damping (kc, cr) the step is linear: per wheel the motor's ZOH
  //    step with the load torque at the end of the step, Ω⁺ = wa + wb vc_x⁺, leaves F_x = −e vc_x⁺ + f0;
  //    then one 3×3 solve (M/dt + K − C) u⁺ = M u/dt + q0 + Q_g with K = Σ Pᵢᵀ diag(e, λ kc) Pᵢ. The
  //    damping is then corrected until it is the one of the END-of-step slip, kc |s⁺|_ε = μN and
  //    cr |Rω⁺|_εr = C_rr N R² (backward Euler of the regularised Coulomb law, so |F| ≤ μN), by a
  //    safeguarded log-space secant per coefficient (docs/vehicle-model.md, "Integrator"). Any positive
  //    damping keeps the step dissipative, so stopping early costs accuracy, never stability.
  // Consistency test |t − 1| ≤ tol on the squares, t² = (c |s⁺|_ε)² / limit², so it needs no sqrt.
  const double tol_lo = (1.0 - p_.contact_tolerance) * (1.0 - p_.contact_tolerance);
  const double tol_hi = (1.0 + p_.contact_tolerance) * (1.0 + p_.contact_tolerance);
  const double eps2 = eps * eps, eps_r2 = eps_r * eps_r;
  double lim2[8];  // limit² per coefficient: 4 contacts, then 4 rolling terms
  for (int i = 0; i < 4; ++i) {
    lim2[i] = mun[i] * mun[i];
    lim2[4 + i] = rrl[i] * rrl[i];
  }
  DampingCorrector corr[8];
  double wa[4], wb[4], un[3], sxs[4], sys[4], oms[4], q[8];
  const int max_iter = p_.contact_max_iterations;
  int solves = 0;
  for (;;) {
    double a3[3][3], r3[3];
    for (int r = 0; r < 3; ++r) {
      r3[r] = r0[r];
      for (int c = 0; c < 3; ++c) a3[r][c] = a0[r][c];
    }
    for (int i = 0; i < 4; ++i) {
      const double dxx = kc[i] * k_eff, dyy = lat * kc[i] * k_eff, xi = wx_[i], yi = wy_[i];
      const double c0x = -kc[i] * zx[i], c0y = -lat * kc[i] * zy[i];  // the deflection's force (N)
      double e, f0;
      if (in.hold[i]) {
        wa[i] = wb[i] = 0.0;
        e = dxx;
        f0 = c0x;
      } else {
        const double inv_den = 1.0 / (1.0 - d.gamma[1][1] * (rho * rho * dxx + cr[i] / (g * g)));
        wa[i] = (free_speed[i] + d.gamma[1][1] * rho * c0x) * inv_den;
        wb[i] = -d.gamma[1][1] * rho * dxx * inv_den;
        e = dxx * (1.0 - rho * wb[i]);
        f0 = dxx * rho * wa[i] + c0x;
      }
      a3[0][0] += e;
      a3[0][2] -= e * yi;
      a3[2][0] -= e * yi;
      a3[1][1] += dyy;
      a3[1][2] += dyy * xi;
      a3[2][1] += dyy * xi;
      a3[2][2] += e * yi * yi + dyy * xi * xi;
      r3[0] += f0;
      r3[2] -= yi * f0;
      r3[1] += c0y;
      r3[2] += xi * c0y;
    }
    solve3(a3, r3, un);
    ++solves;
    // End-of-step slips and q = (c |s⁺|_ε)², (cr |Rω⁺|_εr)².
    for (int i = 0; i < 4; ++i) {
      const double vcx = un[0] - un[2] * wy_[i];
      const double om = in.hold[i] ? 0.0 : wa[i] + wb[i] * vcx;
      const double sx = vcx - rho * om, sy = un[1] + un[2] * wx_[i];
      sxs[i] = sx;
      sys[i] = sy;
      oms[i] = om;
      const double rim = rho * om;
      const double ex = sx * k_eff + zx[i], ey = sy * k_eff + zy[i];  // s_eff
      q[i] = kc[i] * kc[i] * (ex * ex + ey * ey + eps2);
      q[4 + i] = cr[i] * cr[i] * (rim * rim + eps_r2);
    }
    bool converged = true;
    for (int j = 0; j < 8; ++j) converged = converged && q[j] >= tol_lo * lim2[j] && q[j] <= tol_hi * lim2[j];
    if (converged || solves > max_iter) break;
    // Correct every coefficient that is off (a lifted wheel, a held wheel's rolling term or μ = 0 give
    // c = 0 with limit 0, which counts as consistent). The law's damping never exceeds limit/ε (its value
    // at zero slip), so neither does the root: c is kept in [limit/ε · e^−40, limit/ε].
    for (int j = 0; j < 8; ++j) {
      if (q[j] >= tol_lo * lim2[j] && q[j] <= tol_hi * lim2[j]) continue;
      double& c = j < 4 ? kc[j] : cr[j - 4];
      const double log_max = std::log(j < 4 ? mun[j] / eps : rrl[j - 4] / eps_r);
      double x = corr[j].next_log(std::log(c), 0.5 * std::log(q[j] / lim2[j]));
      x = x > log_max ? log_max : (x < log_max - 40.0 ? log_max - 40.0 : x);
      c = std::exp(x);
    }
  }
  s_.contact_solves = solves;
  const double vx1 = un[0], vy1 = un[1], w1 = un[2];

  // 6. Back-substitute the wheels: speeds, slips, forces, motor currents and power.
  double power = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double omega_m = oms[i];
    const double ex = sxs[i] * k_eff + zx[i], ey = sys[i] * k_eff + zy[i];
    const double fx = -kc[i] * ex;
    s_.slip_x_mps[i] = sxs[i];
    s_.slip_y_mps[i] = sys[i];
    s_.force_x_n[i] = fx;
    s_.force_y_n[i] = -lat * kc[i] * ey;
    if (tau_s > 0.0 && !(mun[i] > 0.0)) {
      s_.stiction_x_m[i] = s_.stiction_y_m[i] = 0.0;  // a lifted wheel (or μ = 0) lets go
    } else if (tau_s > 0.0) {
      // z⁺ = z + dt s⁺, saturated at |z|/τ ≤ kStictionSlipMax ε (a sliding contact's deflection stays at
      // the limit, along its slip).
      double nzx = s_.stiction_x_m[i] + dt * sxs[i], nzy = s_.stiction_y_m[i] + dt * sys[i];
      const double zmax = kStictionSlipMax * eps * tau_s, zn2 = nzx * nzx + nzy * nzy;
      if (zn2 > zmax * zmax) {
        const double k = zmax / std::sqrt(zn2);
        nzx *= k;
        nzy *= k;
      }
      s_.stiction_x_m[i] = nzx;
      s_.stiction_y_m[i] = nzy;
    }
    const double i0 = s_.motor_current_a[i];
    double i1;
    if (in.hold[i]) {
      i1 = d.locked_current_decay * i0;
    } else {
      const double load = rho * fx + cr[i] / (g * g) * omega_m;  // at the motor shaft (N·m)
      i1 = d.phi[0][0] * i0 + d.phi[0][1] * g * s_.wheel_speed_radps[i] + d.gamma[0][0] * u[i] + d.gamma[0][1] * load;
    }
    s_.motor_current_a[i] = i1;
    s_.motor_voltage_v[i] = u[i];
    const double w_new = omega_m / g;
    s_.wheel_angle_rad[i] += dt * w_new;
    s_.wheel_speed_radps[i] = w_new;
    power += u[i] * 0.5 * (i0 + i1);
  }

  // 7. Accelerations: accelerometer truth at the chassis centre and the lagged CoG acceleration.
  const double ax = (vx1 - vx) * inv_dt - w1 * vy1;
  const double ay = (vy1 - vy) * inv_dt + w1 * vx1;
  const double wdot = (w1 - w) * inv_dt;
  s_.omega_dot_radps2 = wdot;
  s_.specific_force_B_mps2 = {{ax - g_plane_[0], ay - g_plane_[1], -g_plane_[2]}};
  const double acx = ax - wdot * yc - w1 * w1 * xc;
  const double acy = ay + wdot * xc - w1 * w1 * yc;
  const double alpha = dt / (p_.load_transfer_tau_s + dt);
  s_.cog_accel_filtered_mps2[0] += alpha * (acx - s_.cog_accel_filtered_mps2[0]);
  s_.cog_accel_filtered_mps2[1] += alpha * (acy - s_.cog_accel_filtered_mps2[1]);

  // 8. Pose: the body velocity in the plane, projected on the horizontal, rotated by the mid-step yaw.
  const double gf = s_.grade_forward, gl = s_.grade_left;
  const double kx = plane_kx_, kn = plane_kn_;
  const double hx = vx1 * kx - vy1 * kn * kx * gf * gl;  // horizontal, yaw frame
  const double hy = vy1 * kn * kx * (1.0 + gf * gf);
  const double yaw_rate = w1 * kn * (1.0 + gf * gf);  // ψ̇ = ω n_z / (1 − x_B,z²)
  const double delta = 0.5 * dt * yaw_rate;
  const double cd = 1.0 - 0.5 * delta * delta, sd = delta;
  const double cm = s_.cos_yaw * cd - s_.sin_yaw * sd, sm = s_.sin_yaw * cd + s_.cos_yaw * sd;
  s_.x_m += dt * (cm * hx - sm * hy);
  s_.y_m += dt * (sm * hx + cm * hy);
  set_yaw(s_.yaw_rad + dt * yaw_rate);
  s_.vx_mps = vx1;
  s_.vy_mps = vy1;
  s_.omega_radps = w1;

  // 9. Battery.
  s_.motor_power_w = power;
  s_.bus_current_a = power / v_bus + p_.battery.quiescent_current_a;
  s_.soc = battery_soc_after(p_.battery, s_.soc, s_.bus_current_a, dt);
}

}  // namespace sim
