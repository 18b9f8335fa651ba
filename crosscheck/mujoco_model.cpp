#include "crosscheck/mujoco_model.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace crosscheck {
namespace {

constexpr const char* kModelFile = "georover_crosscheck.xml";

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

// Gravity in the plane frame of docs/vehicle-model.md §4 for the grades (g_f, g_l): the plane's axes are
// x_B = k_x (1, 0, g_f), n = k_n (−g_f, −g_l, 1), y_B = n × x_B, so
// g_B = (−g g_f k_x, −g k_n k_x g_l, −g k_n).
std::array<double, 3> plane_gravity(double g, double g_f, double g_l) {
  const double kx = 1.0 / std::sqrt(1.0 + g_f * g_f);
  const double kn = 1.0 / std::sqrt(1.0 + g_f * g_f + g_l * g_l);
  return {-g * g_f * kx, -g * kn * kx * g_l, -g * kn};
}

// Mass properties of the chassis body so that the whole robot has the planar model's total mass M, CoG
// (x_c, y_c, h) and yaw inertia I_c about the CoG.
struct ChassisMass {
  double mass_kg, x_m, y_m, z_m;  // z relative to the chassis origin (which is at height h)
  double ixx, iyy, izz;           // about the chassis's own CoG (kg·m²)
};

ChassisMass chassis_mass(const sim::VehicleParams& p, const MujocoOptions& o) {
  const auto& r = p.robot;
  const double m_total = double(r.mass_kg) + p.payload_mass_kg;
  const double mw = o.wheel_mass_kg;
  const double a = 0.5 * double(r.axle_base_m), b = 0.5 * double(r.track_m);
  const double h = double(r.cog_height_m), rw = double(r.wheel_radius_m);
  const double L = double(r.length_m), W = double(r.width_m);
  ChassisMass c{};
  c.mass_kg = m_total - 4.0 * mw;
  if (!(c.mass_kg > 0.0)) throw std::invalid_argument("make_mjcf: the four wheels weigh more than the robot; lower wheel_mass_kg");
  // The wheels' CoG is at (0, 0, R); the chassis takes the rest so the total CoG is (x_c, y_c, h).
  c.x_m = m_total * p.cog_offset_x_m / c.mass_kg;
  c.y_m = m_total * p.cog_offset_y_m / c.mass_kg;
  const double z_abs = (m_total * h - 4.0 * mw * rw) / c.mass_kg;  // height above ground
  c.z_m = z_abs - h;
  // Yaw inertia of the whole robot about its CoG: the planar model's (a box of the total mass unless given).
  const double i_total = p.yaw_inertia_kgm2 > 0.0 ? p.yaw_inertia_kgm2 : m_total * (L * L + W * W) / 12.0;
  // Wheels: spheres (2/5 m R²) at (±a, ±b), parallel axis to the total CoG.
  double i_wheels = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double xi = (k == 0 || k == 2) ? a : -a, yi = k < 2 ? b : -b;
    const double dx = xi - p.cog_offset_x_m, dy = yi - p.cog_offset_y_m;
    i_wheels += 0.4 * mw * rw * rw + mw * (dx * dx + dy * dy);
  }
  const double dcx = c.x_m - p.cog_offset_x_m, dcy = c.y_m - p.cog_offset_y_m;
  c.izz = i_total - i_wheels - c.mass_kg * (dcx * dcx + dcy * dcy);
  if (!(c.izz > 0.0)) throw std::invalid_argument("make_mjcf: the wheels alone exceed the yaw inertia; lower wheel_mass_kg");
  // Roll and pitch: a box L × W × 0.1 m of the chassis mass (the planar model has no roll/pitch dynamics).
  const double hc = 0.1;
  c.ixx = c.mass_kg * (W * W + hc * hc) / 12.0;
  c.iyy = c.mass_kg * (L * L + hc * hc) / 12.0;
  return c;
}

}  // namespace

std::string validate(const MujocoOptions& o) {
  if (!finite_positive(o.timestep_s) || o.timestep_s > 0.01) return "timestep_s must be in (0, 0.01] s";
  if (!finite_positive(o.friction_coeff) || o.friction_coeff > 10.0) return "friction_coeff must be in (0, 10]";
  if (!std::isfinite(o.grade_forward) || std::fabs(o.grade_forward) > 10.0) return "grade_forward must be in [-10, 10]";
  if (!std::isfinite(o.grade_left) || std::fabs(o.grade_left) > 10.0) return "grade_left must be in [-10, 10]";
  if (!finite_positive(o.spring_stiffness_npm)) return "spring_stiffness_npm must be > 0 N/m";
  if (!std::isfinite(o.spring_damping_nspm) || o.spring_damping_nspm < 0.0) return "spring_damping_nspm must be >= 0 N*s/m";
  if (!finite_positive(o.wheel_mass_kg)) return "wheel_mass_kg must be > 0 kg";
  if (!finite_positive(o.bus_voltage_v) || o.bus_voltage_v > 100.0) return "bus_voltage_v must be in (0, 100] V";
  if (!finite_positive(o.solref_timeconst_s) || o.solref_timeconst_s < 2.0 * o.timestep_s)
    return "solref_timeconst_s must be >= 2 timestep_s";
  if (!finite_positive(o.solref_dampratio)) return "solref_dampratio must be > 0";
  if (!std::isfinite(o.impratio) || o.impratio < 1.0 || o.impratio > 1000.0) return "impratio must be in [1, 1000]";
  if (o.noslip_iterations < 0 || o.noslip_iterations > 1000) return "noslip_iterations must be in [0, 1000]";
  if (!finite_positive(o.gravity_mps2)) return "gravity_mps2 must be > 0 m/s^2";
  return "";
}

std::string make_mjcf(const sim::VehicleParams& p, const MujocoOptions& o) {
  const std::string bad_params = sim::validate(p);
  if (!bad_params.empty()) throw std::invalid_argument("make_mjcf: " + bad_params);
  const std::string bad = validate(o);
  if (!bad.empty()) throw std::invalid_argument("make_mjcf: " + bad);
  const auto& r = p.robot;
  const double a = 0.5 * double(r.axle_base_m), b = 0.5 * double(r.track_m);
  const double h = double(r.cog_height_m), rw = double(r.wheel_radius_m);
  if (!(h > rw)) throw std::invalid_argument("make_mjcf: cog_height_m must exceed the wheel radius");
  const ChassisMass c = chassis_mass(p, o);
  const std::array<double, 3> g = plane_gravity(o.gravity_mps2, o.grade_forward, o.grade_left);
  // Spring preload: the slide joint sits at 0 under the mean static load of the sprung mass.
  const double preload_m = c.mass_kg * o.gravity_mps2 / 4.0 / o.spring_stiffness_npm;
  // Reflected drive inertia at the wheel (rotor G² + wheel), minus the sphere's own, as hinge armature.
  const double j_drive = sim::wheel_side_inertia_kgm2(p.drivetrain);
  const double armature = std::max(0.0, j_drive - 0.4 * o.wheel_mass_kg * rw * rw);

  std::ostringstream x;
  x.precision(10);
  x << "<mujoco model=\"georover_crosscheck\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    << "  <option timestep=\"" << o.timestep_s << "\" integrator=\"implicit\" cone=\"elliptic\" impratio=\"" << o.impratio
    << "\" noslip_iterations=\"" << o.noslip_iterations << "\" gravity=\"" << g[0]
    << " " << g[1] << " " << g[2] << "\"/>\n"
    << "  <default>\n"
    << "    <geom solref=\"" << o.solref_timeconst_s << " " << o.solref_dampratio << "\" friction=\""
    << o.friction_coeff << " 0 0\" condim=\"3\"/>\n"
    << "  </default>\n"
    << "  <worldbody>\n"
    // Collision filter: wheels (contype 1, conaffinity 2) touch the ground (2, 1) and never each other.
    << "    <geom name=\"ground\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 0\" contype=\"2\" conaffinity=\"1\"/>\n"
    << "    <body name=\"chassis\" pos=\"0 0 " << h << "\">\n"
    << "      <freejoint name=\"chassis_free\"/>\n"
    << "      <inertial pos=\"" << c.x_m << " " << c.y_m << " " << c.z_m << "\" mass=\"" << c.mass_kg
    << "\" diaginertia=\"" << c.ixx << " " << c.iyy << " " << c.izz << "\"/>\n"
    // The chassis box is visual only (no contacts).
    << "      <geom name=\"chassis_box\" type=\"box\" size=\"" << 0.5 * double(r.length_m) << " "
    << 0.5 * double(r.width_m) << " 0.03\" contype=\"0\" conaffinity=\"0\" mass=\"0\"/>\n";
  static const char* names[4] = {"fl", "rl", "fr", "rr"};
  for (int k = 0; k < 4; ++k) {
    const double xi = (k == 0 || k == 2) ? a : -a, yi = k < 2 ? b : -b;
    x << "      <body name=\"wheel_" << names[k] << "\" pos=\"" << xi << " " << yi << " " << rw - h << "\">\n"
      << "        <joint name=\"spring_" << names[k] << "\" type=\"slide\" axis=\"0 0 1\" stiffness=\""
      << o.spring_stiffness_npm << "\" springref=\"" << -preload_m << "\" damping=\"" << o.spring_damping_nspm
      << "\"/>\n"
      << "        <joint name=\"hinge_" << names[k] << "\" type=\"hinge\" axis=\"0 1 0\" armature=\"" << armature
      << "\"/>\n"
      << "        <inertial pos=\"0 0 0\" mass=\"" << o.wheel_mass_kg << "\" diaginertia=\""
      << 0.4 * o.wheel_mass_kg * rw * rw << " " << 0.4 * o.wheel_mass_kg * rw * rw << " "
      << 0.4 * o.wheel_mass_kg * rw * rw << "\"/>\n"
      << "        <geom name=\"tyre_" << names[k] << "\" type=\"sphere\" size=\"" << rw
      << "\" mass=\"0\" contype=\"1\" conaffinity=\"2\"/>\n"
      << "      </body>\n";
  }
  x << "    </body>\n"
    << "  </worldbody>\n"
    << "  <actuator>\n";
  for (int k = 0; k < 4; ++k)
    x << "    <motor name=\"drive_" << names[k] << "\" joint=\"hinge_" << names[k] << "\" gear=\"1\"/>\n";
  x << "  </actuator>\n"
    << "</mujoco>\n";
  return x.str();
}

MujocoRobot::MujocoRobot(const sim::VehicleParams& params, const MujocoOptions& options)
    : mjcf_(make_mjcf(params, options)),
      opt_(options),
      params_(params),
      loop_(options.speed_loop),
      wheel_radius_m_(double(params.robot.wheel_radius_m)) {
  // 2.2.2 loads only from files: the MJCF goes into a virtual file system (heap: mjVFS is ~2 MB).
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kModelFile, int(mjcf_.size())) != 0)
    throw std::runtime_error("MuJoCo: cannot create the model file in the VFS");
  const int idx = mj_findFileVFS(vfs.get(), kModelFile);
  std::memcpy(vfs->filedata[idx], mjcf_.data(), mjcf_.size());
  char err[1000] = "";
  m_ = mj_loadXML(kModelFile, vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (!m_) throw std::runtime_error(std::string("MuJoCo: cannot load the generated MJCF: ") + err);
  d_ = mj_makeData(m_);
  if (!d_) {
    mj_deleteModel(m_);
    throw std::runtime_error("MuJoCo: mj_makeData failed");
  }
  chassis_body_ = mj_name2id(m_, mjOBJ_BODY, "chassis");
  const int free_j = mj_name2id(m_, mjOBJ_JOINT, "chassis_free");
  chassis_qpos_ = m_->jnt_qposadr[free_j];
  chassis_dof_ = m_->jnt_dofadr[free_j];
  static const char* names[4] = {"fl", "rl", "fr", "rr"};
  for (int k = 0; k < 4; ++k) {
    const int j = mj_name2id(m_, mjOBJ_JOINT, (std::string("hinge_") + names[k]).c_str());
    hinge_dof_[size_t(k)] = m_->jnt_dofadr[j];
    wheel_body_[size_t(k)] = mj_name2id(m_, mjOBJ_BODY, (std::string("wheel_") + names[k]).c_str());
    wheel_geom_[size_t(k)] = mj_name2id(m_, mjOBJ_GEOM, (std::string("tyre_") + names[k]).c_str());
  }
  reset();
}

MujocoRobot::~MujocoRobot() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

void MujocoRobot::reset() {
  mj_resetData(m_, d_);
  setpoint_.fill(0.0);
  loop_.reset();
  mj_forward(m_, d_);
  yaw_unwrapped_ = yaw_last_raw_ = 0.0;
  update_yaw();
}

void MujocoRobot::set_grades(double grade_forward, double grade_left) {
  opt_.grade_forward = grade_forward;
  opt_.grade_left = grade_left;
  const std::array<double, 3> g = plane_gravity(opt_.gravity_mps2, grade_forward, grade_left);
  for (int i = 0; i < 3; ++i) m_->opt.gravity[i] = g[size_t(i)];
}

void MujocoRobot::step() {
  const double dt = m_->opt.timestep;
  for (size_t k = 0; k < 4; ++k) measured_[k] = d_->qvel[hinge_dof_[k]];
  const std::array<double, 4> u = loop_.update(setpoint_, measured_, opt_.bus_voltage_v, dt);
  const core::MotorParams& mp = params_.drivetrain.motor;
  const double g = double(mp.gear_ratio), kt = double(mp.torque_nm_per_a), ke = double(mp.back_emf_vs_per_rad);
  const double r = double(mp.resistance_ohm), b = double(mp.viscous_nms_per_rad);
  for (size_t k = 0; k < 4; ++k) {
    // Steady-current DC motor at the wheel: i = (U − Ke G ω)/R, τ = G (Kt i − B G ω).
    const double omega_motor = g * measured_[k];
    const double i_a = (u[k] - ke * omega_motor) / r;
    d_->ctrl[k] = g * (kt * i_a - b * omega_motor);
  }
  mj_step(m_, d_);
  update_yaw();
}

void MujocoRobot::update_yaw() {
  const double* R = d_->xmat + 9 * chassis_body_;
  const double raw = std::atan2(R[3], R[0]);
  double d = raw - yaw_last_raw_;
  while (d > M_PI) d -= 2.0 * M_PI;
  while (d < -M_PI) d += 2.0 * M_PI;
  yaw_unwrapped_ += d;
  yaw_last_raw_ = raw;
}

double MujocoRobot::time_s() const { return d_->time; }
double MujocoRobot::x_m() const { return d_->qpos[chassis_qpos_ + 0]; }
double MujocoRobot::y_m() const { return d_->qpos[chassis_qpos_ + 1]; }
double MujocoRobot::vx_world_mps() const { return d_->qvel[chassis_dof_ + 0]; }
double MujocoRobot::vy_world_mps() const { return d_->qvel[chassis_dof_ + 1]; }
double MujocoRobot::tilt_rad() const {
  const double* R = d_->xmat + 9 * chassis_body_;
  return std::acos(std::max(-1.0, std::min(1.0, R[8])));
}
double MujocoRobot::wheel_speed_radps(int wheel) const { return d_->qvel[hinge_dof_[size_t(wheel)]]; }

double MujocoRobot::wheel_normal_force_n(int wheel) const {
  double sum = 0.0;
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    if (c.geom1 != wheel_geom_[size_t(wheel)] && c.geom2 != wheel_geom_[size_t(wheel)]) continue;
    mjtNum f[6];
    mj_contactForce(m_, d_, i, f);
    sum += f[0];
  }
  return sum;
}

int MujocoRobot::contact_count() const { return d_->ncon; }

double MujocoRobot::mean_penetration_m() const {
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) sum += d_->xpos[3 * wheel_body_[size_t(k)] + 2] - wheel_radius_m_;
  return sum / 4.0;
}

}  // namespace crosscheck
