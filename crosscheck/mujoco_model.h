#pragma once
/// \file mujoco_model.h
/// A MuJoCo 2.2.2 model of the simulated robot, for cross-checking the planar vehicle model (sim::Vehicle)
/// against an independent rigid-body + soft-contact engine (docs/vehicle-model.md, section 12).
///
/// The model, generated as MJCF from sim::VehicleParams:
///  - a chassis body (free joint) whose origin is the chassis centre at the CoG height h above the ground; its
///    inertial frame is placed so that the CoG of the whole robot (chassis + payload + wheels) is at
///    (cog_offset_x, cog_offset_y, h), and its mass is the robot's plus the payload minus the wheels';
///  - four sphere wheels of the Table 1 radius R at (±axle_base/2, ±track/2) (FL, RL, FR, RR), each on a
///    vertical slide joint with a spring (a rigid chassis on four contacts is statically indeterminate and
///    rocks between diagonal wheel pairs; PLATFORM-NOTES.md) and a hinge about body y with the planar model's
///    reflected drive inertia as armature;
///  - a torque actuator per wheel driven by the planar model's drive: the same host speed loop (sim::SpeedLoop,
///    per wheel) turns wheel-speed setpoints into terminal voltages, and the same DC gearmotor turns them into a
///    wheel torque G Kt (U − Ke G ω)/R − B G² ω (the current's 1 ms electrical lag is left out), with the
///    rotor's reflected inertia J G² as hinge armature. (A stiff MuJoCo velocity actuator, kv ~ 1000, makes
///    impulsive torques on a setpoint step that the constraint solver, which sees the explicit actuator force,
///    turns into contact impulses that throw the robot off the ground.)
///  - a horizontal plane; a slope is made by tilting gravity (exact for a uniform slope: the plane frame of
///    sim::Vehicle is the MuJoCo world frame);
///  - elliptic friction cones, isotropic μ, condim 3, implicit integrator, noslip post-solver.
/// Frames: REP 103 (x forward, y left, z up). Wheel order core::WheelIndex (FL, RL, FR, RR).
#include <array>
#include <memory>
#include <string>

#include "sim/run/speed_loop.h"
#include "sim/vehicle/vehicle.h"

struct mjModel_;
struct mjData_;

namespace crosscheck {

/// Free constants of the MuJoCo model (the ones not taken from sim::VehicleParams).
struct MujocoOptions {
  double timestep_s = 1e-3;                ///< physics step (s), > 0
  double friction_coeff = 0.8;             ///< Coulomb μ of wheel and ground (-), > 0
  /// Ground slopes as in sim::PlaneGround: rise per metre along body x (nose up > 0) and along body y (left
  /// side up > 0) (-). Realised by tilting gravity into the plane frame of docs/vehicle-model.md §4.
  double grade_forward = 0.0;
  double grade_left = 0.0;
  double spring_stiffness_npm = 15000.0;   ///< vertical wheel spring (N/m), > 0
  double spring_damping_nspm = 300.0;      ///< vertical wheel damper (N·s/m), ≥ 0 (ζ ≈ 0.7 for a quarter car)
  double wheel_mass_kg = 0.3;              ///< mass of one wheel (kg), part of the robot's mass
  /// Bus voltage of the motors (V), > 0: the planar model's battery sags with load, this bus does not.
  double bus_voltage_v = 12.0;
  /// The wheel-speed controller: the planar model's host speed loop (per wheel), whose output voltages drive
  /// the planar model's DC gearmotor, written as a torque at the wheel (see MujocoRobot::step).
  sim::SpeedLoopConfig speed_loop = per_wheel_loop();
  static sim::SpeedLoopConfig per_wheel_loop() {
    sim::SpeedLoopConfig c;
    c.mode = sim::SpeedLoopMode::kPerWheel;
    c.limit_to_bus = true;
    return c;
  }
  double solref_timeconst_s = 0.02;        ///< contact solref time constant (s), ≥ 2 timestep
  double solref_dampratio = 1.0;           ///< contact solref damping ratio (-)
  double impratio = 1.0;                   ///< friction-to-normal impedance ratio of elliptic cones (-), ≥ 1
  /// MuJoCo's noslip post-solver iterations (0 = off). Without it MuJoCo's soft friction is viscous below the
  /// cone at the cm/s slips of a steady skid turn (|F_t|/μN = 0.66 per wheel at 2.5/3 rad/s), so the contact
  /// force does not scale with the load and an off-centre CoG hardly changes the turn; with it the friction is
  /// Coulomb (|F_t|/μN = 1.000). Results change < 0.2 % from 5 to 50 iterations (docs/vehicle-model.md §12).
  int noslip_iterations = 10;
  double gravity_mps2 = 9.80665;           ///< |g| (m/s²)
};

/// "" when every field is valid, else a message naming the first bad field and its range.
std::string validate(const MujocoOptions& o);

/// The MJCF text of the robot for `params` and `options` (throws std::invalid_argument for invalid options or
/// params).
std::string make_mjcf(const sim::VehicleParams& params, const MujocoOptions& options);

/// The loaded model and its data, with the wheel speed loop. RAII: owns mjModel and mjData. The constructor
/// loads the MJCF through a MuJoCo virtual file system (2.2.2 has no load-from-string); step() allocates
/// nothing. Not thread-safe (one instance per thread is fine).
class MujocoRobot {
 public:
  /// Builds and loads the model; throws std::runtime_error with MuJoCo's message if loading fails and
  /// std::invalid_argument for invalid options/params.
  MujocoRobot(const sim::VehicleParams& params, const MujocoOptions& options);
  ~MujocoRobot();
  MujocoRobot(const MujocoRobot&) = delete;
  MujocoRobot& operator=(const MujocoRobot&) = delete;

  /// Back to the initial state: at rest at the origin, heading +x, wheels on the ground, integrators cleared.
  void reset();
  /// Wheel-speed setpoints (rad/s), FL, RL, FR, RR.
  void set_wheel_setpoints(const std::array<double, 4>& setpoint_radps) { setpoint_ = setpoint_radps; }
  /// Sets gravity for the slopes (-), as MujocoOptions::grade_forward/grade_left.
  void set_grades(double grade_forward, double grade_left);
  /// One update of the wheel speed loops and motors, followed by one mj_step.
  void step();

  double time_s() const;
  double x_m() const;       ///< chassis-centre X in the plane frame (m)
  double y_m() const;       ///< chassis-centre Y (m)
  double vx_world_mps() const;  ///< chassis-centre velocity along the plane-frame X (m/s)
  double vy_world_mps() const;  ///< chassis-centre velocity along the plane-frame Y (m/s)
  double yaw_rad() const { return yaw_unwrapped_; }  ///< heading, continuous (rad)
  double tilt_rad() const;  ///< angle between the chassis z axis and the plane normal (rad)
  double wheel_speed_radps(int wheel) const;  ///< hinge speed of wheel 0..3 (rad/s)
  /// Sum of the contact normal forces on wheel 0..3 (N).
  double wheel_normal_force_n(int wheel) const;
  /// Number of active contacts (4 = every wheel touches the ground).
  int contact_count() const;
  /// Mean distance from the wheel centres to the ground minus R (m): < 0 = contact penetration.
  double mean_penetration_m() const;

  const std::string& mjcf() const { return mjcf_; }
  const mjModel_* model() const { return m_; }
  mjData_* data() { return d_; }

 private:
  void update_yaw();

  std::string mjcf_;
  MujocoOptions opt_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  sim::VehicleParams params_;
  sim::SpeedLoop loop_;
  std::array<double, 4> setpoint_{};
  std::array<double, 4> measured_{};
  int chassis_body_ = -1;
  std::array<int, 4> hinge_dof_{}, wheel_body_{}, wheel_geom_{};
  int chassis_qpos_ = 0, chassis_dof_ = 0;
  double yaw_unwrapped_ = 0.0, yaw_last_raw_ = 0.0;
  double wheel_radius_m_ = 0.0;
};

}  // namespace crosscheck
