// georover kinematics — forward (wheel speeds → v, ω, Rt) and inverse (v, ω → wheel speeds).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "core/kinematics.h"
#include "core/params.h"

namespace georover_cli {
namespace {
struct KinArgs {
  double omega_left = NAN, omega_right = NAN, speed = NAN, yaw_rate = NAN;
  double wheel_radius = core::RobotParams{}.wheel_radius_m;
  double track = core::RobotParams{}.track_m;
  bool json = false;
};
}  // namespace

void register_kinematics(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<KinArgs>();
  auto* cmd = app.add_subcommand("kinematics", "Differential-drive kinematics of the Table 1 robot (forward or inverse)");
  auto* ol = cmd->add_option("--omega-left", a->omega_left, "Left wheel speed (rad/s), forward mode");
  auto* orr = cmd->add_option("--omega-right", a->omega_right, "Right wheel speed (rad/s), forward mode");
  auto* sp = cmd->add_option("--speed", a->speed, "Body forward speed v (m/s), inverse mode");
  auto* yr = cmd->add_option("--yaw-rate", a->yaw_rate, "Body yaw rate w (rad/s, counter-clockwise), inverse mode");
  cmd->add_option("--wheel-radius", a->wheel_radius, "Wheel radius R (m); default Table 1")->check(CLI::PositiveNumber);
  cmd->add_option("--track", a->track, "Left-right wheel distance C (m); default Table 1")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", a->json, "Print JSON");
  ol->needs(orr);
  orr->needs(ol);
  sp->needs(yr);
  yr->needs(sp);
  ol->excludes(sp);
  ol->excludes(yr);
  orr->excludes(sp);
  orr->excludes(yr);
  cmd->callback([a, cmd, exit_code] {
    const bool forward = !std::isnan(a->omega_left);
    const bool inverse = !std::isnan(a->speed);
    if (!forward && !inverse)
      throw CLI::ValidationError("kinematics", "give --omega-left and --omega-right, or --speed and --yaw-rate");
    for (double v : {a->omega_left, a->omega_right, a->speed, a->yaw_rate})
      if (std::isinf(v)) throw CLI::ValidationError("kinematics", "speeds must be finite");
    (void)cmd;
    const core::DriveGeometry g{static_cast<core::real>(a->wheel_radius), static_cast<core::real>(a->track)};
    core::WheelSpeeds w{};
    core::BodyTwist t{};
    if (forward) {
      w = {static_cast<core::real>(a->omega_left), static_cast<core::real>(a->omega_right)};
      t = core::diff_drive_forward(g, w);
    } else {
      w = core::diff_drive_inverse(g, static_cast<core::real>(a->speed), static_cast<core::real>(a->yaw_rate));
      t = core::diff_drive_forward(g, w);
      t.vx_mps = static_cast<core::real>(a->speed);  // report the request exactly
      t.omega_radps = static_cast<core::real>(a->yaw_rate);
    }
    const core::TurnRadius r = core::turning_radius(t.vx_mps, t.omega_radps);
    const bool straight = r.kind == core::MotionKind::kStraight || r.kind == core::MotionKind::kStopped;
    if (a->json) {
      nlohmann::json j;
      j["linear_velocity_mps"] = t.vx_mps;
      j["angular_velocity_radps"] = t.omega_radps;
      j["turning_radius_m"] = straight ? nlohmann::json(nullptr) : nlohmann::json(r.radius_m);
      j["omega_left_radps"] = w.left_radps;
      j["omega_right_radps"] = w.right_radps;
      j["wheel_left_speed_mps"] = core::wheel_linear_speed_mps(g.wheel_radius_m, w.left_radps);
      j["wheel_right_speed_mps"] = core::wheel_linear_speed_mps(g.wheel_radius_m, w.right_radps);
      std::cout << j.dump(2) << "\n";
    } else {
      const char* kind = r.kind == core::MotionKind::kStopped       ? "stopped"
                         : r.kind == core::MotionKind::kStraight    ? "straight line"
                         : r.kind == core::MotionKind::kSpinInPlace ? "spin in place"
                                                                    : (r.radius_m > 0 ? "arc, turning left" : "arc, turning right");
      std::printf("wheel radius R     %.4g m, track C %.4g m\n", double(g.wheel_radius_m), double(g.track_m));
      std::printf("omega left/right   %.6g / %.6g rad/s  (wheel speeds %.6g / %.6g m/s)\n", double(w.left_radps),
                  double(w.right_radps), double(core::wheel_linear_speed_mps(g.wheel_radius_m, w.left_radps)),
                  double(core::wheel_linear_speed_mps(g.wheel_radius_m, w.right_radps)));
      std::printf("linear velocity v  %.6g m/s\n", double(t.vx_mps));
      std::printf("angular velocity w %.6g rad/s\n", double(t.omega_radps));
      if (straight)
        std::printf("turning radius Rt  infinite (%s)\n", kind);
      else
        std::printf("turning radius Rt  %.6g m (%s)\n", double(r.radius_m), kind);
    }
    *exit_code = kExitOk;
  });
}

}  // namespace georover_cli
