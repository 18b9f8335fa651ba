#pragma once
/// \file vehicle.h
/// Vehicle dynamics of the four-wheeled skid-steered robot for the host simulator (double precision).
///
/// Model (derivations and numbers in docs/vehicle-model.md):
///  - A rigid body moving in the plane fitted through the terrain heights under the four wheels. State:
///    world position (X, Y) of the chassis centre and yaw ψ; body-frame velocities v_x, v_y (in the
///    plane) and yaw rate ω (about the plane normal). Height z, roll and pitch follow from the plane fit
///    at every step. Wheels touch at (±a, ±b) = (±axle_base/2, ±track/2); the CoG may be offset.
///  - Each wheel has its own DC gearmotor (drivetrain.h) whose terminal voltage is saturated by the
///    battery bus voltage (battery.h); the bus sags with the total current and the SoC integrates.
///  - Wheel–ground forces are regularised Coulomb friction on each contact's combined slip velocity,
///    with μ and rolling resistance read from the Ground at each wheel (friction.h).
///  - Normal loads come from gravity and the CoG's acceleration (load transfer), with lift-off; the
///    force-angle tip-over margin is evaluated every step and latches `tipped_over` when it goes
///    negative, after which the vehicle is frozen (stability.h).
///  - Integrator: fixed step (1 kHz default), implicit in the contact forces: for a fixed contact damping
///    the force acts on the end-of-step slip, with an exact zero-order hold for the motors and the body
///    and the four wheels solved together through a 3×3 system; the damping is then corrected until it
///    is the friction law's damping of that end-of-step slip (backward Euler of the regularised Coulomb
///    law, so |F| ≤ μN even when the slip jumps, e.g. when braking). Unconditionally stable for the stiff
///    friction at every iterate; deterministic.
/// Frames: REP 103, body x forward, y left, z up; wheel arrays in core::WheelIndex order (FL, RL, FR, RR).
#include <Eigen/Core>
#include <array>
#include <string>

#include "core/params.h"
#include "sim/vehicle/battery.h"
#include "sim/vehicle/drivetrain.h"
#include "sim/vehicle/friction.h"
#include "sim/world/ground.h"
#include "sim/vehicle/stability.h"

namespace sim {

/// Default physics step (s): 1 kHz.
constexpr double kVehicleDefaultDt_s = 1e-3;

/// Constant parameters of the vehicle model.
struct VehicleParams {
  /// Geometry, mass and CoG height (Table 1 + core's assumptions). `robot.motor` is not used: the drive
  /// is `drivetrain` (set it to DrivetrainParams::paper_motor() for the §5.1 motor).
  core::RobotParams robot;
  DrivetrainParams drivetrain;  ///< motor + gearbox + wheel, default 12 V 50:1 gearmotor
  FrictionParams friction;      ///< contact model (μ itself comes from the Ground)
  BatteryParams battery;        ///< default 4S LiFePO4, 6 Ah
  double payload_mass_kg = 0.0;  ///< extra mass carried (kg), ≥ 0; the CoG below is that of robot + payload
  double cog_offset_x_m = 0.0;   ///< CoG of robot + payload ahead of the chassis centre (m)
  double cog_offset_y_m = 0.0;   ///< CoG left of the chassis centre (m)
  /// Yaw inertia about the CoG (kg·m²); 0 = a uniform box of the total mass and the chassis L × W.
  double yaw_inertia_kgm2 = 0.0;
  /// Time constant of the first-order lag on the CoG acceleration used for load transfer and the tip-over
  /// margin (s), ≥ 0: stands for tyre/suspension compliance and breaks the algebraic loop
  /// load → force → acceleration → load. 0 = the previous step's acceleration.
  double load_transfer_tau_s = 0.02;
  /// Implicit contact solve: the step's contact and rolling damping are corrected until each equals the
  /// damping of the end-of-step slip within this relative tolerance (-), > 0 and < 1. The contact force
  /// is then within (1 + tolerance) of the regularised Coulomb law at the end of the step, hence
  /// |F| ≤ (1 + tolerance) μN.
  double contact_tolerance = 1e-3;
  /// Largest number of corrections per step (≥ 0), i.e. at most this + 1 linear solves. 0 keeps the first
  /// guess, the damping of the slip extrapolated from the last steps (a lagged, linearly implicit scheme:
  /// stable, but a sudden change of slip, e.g. braking, then gets a force far above μN). When the limit
  /// is hit the step is still dissipative, only less accurate. Steady states need no correction.
  int contact_max_iterations = 30;
};

/// "" when every field is valid, otherwise a message naming the first bad field (e.g. CoG outside the
/// chassis footprint, negative payload, invalid robot geometry).
std::string validate(const VehicleParams& p);

/// Per-step command.
struct VehicleInput {
  /// Commanded motor terminal voltage per wheel (V); saturated to ±(bus voltage); a non-finite value is
  /// taken as 0 V.
  std::array<double, 4> voltage_v{};
  /// Wheel held by a brake: its speed is 0 and its motor is unpowered (the current decays through L/R).
  std::array<bool, 4> hold{};
};

/// Everything that changes. Outputs of a step (loads, slips, forces, margin, specific force, bus) are the
/// values used in / produced by the last step.
struct VehicleState {
  double time_s = 0.0;  ///< simulated time (s)
  // Pose (world W) and planar twist (body, reference point = chassis centre on the contact plane).
  double x_m = 0.0;         ///< X of the chassis centre (m)
  double y_m = 0.0;         ///< Y of the chassis centre (m)
  double z_m = 0.0;         ///< height of the contact plane under the chassis centre (m)
  double yaw_rad = 0.0;     ///< heading ψ (rad), continuous (not wrapped)
  double vx_mps = 0.0;      ///< forward speed in the contact plane (m/s)
  double vy_mps = 0.0;      ///< lateral speed in the contact plane, left positive (m/s)
  double omega_radps = 0.0; ///< yaw rate about the plane normal, counter-clockwise positive (rad/s)
  double omega_dot_radps2 = 0.0;  ///< yaw acceleration over the last step (rad/s²)
  /// Slopes of the contact plane in the yaw-aligned horizontal frame: dz/dx_fwd and dz/dy_left (-).
  double grade_forward = 0.0;
  double grade_left = 0.0;
  /// Accelerometer truth at the chassis centre: specific force a − g in the body frame (m/s²),
  /// (x, y, z); (0, 0, g) at rest on flat ground.
  std::array<double, 3> specific_force_B_mps2{{0.0, 0.0, 0.0}};
  // Wheels and motors.
  std::array<double, 4> wheel_angle_rad{};     ///< wheel rotation since start (rad), forward positive
  std::array<double, 4> wheel_speed_radps{};   ///< wheel speed (rad/s)
  std::array<double, 4> motor_current_a{};     ///< armature current (A)
  std::array<double, 4> motor_voltage_v{};     ///< applied terminal voltage after saturation (V)
  // Contacts.
  std::array<double, 4> normal_n{};            ///< normal load (N), 0 when lifted
  std::array<double, 4> mu{};                  ///< friction coefficient at the wheel (-)
  std::array<double, 4> slip_x_mps{};          ///< longitudinal slip v_x,i − R ω_i (m/s)
  std::array<double, 4> slip_y_mps{};          ///< lateral slip v_y,i (m/s)
  std::array<double, 4> force_x_n{};           ///< longitudinal contact force on the body (N)
  std::array<double, 4> force_y_n{};           ///< lateral contact force on the body (N)
  /// Static-friction deflection of each contact, body x and y (m) (FrictionParams::stiction_time_s).
  std::array<double, 4> stiction_x_m{};
  std::array<double, 4> stiction_y_m{};
  /// Linear solves the last step's implicit contact solve used: 1 = the first guess of the damping was
  /// already consistent with the end-of-step slip; at most contact_max_iterations + 1; 0 once tipped.
  int contact_solves = 0;
  // Battery.
  double soc = 1.0;              ///< state of charge (-)
  double bus_voltage_v = 0.0;    ///< bus voltage used by the last step (V)
  double bus_current_a = 0.0;    ///< battery current of the last step (A), negative when charging
  double motor_power_w = 0.0;    ///< electrical power into the four motors (W)
  bool battery_collapsed = false;  ///< the demanded power exceeded what the battery can deliver
  // Stability.
  std::array<double, 2> cog_accel_filtered_mps2{{0.0, 0.0}};  ///< lagged CoG acceleration (plane x, y)
  double stability_margin_nm = 0.0;  ///< force-angle measure β (N·m), < 0 = tipping
  double stability_angle_rad = 0.0;  ///< smallest force angle θ (rad)
  int critical_edge = -1;            ///< RectForceAngle edge that sets β
  int lifted_wheel = -1;             ///< wheel lifted off the ground, or −1
  bool tipped_over = false;          ///< latched when β < 0; the vehicle is then frozen
  // Cached trigonometry of yaw_rad (kept consistent by the Vehicle).
  double cos_yaw = 1.0;
  double sin_yaw = 0.0;
};

/// Roll angle (rad) of the body, ZYX convention (REP 103): positive = left side up.
double roll_rad(const VehicleState& s);
/// Pitch angle (rad), ZYX convention: positive = nose down.
double pitch_rad(const VehicleState& s);
/// Orientation of the body B in the world W (columns: body x, y, z axes in W): the yaw ψ about W's z and
/// the contact plane's tilt; equals Rz(ψ)·Ry(pitch)·Rx(roll). For sensors that need the 3D attitude.
Eigen::Matrix3d rotation_WB(const VehicleState& s);

/// The vehicle: constant parameters, the ground it drives on, and its state.
/// Not thread-safe; the hot path (step) neither allocates nor throws for valid dt.
class Vehicle {
 public:
  /// Builds the model and places the vehicle at rest at (x, y, yaw) with state of charge soc.
  /// Throws std::invalid_argument with the message of validate() for bad params. `ground` must outlive
  /// the vehicle.
  Vehicle(const VehicleParams& params, const Ground& ground, double x_m = 0.0, double y_m = 0.0,
          double yaw_rad = 0.0, double soc = 1.0);

  /// Puts the vehicle at rest at (x, y, yaw) with state of charge soc ∈ [0, 1] and clears every output and
  /// the tipped flag.
  void reset(double x_m, double y_m, double yaw_rad, double soc = 1.0);

  /// Advances by dt_s (s). Throws std::invalid_argument if dt_s is not finite and positive. Changing
  /// dt_s between calls is allowed (the motor discretisation is rebuilt) but the model is meant for a
  /// fixed step. After tipping over only time advances.
  void step(const VehicleInput& input, double dt_s = kVehicleDefaultDt_s);

  const VehicleState& state() const { return s_; }
  /// Replaces the state, e.g. to start with a velocity (tests); cos_yaw/sin_yaw are taken from yaw_rad.
  void set_state(const VehicleState& state);
  /// An obstacle's contact: the chassis is pushed out by depth_m along normal_W (a unit vector out of the
  /// obstacle, world frame) and the velocity into the obstacle is removed (a plastic impact); the wheels
  /// keep turning and slip, as a stalled robot's do.
  void resolve_contact(const Eigen::Vector2d& normal_W, double depth_m);
  /// Sets yaw and its cached trigonometry.
  void set_yaw(double yaw_rad);

  const VehicleParams& params() const { return p_; }
  const Ground& ground() const { return *ground_; }
  double total_mass_kg() const { return mass_; }
  double yaw_inertia_cog_kgm2() const { return inertia_; }
  /// Rotating inertia of one drive seen at the wheel (kg·m²).
  double wheel_side_inertia_kgm2() const { return wheel_inertia_; }
  /// Kinetic energy of the body and the four drives (J).
  double kinetic_energy_j() const;
  /// Effective wheel radius R (m).
  double wheel_radius_m() const { return wheel_r_; }

 private:
  void sense_ground();           // plane fit, μ, C_rr under the wheels
  void update_loads_and_margin();  // normal loads and force-angle margin from the current plane and accel

  VehicleParams p_;
  const Ground* ground_;
  VehicleState s_;
  DrivetrainDiscrete disc_{};
  RectForceAngle force_angle_;
  SupportGeometry support_{};
  // Derived constants.
  double mass_ = 0, inertia_ = 0, wheel_r_ = 0, gear_ = 1, rho_ = 0, wheel_inertia_ = 0;
  double wx_[4] = {0, 0, 0, 0}, wy_[4] = {0, 0, 0, 0};
  // Per-step scratch kept between sense and integrate.
  double crr_[4] = {0, 0, 0, 0};
  double g_plane_[3] = {0, 0, 0};  // gravity in the plane frame (m/s²)
  double plane_kx_ = 1, plane_kn_ = 1;
  // |s|_ε and |Rω|_εr per wheel at the start of the previous step (0 = unknown), for the first guess of
  // the implicit contact solve. Results depend on them only within contact_tolerance.
  double prev_slip_[4] = {0, 0, 0, 0}, prev_rim_[4] = {0, 0, 0, 0};
};

}  // namespace sim
