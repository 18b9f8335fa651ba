// CI tests of issue 4 §5: the georover firmware .elf in simavr, in lock-step with the vehicle simulator
// (hil::HilController). Each run is a few simulated seconds (~0.2 s of wall time per simulated second).
// They skip — loudly — only when the firmware has not been built; CI builds it.
#include "hil/hil_controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/controller.h"
#include "sim/scenario/scenario.h"
#include "tests/hil/testfw.h"

namespace {

using hil_test::Track;

// Flat ground; the encoder and gains settings every test here shares.
//  - the encoder: the simulator's default 360 quadrature edges per wheel turn; firmware/encoders.h decodes
//    x2 (both edges of channel A), giving the 180 counts per turn core::ControllerParams assumes.
//  - send_gains: the companion sends the scenario's kp = 2, ki = 10 (sim/run/speed_loop.h's tuning for this
//    drivetrain) with SetPidGains; with the paper's §4.4 gains the wheel speeds take ~40 s to settle.
std::string base_toml(const std::string& name, double lateral_ratio = 1.0, const std::string& terrain = "",
                      const std::string& friction_extra = "", const std::string& sensors_extra = "") {
  return "[scenario]\nname = \"" + name + "\"\nduration_s = 10\nseed = 7\nlog_rate_hz = 50\n" +
         (terrain.empty() ? std::string("[terrain]\ntype = \"plane\"\nfriction_coeff = 0.8\n") : terrain) +
         "[friction]\nlateral_ratio = " + std::to_string(lateral_ratio) + "\n" + friction_extra +
         "[sensors.scanner]\nenabled = false\n" + sensors_extra +
         "[controller]\nsend_gains = true\n";
}

// The IMU as the firmware configures the MPU-6050 (firmware/mpu6050.cpp: DLPF_CFG = 3, SMPLRT_DIV = 0, so
// a new sample every 1 ms), not the simulator's default 100 Hz output. HOLD's braking integrates the forward
// specific force: with a sample held for 10 ms its age at the control tick (0–10 ms, set by the loop's
// phase) shifts the speed estimate by up to a·10 ms, and the release by up to two ticks (docs/hil.md).
const char* const kFirmwareImu = "[sensors.imu]\nrate_hz = 1000\n";

struct HilRig {
  sim::Scenario sc;
  hil::HilParams hp;
  std::unique_ptr<hil::HilController> ctl;
  std::unique_ptr<sim::Simulation> sim;
  Track track;

  /// simavr_bus: simavr's own TWI timing instead of the bit rate's (hil::AvrParams::twi_bit_rate_timing).
  HilRig(const std::string& fw, const std::string& toml, bool simavr_bus = false)
      : sc(sim::load_scenario_text(toml, "hil_test.toml")) {
    hp.firmware = fw;
    hp.avr.twi_bit_rate_timing = !simavr_bus;
    ctl = std::make_unique<hil::HilController>(hp, sc);
    sim = std::make_unique<sim::Simulation>(sc, sc.seed, ctl.get());
  }
  double t() const { return sim->vehicle().state().time_s; }
  /// Steps until simulated time t_end (s).
  void run_to(double t_end) {
    while (t() < t_end - 1e-9) sim->step(&track);
  }
  const core::proto::Telemetry& telemetry() { return sim->companion()->telemetry(); }
};

// Tests that AUTO with ωL = 10, ωR = 12 rad/s drives the paper's 1.32 m circle (R = C/2·(ωR+ωL)/(ωR−ωL),
// C = 0.24 m) within 5 % where lateral wheel scrub is small. The kinematic radius holds only without
// scrub: lateral_ratio 0.1 (lateral friction μ_y = 0.08) still carries the centripetal force
// v²/R = 0.52 m/s² but hardly resists the yaw; at 0.05 the robot slides outward (μ_y g = 0.39 m/s² <
// 0.52), so the path is no circle at all.
TEST(HilFirmware, AutoCircleMatchesKinematicRadiusWithoutScrub) {
  HIL_REQUIRE_FIRMWARE(fw);
  HilRig rig(fw, base_toml("circle_low_scrub", 0.1) + "[[drive]]\nduration_s = 10\nomega_left_radps = 10\nomega_right_radps = 12\n");
  rig.run_to(8.0);
  const auto c = hil_test::fit_circle(rig.track.poses, 3.0, 8.0);
  const double expected = 0.24 / 2 * (12.0 + 10.0) / (12.0 - 10.0);
  EXPECT_NEAR(c[2], expected, 0.05 * expected) << "centre " << c[0] << ", " << c[1];
  EXPECT_EQ(rig.sim->companion()->frame_errors(), 0u);
  EXPECT_EQ(rig.ctl->stats().resets, 0u);
}

// Tests that on isotropic ground the same firmware's circle is the skid-steer one: within 5 % of the radius
// the host wheel-speed loop gives on the same ground (an independent controller; ≈ 2.16 m, far from 1.32).
TEST(HilFirmware, AutoCircleOnIsotropicGroundMatchesTheSkidSteerRadius) {
  HIL_REQUIRE_FIRMWARE(fw);
  const std::string drive = "[[drive]]\nduration_s = 10\nomega_left_radps = 10\nomega_right_radps = 12\n";
  HilRig rig(fw, base_toml("circle_isotropic", 1.0) + drive);
  rig.run_to(8.0);
  const double r_hil = hil_test::fit_circle(rig.track.poses, 3.0, 8.0)[2];
  // Reference: the scripted mode (sim::SpeedLoop, per side) on the same scenario.
  sim::Scenario ref = sim::load_scenario_text(base_toml("circle_isotropic_ref", 1.0) + drive, "ref.toml");
  Track tr;
  sim::RunOptions o;
  o.duration_s = 8.0;
  sim::run_scenario(ref, o, &tr);
  const double r_ref = hil_test::fit_circle(tr.poses, 3.0, 8.0)[2];
  EXPECT_GT(r_ref, 1.5 * 1.32);  // the skid-steer circle is much wider than the kinematic one
  EXPECT_NEAR(r_hil, r_ref, 0.05 * r_ref);
}

// Tests MANUAL: the stick centred arms the joystick, pushed forward the robot drives straight ahead,
// centred again it brakes and stands within 1 s.
TEST(HilFirmware, ManualJoystickForwardDrivesCentredStops) {
  HIL_REQUIRE_FIRMWARE(fw);
  HilRig rig(fw, base_toml("manual") +
                     "[[drive]]\nduration_s = 0.5\njoystick_throttle = 0\njoystick_steer = 0\n"
                     "[[drive]]\nduration_s = 2\njoystick_throttle = 1\njoystick_steer = 0\n"
                     "[[drive]]\nduration_s = 6.5\njoystick_throttle = 0\njoystick_steer = 0\n");
  rig.run_to(0.5);
  EXPECT_EQ(rig.telemetry().mode, static_cast<uint8_t>(core::proto::Mode::kManual));
  EXPECT_TRUE(rig.telemetry().status & core::kStatusManualArmed);
  EXPECT_LT(std::abs(rig.track.at(0.5).x), 0.01);
  rig.run_to(2.5);
  const Track::Pose moving = rig.track.at(2.5);
  EXPECT_GT(moving.x, 0.8);                 // full stick: ~0.9 m/s after the slew
  EXPECT_LT(std::abs(moving.y), 0.05 * moving.x);
  EXPECT_GT(moving.vx, 0.5);
  EXPECT_GT(rig.telemetry().duty[0], 200);  // open-loop duty from the stick
  // Centred: the command slews to zero (0.25 s) and the bridges brake (manual_centred_brakes; the paper's
  // sketch coasted, and the rover then rolled ~4.5 s); at rest within 1 s.
  rig.run_to(3.0);
  EXPECT_EQ(rig.telemetry().duty[0], 0);
  EXPECT_EQ(rig.telemetry().duty[1], 0);
  EXPECT_EQ(rig.ctl->bridge(0).mode, core::BridgeMode::kBrake);
  EXPECT_EQ(rig.ctl->bridge(1).mode, core::BridgeMode::kBrake);
  double t_stand = -1;
  while (rig.t() < 4.0) {
    rig.sim->step(&rig.track);
    const double vx = rig.sim->vehicle().state().vx_mps;
    if (std::abs(vx) >= 0.02) {
      t_stand = -1;
    } else if (t_stand < 0) {
      t_stand = rig.t();
    }
  }
  ASSERT_GT(t_stand, 0) << "still rolling 1.5 s after centring";
  EXPECT_LE(t_stand - 2.5, 1.0);
  std::printf("MANUAL centred at 2.5 s from %.2f m/s: at rest %.3f s later\n", moving.vx, t_stand - 2.5);
  rig.run_to(9.0);
  EXPECT_LT(std::abs(rig.track.at(9.0).vx), 0.02);
}

// What happens after the companion falls silent (or HOLD is commanded) at speed, stepped to t_end.
struct StopTrace {
  double t_stand = -1;   // the rover below 2 cm/s from then on (s, simulation time)
  double min_vx = 1e9;   // smallest forward speed: negative = backing up (m/s)
  bool reversed = false; // a bridge drove in reverse (active braking or the PID braking)
  bool slowdown_seen = false, braking_seen = false;  // telemetry status bits
};
StopTrace trace_stop(HilRig& rig, double t_end) {
  StopTrace s;
  while (rig.t() < t_end) {
    rig.sim->step(&rig.track);
    const core::BridgeMode l = rig.ctl->bridge(0).mode, r = rig.ctl->bridge(1).mode;
    s.reversed = s.reversed || l == core::BridgeMode::kReverse || r == core::BridgeMode::kReverse;
    s.slowdown_seen = s.slowdown_seen || (rig.telemetry().status & core::kStatusLinkSlowdown);
    s.braking_seen = s.braking_seen || (rig.telemetry().status & core::kStatusActiveBraking);
    const double vx = rig.sim->vehicle().state().vx_mps;
    s.min_vx = std::min(s.min_vx, vx);
    if (std::abs(vx) >= 0.02) {
      s.t_stand = -1;  // standing means staying still
    } else if (s.t_stand < 0) {
      s.t_stand = rig.t();
    }
  }
  return s;
}

// Tests the link failsafe (issue 4 §5 c): when the companion stops sending, the rover stands still within
// 0.6 s, whenever within its 0.1 s command period the silence begins. 250 ms after the last command the
// firmware starts slowing down (3 m/s²), at 500 ms it enters HOLD (CommandTimeout), both bridges brake
// (or hold with a few duty counts of slope feedforward); the rover never backs up. Measured without the slowdown (shorting at HOLD only), it stood ~0.4 s after
// HOLD, i.e. up to 0.9 s after the silence.
TEST(HilFirmware, SilentCompanionStandsStillWithin600ms) {
  HIL_REQUIRE_FIRMWARE(fw);
  for (const double phase : {0.001, 0.05, 0.099}) {  // silence 1, 50, 99 ms after a command went out
    HilRig rig(fw, base_toml("silence", 1.0, "", "", kFirmwareImu) + "[[drive]]\nduration_s = 10\nomega_left_radps = 8\nomega_right_radps = 8\n");
    rig.run_to(2.0 + phase);
    const double v0 = rig.sim->vehicle().state().vx_mps;
    ASSERT_GT(v0, 0.5);
    rig.sim->companion()->set_silent(true);
    const double t_silent = rig.t();
    const StopTrace s = trace_stop(rig, t_silent + 1.5);
    ASSERT_GT(s.t_stand, 0) << "never came to rest";
    EXPECT_LE(s.t_stand - t_silent, 0.6) << "still moving 0.6 s after the companion went silent";
    EXPECT_GT(s.t_stand - t_silent, 0.25) << "stopped before the slowdown could begin";
    EXPECT_GT(s.min_vx, -0.02) << "the rover backed up";
    EXPECT_TRUE(s.slowdown_seen);
    // Both bridges brake, or hold with the slope feedforward's few duty counts: the IMU's forward reading at
    // HOLD still carries the end of the slowdown, up to ~1 m/s² (12 counts; see HoldAtSpeedBrakesActively).
    for (int side = 0; side < 2; ++side) {
      const core::BridgeOutput& b = rig.ctl->bridge(side);
      EXPECT_TRUE(b.mode == core::BridgeMode::kBrake || std::abs(core::bridge_signed_duty(b)) <= 12)
          << "side " << side << " duty " << core::bridge_signed_duty(b);
    }
    EXPECT_EQ(rig.telemetry().mode, static_cast<uint8_t>(core::proto::Mode::kHold));
    EXPECT_TRUE(rig.telemetry().faults_latched & core::kFaultCommandTimeout);
    std::printf("silent %3.0f ms after a command, from %.2f m/s: at rest (< 2 cm/s) %.3f s after the silence, "
                "min vx %.4f m/s\n",
                phase * 1e3, v0, s.t_stand - t_silent, s.min_vx);
  }
}

// Tests HOLD commanded at 0.6 m/s: the firmware brakes with reverse voltage (status bit) until the IMU's
// speed estimate says the ground has stopped, then shorts; the rover is at rest within 0.15 s of the
// command and does not back up.
TEST(HilFirmware, HoldAtSpeedBrakesActively) {
  HIL_REQUIRE_FIRMWARE(fw);
  HilRig rig(fw, base_toml("hold_at_speed", 1.0, "", "", kFirmwareImu) + "[[drive]]\nduration_s = 2\nomega_left_radps = 8\nomega_right_radps = 8\n"
                                                "[[drive]]\nduration_s = 8\nhold = true\n");
  rig.run_to(2.0);
  const double v0 = rig.sim->vehicle().state().vx_mps;
  ASSERT_GT(v0, 0.5);
  const StopTrace s = trace_stop(rig, 3.0);
  ASSERT_GT(s.t_stand, 0) << "never came to rest";
  EXPECT_TRUE(s.reversed);
  EXPECT_TRUE(s.braking_seen);
  EXPECT_LE(s.t_stand - 2.0, 0.15);
  EXPECT_GT(s.min_vx, -0.02) << "the rover backed up";
  // Then the hill hold: on flat ground a short, or the slope feedforward's few duty counts from the IMU's
  // forward reading at HOLD (hold_position_ff_duty_per_mps2 = 12 per m/s²; the rover's own acceleration then
  // is a few 0.1 m/s²), never a drive.
  const core::BridgeOutput& b = rig.ctl->bridge(0);
  EXPECT_TRUE(b.mode == core::BridgeMode::kBrake || std::abs(core::bridge_signed_duty(b)) <= 6)
      << "duty " << core::bridge_signed_duty(b);
  EXPECT_EQ(rig.telemetry().mode, static_cast<uint8_t>(core::proto::Mode::kHold));
  std::printf("HOLD at %.2f m/s: at rest %.3f s later, min vx %.4f m/s, then duty %d\n", v0, s.t_stand - 2.0, s.min_vx,
              core::bridge_signed_duty(b));
}

// Tests robustness to line noise: 10,000 random bytes on the UART; the firmware keeps running (telemetry
// continues, no reset), its decoder error counter rises, and valid commands after the noise work again.
TEST(HilFirmware, RandomBytesDoNotStopTheFirmware) {
  HIL_REQUIRE_FIRMWARE(fw);
  HilRig rig(fw, base_toml("noise") + "[[drive]]\nduration_s = 10\nomega_left_radps = 8\nomega_right_radps = 8\n");
  rig.run_to(1.0);
  const uint32_t errors_before = hil::decoder_errors(rig.telemetry().rx);
  const uint64_t frames_before = rig.sim->companion()->telemetry_frames();
  std::mt19937 gen(42);
  std::vector<uint8_t> noise(10000);
  for (uint8_t& b : noise) b = static_cast<uint8_t>(gen());
  rig.sim->companion()->inject(noise);
  rig.run_to(2.0);  // the noise occupies the line for ~0.94 s (93.5 µs per byte)
  // Telemetry kept coming during the noise: 20 Hz → ~20 frames in this second.
  EXPECT_GE(rig.sim->companion()->telemetry_frames() - frames_before, 15u);
  rig.run_to(4.0);
  const core::proto::Telemetry& t = rig.telemetry();
  EXPECT_GT(hil::decoder_errors(t.rx), errors_before + 30) << "the robot's decoder saw the garbage";
  EXPECT_EQ(rig.ctl->stats().resets, 0u);
  EXPECT_FALSE(rig.ctl->stats().halted);
  // Commands after the noise: back in AUTO at the commanded speed.
  EXPECT_EQ(t.mode, static_cast<uint8_t>(core::proto::Mode::kAuto));
  // The commanded setpoints reached the PID and the wheels follow them (the telemetry's own speed is the
  // encoder estimate, ±1 rad/s of quantisation at 8 rad/s with 180 counts per turn and a 5 ms tick).
  EXPECT_EQ(t.wheel_setpoint_crad_s[0], 800);
  EXPECT_EQ(t.wheel_setpoint_crad_s[1], 800);
  EXPECT_NEAR(rig.sim->vehicle().state().wheel_speed_radps[0], 8.0, 0.5);
  EXPECT_NEAR(rig.sim->vehicle().state().wheel_speed_radps[2], 8.0, 0.5);
  EXPECT_NEAR(t.wheel_speed_crad_s[0] / 100.0, 8.0, 1.5);
  EXPECT_GT(rig.sim->vehicle().state().vx_mps, 0.4);
}

// Tests the tilt failsafe: driving onto a 33° ramp (tilt limit 30°) the firmware switches to HOLD with the
// tilt fault latched, both bridges off (brake or coast), and refuses AUTO afterwards. The fault is a
// condition only while the accelerometer shows > 25° (30° − hysteresis): braking on the slope changes the
// specific force at once, so a 50 ms telemetry frame rarely catches it active; latched is the flag.
TEST(HilFirmware, TiltBeyondTheLimitStopsTheMotors) {
  HIL_REQUIRE_FIRMWARE(fw);
  // Flat to x = 0.5 m, then 1.3 m up over 2 m (33°), then flat again; μ = 1 so that it can climb.
  const std::string t = base_toml("tilt", 1.0,
                                  "[terrain]\ntype = \"shapes\"\nfriction_coeff = 1.0\norigin_x_m = -2\norigin_y_m = -3\n"
                                  "cell_m = 0.05\nrows = 121\ncols = 141\n"
                                  "[[terrain.shape]]\nkind = \"ramp\"\nx_m = 0.5\ny_m = 0\nyaw_rad = 0\nlength_m = 2\n"
                                  "width_m = 6\nrise_m = 1.3\nplateau_length_m = 2\n") +
                        "[[drive]]\nduration_s = 10\nomega_left_radps = 6\nomega_right_radps = 6\n";
  HilRig rig(fw, t);
  double t_tilt = -1;
  uint16_t tilt_at_trip = 0;
  core::BridgeMode modes_at_trip[2] = {core::BridgeMode::kForward, core::BridgeMode::kForward};
  double max_pitch = 0;
  while (rig.t() < 5.0) {
    rig.sim->step(&rig.track);
    max_pitch = std::fmax(max_pitch, -sim::pitch_rad(rig.sim->vehicle().state()));
    if (t_tilt < 0 && rig.sim->companion()->telemetry_frames() > 0 && (rig.telemetry().faults_latched & core::kFaultTilt)) {
      t_tilt = rig.t();
      tilt_at_trip = rig.telemetry().tilt_mrad;
      modes_at_trip[0] = rig.ctl->bridge(0).mode;
      modes_at_trip[1] = rig.ctl->bridge(1).mode;
      EXPECT_EQ(rig.telemetry().mode, static_cast<uint8_t>(core::proto::Mode::kHold));
    }
  }
  EXPECT_GT(max_pitch, 0.5236) << "the robot never got beyond 30 degrees";
  ASSERT_GT(t_tilt, 0.5) << "no tilt fault (or one at the start, on flat ground)";
  for (int s = 0; s < 2; ++s)
    EXPECT_TRUE(modes_at_trip[s] == core::BridgeMode::kBrake || modes_at_trip[s] == core::BridgeMode::kCoast) << "side " << s;
  // The fault stays latched and blocks AUTO: the robot, braked, slides back down the ramp, and the
  // companion's SetMode(AUTO) requests are refused.
  const core::proto::Telemetry& tm = rig.telemetry();
  EXPECT_EQ(tm.mode, static_cast<uint8_t>(core::proto::Mode::kHold));
  EXPECT_TRUE(tm.faults_latched & core::kFaultTilt);
  EXPECT_GT(rig.sim->companion()->acks_refused(), 0u);
  EXPECT_GT(rig.sim->companion()->fault_events(), 1u);
  EXPECT_FALSE(rig.sim->summary().tipped_over);
  std::printf("tilt fault at %.3f s (telemetry tilt then %u mrad), max pitch %.3f rad\n", t_tilt, tilt_at_trip, max_pitch);
}

// Tests that the in-process controller (georover sim --controller core) and the firmware in simavr drive
// the same trajectory: straight, circle, twist, hold. Tolerance 1 % of the path length in position and
// 0.02 rad in heading. Both run the same core::Controller code with the same inputs and the same loop plan
// (core/loop_plan.h); what differs is timing — the firmware's first loop starts after its set-up, so its
// 5 ms control ticks fall at other instants; its I2C reads take their bus time before step(), and its
// outputs take effect at the next 1 ms lock-step boundary; the AVR's float library (sinf, atan2f in the
// odometry) also differs from glibc in the last bits. A 2.5 ms shift of the control timing at 0.8 m/s is
// 2 mm per speed change.
TEST(HilFirmware, InProcessAndHilTrajectoriesAgree) {
  HIL_REQUIRE_FIRMWARE(fw);
  const std::string toml = base_toml("compare") +
                           "[[drive]]\nduration_s = 2\nomega_left_radps = 10\nomega_right_radps = 10\n"
                           "[[drive]]\nduration_s = 2\nomega_left_radps = 10\nomega_right_radps = 12\n"
                           "[[drive]]\nduration_s = 2\nspeed_mps = 0.4\nyaw_rate_radps = -0.8\n"
                           "[[drive]]\nduration_s = 1\nhold = true\n";
  HilRig rig(fw, toml);
  rig.run_to(7.0);
  sim::Scenario sc = sim::load_scenario_text(toml, "compare.toml");
  sc.controller.loop = sim::ControllerLoop::kCore;
  sim::Simulation in_process(sc, sc.seed);
  Track tr;
  while (in_process.vehicle().state().time_s < 7.0 - 1e-9) in_process.step(&tr);
  ASSERT_EQ(tr.poses.size(), rig.track.poses.size());
  double path = 0, max_err = 0, max_yaw_err = 0;
  for (size_t i = 0; i < tr.poses.size(); ++i) {
    if (i > 0) path += std::hypot(tr.poses[i].x - tr.poses[i - 1].x, tr.poses[i].y - tr.poses[i - 1].y);
    max_err = std::fmax(max_err, std::hypot(tr.poses[i].x - rig.track.poses[i].x, tr.poses[i].y - rig.track.poses[i].y));
    max_yaw_err = std::fmax(max_yaw_err, std::abs(tr.poses[i].yaw - rig.track.poses[i].yaw));
  }
  ASSERT_GT(path, 3.0);
  EXPECT_LT(max_err, 0.01 * path) << "path " << path << " m";
  EXPECT_LT(max_yaw_err, 0.02);
  std::printf("in-process vs HIL over %.2f m: max position difference %.4f m, heading %.4f rad\n", path, max_err, max_yaw_err);
}

// Tests hill hold as flashed: HOLD commanded at 0.6 m/s up a 27 % (15°) grade; the rover stands within
// 0.5 s and holds its place (< 5 mm over the next second) instead of rolling back down.
TEST(HilFirmware, HoldOnASlopeHoldsThePosition) {
  HIL_REQUIRE_FIRMWARE(fw);
  HilRig rig(fw, base_toml("hill_hold", 1.0, "[terrain]\ntype = \"plane\"\ngrade_x = 0.27\nfriction_coeff = 0.8\n", "",
                           kFirmwareImu) +
                     "[[drive]]\nduration_s = 2\nomega_left_radps = 8\nomega_right_radps = 8\n"
                     "[[drive]]\nduration_s = 8\nhold = true\n");
  rig.run_to(2.0);
  ASSERT_GT(rig.sim->vehicle().state().vx_mps, 0.4);
  const StopTrace s = trace_stop(rig, 2.6);
  const double x0 = rig.sim->vehicle().state().x_m;
  rig.run_to(3.6);
  const double drift = rig.sim->vehicle().state().x_m - x0;
  ASSERT_GT(s.t_stand, 0) << "never came to rest";
  EXPECT_LE(s.t_stand - 2.0, 0.5);
  EXPECT_LT(std::abs(drift), 0.005);
  EXPECT_EQ(rig.telemetry().mode, static_cast<uint8_t>(core::proto::Mode::kHold));
  std::printf("HOLD at 0.6 m/s up 27 %%: at rest %.3f s later, %.1f mm in the next second\n", s.t_stand - 2.0,
              1e3 * drift);
}

// Tests the firmware's VL53L0X driver against the emulated part: the init runs ST's sequence (tuning
// settings, reference SPADs, VHV and phase calibration: exactly two calibrations), every single shot is
// started with the stop variable written back, none before the init was complete, and the scan streams
// valid points.
TEST(HilFirmware, RangerInitFollowsTheApiSequence) {
  HIL_REQUIRE_FIRMWARE(fw);
  HilRig rig(fw, "[scenario]\nname = \"ranger\"\nduration_s = 3\nseed = 7\n[terrain]\ntype = \"plane\"\n"
                 "[[obstacle]]\nkind = \"circle\"\nx_m = 0.8\ny_m = 0\nradius_m = 0.3\n"
                 "[controller]\nsend_gains = true\n[[drive]]\nduration_s = 3\nhold = true\n");
  rig.run_to(3.0);
  const hil::HilStats& st = rig.ctl->stats();
  EXPECT_EQ(st.range_calibrations, 2u);
  EXPECT_GT(st.range_measurements, 50u);
  EXPECT_EQ(st.range_unconfigured, 0u);
  EXPECT_EQ(st.range_without_stop_variable, 0u);
  EXPECT_GT(rig.sim->companion()->scan_points(), 50u);
  EXPECT_EQ(st.resets, 0u);
  std::printf("VL53L0X: %llu calibrations, %llu measurements, %llu scan points\n",
              static_cast<unsigned long long>(st.range_calibrations), static_cast<unsigned long long>(st.range_measurements),
              static_cast<unsigned long long>(rig.sim->companion()->scan_points()));
}

// Tests that the VL53L0X init recomputes the timing budget after switching the MSRC and TCC steps off, as
// ST's API does: the emulated part's registers then give the tuned sequence's 33,849 µs to the timeout
// encoding's resolution, 33,823 µs (hand-computed in tests/hil/test_twi_devices.cpp), not the 31,230 µs
// the shortened sequence takes without it.
TEST(HilFirmware, RangerInitRecomputesTheTimingBudget) {
  HIL_REQUIRE_FIRMWARE(fw);
  HilRig rig(fw, "[scenario]\nname = \"budget\"\nduration_s = 1\nseed = 7\n[terrain]\ntype = \"plane\"\n"
                 "[controller]\nsend_gains = true\n[[drive]]\nduration_s = 1\nhold = true\n");
  rig.run_to(0.5);
  EXPECT_EQ(rig.ctl->stats().range_calibrations, 2u);
  EXPECT_EQ(rig.ctl->ranger().budget_us(), 33823u);
}

// Tests the loop at real bus timing (the TWI timed at the firmware's 400 kHz): driving a circle with the
// scan running, no loop body takes more than 2,350 µs of its 2,500 µs slot (the firmware's own
// loop_exec_us, the largest telemetry maximum of the run) and the fixed-rate schedule holds (one watchdog
// kick per 2.5 ms). The emulated ranger's part error 0, 5 and 10 %
// (shots of 33.8, 35.5 and 37.2 ms, each spread by up to 1 ms) puts shot completions at every phase of the
// 5 ms control tick. Before the loop plan the worst loop took 2,904 µs at this bus timing (a shot's
// completion with a Telemetry frame and an LM75 read) and 2,544 µs with simavr's faster bus.
TEST(HilFirmware, EveryLoopFitsItsSlotAtRealBusTiming) {
  HIL_REQUIRE_FIRMWARE(fw);
  const sim::Scenario sc = sim::load_scenario("flat_circle");
  double worst_us = 0;
  for (const double error : {0.0, 0.05, 0.10}) {
    hil::HilParams hp;
    hp.firmware = fw;
    hp.ranger_clock_error_min = hp.ranger_clock_error_max = error;
    hil::HilController ctl(hp, sc);
    sim::Simulation simulation(sc, sc.seed, &ctl);
    // From 0.5 s on: the first loops after set-up catch up with the fixed-rate schedule.
    uint64_t kicks = 0;
    ctl.avr().on_wdr([&](uint64_t) { kicks += ctl.avr().time_s() > 0.5 ? 1 : 0; });
    double loop_us = 0;
    while (simulation.vehicle().state().time_s < 4.0) {
      simulation.step(nullptr);
      if (simulation.vehicle().state().time_s > 0.5 && simulation.companion()->telemetry_frames() > 0)
        loop_us = std::fmax(loop_us, simulation.companion()->telemetry().loop_exec_us_max);
    }
    const hil::HilStats& st = ctl.stats();
    EXPECT_EQ(st.resets, 0u);
    EXPECT_GT(st.range_measurements, 60u) << "the scan runs";
    EXPECT_GT(simulation.companion()->telemetry_frames(), 60u);
    EXPECT_LE(loop_us, 2350.0) << "part error " << error;
    EXPECT_NEAR(static_cast<double>(kicks), 3.5 / 0.0025, 1.0) << "part error " << error;
    worst_us = std::fmax(worst_us, loop_us);
    std::printf("part error %.2f: worst loop %.0f us, %llu kicks in 3.5 s, %llu shots, %llu telemetry frames\n",
                error, loop_us, static_cast<unsigned long long>(kicks), static_cast<unsigned long long>(st.range_measurements),
                static_cast<unsigned long long>(simulation.companion()->telemetry_frames()));
  }
  std::printf("worst loop at real bus timing: %.0f us of 2500\n", worst_us);
}

// Tests the program-counter profile: it attributes the firmware's time to its functions, finds the main
// loop's wait for the next 2.5 ms slot, and the busy part is a plausible share of the loop. The firmware
// sleeps through most of its wait (firmware/idle_wait.h): the largest share is "(sleep)"; before, the wait
// spun on micros() and main/micros led the profile.
TEST(HilFirmware, ProfileFindsTheMainLoopWait) {
  HIL_REQUIRE_FIRMWARE(fw);
  sim::Scenario sc = sim::load_scenario_text(base_toml("profile") + "[[drive]]\nduration_s = 1\nomega_left_radps = 8\nomega_right_radps = 8\n",
                                             "profile.toml");
  hil::HilParams hp;
  hp.firmware = fw;
  hp.profile_interval_cycles = 97;
  sim::RunOptions o;
  o.duration_s = 1.0;
  const hil::HilRunSummary r = hil::run_hil(sc, hp, o);
  EXPECT_NEAR(r.profile.samples, 16e6 / 97, 0.01 * 16e6 / 97);  // each sample may land up to one instruction late
  double total = 0;
  for (const auto& f : r.profile.functions) total += f.second;
  EXPECT_NEAR(total, 1.0, 1e-9);
  ASSERT_FALSE(r.profile.functions.empty());
  EXPECT_EQ(r.profile.functions[0].first, "(sleep)");
  EXPECT_GT(r.profile.sleep_share, 0.2);
  EXPECT_LE(r.profile.sleep_share, r.profile.wait_share);
  EXPECT_GT(r.profile.wait_share, 0.1);
  EXPECT_LT(r.profile.wait_share, 0.9);
  EXPECT_NEAR(r.busy_cycles_per_loop, (1 - r.profile.wait_share) * r.firmware_cycles_per_loop, 1e-6);
  EXPECT_NEAR(r.firmware_cycles_per_loop, 40000.0, 50.0);  // the 400 Hz fixed-rate loop at 16 MHz
}

}  // namespace

// Tests HOLD as flashed from BOOT (the companion's first command is HOLD: a rover parked on a slope at
// power-up) and from AUTO after 3 s at zero setpoints on the steepest grades: < 1 cm in the 60 s after HOLD
// was commanded, the stop included. AUTO at zero setpoints does not stand on −27 %: the rover still rolls
// at about 0.2 m/s when HOLD is commanded (an open defect of AUTO's zero-speed hold, docs/hil.md), so this
// case includes stopping from that speed. Before, HOLD from BOOT left the motors at 0 V and the rover rolled down the slope; before the
// slope feedforward (hold_position_ff_duty_per_mps2) HOLD from AUTO on −27 % drifted 10.1 mm.
TEST(HilFirmware, HoldFromBootAndAutoHoldsOnSlopes) {
  HIL_REQUIRE_FIRMWARE(fw);
  struct Case {
    const char* entry;
    double grade;
  };
  for (const Case c : {Case{"boot", 0.27}, Case{"auto", -0.27}}) {
    const std::string pre = std::string(c.entry) == "auto"
                                ? "[[drive]]\nduration_s = 3\nomega_left_radps = 0\nomega_right_radps = 0\n"
                                : "";
    HilRig rig(fw, base_toml("hold_entry", 1.0,
                             "[terrain]\ntype = \"plane\"\ngrade_x = " + std::to_string(c.grade) +
                                 "\nfriction_coeff = 0.8\n",
                             "stiction_time_s = 0.05\n", kFirmwareImu) +
                       pre + "[[drive]]\nduration_s = 61\nhold = true\n");
    const double t_hold = pre.empty() ? 0.0 : 3.0;
    rig.run_to(t_hold);
    const double x0 = rig.sim->vehicle().state().x_m;
    const double v0 = rig.sim->vehicle().state().vx_mps;
    rig.run_to(t_hold + 60.0);
    const double drift = rig.sim->vehicle().state().x_m - x0;
    EXPECT_EQ(rig.telemetry().mode, static_cast<uint8_t>(core::proto::Mode::kHold)) << c.entry;
    EXPECT_LT(std::abs(drift), 0.01) << c.entry << " grade " << c.grade;
    std::printf("HIL, HOLD from %s on grade %+.2f (moving at %+.3f m/s when commanded): %+.1f mm in 60 s\n", c.entry,
                c.grade, v0, 1e3 * drift);
  }
}
