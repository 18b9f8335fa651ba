// Tests of the controller-in-the-loop pieces of sim/runner (shared by `georover sim --controller core` and
// the HIL bridge): the board conversions, the scripted companion, the in-process CoreLoopController, and
// the new scenario keys. (They live with the HIL tests because these are the parts the HIL mode uses.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <string>

#include "core/joystick.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"
#include "tests/hil/testfw.h"

namespace {

using core::proto::Message;
using core::proto::Mode;
using core::proto::MsgType;

// The link constants of the default (Table 1) robot.
const companion::RobotConfig kRobot = sim::robot_config(sim::Scenario{});

// Tests the ADC helpers: simavr's transfer function at its ends, and that adc_mv_for_counts gives the
// smallest voltage that reads each count.
TEST(Board, AdcCountsAndTheirSmallestVoltage) {
  EXPECT_EQ(sim::board::adc_counts(0), 0);
  EXPECT_EQ(sim::board::adc_counts(2500), 511);   // 2500·1023/5000 = 511.5
  EXPECT_EQ(sim::board::adc_counts(5000), 1023);
  EXPECT_EQ(sim::board::adc_counts(9000), 1023);
  for (uint16_t c = 0; c <= 1023; ++c) {
    const uint32_t mv = sim::board::adc_mv_for_counts(c);
    ASSERT_EQ(sim::board::adc_counts(mv), c) << c;
    if (mv > 0) {
      ASSERT_LT(sim::board::adc_counts(mv - 1), c) << c;
    }
  }
  EXPECT_EQ(sim::board::volts_to_mv(0.5104), 510u);
  EXPECT_EQ(sim::board::volts_to_mv(-1), 0u);
  EXPECT_EQ(sim::board::volts_to_mv(NAN), 0u);
  EXPECT_EQ(sim::board::volts_to_mv(7.0), 5000u);
}

// Tests the joystick positions: centred reads 512 (the paper's dead zone → 0), the ends read 0 and 1023
// (full ±255 commands).
TEST(Board, JoystickPositions) {
  EXPECT_EQ(sim::board::joystick_counts(0.0), 512);
  EXPECT_EQ(sim::board::joystick_counts(1.0), 1023);
  EXPECT_EQ(sim::board::joystick_counts(-1.0), 0);
  EXPECT_EQ(sim::board::joystick_counts(NAN), 512);
  EXPECT_EQ(core::joystick_to_command(sim::board::joystick_counts(0.0)), 0);
  EXPECT_EQ(core::joystick_to_command(sim::board::joystick_counts(1.0)), 255);
  EXPECT_EQ(core::joystick_to_command(sim::board::joystick_counts(-1.0)), -255);
}

// Tests the replayed encoder positions: `from` at the step start, `to` by its end, one count per edge at
// edge_time, monotonic.
TEST(Board, EncoderPositionDuringAStep) {
  sim::BoardFrame f;
  f.t0_s = 2.0;
  f.dt_s = 0.001;
  f.encoder_from[0] = 10;
  f.encoder_to[0] = 14;
  f.encoder_from[1] = 3;
  f.encoder_to[1] = 0;
  EXPECT_EQ(f.encoder_at(0, 2.0), 10);
  EXPECT_EQ(f.encoder_at(0, 2.001), 14);
  EXPECT_EQ(f.encoder_at(1, 2.001), 0);
  for (int k = 1; k <= 4; ++k) {
    const double t = sim::board::edge_time(2.0, 0.001, 4, k);
    EXPECT_EQ(f.encoder_at(0, t), 10 + k);
    EXPECT_EQ(f.encoder_at(0, t - 1e-9), 10 + k - 1);
  }
  int64_t prev = 3;
  for (double t = 2.0; t <= 2.001; t += 1e-5) {
    const int64_t q = f.encoder_at(1, t);
    EXPECT_LE(q, prev);
    prev = q;
  }
}

// Decodes every frame in `bytes` (what the companion sent) with a robot-side decoder.
std::vector<Message> decode(const std::vector<uint8_t>& bytes) {
  core::proto::CommandDecoder d;
  std::vector<Message> out;
  for (uint8_t b : bytes) {
    Message m;
    if (d.feed(b, m) == core::proto::DecodeStatus::kMessage) out.push_back(m);
  }
  return out;
}

// A Telemetry frame as the robot would send it, in the given mode.
std::vector<uint8_t> telemetry_frame(Mode mode, uint8_t status) {
  Message m{};
  m.type = MsgType::kTelemetry;
  m.seq = 0;
  m.telemetry = core::proto::Telemetry{};
  m.telemetry.mode = static_cast<uint8_t>(mode);
  m.telemetry.status = status;
  uint8_t buf[core::proto::kMaxWireBytes];
  const size_t n = core::proto::encode_frame(m, buf, sizeof buf);
  return std::vector<uint8_t>(buf, buf + n);
}

// Tests the companion's opening: SetMode(AUTO), ScanControl, SetWheelSpeeds in 0.01 rad/s, with rising seq;
// then setpoints every command period, and SetMode repeated every mode_retry_s until telemetry shows AUTO.
TEST(ScriptedCompanion, CommandsAutoAndKeepsTheLinkAlive) {
  sim::ScriptedCompanion::Params p;
  sim::ScriptedCompanion c(p, kRobot);
  sim::DriveSegment seg;
  seg.kind = sim::DriveSegment::Kind::kWheelSpeeds;
  seg.omega_left_radps = 10;
  seg.omega_right_radps = -12.345;
  std::vector<uint8_t> out;
  c.tick(0.0, &seg, out);
  auto m = decode(out);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].type, MsgType::kSetMode);
  EXPECT_EQ(m[0].set_mode.mode, static_cast<uint8_t>(Mode::kAuto));
  EXPECT_EQ(m[1].type, MsgType::kScanControl);
  EXPECT_EQ(m[1].scan_control.run, 1);
  EXPECT_EQ(m[2].type, MsgType::kSetWheelSpeeds);
  EXPECT_EQ(m[2].set_wheel_speeds.left_crad_s, 1000);
  EXPECT_EQ(m[2].set_wheel_speeds.right_crad_s, -1235);
  EXPECT_EQ(m[1].seq, static_cast<uint8_t>(m[0].seq + 1));
  out.clear();
  c.tick(0.05, &seg, out);
  EXPECT_TRUE(out.empty());
  c.tick(0.1, &seg, out);
  m = decode(out);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].type, MsgType::kSetWheelSpeeds);
  out.clear();
  c.tick(0.25, &seg, out);  // no telemetry yet: SetMode and ScanControl again
  m = decode(out);
  ASSERT_GE(m.size(), 2u);
  EXPECT_EQ(m[0].type, MsgType::kSetMode);
  // Telemetry in AUTO and scanning: no more SetMode / ScanControl, only setpoints.
  for (uint8_t b : telemetry_frame(Mode::kAuto, core::kStatusScanning)) c.receive(b);
  EXPECT_EQ(c.telemetry_frames(), 1u);
  out.clear();
  for (double t = 0.3; t < 1.0; t += 0.001) c.tick(t, &seg, out);
  m = decode(out);
  EXPECT_EQ(m.size(), 7u);  // every 0.1 s
  for (const Message& x : m) EXPECT_EQ(x.type, MsgType::kSetWheelSpeeds);
}

// Tests a joystick segment (SetMode(MANUAL), then Heartbeats at 10 Hz), a twist segment (SetTwist in mm/s
// and mrad/s), silence (nothing at all) and injected bytes (sent first, raw).
TEST(ScriptedCompanion, ManualTwistSilenceAndInjection) {
  sim::ScriptedCompanion::Params p;
  p.scan = false;
  sim::ScriptedCompanion c(p, kRobot);
  sim::DriveSegment stick;
  stick.kind = sim::DriveSegment::Kind::kJoystick;
  std::vector<uint8_t> out;
  c.tick(0.0, &stick, out);
  auto m = decode(out);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].set_mode.mode, static_cast<uint8_t>(Mode::kManual));
  EXPECT_EQ(m[1].type, MsgType::kHeartbeat);
  EXPECT_EQ(c.wanted_mode(), Mode::kManual);
  sim::DriveSegment twist;
  twist.kind = sim::DriveSegment::Kind::kTwist;
  twist.speed_mps = 0.825;
  twist.yaw_rate_radps = -0.625;
  out.clear();
  c.tick(0.01, &twist, out);
  m = decode(out);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].set_mode.mode, static_cast<uint8_t>(Mode::kAuto));
  EXPECT_EQ(m[1].type, MsgType::kSetTwist);
  EXPECT_EQ(m[1].set_twist.v_mm_s, 825);
  EXPECT_EQ(m[1].set_twist.omega_mrad_s, -625);
  EXPECT_NEAR(c.setpoint_radps(0), 12.0, 1e-3);  // (v + ωC/2)/R: the left side is the outer one
  EXPECT_NEAR(c.setpoint_radps(1), 10.0, 1e-3);
  c.set_silent(true);
  out.clear();
  for (double t = 0.02; t < 2.0; t += 0.001) c.tick(t, &twist, out);
  EXPECT_TRUE(out.empty());
  c.set_silent(false);
  c.inject({0xAA, 0xBB});
  c.tick(2.0, &twist, out);
  ASSERT_GE(out.size(), 3u);
  EXPECT_EQ(out[0], 0xAA);
  EXPECT_EQ(out[1], 0xBB);
}

// Tests that the companion counts malformed frames from the robot and still decodes the good one after.
TEST(ScriptedCompanion, CountsFrameErrors) {
  sim::ScriptedCompanion c(sim::ScriptedCompanion::Params{}, kRobot);
  for (uint8_t b : {0x05, 0x11, 0x22, 0x33, 0x44, 0x00}) c.receive(b);  // a frame with a bad CRC
  EXPECT_EQ(c.frame_errors(), 1u);
  for (uint8_t b : telemetry_frame(Mode::kHold, 0)) c.receive(b);
  EXPECT_EQ(c.telemetry_frames(), 1u);
  EXPECT_EQ(c.telemetry().mode, static_cast<uint8_t>(Mode::kHold));
  EXPECT_EQ(c.frame_errors(), 1u);
}

// A board for the in-process controller alone: fixed sensor values, a scripted scanner, and a loopback of
// the serial line through a ScriptedCompanion.
struct FakeBoard : sim::RoverBoard {
  sim::BoardFrame f;
  std::deque<std::pair<double, uint8_t>> down;
  std::vector<std::pair<double, uint8_t>> up;
  std::vector<double> steps, measures;
  sim::ScriptedCompanion companion{sim::ScriptedCompanion::Params{}, kRobot};
  const sim::BoardFrame& frame() const override { return f; }
  bool step_pulse(double t, bool) override {
    steps.push_back(t);
    return steps.size() == 3;  // the third step passes the magnet
  }
  sim::RangeReading measure_range(double t) override {
    measures.push_back(t);
    sim::RangeReading r;
    r.valid = true;
    r.status = sim::RangeStatus::kValid;
    r.range_mm = 1500;
    return r;
  }
  double range_budget_s() const override { return 0.033; }
  bool take_downlink(double until, uint8_t* b, double* t) override {
    if (down.empty() || down.front().first > until) return false;
    *t = down.front().first;
    *b = down.front().second;
    down.pop_front();
    return true;
  }
  void uplink(uint8_t b, double t) override {
    up.push_back({t, b});
    companion.receive(b);
  }
};

// Tests the in-process loop: one Controller::step per 2.5 ms; commands arrive through the serial model
// and put it in AUTO; telemetry comes back at 20 Hz and its bytes leave no faster than the baud rate;
// encoder counts are decoded x2; the scan steps and one measurement per step comes back as range_new.
TEST(CoreLoopController, RunsTheFirmwareBoardLayerInProcess) {
  FakeBoard b;
  b.f.dt_s = 0.001;
  b.f.imu_valid = true;
  b.f.temperature_valid = true;
  b.f.temperature_c = 21.3;
  for (int i = 0; i < 4; ++i) b.f.adc_mv[i] = i < 2 ? sim::board::adc_mv_for_counts(512) : 600;
  sim::CoreLoopController ctl;
  sim::DriveSegment seg;
  seg.kind = sim::DriveSegment::Kind::kWheelSpeeds;
  seg.omega_left_radps = 5;
  seg.omega_right_radps = 5;
  int64_t q = 0;
  for (int k = 0; k < 1000; ++k) {
    b.f.t0_s = k * 0.001;
    std::vector<uint8_t> out;
    b.companion.tick(b.f.t0_s, &seg, out);
    for (uint8_t x : out) b.down.push_back({b.f.t0_s, x});
    b.f.encoder_from[0] = b.f.encoder_from[1] = q;
    q += 1;  // one quadrature count per ms on both sides
    b.f.encoder_to[0] = b.f.encoder_to[1] = q;
    ctl.advance(b);
  }
  EXPECT_EQ(ctl.loops(), 400u);  // 1 s / 2.5 ms
  EXPECT_EQ(ctl.controller().mode(), Mode::kAuto);
  EXPECT_FLOAT_EQ(ctl.controller().setpoint_radps(0), 5.0f);
  EXPECT_NEAR(b.companion.telemetry_frames(), 20.0, 1.0);
  EXPECT_EQ(b.companion.frame_errors(), 0u);
  for (size_t i = 1; i < b.up.size(); ++i) ASSERT_GE(b.up[i].first - b.up[i - 1].first, 10.0 / 115200 - 1e-12);
  // x2 decoding: 1000 quadrature counts → 500 in the firmware's counter (as reported in telemetry).
  EXPECT_NEAR(b.companion.telemetry().encoder_counts[0], sim::board::decoded_count(q - 1), 30);
  EXPECT_EQ(b.companion.telemetry().temperature_cdeg_c, 2100);  // the LM75's 0.5 °C step below 21.3
  // Scan (core/loop_plan.h): each step waits for its 33 ms measurement. A step made in the loop that read
  // the previous result runs part 1 of the start there, part 2 (the shot) 5 ms later in the next loop
  // without a tick; the result is read in the first loop without a tick from 30 ms after the shot's start
  // on that finds it done, 35 ms after the start: one step every 40 ms. The first step (made in a
  // transmitting loop) starts its shot 7.5 or 10 ms later: 42.5-45 ms.
  ASSERT_GT(b.steps.size(), 20u);
  EXPECT_GE(b.measures.size() + 1, b.steps.size());
  EXPECT_LE(b.measures.size(), b.steps.size());
  EXPECT_GE(b.steps[1] - b.steps[0], 0.0425 - 1e-9);
  EXPECT_LE(b.steps[1] - b.steps[0], 0.045 + 1e-9);
  for (size_t i = 2; i < b.steps.size(); ++i) EXPECT_NEAR(b.steps[i] - b.steps[i - 1], 0.040, 1e-9) << i;
  EXPECT_GT(b.companion.scan_points(), 15u);
}

// Tests the whole in-process mode in a Simulation (`georover sim --controller core`): AUTO reached and the
// wheel speeds tracked.
TEST(CoreLoopController, DrivesTheSimulatedRover) {
  sim::Scenario sc = sim::load_scenario_text(
      "[scenario]\nname = \"core\"\nduration_s = 3\n[controller]\ntype = \"core\"\nsend_gains = true\n"
      "[[drive]]\nduration_s = 3\nomega_left_radps = 8\nomega_right_radps = 8\n",
      "core.toml");
  EXPECT_EQ(sc.controller.loop, sim::ControllerLoop::kCore);
  sim::Simulation s(sc, 1);
  ASSERT_NE(s.companion(), nullptr);
  sim::RunOptions o;
  s.run(o, nullptr);
  const sim::VehicleState& v = s.vehicle().state();
  EXPECT_NEAR(v.wheel_speed_radps[0], 8.0, 0.4);
  EXPECT_NEAR(v.wheel_speed_radps[2], 8.0, 0.4);
  EXPECT_EQ(s.companion()->telemetry().mode, static_cast<uint8_t>(Mode::kAuto));
  EXPECT_TRUE(s.companion()->gains_acked());
  EXPECT_GT(v.x_m, 1.0);
}

// Tests a joystick segment in the scripted mode (no controller): the paper's open-loop mapping drives
// forward, and centred it coasts.
TEST(Scenario, JoystickSegmentInTheScriptedMode) {
  sim::Scenario sc = sim::load_scenario_text(
      "[scenario]\nname = \"stick\"\nduration_s = 2\n[[drive]]\nduration_s = 1\njoystick_throttle = 1\njoystick_steer = 0\n"
      "[[drive]]\nduration_s = 1\njoystick_throttle = 0\njoystick_steer = 0\n",
      "stick.toml");
  ASSERT_EQ(sc.drive[0].kind, sim::DriveSegment::Kind::kJoystick);
  sim::Simulation s(sc, 1);
  for (int k = 0; k < 1000; ++k) s.step(nullptr);
  const double v_full = s.vehicle().state().vx_mps;
  EXPECT_GT(v_full, 0.5);
  // Full duty at the bus voltage: the motors see (nearly) the whole battery.
  EXPECT_GT(s.vehicle().state().motor_voltage_v[0], 12.0);
  for (int k = 0; k < 100; ++k) s.step(nullptr);
  EXPECT_LT(s.vehicle().state().vx_mps, v_full);
  EXPECT_LT(std::abs(s.vehicle().state().motor_current_a[0]), 0.5) << "coasting: no current";
}

// Tests the new keys' errors: a joystick segment mixed with wheel speeds, and a lone stick axis.
TEST(Scenario, JoystickKeysAreChecked) {
  auto error_of = [](const std::string& drive) {
    try {
      sim::load_scenario_text("[scenario]\nname = \"x\"\n" + drive, "x.toml");
    } catch (const sim::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("[[drive]]\nduration_s = 1\njoystick_throttle = 1\njoystick_steer = 0\nomega_left_radps = 1\n"
                     "omega_right_radps = 1\n")
                .find("joystick"),
            std::string::npos);
  EXPECT_NE(error_of("[[drive]]\nduration_s = 1\njoystick_throttle = 1\n").find("joystick_steer"), std::string::npos);
  EXPECT_NE(error_of("[[drive]]\nduration_s = 1\njoystick_throttle = 2\njoystick_steer = 0\n").find("joystick_throttle"),
            std::string::npos);
  EXPECT_NE(error_of("[controller]\ntype = \"firmware\"\n").find("controller.type"), std::string::npos);
}

}  // namespace

// Runs the in-process controller (params as flashed unless changed) on flat μ = 0.8 ground at 8 rad/s for
// 2 s + phase, then either silences the companion or (hold) switches to a hold segment; returns how long
// after that the rover came to rest (< 2 cm/s from then on) and its smallest forward speed.
struct StopResult {
  double stand_s = -1, min_vx = 1e9;
  double peak_bridge_a = 0;  // largest |output current| of one side's bridge (both motors) after the silence / HOLD
  double x_at_0p6_m = 0, x_end_m = 0;  // the chassis x 0.6 s after the silence / hold, and at the end
  bool active_braking = false;
};
StopResult stop_in_process(const core::ControllerParams& cp, bool hold, double phase_s, double grade_x = 0,
                           const std::string& extra_toml = "", double loop_phase_s = 0) {
  const std::string drive = hold ? "[[drive]]\nduration_s = " + std::to_string(2.0 + phase_s) +
                                       "\nomega_left_radps = 8\nomega_right_radps = 8\n[[drive]]\nduration_s = 8\nhold = true\n"
                                 : "[[drive]]\nduration_s = 10\nomega_left_radps = 8\nomega_right_radps = 8\n";
  sim::Scenario sc = sim::load_scenario_text(
      "[scenario]\nname = \"core_stop\"\nduration_s = 10\nseed = 7\n[terrain]\ntype = \"plane\"\n"
      "grade_x = " + std::to_string(grade_x) + "\nfriction_coeff = 0.8\n[sensors.scanner]\nenabled = false\n" + extra_toml +
      "[controller]\ntype = \"core\"\nsend_gains = true\n" + drive,
      "core_stop.toml");
  sim::CoreLoopParams lp;
  lp.controller = cp;
  lp.loop_phase_s = loop_phase_s;
  sim::CoreLoopController ctl(lp);
  sim::Simulation s(sc, sc.seed, &ctl);
  hil_test::Track track;
  while (s.vehicle().state().time_s < 2.0 + phase_s - 1e-9) s.step(&track);
  EXPECT_GT(s.vehicle().state().vx_mps, 0.5);
  if (!hold) s.companion()->set_silent(true);
  const double t0 = s.vehicle().state().time_s;
  StopResult r;
  while (s.vehicle().state().time_s < t0 + 1.5) {
    s.step(&track);
    const sim::VehicleState& v = s.vehicle().state();
    r.active_braking = r.active_braking || ctl.controller().active_braking(0) || ctl.controller().active_braking(1);
    r.min_vx = std::min(r.min_vx, v.vx_mps);
    r.peak_bridge_a = std::max({r.peak_bridge_a, std::abs(v.motor_current_a[0] + v.motor_current_a[1]),
                                std::abs(v.motor_current_a[2] + v.motor_current_a[3])});
    if (v.time_s - t0 <= 0.6) r.x_at_0p6_m = v.x_m;
    r.x_end_m = v.x_m;
    if (std::abs(v.vx_mps) >= 0.02) {
      r.stand_s = -1;
    } else if (r.stand_s < 0) {
      r.stand_s = v.time_s - t0;
    }
  }
  EXPECT_EQ(ctl.controller().mode(), Mode::kHold);
  return r;
}

// p with HOLD reduced to shorted motors: no active braking, no hill hold (the comparison the tests quote).
core::ControllerParams shorting_only(core::ControllerParams p) {
  p.hold_reverse_duty = 0;
  p.hold_position_duty_max = 0;
  return p;
}

// Tests the link failsafe in process (the same core::Controller as the firmware, so its parameters can be
// varied): silent at any phase of the 0.1 s command period, the rover is at rest within 0.6 s and does not
// back up; without the link slowdown it is not (HOLD at 0.5 s and ~0.1 s of braking), and shorting alone
// at HOLD is slower still.
TEST(CoreLoopController, SilentCompanionStandsStillWithin600ms) {
  const core::ControllerParams flashed;
  for (const double phase : {0.001, 0.05, 0.099}) {
    const StopResult r = stop_in_process(flashed, false, phase);
    ASSERT_GT(r.stand_s, 0);
    EXPECT_LE(r.stand_s, 0.6) << "phase " << phase;
    EXPECT_GT(r.min_vx, -0.02) << "phase " << phase;
    std::printf("in process, silent %2.0f ms after a command: at rest after %.3f s, min vx %.4f m/s\n", phase * 1e3,
                r.stand_s, r.min_vx);
  }
  core::ControllerParams no_slowdown;
  no_slowdown.link_slowdown_ms = 0;
  const StopResult a = stop_in_process(no_slowdown, false, 0.001);
  const StopResult b = stop_in_process(shorting_only(no_slowdown), false, 0.001);
  ASSERT_GT(a.stand_s, 0);
  ASSERT_GT(b.stand_s, 0);
  EXPECT_TRUE(a.active_braking);
  EXPECT_FALSE(b.active_braking);
  EXPECT_GT(a.stand_s, 0.5);
  EXPECT_GT(b.stand_s, a.stand_s + 0.1);
  std::printf("in process, silent 1 ms after a command, no slowdown: at rest after %.3f s with active braking, "
              "%.3f s shorting only\n", a.stand_s, b.stand_s);
}

// Tests HOLD at 0.6 m/s in process: active braking stops the rover within 0.15 s without backing up, at
// least twice as fast as shorting alone.
TEST(CoreLoopController, HoldAtSpeedBrakesActively) {
  const core::ControllerParams flashed;
  const StopResult a = stop_in_process(flashed, true, 0.0);
  const StopResult b = stop_in_process(shorting_only(core::ControllerParams{}), true, 0.0);
  ASSERT_GT(a.stand_s, 0);
  ASSERT_GT(b.stand_s, 0);
  EXPECT_TRUE(a.active_braking);
  EXPECT_LE(a.stand_s, 0.15);
  EXPECT_GT(a.min_vx, -0.02);
  EXPECT_GT(b.stand_s, 2 * a.stand_s);
  std::printf("in process, HOLD at 0.6 m/s: at rest after %.3f s with active braking, %.3f s shorting only\n", a.stand_s,
              b.stand_s);
}

// Tests that HOLD at 0.6 m/s stops alike whatever the loop's phase against the simulation's 1 ms steps (the
// flashed firmware's phase follows from its set-up time, e.g. the I2C bus timing): over ten phases 0.25 ms
// apart the stop times lie within one control tick (5 ms) of each other, each within 0.15 s, none backing
// up. Before (full reverse from the filtered encoder speed at HOLD, released on the encoders' reversal) they
// spread over 0.110–0.210 s (measured with the half-tick release prediction already in): the release fell on
// whichever tick the wheel's one encoder count did, and the hill hold's damping on the quantised encoder
// speed then pushed the rover to and fro.
TEST(CoreLoopController, HoldAtSpeedStopDoesNotDependOnTheLoopPhase) {
  const core::ControllerParams flashed;
  double lo = 1e9, hi = -1e9, min_vx = 1e9;
  for (int k = 0; k < 10; ++k) {
    const StopResult r = stop_in_process(flashed, true, 0.0, 0.0, "", 0.00025 * k);
    ASSERT_GT(r.stand_s, 0) << "phase " << 0.25 * k << " ms";
    EXPECT_LE(r.stand_s, 0.15) << "phase " << 0.25 * k << " ms";
    lo = std::min(lo, r.stand_s);
    hi = std::max(hi, r.stand_s);
    min_vx = std::min(min_vx, r.min_vx);
  }
  EXPECT_LT(hi - lo, 0.005);
  EXPECT_GT(min_vx, -0.02);
  std::printf("in process, HOLD at 0.6 m/s over loop phases 0..2.25 ms: at rest after %.3f..%.3f s, min vx %.4f m/s\n",
              lo, hi, min_vx);
}

// The shortest stop from v0 to v1 (m/s) on flat ground when each of the two bridges carries at most
// bridge_a (A), from the simulator's default drivetrain (sim::DrivetrainParams) and the Table 1 rover: the
// wheel torque is at most Kt·G·bridge_a/2 per motor, so the braking force is at most F_b = 2·bridge_a·Kt·G/R;
// rolling resistance adds C_rr·m·g and the gearmotors' viscous friction c·v with c = 4·B·G²/R²; the wheels'
// and rotors' inertia adds 4·J/R² to the mass (J = J_rotor·G² + J_wheel). Momentum over the stop (the wheels
// start rolling and end at rest, slip or not): m_eff·dv/dt ≥ −(F_b + F_rr + c·v), so
//     t ≥ (m_eff / c)·ln((F_b + F_rr + c·v0) / (F_b + F_rr + c·v1)).
// With the defaults (Kt·G = 0.6 N·m/A, R = 0.075 m, m = 15 kg, m_eff = 24.49 kg, C_rr = 0.02, c = 3.56 N·s/m)
// from 0.6 to 0.02 m/s: 0.169 s at 5 A, 0.187 s at 4.5 A; 0.15 s would take 5.7 A per bridge.
double stop_time_bound_s(double bridge_a, double v0_mps, double v1_mps) {
  const sim::DrivetrainParams d;
  const double r = 0.075, m = 15.0, kt_wheel = double(d.motor.torque_nm_per_a) * double(d.motor.gear_ratio);
  const double m_eff = m + 4.0 * sim::wheel_side_inertia_kgm2(d) / (r * r);
  const double f0 = 2.0 * bridge_a * kt_wheel / r + 0.02 * m * 9.81;
  const double c = 4.0 * double(d.motor.viscous_nms_per_rad) * double(d.motor.gear_ratio) * double(d.motor.gear_ratio) / (r * r);
  return m_eff / c * std::log((f0 + c * v0_mps) / (f0 + c * v1_mps));
}

// Tests HOLD at 0.6 m/s under the bridge current limit (firmware limit 4.5 A, the simulated TA6586 with its
// 5 A): the active braking draws the limit against the back-EMF taken from the IMU's ground speed, so the
// rover is at rest within 15 ms (three control ticks) of the physical bound at 4.5 A, never faster than the
// bound at the driver's 5 A, does not back up, and no bridge carries more than the driver's 5 A. With the
// back-EMF from the filtered encoder speed (before) it took 0.265 s and backed up at 3.1 cm/s.
TEST(CoreLoopController, HoldAtSpeedBrakesAtTheCurrentLimit) {
  core::ControllerParams limited;
  limited.bridge_current_limit_a = 4.5f;
  const StopResult a = stop_in_process(limited, true, 0.0, 0.0, "[driver]\nenabled = true\n");
  const double bound_5a = stop_time_bound_s(5.0, 0.6, 0.02), bound_4p5a = stop_time_bound_s(4.5, 0.6, 0.02);
  EXPECT_NEAR(bound_5a, 0.169, 0.001);
  EXPECT_NEAR(bound_4p5a, 0.187, 0.001);
  ASSERT_GT(a.stand_s, 0);
  EXPECT_GE(a.stand_s, bound_5a);
  EXPECT_LE(a.stand_s, bound_4p5a + 0.015);
  EXPECT_GT(a.min_vx, -0.02);
  EXPECT_LE(a.peak_bridge_a, 5.0 * 1.01);
  std::printf("in process, HOLD at 0.6 m/s, 4.5 A firmware limit, 5 A driver: at rest after %.3f s (bound %.3f s at "
              "4.5 A, %.3f s at 5 A), min vx %.4f m/s, peak %.2f A per bridge\n",
              a.stand_s, bound_4p5a, bound_5a, a.min_vx, a.peak_bridge_a);
}

// Tests HOLD on slopes (hill hold): commanded at 0.6 m/s up or down a 10 % or 27 % (15°) grade, the rover
// stands within 0.5 s and then holds its place (< 5 mm in the next 0.9 s); without the hill hold the
// shorted motors let it creep down the slope for good.
TEST(CoreLoopController, HoldOnASlopeStandsAndHolds) {
  const core::ControllerParams flashed;
  for (const double grade : {0.1, 0.27, -0.1, -0.27}) {
    const StopResult a = stop_in_process(flashed, true, 0.0, grade);
    ASSERT_GT(a.stand_s, 0) << "grade " << grade;
    EXPECT_LE(a.stand_s, 0.5) << "grade " << grade;
    EXPECT_LT(std::abs(a.x_end_m - a.x_at_0p6_m), 0.005) << "grade " << grade;
    std::printf("in process, HOLD at 0.6 m/s on grade %+.2f: at rest after %.3f s, %.1f mm in the next 0.9 s, "
                "min vx %.3f m/s\n", grade, a.stand_s, 1e3 * (a.x_end_m - a.x_at_0p6_m), a.min_vx);
  }
  core::ControllerParams no_hill_hold;
  no_hill_hold.hold_position_duty_max = 0;
  const StopResult c = stop_in_process(no_hill_hold, true, 0.0, 0.27);
  EXPECT_LT(c.stand_s, 0) << "shorted motors alone held on 27 %";
  EXPECT_GT(std::abs(c.x_end_m - c.x_at_0p6_m), 0.05);
  std::printf("in process, 27 %% uphill without hill hold: %.0f mm in 0.9 s\n", 1e3 * (c.x_end_m - c.x_at_0p6_m));
}

// Runs HOLD entered from `entry` ("boot": the companion's first command is HOLD; "manual": 1 s of MANUAL
// with the stick centred; "auto": 1 s of AUTO at zero setpoints) on a plane of grade `grade` (uphill
// along +x) with the in-process controller; returns the chassis x when HOLD was commanded and 60 s later.
struct HoldDrift {
  double x_hold_m = 0, x_end_m = 0;
  bool held = false;
};
std::string hold_entry_toml(const std::string& entry, double grade) {
  std::string pre;
  if (entry == "manual") pre = "[[drive]]\nduration_s = 1\njoystick_throttle = 0\njoystick_steer = 0\n";
  if (entry == "auto") pre = "[[drive]]\nduration_s = 1\nomega_left_radps = 0\nomega_right_radps = 0\n";
  return "[scenario]\nname = \"hold_" + entry + "\"\nduration_s = 62\nseed = 5\nlog_rate_hz = 10\n[terrain]\ntype = \"plane\"\n"
         "grade_x = " + std::to_string(grade) + "\nfriction_coeff = 0.8\n[friction]\nstiction_time_s = 0.05\n"
         "[sensors.scanner]\nenabled = false\n[controller]\ntype = \"core\"\nsend_gains = true\n" + pre + "[[drive]]\nduration_s = 61\nhold = true\n";
}
HoldDrift hold_drift_in_process(const std::string& entry, double grade, const core::ControllerParams& cp = {}) {
  const sim::Scenario sc = sim::load_scenario_text(hold_entry_toml(entry, grade), "hold_entry.toml");
  sim::CoreLoopParams lp;
  lp.controller = cp;
  sim::CoreLoopController ctl(lp);
  sim::Simulation s(sc, sc.seed, &ctl);
  hil_test::Track track;
  const double t_hold = entry == "boot" ? 0.0 : 1.0;
  while (s.vehicle().state().time_s < t_hold - 1e-9) s.step(&track);
  HoldDrift r;
  r.x_hold_m = s.vehicle().state().x_m;
  while (s.vehicle().state().time_s < t_hold + 60.0 - 1e-9) s.step(&track);
  r.x_end_m = s.vehicle().state().x_m;
  r.held = ctl.controller().mode() == Mode::kHold && ctl.controller().holding_position(0) &&
           ctl.controller().holding_position(1);
  return r;
}

// Tests that HOLD holds position on ±10 % and ±27 % grades whatever mode it is entered from — BOOT (a rover
// parked on a slope at power-up), MANUAL with the stick centred and AUTO at zero setpoints (shorted motors:
// it rolls down the slope at ~0.2 m/s on 27 % until HOLD): < 1 cm in the 60 s after HOLD was commanded.
// Before, HOLD from BOOT left the motors at 0 V and the rover rolled ~4 m in 60 s on 10 %; without the slope
// feedforward (hold_position_ff_duty_per_mps2 = 0) the P loop's load error left 9.0–10.1 mm from MANUAL/AUTO
// on ±27 % (checked below). The ground has static friction (friction.stiction_time_s): without it the held
// wheels' contacts creep at the regularisation's creep speed whatever the controller does (2 cm in 60 s on 27 %).
TEST(CoreLoopController, HoldFromEveryModeHoldsOnSlopes) {
  for (const char* entry : {"boot", "manual", "auto"}) {
    for (const double grade : {0.1, 0.27, -0.1, -0.27}) {
      const HoldDrift d = hold_drift_in_process(entry, grade);
      EXPECT_TRUE(d.held) << entry << " grade " << grade;
      EXPECT_LT(std::abs(d.x_end_m - d.x_hold_m), 0.01) << entry << " grade " << grade;
      std::printf("in process, HOLD from %-6s on grade %+.2f: %+.1f mm in 60 s\n", entry, grade,
                  1e3 * (d.x_end_m - d.x_hold_m));
    }
  }
  core::ControllerParams no_feedforward;
  no_feedforward.hold_position_ff_duty_per_mps2 = 0;
  const HoldDrift p = hold_drift_in_process("auto", -0.27, no_feedforward);
  EXPECT_GT(std::abs(p.x_end_m - p.x_hold_m), 0.0095) << "the P loop alone";
  std::printf("in process, HOLD from auto on grade -0.27 without the slope feedforward: %+.1f mm in 60 s\n",
              1e3 * (p.x_end_m - p.x_hold_m));
}

// Tests the bridge current limit as flashed (core::ControllerParams::bridge_current_limit_a) on the simulated
// gearmotors: HOLD at 0.8 m/s on flat μ = 0.8 ground, with the active braking at a fixed full reverse
// (hold_brake_current_a = 0). Without the limit it draws far above what one TA6586 carries (> 15 A through
// one bridge: two motors); with an 8 A limit the simulated bridge current (|i| of the side's two motors
// summed) stays within it (+5 % for the current's rise within one 5 ms tick), and the rover still stops.
// The default back-EMF braking (hold_brake_current_a) draws far less than full reverse, without the limit
// and with the defaults (the 8 A limit on): checked too. Prints the stop times (README).
TEST(CoreLoopController, BridgeCurrentLimitBoundsTheBrakingCurrent) {
  auto run = [](float limit_a, double* stand_s, float brake_a = 0.0f) {
    const std::string toml =
        "[scenario]\nname = \"brake_current\"\nduration_s = 5\nseed = 7\n[terrain]\ntype = \"plane\"\n"
        "friction_coeff = 0.8\n[sensors.scanner]\nenabled = false\n[controller]\ntype = \"core\"\nsend_gains = true\n"
        "[[drive]]\nduration_s = 2\nomega_left_radps = 10.7\nomega_right_radps = 10.7\n[[drive]]\nduration_s = 3\nhold = true\n";
    const sim::Scenario sc = sim::load_scenario_text(toml, "brake_current.toml");
    sim::CoreLoopParams lp;
    lp.controller.bridge_current_limit_a = limit_a;
    lp.controller.hold_brake_current_a = brake_a;
    sim::CoreLoopController ctl(lp);
    sim::Simulation s(sc, sc.seed, &ctl);
    hil_test::Track track;
    double peak_a = 0;
    *stand_s = -1;
    while (s.vehicle().state().time_s < 5.0 - 1e-9) {
      s.step(&track);
      const sim::VehicleState& v = s.vehicle().state();
      if (v.time_s > 2.0) {
        peak_a = std::max({peak_a, std::abs(v.motor_current_a[0]) + std::abs(v.motor_current_a[1]),
                           std::abs(v.motor_current_a[2]) + std::abs(v.motor_current_a[3])});
        if (std::abs(v.vx_mps) >= 0.02) {
          *stand_s = -1;
        } else if (*stand_s < 0) {
          *stand_s = v.time_s - 2.0;
        }
      }
    }
    return peak_a;
  };
  double stand_free = 0, stand_limited = 0;
  const double free_a = run(0.0f, &stand_free);
  const double limited_a = run(8.0f, &stand_limited);
  const float default_brake_a = core::ControllerParams{}.hold_brake_current_a;
  double stand_default = 0;
  const double default_a = run(0.0f, &stand_default, default_brake_a);
  EXPECT_GT(free_a, 15.0);
  EXPECT_LT(limited_a, 8.0 * 1.05);
  ASSERT_GT(stand_limited, 0);
  EXPECT_LT(stand_limited, 1.0);
  EXPECT_LT(default_a, 0.5 * free_a) << "the back-EMF braking draws far less than full reverse";
  ASSERT_GT(stand_default, 0);
  const core::ControllerParams defaults;
  ASSERT_GT(defaults.bridge_current_limit_a, 0.0f) << "the limit is on as flashed";
  double stand_both = 0;
  const double both_a = run(defaults.bridge_current_limit_a, &stand_both, default_brake_a);
  EXPECT_LT(both_a, defaults.bridge_current_limit_a * 1.05);
  ASSERT_GT(stand_both, 0);
  EXPECT_LT(stand_both, stand_default + 0.02) << "the limit hardly slows the back-EMF braking";
  std::printf("HOLD at 0.8 m/s, full reverse: peak bridge current %.1f A, at rest %.3f s later without the limit; "
              "%.1f A, %.3f s with an 8 A limit; back-EMF braking at %.1f A: %.1f A, %.3f s without the limit, "
              "%.1f A, %.3f s with the defaults (%.0f A limit)\n", free_a, stand_free, limited_a, stand_limited,
              default_brake_a, default_a, stand_default, both_a, stand_both, defaults.bridge_current_limit_a);
}
