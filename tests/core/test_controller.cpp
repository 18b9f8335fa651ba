// Tests of core/controller: the firmware's logic driven step by step against a simple simulated plant
// (first-order wheels turning bridge voltage into encoder counts, a stepper scanner with an index magnet),
// talking to it only through the serial protocol and the pins, as the companion and the hardware would.
#include "core/controller.h"

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "core/scan.h"

namespace {

using core::Controller;
using core::ControllerInputs;
using core::ControllerParams;
using core::proto::Message;
using core::proto::Mode;
using core::proto::MsgType;

constexpr double kPi = 3.14159265358979323846;
constexpr int kLoopUs = 5000;      // the test loop: 200 Hz, one control tick per step
constexpr double kPlantGain = 8.0;  // wheel speed per volt at steady state (rad/s/V)
constexpr double kPlantTau = 0.1;   // wheel time constant driven or braked (s)
constexpr double kCoastTau = 2.0;   // time constant when the bridge is open (s)
constexpr int kCpr = 360;

// Gains for the test plant: char. polynomial τs² + (1 + K kp)s + K ki = 0.1 s² + 5 s + 40 → poles −10, −40 /s.
ControllerParams test_params() {
  ControllerParams p;
  p.pid = core::PidConfig{core::PidGains{0.5f, 5.0f, 0.0f}, -12.0f, 12.0f, 0.0f};
  p.encoder_counts_per_rev = kCpr;
  p.bridge_current_limit_a = 0;  // the test plant has no motor current (BridgeCurrentLimit… sets one)
  return p;
}

Message make(MsgType t) {
  Message m;
  std::memset(&m, 0, sizeof m);
  m.type = t;
  return m;
}

// The robot in a box: controller + wheels + scanner + a companion-side codec.
class Rig {
 public:
  explicit Rig(const ControllerParams& p = test_params()) : c(p) {
    in.imu_valid = true;
    in.temperature_valid = true;
    in.temperature_c = 21.5f;
    in.gas_adc[0] = 300;
    in.gas_adc[1] = 400;
  }

  void send(Message m) {
    m.seq = seq_++;
    uint8_t buf[core::proto::kMaxWireBytes];
    const size_t n = core::proto::encode_frame(m, buf, sizeof buf);
    ASSERT_GT(n, 0u);
    for (size_t i = 0; i < n; ++i) c.feed_byte(buf[i]);
  }
  void send_raw(const std::vector<uint8_t>& bytes) {
    for (uint8_t b : bytes) c.feed_byte(b);
  }
  void mode(Mode mode) {
    Message m = make(MsgType::kSetMode);
    m.set_mode.mode = static_cast<uint8_t>(mode);
    send(m);
  }
  void wheels(double left_radps, double right_radps) {
    Message m = make(MsgType::kSetWheelSpeeds);
    m.set_wheel_speeds.left_crad_s = static_cast<int16_t>(std::lround(left_radps * 100));
    m.set_wheel_speeds.right_crad_s = static_cast<int16_t>(std::lround(right_radps * 100));
    send(m);
  }
  void twist(double v_mps, double omega_radps) {
    Message m = make(MsgType::kSetTwist);
    m.set_twist.v_mm_s = static_cast<int16_t>(std::lround(v_mps * 1000));
    m.set_twist.omega_mrad_s = static_cast<int16_t>(std::lround(omega_radps * 1000));
    send(m);
  }
  void heartbeat() { send(make(MsgType::kHeartbeat)); }
  void clear(uint16_t mask) {
    Message m = make(MsgType::kClearFaults);
    m.clear_faults.mask = mask;
    send(m);
  }
  void scan(uint8_t run, uint16_t period_ms) {
    Message m = make(MsgType::kScanControl);
    m.scan_control.run = run;
    m.scan_control.step_period_ms = period_ms;
    send(m);
  }

  // One loop: sensors → controller → plant (1 ms substeps) → serial out.
  void step() {
    ++k_;
    in.now_us = t_us_;
    for (int s = 0; s < 2; ++s) in.encoder_counts[s] = static_cast<int32_t>(std::floor(angle[s] * kCpr / (2 * kPi)));
    // Real IMUs are noisy; a constant reading would (rightly) be flagged as stuck.
    in.gyro_z_radps = gyro_radps + 1e-4f * static_cast<float>(k_ % 5);
    in.accel_mps2[0] = accel[0] + 1e-3f * static_cast<float>(k_ % 3);
    in.accel_mps2[1] = accel[1];
    in.accel_mps2[2] = accel[2];
    in.index_pulse = index_pending_;
    index_pending_ = false;
    in.range_new = range_pending_ && ranger_on;
    if (in.range_new) {
      in.range_mm = range_of(rotor);
      in.range_status = status_of(rotor);
    }
    range_pending_ = false;
    in.geiger_pulses = geiger_per_step;
    out = c.step(in);
    ++steps_;
    if (out.step_pulse) {
      rotor = (rotor + 1) % 200;
      if (rotor == 0) index_pending_ = true;
      range_pending_ = true;
    }
    const core::BridgeOutput* br[2] = {&out.left, &out.right};
    for (int sub = 0; sub < kLoopUs / 1000; ++sub) {
      for (int s = 0; s < 2; ++s) {
        const double dt = 1e-3;
        if (blocked[s]) {
          omega[s] = 0;
          continue;
        }
        if (core::bridge_is_open_circuit(*br[s])) {
          omega[s] += dt * (-omega[s] / kCoastTau);
        } else {
          const double v = core::bridge_voltage_v(*br[s], 12.0f);
          omega[s] += dt * (kPlantGain * v - omega[s]) / kPlantTau;
        }
        angle[s] += omega[s] * dt;
      }
    }
    t_us_ += kLoopUs;
    uint8_t buf[40];  // a small UART buffer: frames leave in pieces
    for (;;) {
      const size_t n = c.take_tx(buf, sizeof buf);
      if (n == 0) break;
      for (size_t i = 0; i < n; ++i) {
        text.push_back(static_cast<char>(buf[i]));
        Message m;
        if (dec.feed(buf[i], m) == core::proto::DecodeStatus::kMessage) up.push_back(m);
      }
      if (!drain_all) break;
    }
  }

  // Runs for ms milliseconds; with keepalive a Heartbeat goes down every 100 ms.
  void run_ms(int ms, bool keepalive = false) {
    const int n = ms * 1000 / kLoopUs;
    for (int i = 0; i < n; ++i) {
      if (keepalive && (steps_ % 20) == 0) heartbeat();
      step();
    }
  }

  double time_s() const { return static_cast<double>(t_us_) * 1e-6; }

  std::vector<Message> of_type(MsgType t) const {
    std::vector<Message> v;
    for (const Message& m : up)
      if (m.type == t) v.push_back(m);
    return v;
  }
  // The result of the last Ack for a command type, or -1.
  int last_ack(MsgType t) const {
    int r = -1;
    for (const Message& m : up)
      if (m.type == MsgType::kAck && m.ack.acked_type == static_cast<uint8_t>(t)) r = m.ack.result;
    return r;
  }

  Controller c;
  ControllerInputs in;
  core::ControllerOutputs out;
  core::proto::HostDecoder dec;
  std::vector<Message> up;
  std::string text;
  double omega[2] = {0, 0};
  double angle[2] = {0, 0};
  bool blocked[2] = {false, false};
  float gyro_radps = 0;
  float accel[3] = {0, 0, 9.80665f};
  uint16_t geiger_per_step = 0;
  bool drain_all = true;
  bool ranger_on = true;
  int rotor = 37;  // the scanner does not start at the index
  std::function<uint16_t(int)> range_of = [](int r) { return static_cast<uint16_t>(1000 + r); };
  std::function<uint8_t(int)> status_of = [](int r) { return static_cast<uint8_t>(r % 50 == 7 ? 4 : 0); };

 private:
  uint32_t t_us_ = 1000000;
  uint64_t k_ = 0;
  uint64_t steps_ = 0;
  uint8_t seq_ = 0;
  bool index_pending_ = false;
  bool range_pending_ = false;
};

double mean_speed(Rig& r, int side, int ms) {
  const double a0 = r.angle[side];
  const double t0 = r.time_s();
  r.run_ms(ms, true);
  return (r.angle[side] - a0) / (r.time_s() - t0);
}

// ---------------------------------------------------------------------------------------------
// Safe start

// Tests the boot state: motors coast whatever the joystick says, setpoints are refused, a delimiter is
// the first byte out and the reset is reported as a FaultEvent.
TEST(Controller, SafeStartMotorsOffUntilModeCommand) {
  Rig r;
  r.in.throttle_adc = 1023;  // stick held forward at power-up
  r.run_ms(300);
  EXPECT_EQ(r.c.mode(), Mode::kBoot);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kCoast);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kCoast);
  EXPECT_EQ(r.out.left.in1_duty, 0);
  EXPECT_EQ(r.out.left.in2_duty, 0);
  EXPECT_DOUBLE_EQ(r.angle[0], 0.0);
  ASSERT_FALSE(r.text.empty());
  EXPECT_EQ(r.text[0], '\0');
  const std::vector<Message> faults = r.of_type(MsgType::kFaultEvent);
  ASSERT_FALSE(faults.empty());
  EXPECT_TRUE(faults[0].fault_event.raised & core::kFaultReset);
  EXPECT_EQ(r.dec.counters().seq_gaps, 0);
  r.mode(Mode::kHold);
  r.wheels(10, 10);
  r.run_ms(20);
  EXPECT_EQ(r.last_ack(MsgType::kSetWheelSpeeds), static_cast<int>(core::proto::AckResult::kRefused));
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
}

// Tests that MANUAL drives only after the joystick has been seen centred (a stick held forward when the
// mode is entered does nothing), and that boot_to_manual waits for the centre too.
TEST(Controller, ManualRequiresCentredJoystickFirst) {
  Rig r;
  r.in.throttle_adc = 1023;
  r.run_ms(20);
  r.mode(Mode::kManual);
  r.run_ms(300);
  EXPECT_EQ(r.c.mode(), Mode::kManual);
  EXPECT_FALSE(r.c.manual_armed());
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);  // not driven (manual_centred_brakes: shorted)
  EXPECT_NEAR(r.omega[0], 0.0, 1e-9);
  EXPECT_EQ(r.last_ack(MsgType::kSetMode), 0);
  r.in.throttle_adc = 512;
  r.run_ms(20);
  EXPECT_TRUE(r.c.manual_armed());
  r.in.throttle_adc = 1023;
  r.run_ms(500);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kForward);
  EXPECT_GT(r.omega[0], 1.0);

  ControllerParams p = test_params();
  p.boot_to_manual = true;
  Rig b(p);
  b.in.throttle_adc = 0;  // pulled back
  b.run_ms(200);
  EXPECT_EQ(b.c.mode(), Mode::kBoot);
  b.in.throttle_adc = 520;
  b.run_ms(10);
  EXPECT_EQ(b.c.mode(), Mode::kManual);
  EXPECT_TRUE(b.c.manual_armed());
}

// Tests that invalid parameters leave the controller inert: BOOT, config fault, MANUAL/AUTO refused.
TEST(Controller, InvalidParamsAreInert) {
  ControllerParams p = test_params();
  p.supply_voltage_v = -1;
  EXPECT_EQ(core::validate(p), core::ControllerParamError::kSupplyVoltage);
  Rig r(p);
  r.mode(Mode::kAuto);
  r.run_ms(200);
  EXPECT_EQ(r.c.mode(), Mode::kBoot);
  EXPECT_TRUE(r.c.faults_active() & core::kFaultConfig);
  EXPECT_EQ(r.last_ack(MsgType::kSetMode), static_cast<int>(core::proto::AckResult::kRefused));
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kCoast);
  EXPECT_FALSE(r.out.loop_ok);
  const std::vector<Message> tel = r.of_type(MsgType::kTelemetry);
  ASSERT_FALSE(tel.empty());  // still reporting, so the companion learns why
  EXPECT_TRUE(tel.back().telemetry.faults_active & core::kFaultConfig);
  ControllerParams q = test_params();
  q.tilt_limit_rad = 2.0f;
  EXPECT_EQ(core::validate(q), core::ControllerParamError::kTilt);
  q = test_params();
  q.control_period_us = 100;
  EXPECT_EQ(core::validate(q), core::ControllerParamError::kControlPeriod);
  EXPECT_EQ(core::validate(test_params()), core::ControllerParamError::kOk);
}

// Tests validate() on every float field at the edges of its documented range: NaN and infinities are
// always refused; "> 0" fields refuse 0 and −0 and accept the smallest subnormal; "≥ 0" fields accept 0
// and −0 and refuse the smallest negative; finite-only fields accept negatives. The error names the field.
TEST(Controller, ValidateFloatEdges) {
  using E = core::ControllerParamError;
  using Field = std::function<float&(ControllerParams&)>;
  enum Kind { kPositive, kNonNegative, kFinite };
  struct Case {
    const char* name;
    Field field;
    Kind kind;
    E error;
  };
  const std::vector<Case> cases = {
      {"wheel_radius_m", [](ControllerParams& p) -> float& { return p.geometry.wheel_radius_m; }, kPositive,
       E::kGeometry},
      {"track_m", [](ControllerParams& p) -> float& { return p.geometry.track_m; }, kPositive, E::kGeometry},
      {"supply_voltage_v", [](ControllerParams& p) -> float& { return p.supply_voltage_v; }, kPositive,
       E::kSupplyVoltage},
      {"kp", [](ControllerParams& p) -> float& { return p.pid.gains.kp; }, kFinite, E::kPid},
      {"ki", [](ControllerParams& p) -> float& { return p.pid.gains.ki; }, kFinite, E::kPid},
      {"kd", [](ControllerParams& p) -> float& { return p.pid.gains.kd; }, kFinite, E::kPid},
      {"derivative_filter_tau_s", [](ControllerParams& p) -> float& { return p.pid.derivative_filter_tau_s; },
       kNonNegative, E::kPid},
      {"speed_filter_tau_s", [](ControllerParams& p) -> float& { return p.speed_filter_tau_s; }, kNonNegative,
       E::kSpeedFilter},
      {"max_wheel_speed_radps", [](ControllerParams& p) -> float& { return p.max_wheel_speed_radps; }, kPositive,
       E::kMaxWheelSpeed},
      {"manual_max_speed_radps", [](ControllerParams& p) -> float& { return p.manual_max_speed_radps; }, kPositive,
       E::kManualMaxSpeed},
      {"tilt_limit_rad", [](ControllerParams& p) -> float& { return p.tilt_limit_rad; }, kPositive, E::kTilt},
      {"tilt_hysteresis_rad", [](ControllerParams& p) -> float& { return p.tilt_hysteresis_rad; }, kNonNegative,
       E::kTilt},
      {"encoder_max_radps", [](ControllerParams& p) -> float& { return p.encoder_max_radps; }, kPositive,
       E::kEncoderMax},
      {"link_slowdown_radps2", [](ControllerParams& p) -> float& { return p.link_slowdown_radps2; }, kPositive,
       E::kCommandTimeout},
      {"hold_brake_min_radps", [](ControllerParams& p) -> float& { return p.hold_brake_min_radps; }, kNonNegative,
       E::kHoldBrake},
      {"hold_release_mps", [](ControllerParams& p) -> float& { return p.hold_release_mps; }, kPositive,
       E::kHoldBrake},
      {"hold_release_radps", [](ControllerParams& p) -> float& { return p.hold_release_radps; }, kPositive,
       E::kHoldBrake},
      {"hold_position_kd_duty_per_radps", [](ControllerParams& p) -> float& { return p.hold_position_kd_duty_per_radps; },
       kNonNegative, E::kHoldBrake},
      {"hold_brake_current_a", [](ControllerParams& p) -> float& { return p.hold_brake_current_a; }, kNonNegative,
       E::kHoldBrake},
      {"hold_position_ff_duty_per_mps2", [](ControllerParams& p) -> float& { return p.hold_position_ff_duty_per_mps2; },
       kNonNegative, E::kHoldBrake},
      {"bridge_current_limit_a", [](ControllerParams& p) -> float& { return p.bridge_current_limit_a; }, kNonNegative,
       E::kCurrentLimit},
      {"motor_resistance_ohm", [](ControllerParams& p) -> float& { return p.motor_resistance_ohm; }, kPositive,
       E::kCurrentLimit},
      {"motor_back_emf_v_per_radps", [](ControllerParams& p) -> float& { return p.motor_back_emf_v_per_radps; },
       kNonNegative, E::kCurrentLimit},
  };
  const float nan = std::nanf(""), inf = INFINITY, tiny = std::nextafter(0.0f, 1.0f);
  for (const Case& c : cases) {
    std::vector<float> bad = {nan, -nan, inf, -inf};
    std::vector<float> good;
    switch (c.kind) {
      case kPositive:
        bad.insert(bad.end(), {0.0f, -0.0f, -tiny, -1.0f});
        good = {tiny, 1e-3f};
        break;
      case kNonNegative:
        bad.insert(bad.end(), {-tiny, -1.0f});
        good = {0.0f, -0.0f, tiny};
        break;
      case kFinite: good = {-1.0f, 0.0f}; break;
    }
    for (float v : bad) {
      ControllerParams p = test_params();
      c.field(p) = v;
      EXPECT_EQ(core::validate(p), c.error) << c.name << " = " << v;
    }
    for (float v : good) {
      ControllerParams p = test_params();
      if (c.error == E::kTilt) p.tilt_hysteresis_rad = 0;  // must stay below the limit
      c.field(p) = v;
      EXPECT_EQ(core::validate(p), E::kOk) << c.name << " = " << v;
    }
  }
  // The PID output range must be ordered; the tilt limit below 90°, its hysteresis below the limit.
  ControllerParams p = test_params();
  p.pid.output_min = p.pid.output_max;
  EXPECT_EQ(core::validate(p), E::kPid);
  p = test_params();
  p.pid.output_max = nan;
  EXPECT_EQ(core::validate(p), E::kPid);
  p = test_params();
  p.tilt_limit_rad = 0.5f * core::kPi;
  EXPECT_EQ(core::validate(p), E::kTilt);
  p.tilt_limit_rad = std::nextafter(0.5f * core::kPi, 0.0f);
  EXPECT_EQ(core::validate(p), E::kOk);
  p.tilt_hysteresis_rad = p.tilt_limit_rad;
  EXPECT_EQ(core::validate(p), E::kTilt);
  p.tilt_hysteresis_rad = std::nextafter(p.tilt_limit_rad, 0.0f);
  EXPECT_EQ(core::validate(p), E::kOk);
}

// ---------------------------------------------------------------------------------------------
// AUTO

// Tests closed-loop wheel-speed tracking: the plant's mean speed converges to the setpoints (the paper's
// ωL = 10, ωR = 12 rad/s), the estimate follows the truth, and the telemetry reports the setpoints.
TEST(Controller, AutoWheelSpeedTrackingConverges) {
  Rig r;
  r.mode(Mode::kAuto);
  r.wheels(10, 12);
  r.run_ms(1500, true);
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
  const double left = mean_speed(r, 0, 1000);
  EXPECT_NEAR(left, 10.0, 0.2);
  const double a1 = r.angle[1];
  r.run_ms(1000, true);
  EXPECT_NEAR((r.angle[1] - a1) / 1.0, 12.0, 0.2);
  EXPECT_NEAR(r.c.wheel_speed_radps(0), 10.0, 2.0);  // one count per tick is 3.5 rad/s: filtered, not exact
  EXPECT_NEAR(r.c.wheel_speed_radps(1), 12.0, 2.0);
  const std::vector<Message> tel = r.of_type(MsgType::kTelemetry);
  ASSERT_FALSE(tel.empty());
  EXPECT_EQ(tel.back().telemetry.wheel_setpoint_crad_s[0], 1000);
  EXPECT_EQ(tel.back().telemetry.wheel_setpoint_crad_s[1], 1200);
  EXPECT_EQ(tel.back().telemetry.status & core::kStatusClosedLoop, core::kStatusClosedLoop);
  // Steady state needs V = ω/K = 1.25 V and 1.5 V, i.e. mean duties of 26.6 and 31.9 out of 255.
  double duty[2] = {0, 0};
  for (size_t i = tel.size() - 20; i < tel.size(); ++i)
    for (int s = 0; s < 2; ++s) duty[s] += tel[i].telemetry.duty[s] / 20.0;
  EXPECT_NEAR(duty[0], 26.6, 3.0);
  EXPECT_NEAR(duty[1], 31.9, 3.0);
}

// Tests the (v, ω) → wheel-speed conversion (§4.12: v = 0.825 m/s, ω = 0.625 rad/s ↔ 10, 12 rad/s) and the
// limit that keeps the wheel-speed ratio.
TEST(Controller, TwistConversion) {
  Rig r;
  r.mode(Mode::kAuto);
  r.twist(0.825, 0.625);
  r.step();
  EXPECT_NEAR(r.c.setpoint_radps(0), (0.825 - 0.625 * 0.12) / 0.075, 1e-3);
  EXPECT_NEAR(r.c.setpoint_radps(1), (0.825 + 0.625 * 0.12) / 0.075, 1e-3);
  r.twist(3.0, 2.5);  // 36 and 44 rad/s → scaled by 30/44
  r.step();
  EXPECT_NEAR(r.c.setpoint_radps(1), 30.0, 1e-3);
  EXPECT_NEAR(r.c.setpoint_radps(0), 36.0 * 30.0 / 44.0, 1e-3);
  r.wheels(-40, 20);
  r.step();
  EXPECT_NEAR(r.c.setpoint_radps(0), -30.0, 1e-3);
  EXPECT_NEAR(r.c.setpoint_radps(1), 15.0, 1e-3);
  r.twist(-0.3, 0.0);  // reverse drives the plant backwards
  r.run_ms(1500, true);
  EXPECT_LT(r.omega[0], -3.0);
  EXPECT_LT(r.omega[1], -3.0);
}

// Tests that a zero setpoint stops the wheels and the bridge brakes at zero in AUTO.
TEST(Controller, AutoZeroSetpointBrakes) {
  Rig r;
  r.mode(Mode::kAuto);
  r.wheels(10, 10);
  r.run_ms(1000, true);
  r.wheels(0, 0);
  r.run_ms(1000, true);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kBrake);
  EXPECT_NEAR(r.omega[0], 0.0, 0.05);
}

// Tests the heartbeat timeout: with commands stopping at t0, the controller is still in AUTO one loop
// before t0 + 500 ms and in HOLD (braking, fault reported) one loop after it.
TEST(Controller, HeartbeatTimeoutHoldsWithin500ms) {
  Rig r;
  r.mode(Mode::kAuto);
  r.wheels(8, 8);
  r.run_ms(1000, true);
  r.heartbeat();  // the last command, received just before the step at t0
  const double t0 = r.time_s();
  while (r.time_s() < t0 + 0.5 - 0.0051) r.step();
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
  while (r.time_s() < t0 + 0.5 + 0.0051) r.step();
  EXPECT_EQ(r.c.mode(), Mode::kHold);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kBrake);
  EXPECT_TRUE(r.c.faults_latched() & core::kFaultCommandTimeout);
  r.run_ms(20);
  bool reported = false;
  for (const Message& m : r.of_type(MsgType::kFaultEvent)) {
    reported |= (m.fault_event.raised & core::kFaultCommandTimeout) != 0;
  }
  EXPECT_TRUE(reported);
  // Back to AUTO works (the timeout does not block), and commands keep it there.
  r.mode(Mode::kAuto);
  r.run_ms(1000, true);
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
}

// Steps the rig with its accelerometer showing the wheels' mean acceleration (the rig's wheels are the
// body: no slip), for ms milliseconds; returns the smallest left wheel speed seen and counts the steps with
// each bridge mode on the left.
struct BrakeTrace {
  double min_omega = 1e9;
  int reverse_steps = 0, brake_steps = 0, forward_steps = 0;
  double first_brake_s = -1;
};
BrakeTrace run_with_imu(Rig& r, int ms, double wheel_radius_m = 0.075) {
  BrakeTrace t;
  for (int i = 0; i < ms * 1000 / kLoopUs; ++i) {
    const double w0 = 0.5 * (r.omega[0] + r.omega[1]);
    r.step();
    const double w1 = 0.5 * (r.omega[0] + r.omega[1]);
    r.accel[0] = static_cast<float>(wheel_radius_m * (w1 - w0) / (kLoopUs * 1e-6));
    t.min_omega = std::min(t.min_omega, r.omega[0]);
    switch (r.out.left.mode) {
      case core::BridgeMode::kReverse: ++t.reverse_steps; break;
      case core::BridgeMode::kForward: ++t.forward_steps; break;
      case core::BridgeMode::kBrake:
        ++t.brake_steps;
        if (t.first_brake_s < 0 && t.reverse_steps > 0) t.first_brake_s = r.time_s();
        break;
      default: break;
    }
  }
  r.accel[0] = 0;
  return t;
}

// Tests HOLD at speed: each side is driven full reverse (IN1 LOW, IN2 255, no slew), the status shows the
// active braking, the IMU's speed estimate ends it as the wheels reach rest, then both bridges brake (short);
// the wheels stop without turning backwards, much sooner than shorting alone; setpoints are refused.
TEST(Controller, HoldAtSpeedBrakesActivelyThenShorts) {
  double stop_s[2] = {0, 0};
  for (int variant = 0; variant < 2; ++variant) {
    ControllerParams p = test_params();
    // The rig's wheels follow the voltage with τ = 0.1 s and no body inertia: full reverse would swing them
    // by 5 rad/s per 5 ms tick. At duty 40 (1.9 V) a tick changes them by ≤ 1.3 rad/s.
    p.hold_reverse_duty = variant == 1 ? 0 : 40;  // variant 1: shorting only
    // The fixed reverse duty (the back-EMF braking of hold_brake_current_a is tested with the vehicle in
    // tests/hil: this rig's wheel is the body, with no slip to limit).
    p.hold_brake_current_a = 0;
    // The hill hold's position loop is tested with the vehicle (tests/hil): this massless wheel would
    // only show its quantisation limit cycle.
    p.hold_position_duty_max = 0;
    Rig r(p);
    r.mode(Mode::kAuto);
    r.wheels(10, 10);
    r.run_ms(800, true);
    ASSERT_GT(r.omega[0], 9.0);
    r.mode(Mode::kHold);
    const double t0 = r.time_s();
    r.step();
    if (variant == 0) {
      EXPECT_TRUE(r.c.active_braking(0) && r.c.active_braking(1));
      EXPECT_EQ(r.out.left.mode, core::BridgeMode::kReverse);
      EXPECT_EQ(r.out.left.in1_duty, 0);
      EXPECT_EQ(r.out.left.in2_duty, 40);
      EXPECT_EQ(r.out.right.mode, core::BridgeMode::kReverse);
    } else {
      EXPECT_FALSE(r.c.active_braking(0));
      EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
    }
    const size_t telemetry_before = r.of_type(MsgType::kTelemetry).size();
    const BrakeTrace tr = run_with_imu(r, 1000);
    bool status_seen = false;
    const std::vector<Message> tm = r.of_type(MsgType::kTelemetry);
    for (size_t i = telemetry_before; i < tm.size(); ++i) status_seen |= (tm[i].telemetry.status & core::kStatusActiveBraking) != 0;
    EXPECT_EQ(status_seen, variant == 0);
    EXPECT_EQ(tr.forward_steps, 0);
    if (variant == 0) {
      EXPECT_GT(tr.first_brake_s, 0) << "never shorted after the reverse drive";
      EXPECT_LT(tr.first_brake_s - t0, 0.3);
    }
    EXPECT_GT(tr.min_omega, -1.5) << "the braking drove the wheels backwards";
    EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
    EXPECT_EQ(r.out.right.mode, core::BridgeMode::kBrake);
    EXPECT_FALSE(r.c.active_braking(0) || r.c.active_braking(1));
    EXPECT_NEAR(r.omega[0], 0.0, 0.1);
    // How long to 0.2 rad/s: replay, timing it.
    Rig q(p);
    q.mode(Mode::kAuto);
    q.wheels(10, 10);
    q.run_ms(800, true);
    q.mode(Mode::kHold);
    const double q0 = q.time_s();
    while (q.omega[0] > 0.2 && q.time_s() < q0 + 2) run_with_imu(q, 5);
    stop_s[variant] = q.time_s() - q0;
    r.wheels(10, 10);
    r.run_ms(100);
    EXPECT_EQ(r.last_ack(MsgType::kSetWheelSpeeds), static_cast<int>(core::proto::AckResult::kRefused));
    EXPECT_EQ(r.c.mode(), Mode::kHold);
  }
  std::printf("10 rad/s to 0.2 rad/s: %.3f s with active braking, %.3f s shorting only\n", stop_s[0], stop_s[1]);
  EXPECT_LT(stop_s[0], 0.5 * stop_s[1]);
}

// Tests the encoder fallback: with the IMU invalid the active braking ends when the side's wheel speed has
// fallen to hold_release_radps, and HOLD entered slower than hold_brake_min_radps only shorts.
TEST(Controller, HoldBrakingWithoutImuFollowsTheEncoders) {
  ControllerParams p = test_params();
  p.hold_position_duty_max = 0;  // as in HoldAtSpeedBrakesActivelyThenShorts
  Rig r(p);
  r.mode(Mode::kAuto);
  r.wheels(10, 10);
  r.run_ms(800, true);
  r.in.imu_valid = false;
  r.run_ms(20, true);
  r.mode(Mode::kHold);
  r.step();
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kReverse);
  BrakeTrace tr;
  while (r.c.active_braking(0) && tr.reverse_steps < 100) {
    tr.reverse_steps++;
    r.step();
  }
  EXPECT_LT(tr.reverse_steps, 100);
  EXPECT_LT(r.c.wheel_speed_radps(0), r.c.params().hold_release_radps + 0.01f);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
  r.run_ms(500);
  EXPECT_NEAR(r.omega[0], 0.0, 0.2);
  // Slow: shorting only.
  r.mode(Mode::kAuto);
  r.wheels(1.5, 1.5);
  r.run_ms(800, true);
  r.mode(Mode::kHold);
  r.step();
  EXPECT_FALSE(r.c.active_braking(0) || r.c.active_braking(1));
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
}

// Tests that a tilt fault at speed never brakes actively (reverse drive on a tipping robot): the bridges go
// straight to brake.
TEST(Controller, TiltHoldNeverDrivesInReverse) {
  Rig r;
  r.mode(Mode::kAuto);
  r.wheels(10, 10);
  r.run_ms(800, true);
  r.accel[0] = 9.80665f * 0.6f;  // 37° pitch
  r.accel[2] = 9.80665f * 0.8f;
  int reverse = 0;
  for (int i = 0; i < 100; ++i) {
    if (i % 20 == 0) r.heartbeat();
    r.step();
    reverse += r.out.left.mode == core::BridgeMode::kReverse || r.out.right.mode == core::BridgeMode::kReverse;
  }
  EXPECT_EQ(r.c.mode(), Mode::kHold);
  EXPECT_TRUE(r.c.faults_latched() & core::kFaultTilt);
  EXPECT_EQ(reverse, 0);
  EXPECT_FALSE(r.c.active_braking(0) || r.c.active_braking(1));
}

// Tests the link slowdown: link_slowdown_ms (250 ms) after the last command both setpoints start shrinking
// by one factor (the turn's ratio holds), the faster side at link_slowdown_radps2; the status shows it;
// a command (even a heartbeat) restores the commanded setpoints; silence to the end stops the wheels
// before the 500 ms timeout's HOLD.
TEST(Controller, LinkSlowdownBeforeTheTimeout) {
  Rig r;
  const ControllerParams& p = r.c.params();
  r.mode(Mode::kAuto);
  r.wheels(4, 8);
  r.run_ms(1000, true);
  r.heartbeat();
  const double t0 = r.time_s();
  while (r.time_s() < t0 + p.link_slowdown_ms * 1e-3 - 0.006) r.step();
  EXPECT_EQ(r.c.link_scale(), 1.0f);
  // 100 ms into the slowdown the faster side's setpoint has lost 40 rad/s² · 0.1 s = 4 rad/s of 8.
  while (r.time_s() < t0 + p.link_slowdown_ms * 1e-3 + 0.1) r.step();
  const double expected = 1.0 - p.link_slowdown_radps2 * 0.1 / 8.0;
  EXPECT_NEAR(r.c.link_scale(), expected, 0.03);
  r.run_ms(50);
  const Message t = r.of_type(MsgType::kTelemetry).back();
  EXPECT_TRUE(t.telemetry.status & core::kStatusLinkSlowdown);
  EXPECT_NEAR(static_cast<double>(t.telemetry.wheel_setpoint_crad_s[1]) / t.telemetry.wheel_setpoint_crad_s[0], 2.0, 0.02);
  EXPECT_LT(t.telemetry.wheel_setpoint_crad_s[1], 800 * expected);
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
  // A heartbeat: the commanded speeds again.
  r.heartbeat();
  r.step();
  EXPECT_EQ(r.c.link_scale(), 1.0f);
  r.run_ms(600, true);
  EXPECT_NEAR(r.omega[1], 8.0, 0.5);
  // Silence to the end: at rest (shorted at zero setpoint) by the time HOLD comes.
  r.heartbeat();
  const double t1 = r.time_s();
  float scale_in_auto = 1;
  while (r.c.mode() == Mode::kAuto && r.time_s() < t1 + 1) {
    scale_in_auto = r.c.link_scale();
    r.step();
  }
  EXPECT_EQ(r.c.mode(), Mode::kHold);
  EXPECT_NEAR(r.time_s() - t1, p.command_timeout_ms * 1e-3, 0.006);
  EXPECT_EQ(scale_in_auto, 0.0f);
  EXPECT_LT(std::abs(r.omega[1]), 0.5);
  EXPECT_FALSE(r.c.active_braking(1));  // slower than hold_brake_min_radps: HOLD only shorts
  // Off: with link_slowdown_ms = 0 the setpoints hold until the timeout.
  ControllerParams off = test_params();
  off.link_slowdown_ms = 0;
  Rig o(off);
  o.mode(Mode::kAuto);
  o.wheels(8, 8);
  o.run_ms(800, true);
  o.heartbeat();
  o.run_ms(480);
  EXPECT_EQ(o.c.link_scale(), 1.0f);
  EXPECT_NEAR(o.omega[0], 8.0, 0.5);
}

// One float drawn from the edge cases of the range checks or an ordinary value.
rc::Gen<float> edgy_float() {
  return rc::gen::oneOf(rc::gen::element(0.0f, -0.0f, std::nanf(""), INFINITY, -INFINITY, 1e-45f, -1e-45f,
                                         3.4028235e38f, -3.4028235e38f, 1e-3f, 0.5235988f, 1.5707964f, 6.2831855f,
                                         65.534f, 65.535f),
                        rc::gen::map(rc::gen::inRange(-2000000, 2000000), [](int v) { return v * 1e-3f; }));
}

// Tests that the compile-time validation (the firmware's) gives the run-time result for any parameters:
// every float field of ControllerParams and the integer fields the checks compare, drawn around their edges.
RC_GTEST_PROP(Controller, CompileTimeValidationMatchesRunTime, ()) {
  ControllerParams p;
  float* floats[] = {&p.geometry.wheel_radius_m, &p.geometry.track_m, &p.supply_voltage_v, &p.pid.gains.kp,
                     &p.pid.gains.ki, &p.pid.gains.kd, &p.pid.output_min, &p.pid.output_max,
                     &p.pid.derivative_filter_tau_s, &p.speed_filter_tau_s, &p.max_wheel_speed_radps,
                     &p.manual_max_speed_radps, &p.link_slowdown_radps2, &p.hold_brake_min_radps, &p.hold_release_mps,
                     &p.hold_release_radps, &p.tilt_limit_rad, &p.tilt_hysteresis_rad, &p.encoder_max_radps,
                     &p.scan.angle_step_rad, &p.scan.max_range_m};
  // Most draws change a few fields, so that later checks are reached too.
  const int changes = *rc::gen::inRange(0, 4);
  for (int i = 0; i < changes; ++i) {
    const size_t k = *rc::gen::inRange<size_t>(0, sizeof floats / sizeof floats[0]);
    *floats[k] = *edgy_float();
  }
  if (*rc::gen::inRange(0, 4) == 0) p.control_period_us = *rc::gen::inRange<uint16_t>(0, 60000);
  if (*rc::gen::inRange(0, 4) == 0) p.link_slowdown_ms = *rc::gen::inRange<uint16_t>(0, 700);
  if (*rc::gen::inRange(0, 4) == 0) p.scan_step_period_ms = *rc::gen::inRange<uint16_t>(0, 12000);
  if (*rc::gen::inRange(0, 4) == 0) p.hold_reverse_max_ms = *rc::gen::inRange<uint16_t>(0, 3);
  RC_ASSERT(core::validate_constexpr(p) == core::validate(p));
}

// Tests validate_constexpr in a constant expression: the defaults pass, a broken field fails with its error.
TEST(Controller, CompileTimeValidationIsAConstantExpression) {
  static_assert(core::validate_constexpr(ControllerParams{}) == core::ControllerParamError::kOk, "defaults");
  constexpr ControllerParams bad = [] {
    ControllerParams p;
    p.link_slowdown_ms = p.command_timeout_ms;
    return p;
  }();
  static_assert(core::validate_constexpr(bad) == core::ControllerParamError::kCommandTimeout, "slowdown ≥ timeout");
  SUCCEED();
}

// Tests the validation of the link-slowdown time: it must be shorter than the timeout.
TEST(Controller, LinkSlowdownMustPrecedeTheTimeout) {
  ControllerParams p;
  p.link_slowdown_ms = p.command_timeout_ms;
  EXPECT_EQ(core::validate(p), core::ControllerParamError::kCommandTimeout);
  p.link_slowdown_ms = static_cast<uint16_t>(p.command_timeout_ms - 1);
  EXPECT_EQ(core::validate(p), core::ControllerParamError::kOk);
  p.hold_reverse_max_ms = 0;
  EXPECT_EQ(core::validate(p), core::ControllerParamError::kHoldBrake);
}

// ---------------------------------------------------------------------------------------------
// MANUAL

// Tests the paper's joystick: forward drives both sides forward open-loop (duty = map(adc), IN1 PWM /
// IN2 LOW), steer right spins clockwise, centred coasts (LOW/LOW, the paper's "Stop").
TEST(Controller, ManualJoystickForwardAndCentredStop) {
  Rig r;
  r.mode(Mode::kManual);
  r.run_ms(20);
  ASSERT_TRUE(r.c.manual_armed());
  r.in.throttle_adc = 1023;
  r.run_ms(600);  // slew 1020 duty/s: full duty after 0.25 s
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kForward);
  EXPECT_EQ(r.out.left.in1_duty, 255);
  EXPECT_EQ(r.out.left.in2_duty, 0);
  EXPECT_EQ(r.out.right.in1_duty, 255);
  EXPECT_GT(r.omega[0], 20.0);
  EXPECT_GT(r.omega[1], 20.0);
  // Part stick: map(768, 0, 1023, −255, 255) = 768·510/1023 − 255 = 382 − 255 = 127 (integer division).
  r.in.throttle_adc = 768;
  r.run_ms(400);
  EXPECT_EQ(r.out.left.in1_duty, 127);
  r.in.throttle_adc = 512;
  r.in.steer_adc = 1023;  // pure steer right: left forward, right reverse
  r.run_ms(600);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kForward);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kReverse);
  EXPECT_GT(r.omega[0], 0.0);
  EXPECT_LT(r.omega[1], 0.0);
  r.in.steer_adc = 512;
  r.run_ms(600);
  // Centred: brake (both inputs 255) once the command has slewed to 0, by default.
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kBrake);
  r.run_ms(500);
  EXPECT_NEAR(r.omega[0], 0.0, 0.1);
  EXPECT_NEAR(r.omega[1], 0.0, 0.1);
}

// Tests the paper's stop: with manual_centred_brakes = false a centred stick coasts (IN1 = IN2 = LOW) and
// the wheels run down slowly.
TEST(Controller, ManualCentredCoastsLikeThePaperWhenAsked) {
  ControllerParams p = test_params();
  p.manual_centred_brakes = false;
  Rig r(p);
  r.mode(Mode::kManual);
  r.run_ms(20);
  r.in.throttle_adc = 1023;
  r.run_ms(600);
  ASSERT_GT(r.omega[0], 20.0);
  r.in.throttle_adc = 512;
  r.run_ms(600);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kCoast);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kCoast);
  EXPECT_EQ(r.out.left.in1_duty, 0);
  EXPECT_EQ(r.out.left.in2_duty, 0);
  EXPECT_GT(r.omega[0], 5.0);  // coasting, τ = 2 s
}

// Tests closed-loop MANUAL: full stick is manual_max_speed_radps under PID, centred brakes.
TEST(Controller, ManualClosedLoopOption) {
  ControllerParams p = test_params();
  p.manual_closed_loop = true;
  p.manual_max_speed_radps = 15.0f;
  Rig r(p);
  r.mode(Mode::kManual);
  r.run_ms(20);
  r.in.throttle_adc = 1023;
  r.run_ms(1500);
  EXPECT_NEAR(mean_speed(r, 0, 1000), 15.0, 0.3);
  r.in.throttle_adc = 512;
  r.run_ms(800);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
}

// ---------------------------------------------------------------------------------------------
// Failsafes

// Tests tilt: 35° for longer than the persistence time stops the robot (HOLD, brakes, fault), AUTO is
// refused while latched, the fault clears only once level, and then AUTO is accepted again. A 25° slope
// and a 50 ms bump at 35° do not trip.
TEST(Controller, TiltStopsAndReports) {
  Rig r;
  auto tilt = [&](double deg) {
    r.accel[0] = static_cast<float>(9.80665 * std::sin(deg * kPi / 180));
    r.accel[2] = static_cast<float>(9.80665 * std::cos(deg * kPi / 180));
  };
  r.mode(Mode::kAuto);
  r.wheels(8, 8);
  tilt(25);
  r.run_ms(500, true);
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
  tilt(35);
  r.run_ms(50, true);
  tilt(25);
  r.run_ms(200, true);
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
  EXPECT_FALSE(r.c.faults_latched() & core::kFaultTilt);
  tilt(35);
  r.run_ms(150, true);
  EXPECT_EQ(r.c.mode(), Mode::kHold);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kBrake);
  EXPECT_TRUE(r.c.faults_active() & core::kFaultTilt);
  EXPECT_TRUE(r.c.faults_latched() & core::kFaultTilt);
  r.mode(Mode::kAuto);
  r.step();
  EXPECT_EQ(r.c.mode(), Mode::kHold);
  EXPECT_EQ(r.last_ack(MsgType::kSetMode), static_cast<int>(core::proto::AckResult::kRefused));
  r.clear(core::kFaultTilt);
  r.step();
  EXPECT_EQ(r.last_ack(MsgType::kClearFaults), static_cast<int>(core::proto::AckResult::kStillActive));
  tilt(27);  // below the limit but inside the 5° hysteresis: still active
  r.run_ms(50);
  EXPECT_TRUE(r.c.faults_active() & core::kFaultTilt);
  tilt(10);
  r.run_ms(50);
  EXPECT_FALSE(r.c.faults_active() & core::kFaultTilt);
  r.clear(core::kFaultTilt);
  r.step();
  EXPECT_EQ(r.last_ack(MsgType::kClearFaults), 0);
  EXPECT_FALSE(r.c.faults_latched() & core::kFaultTilt);
  r.mode(Mode::kAuto);
  r.step();
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
  // The robot on its back (gravity along −z) also counts as tilted.
  r.accel[0] = 0;
  r.accel[2] = -9.80665f;
  r.run_ms(200, true);
  EXPECT_EQ(r.c.mode(), Mode::kHold);
}

// Tests stall detection: a blocked left wheel under a high command is switched off (coast) after
// stall_time_ms, reported, and the right side keeps running; ClearFaults re-enables the side.
TEST(Controller, StallStopsThatSide) {
  Rig r;
  r.blocked[0] = true;
  r.mode(Mode::kAuto);
  r.wheels(20, 20);
  r.run_ms(300, true);
  EXPECT_FALSE(r.c.faults_latched() & core::kFaultStallLeft);  // duty still rising: not yet stalled
  r.run_ms(1200, true);
  EXPECT_TRUE(r.c.faults_latched() & core::kFaultStallLeft);
  EXPECT_FALSE(r.c.faults_latched() & core::kFaultStallRight);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kCoast);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kForward);
  EXPECT_NEAR(mean_speed(r, 1, 500), 20.0, 0.5);
  bool reported = false;
  for (const Message& m : r.of_type(MsgType::kFaultEvent)) {
    reported |= (m.fault_event.raised & core::kFaultStallLeft) != 0;
  }
  EXPECT_TRUE(reported);
  r.blocked[0] = false;
  r.clear(core::kFaultStallLeft);
  r.run_ms(1500, true);
  EXPECT_FALSE(r.c.faults_latched() & core::kFaultStallLeft);
  EXPECT_NEAR(mean_speed(r, 0, 500), 20.0, 0.5);
}

// Tests the stall in MANUAL without a companion: pushing into an obstacle switches the side off; letting
// go of the stick (centred) acknowledges it and the side drives again.
TEST(Controller, ManualStallClearedByCentring) {
  Rig r;
  r.mode(Mode::kManual);
  r.run_ms(20);
  r.blocked[1] = true;
  r.in.throttle_adc = 1023;
  r.run_ms(1000);
  EXPECT_TRUE(r.c.faults_latched() & core::kFaultStallRight);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kCoast);
  EXPECT_EQ(r.out.left.mode, core::BridgeMode::kForward);
  r.blocked[1] = false;
  r.in.throttle_adc = 512;
  r.run_ms(20);
  EXPECT_FALSE(r.c.faults_latched() & core::kFaultStallRight);
  r.in.throttle_adc = 1023;
  r.run_ms(500);
  EXPECT_EQ(r.out.right.mode, core::BridgeMode::kForward);
  EXPECT_GT(r.omega[1], 20.0);
}

// Tests that a wheel turning normally under full duty is never flagged as stalled.
TEST(Controller, NoStallWhenTurning) {
  Rig r;
  r.mode(Mode::kManual);
  r.run_ms(20);
  r.in.throttle_adc = 1023;
  r.run_ms(3000);
  EXPECT_FALSE(r.c.faults_latched() & (core::kFaultStallLeft | core::kFaultStallRight));
}

// Tests the sensor fault flags: IMU invalid, NaN, stuck; gas ADC out of range; temperature invalid; and
// that each condition clears when the sensor recovers (the latch stays until ClearFaults).
TEST(Controller, SensorFaultsFlagged) {
  Rig r;
  r.run_ms(50);
  EXPECT_EQ(r.c.faults_active(), 0);
  r.in.imu_valid = false;
  r.step();
  EXPECT_TRUE(r.c.faults_active() & core::kFaultImuInvalid);
  r.in.imu_valid = true;
  r.gyro_radps = NAN;
  r.step();
  EXPECT_TRUE(r.c.faults_active() & core::kFaultImuInvalid);
  r.gyro_radps = 0;
  r.step();
  EXPECT_FALSE(r.c.faults_active() & core::kFaultImuInvalid);
  EXPECT_TRUE(r.c.faults_latched() & core::kFaultImuInvalid);
  r.in.gas_adc[1] = 1023;  // shorted or open sensor
  r.step();
  EXPECT_TRUE(r.c.faults_active() & core::kFaultGasAdcRange);
  r.in.gas_adc[1] = 400;
  r.in.temperature_valid = false;
  r.step();
  EXPECT_FALSE(r.c.faults_active() & core::kFaultGasAdcRange);
  EXPECT_TRUE(r.c.faults_active() & core::kFaultTemperatureInvalid);
  r.in.temperature_valid = true;
  r.step();
  EXPECT_FALSE(r.c.faults_active() & core::kFaultTemperatureInvalid);
  r.clear(0xFFFF);
  r.step();
  EXPECT_EQ(r.c.faults_latched(), 0);
  EXPECT_EQ(r.last_ack(MsgType::kClearFaults), 0);

  // Stuck: feed bit-identical readings directly (the rig adds noise).
  ControllerInputs in = r.in;
  uint32_t t = in.now_us;
  for (int i = 0; i < 150; ++i) {
    in.now_us = (t += kLoopUs);
    r.c.step(in);
  }
  EXPECT_FALSE(r.c.faults_active() & core::kFaultImuStuck);  // 0.75 s
  for (int i = 0; i < 60; ++i) {
    in.now_us = (t += kLoopUs);
    r.c.step(in);
  }
  EXPECT_TRUE(r.c.faults_active() & core::kFaultImuStuck);  // past 1 s
  in.gyro_z_radps += 0.01f;
  in.now_us = (t += kLoopUs);
  r.c.step(in);
  EXPECT_FALSE(r.c.faults_active() & core::kFaultImuStuck);
}

// Tests the range-sensor timeout while scanning: missing readings become timeout points and a fault.
TEST(Controller, RangeTimeoutFlagged) {
  Rig r;
  r.scan(1, 10);
  r.ranger_on = false;
  r.run_ms(1000);
  EXPECT_TRUE(r.c.faults_active() & core::kFaultRangeTimeout);
  bool timeout_point = false;
  for (const Message& m : r.of_type(MsgType::kScanBatch))
    for (int i = 0; i < m.scan_batch.count; ++i)
      timeout_point |= (m.scan_batch.points[i].status_flags & core::proto::kScanStatusMask) ==
                       core::proto::kScanStatusTimeout;
  EXPECT_TRUE(timeout_point);
  r.ranger_on = true;
  r.run_ms(300);
  EXPECT_FALSE(r.c.faults_active() & core::kFaultRangeTimeout);
}

// Tests the watchdog seam: loop_ok while steps come regularly, false for a step after a long gap (and a
// loop-overrun fault), an encoder glitch flagged without corrupting the speed estimate.
TEST(Controller, LoopOkAndEncoderJump) {
  Rig r;
  r.run_ms(50);
  EXPECT_TRUE(r.out.loop_ok);
  ControllerInputs in = r.in;
  in.now_us += 80000;  // 80 ms stall of the loop
  EXPECT_FALSE(r.c.step(in).loop_ok);
  EXPECT_TRUE(r.c.faults_latched() & core::kFaultLoopOverrun);
  in.now_us += 5000;
  EXPECT_TRUE(r.c.step(in).loop_ok);
  in.now_us += 5000;
  in.encoder_counts[0] += 100000;
  r.c.step(in);
  EXPECT_TRUE(r.c.faults_latched() & core::kFaultEncoderJump);
  EXPECT_NEAR(r.c.wheel_speed_radps(0), 0.0, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Control-tick timing

// A controller whose command counts its control ticks: MANUAL open loop from power-up (boot_to_manual,
// stick centred at first), a slew limit of 100 duty/s so that every tick shorter than 10 ms moves the
// command by exactly one step towards full throttle, and no stall or sensor checks.
ControllerParams tick_counting_params() {
  ControllerParams p = test_params();
  p.boot_to_manual = true;
  p.slew_duty_per_s = 100;
  p.stall_duty = 255;
  p.sensors = 0;
  return p;
}

// Tests the long-run tick rate with jittery loop timestamps (a fixed-rate loop stamped with micros(): each
// step up to ±400 µs off its 2.5 ms or 3 ms slot): exactly one tick per control period elapsed since the
// first step, i.e. the rate is 1/period, not lower; and control_tick_due() predicts every step's tick.
TEST(Controller, ControlTickRateWithJitteryTimestamps) {
  for (const uint32_t loop_us : {2500u, 3000u}) {
    Controller c(tick_counting_params());
    ControllerInputs in;
    uint32_t lcg = 12345;
    auto jitter = [&lcg]() {
      lcg = lcg * 1103515245u + 12345u;
      return static_cast<int32_t>((lcg >> 8) % 801u) - 400;  // −400..400 µs
    };
    const uint32_t t0 = 1000000;
    in.now_us = t0;
    c.step(in);  // initialises
    in.now_us = t0 + loop_us;
    c.step(in);  // BOOT → MANUAL, armed with the stick centred
    ASSERT_EQ(c.mode(), Mode::kManual);
    ASSERT_TRUE(c.manual_armed());
    const uint32_t t1 = in.now_us;
    in.throttle_adc = 1023;  // full forward: the command climbs one step per tick
    int mispredicted = 0;
    int16_t last = c.command(0);
    for (uint32_t k = 2; k < 2 + 200000 / loop_us; ++k) {  // 200 ms: stays below 255 steps
      in.now_us = static_cast<uint32_t>(static_cast<int32_t>(t0 + k * loop_us) + jitter());
      const bool predicted = c.control_tick_due(in.now_us);
      c.step(in);
      mispredicted += predicted != (c.command(0) != last);
      last = c.command(0);
    }
    const uint32_t tn = in.now_us;
    const uint32_t period = 5000;
    // Ticks are due at t0 + j·period; each runs at the first step at or after its due time.
    const int expected = static_cast<int>((tn - t0) / period - (t1 - t0) / period);
    EXPECT_EQ(c.command(0), expected) << "loop " << loop_us << " us";
    EXPECT_EQ(mispredicted, 0) << "loop " << loop_us << " us";
  }
}

// Tests the backlog cap: after a 40 ms stall of a 2.5 ms loop the controller ticks at the stall, once more
// at the next step (the one catch-up tick), then every second step again — no burst of seven catch-ups.
TEST(Controller, ControlTickBacklogCappedAfterStall) {
  Controller c(tick_counting_params());
  ControllerInputs in;
  uint32_t t = 1000000;
  in.now_us = t;
  c.step(in);
  in.now_us = t += 2500;
  c.step(in);
  in.throttle_adc = 1023;
  for (int k = 0; k < 20; ++k) {
    in.now_us = t += 2500;
    c.step(in);
  }
  EXPECT_EQ(c.command(0), 10);  // 50 ms on schedule: 10 ticks
  in.now_us = t += 40000;
  EXPECT_TRUE(c.control_tick_due(in.now_us));
  c.step(in);
  const int16_t after_stall = c.command(0);
  EXPECT_GT(after_stall, 10);
  std::vector<int> ticked;
  for (int k = 1; k <= 8; ++k) {
    in.now_us = t += 2500;
    const int16_t before = c.command(0);
    c.step(in);
    if (c.command(0) != before) ticked.push_back(k);
  }
  EXPECT_EQ(ticked, (std::vector<int>{1, 3, 5, 7}));
}

// ---------------------------------------------------------------------------------------------
// Serial link

// Tests that corrupt and malformed bytes are counted by class and that valid commands after them work;
// the counters also reach the companion in the telemetry.
TEST(Controller, CorruptBytesCountedThenCommandsWork) {
  Rig r;
  r.run_ms(20);
  r.send_raw({0x05, 0x01, 0x02, 0x00});                // truncated
  r.send_raw({0x06, 0x01, 0x03, 0x07, 0xAA, 0xBB, 0x00});  // SetMode with a wrong CRC
  std::vector<uint8_t> junk(300, 0x42);
  junk.push_back(0);
  r.send_raw(junk);                                    // oversized
  r.send_raw({0x06, 0x01, 0x03, 0x07, 0xAA, 0xBB});    // garbage with no delimiter...
  r.send_raw({0x00});                                   // ...until the sender's resync byte
  const core::proto::DecoderCounters& c = r.c.rx_counters();
  EXPECT_EQ(c.truncated, 1);
  EXPECT_EQ(c.crc_errors, 2);
  EXPECT_EQ(c.oversized, 1);
  EXPECT_EQ(c.frames_ok, 0);
  r.mode(Mode::kAuto);
  r.wheels(5, 5);
  r.run_ms(1000, true);
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
  EXPECT_GT(r.omega[0], 3.0);
  const core::proto::Telemetry t = r.of_type(MsgType::kTelemetry).back().telemetry;
  EXPECT_EQ(t.rx.truncated, 1);
  EXPECT_EQ(t.rx.crc_errors, 2);
  EXPECT_EQ(t.rx.oversized, 1);
  EXPECT_GE(t.rx.frames_ok, 10);
}

// Tests the Ack rules: configuration commands are always answered, bad values are rejected without effect.
TEST(Controller, AcksAndBadValues) {
  Rig r;
  Message m = make(MsgType::kSetMode);
  m.set_mode.mode = 7;
  r.send(m);
  r.step();
  EXPECT_EQ(r.last_ack(MsgType::kSetMode), static_cast<int>(core::proto::AckResult::kBadValue));
  EXPECT_EQ(r.c.mode(), Mode::kBoot);
  m.set_mode.mode = 0;  // BOOT cannot be requested
  r.send(m);
  r.step();
  EXPECT_EQ(r.last_ack(MsgType::kSetMode), static_cast<int>(core::proto::AckResult::kBadValue));
  r.scan(2, 10);
  r.step();
  EXPECT_EQ(r.last_ack(MsgType::kScanControl), static_cast<int>(core::proto::AckResult::kBadValue));
  EXPECT_FALSE(r.c.scanning());
  Message g = make(MsgType::kSetPidGains);
  g.set_pid_gains = {800, 4000, 0};
  r.send(g);
  r.step();
  EXPECT_EQ(r.last_ack(MsgType::kSetPidGains), 0);
  const std::vector<Message> acks = r.of_type(MsgType::kAck);
  ASSERT_GE(acks.size(), 4u);
  EXPECT_EQ(acks.back().ack.acked_seq, 3);  // the fourth command sent
}

// Tests that the new PID gains are applied: with Ki = 0 a steady error remains, with Ki > 0 it vanishes.
TEST(Controller, PidGainsCommandApplies) {
  Rig r;
  Message g = make(MsgType::kSetPidGains);
  g.set_pid_gains = {500, 0, 0};  // P only: steady state ω = K kp e → ω/ω* = 4/5
  r.send(g);
  r.mode(Mode::kAuto);
  r.wheels(10, 10);
  r.run_ms(1500, true);
  EXPECT_NEAR(mean_speed(r, 0, 1000), 8.0, 0.4);
  g.set_pid_gains = {500, 5000, 0};
  r.send(g);
  r.run_ms(1500, true);
  EXPECT_NEAR(mean_speed(r, 0, 1000), 10.0, 0.2);
}

// Tests the telemetry: its rate, and that its fields carry the inputs and the state with the right scales;
// the odometry increments add up to the arc computed independently from the encoder counts.
TEST(Controller, TelemetryDecodesWithRightValues) {
  Rig r;
  r.gyro_radps = 0.25f;
  r.accel[0] = 1.0f;
  r.accel[1] = -0.5f;
  r.accel[2] = 9.7f;
  r.geiger_per_step = 3;
  r.mode(Mode::kAuto);
  r.wheels(10, 12);
  r.run_ms(2000, true);
  const size_t before = r.of_type(MsgType::kTelemetry).size();
  r.run_ms(1000, true);
  const std::vector<Message> tel = r.of_type(MsgType::kTelemetry);
  EXPECT_NEAR(static_cast<double>(tel.size() - before), 20.0, 1.0);  // 20 Hz
  const core::proto::Telemetry& t = tel.back().telemetry;
  EXPECT_EQ(t.mode, static_cast<uint8_t>(Mode::kAuto));
  EXPECT_EQ(t.gas_adc[0], 300);
  EXPECT_EQ(t.gas_adc[1], 400);
  EXPECT_EQ(t.temperature_cdeg_c, 2150);
  EXPECT_NEAR(t.gyro_z_mrad_s, 250, 1);
  EXPECT_NEAR(t.accel_mm_s2[0], 1000, 3);
  EXPECT_EQ(t.accel_mm_s2[1], -500);
  EXPECT_EQ(t.accel_mm_s2[2], 9700);
  const double tilt = std::atan2(std::hypot(1.0, 0.5), 9.7);
  EXPECT_NEAR(t.tilt_mrad, tilt * 1000, 1.0);
  EXPECT_EQ(t.current_ma[0], core::proto::kNotAvailableI16);
  EXPECT_EQ(t.faults_active, 0);
  EXPECT_EQ(t.status & core::kStatusLoopOk, core::kStatusLoopOk);
  EXPECT_GE(t.loop_period_us_max, kLoopUs);
  EXPECT_LE(t.loop_period_us_max, kLoopUs);
  // Geiger: cumulative, 3 per step from the second step on (the first step only initialises).
  EXPECT_EQ(t.geiger_counts % 3, 0u);
  EXPECT_NEAR(static_cast<double>(t.geiger_counts), 3.0 * (r.time_s() - 1.0) / 0.005, 3.0 * 25);
  EXPECT_NEAR(t.wheel_speed_crad_s[0], 1000, 350);  // count quantisation: 3.5 rad/s per count per tick
  // Counts as the plant produced them (a telemetry is at most one period old).
  EXPECT_NEAR(t.encoder_counts[0], std::floor(r.angle[0] * kCpr / (2 * kPi)), 10.0 * kCpr / (2 * kPi) * 0.06);
  // Odometry: the sum of increments rotated into the first frame equals the arc of the count changes.
  double x = 0, y = 0, yaw = 0;
  for (size_t i = before; i < tel.size(); ++i) {
    const double dx = tel[i].telemetry.odom_dx_mm * 1e-3, dy = tel[i].telemetry.odom_dy_mm * 1e-3;
    x += dx * std::cos(yaw) - dy * std::sin(yaw);
    y += dx * std::sin(yaw) + dy * std::cos(yaw);
    yaw += tel[i].telemetry.odom_dyaw_mrad * 1e-3;
  }
  const core::proto::Telemetry& t0 = tel[before - 1].telemetry;
  const double dl = (t.encoder_counts[0] - t0.encoder_counts[0]) * 2 * kPi / kCpr;
  const double dr = (t.encoder_counts[1] - t0.encoder_counts[1]) * 2 * kPi / kCpr;
  const double ds = 0.075 * (dl + dr) / 2, dpsi = 0.075 * (dr - dl) / 0.24;
  EXPECT_NEAR(yaw, dpsi, 0.02);  // the sum of 20 roundings to 1 mrad
  // Constant wheel speeds: an arc of length ds turning by dpsi.
  EXPECT_NEAR(x, ds * std::sin(dpsi) / dpsi, 0.015);  // 20 roundings to 1 mm
  EXPECT_NEAR(y, ds * (1 - std::cos(dpsi)) / dpsi, 0.015);
}

// Tests that a slow link (a few bytes per loop) never corrupts frames: telemetry goes out late but intact.
TEST(Controller, SlowLinkKeepsFramesIntact) {
  Rig r;
  r.drain_all = false;  // 40 bytes per 5 ms loop, 8 kB/s: about a 80 kbaud UART
  r.scan(1, 5);
  r.mode(Mode::kAuto);
  r.run_ms(2000, true);
  const core::proto::DecoderCounters& c = r.dec.counters();
  EXPECT_EQ(c.crc_errors + c.truncated + c.oversized + c.bad_length + c.unknown_type, 0);
  EXPECT_EQ(c.seq_gaps, 0);
  EXPECT_GT(r.of_type(MsgType::kTelemetry).size(), 30u);
  EXPECT_GT(r.of_type(MsgType::kScanBatch).size(), 20u);
}

// ---------------------------------------------------------------------------------------------
// Scan

// Tests the scan stream: points after the index have angle k·1.8°, the plant's range at that rotor
// position, invalid points (status 4) flagged, a revolution-start flag at every index, one step per period.
TEST(Controller, ScanPointsWithIndexReset) {
  Rig r;
  r.scan(1, 10);
  r.run_ms(5000);  // 10 ms per step: 500 steps, 2.5 revolutions
  std::vector<core::proto::ScanPointWire> pts;
  for (const Message& m : r.of_type(MsgType::kScanBatch))
    for (int i = 0; i < m.scan_batch.count; ++i) pts.push_back(m.scan_batch.points[i]);
  ASSERT_GT(pts.size(), 450u);
  EXPECT_LT(pts.size(), 501u);
  // The rotor started at 37: the first 162 points (steps to 38..199) precede the index and are unaligned.
  size_t first_aligned = 0;
  while (first_aligned < pts.size() && !(pts[first_aligned].status_flags & core::proto::kScanFlagAligned)) {
    ++first_aligned;
  }
  EXPECT_EQ(first_aligned, 200u - 38u);
  int revolutions = 0;
  for (size_t i = first_aligned; i < pts.size(); ++i) {
    const int rotor = static_cast<int>((i - first_aligned) % 200);
    const core::proto::ScanPointWire& p = pts[i];
    EXPECT_EQ(p.angle_cdeg, rotor * 180) << i;
    EXPECT_TRUE(p.status_flags & core::proto::kScanFlagAligned);
    const bool start = (p.status_flags & core::proto::kScanFlagRevStart) != 0;
    EXPECT_EQ(start, rotor == 0) << i;
    revolutions += start;
    if (rotor % 50 == 7) {
      EXPECT_FALSE(p.status_flags & core::proto::kScanFlagValid);
      EXPECT_EQ(p.status_flags & core::proto::kScanStatusMask, 4);
      EXPECT_EQ(p.range_mm, core::kScanNoReturnMm);
    } else {
      EXPECT_TRUE(p.status_flags & core::proto::kScanFlagValid);
      EXPECT_EQ(p.range_mm, 1000 + rotor);
    }
  }
  EXPECT_EQ(revolutions, 2);
  EXPECT_EQ(r.c.tx_dropped(), 0);
  // Ranges beyond the 2 m maximum are clamped.
  r.range_of = [](int) { return static_cast<uint16_t>(5000); };
  r.status_of = [](int) { return static_cast<uint8_t>(0); };
  r.run_ms(100);
  const Message last = r.of_type(MsgType::kScanBatch).back();
  EXPECT_EQ(last.scan_batch.points[last.scan_batch.count - 1].range_mm, 2000);
  // Stop: no more steps.
  r.scan(0, 0);
  r.step();
  const int rotor = r.rotor;
  r.run_ms(200);
  EXPECT_EQ(r.rotor, rotor);
  EXPECT_FALSE(r.c.scanning());
}

// Tests console mode: the scan runs from power-up and valid points come out as the sketch's
// "angle,range," lines for the Serial Monitor, with no binary frames.
TEST(Controller, ConsoleModePrintsSketchLines) {
  ControllerParams p = test_params();
  p.console_mode = true;
  Rig r(p);
  r.rotor = 197;
  r.run_ms(400);  // 20 ms per step: to 198, 199 (unaligned), 0 (index), 1, 2, ...
  EXPECT_TRUE(r.up.empty());
  EXPECT_EQ(r.text.find('\0'), std::string::npos);
  // Before the first index the angle counts from power-up, as in the sketch; the index resets it to 0.
  EXPECT_EQ(r.text.rfind("0.0,1198,\r\n1.8,1199,\r\n0.0,1000,\r\n1.8,1001,\r\n3.6,1002,\r\n", 0), 0u) << r.text;
  EXPECT_EQ(r.text.find("12.6,"), std::string::npos);  // rotor 7 is a phase-fail point: not printed
  EXPECT_NE(r.text.find("10.8,1006,\r\n14.4,1008,"), std::string::npos);
  // Switching to binary starts with a delimiter, then frames decode.
  r.c.set_console(false);
  r.text.clear();
  r.run_ms(200);
  ASSERT_FALSE(r.text.empty());
  EXPECT_EQ(r.text[0], '\0');
  EXPECT_FALSE(r.of_type(MsgType::kTelemetry).empty());
}

// Tests that the console lines of a whole revolution are exactly what core::format_console_line prints for
// the stepper angles k·1.8° (the controller formats the integer wire angle itself; the two must agree).
TEST(Controller, ConsoleLinesMatchFormatConsoleLine) {
  ControllerParams p = test_params();
  p.console_mode = true;
  Rig r(p);
  r.rotor = 199;  // the first step reaches the index
  r.run_ms(20 * 203);
  std::string expected;
  for (int k = 0; k < 200; ++k) {
    if (k % 50 == 7) continue;  // phase-fail points are not printed
    char line[32];
    ASSERT_GT(core::format_console_line(line, sizeof line, static_cast<float>(k) * 1.8f,
                                        static_cast<uint16_t>(1000 + k)), 0);
    expected += std::string(line) + "\r\n";
  }
  ASSERT_GE(r.text.size(), expected.size());
  EXPECT_EQ(r.text.substr(0, expected.size()), expected);
}

// Tests odometry_increment() against the arc computed independently in double precision: a left turn
// (both wheels forward, right faster), a pure rotation on the spot, a straight line and a reverse arc.
TEST(Controller, OdometryIncrementIsTheArc) {
  struct Case {
    int32_t left, right;
  };
  for (const Case& k : {Case{100, 140}, Case{-60, 60}, Case{250, 250}, Case{-90, -30}, Case{3, 2}}) {
    Controller c(test_params());
    ControllerInputs in;
    in.encoder_counts[0] = 1000;
    in.encoder_counts[1] = -5000;
    c.step(in);
    in.now_us += 5000;
    in.encoder_counts[0] += k.left;
    in.encoder_counts[1] += k.right;
    c.step(in);
    const double dl = k.left * 2 * kPi / kCpr, dr = k.right * 2 * kPi / kCpr;
    const double ds = 0.075 * (dl + dr) / 2, dpsi = 0.075 * (dr - dl) / 0.24;
    const double x = dpsi == 0 ? ds : ds * std::sin(dpsi) / dpsi;
    const double y = dpsi == 0 ? 0 : ds * (1 - std::cos(dpsi)) / dpsi;
    const core::Pose2 inc = c.odometry_increment();
    EXPECT_NEAR(inc.x_m, x, 1e-6) << k.left << " " << k.right;
    EXPECT_NEAR(inc.y_m, y, 1e-6) << k.left << " " << k.right;
    EXPECT_NEAR(inc.yaw_rad, dpsi, 1e-6) << k.left << " " << k.right;
  }
}

// Tests console mode switched on at run time (the typed `console` command): the scan starts as at
// power-up, points come out as text lines and no frames; the typed text is not counted as a malformed
// frame; switching back gives frames again, and the companion's next commands decode without any error or
// sequence gap.
TEST(Controller, ConsoleAtRunTimeStartsScan) {
  Rig r;
  r.run_ms(100);
  EXPECT_FALSE(r.c.console());
  EXPECT_FALSE(r.c.scanning());
  const std::string typed = "console\n";
  r.send_raw(std::vector<uint8_t>(typed.begin(), typed.end()));
  r.c.set_console(true);
  EXPECT_TRUE(r.c.console());
  EXPECT_TRUE(r.c.scanning());
  const size_t frames_before = r.up.size();
  r.text.clear();
  r.rotor = 195;
  r.run_ms(400);  // 20 ms per step: about 20 points
  EXPECT_EQ(r.up.size(), frames_before);
  // The first points count from the start of the scan, the index (rotor 0) resets the angle.
  EXPECT_EQ(r.text.rfind("0.0,1196,\r\n1.8,1197,\r\n3.6,1198,\r\n5.4,1199,\r\n0.0,1000,\r\n1.8,1001,\r\n", 0), 0u)
      << r.text;
  EXPECT_EQ(r.text.find('\0'), std::string::npos);
  const std::string back = "binary\n";
  r.send_raw(std::vector<uint8_t>(back.begin(), back.end()));
  r.c.set_console(false);
  EXPECT_FALSE(r.c.console());
  EXPECT_TRUE(r.c.scanning());  // the scan keeps running in binary mode
  r.mode(Mode::kAuto);
  r.run_ms(200, true);
  EXPECT_EQ(r.c.mode(), Mode::kAuto);
  EXPECT_EQ(r.last_ack(MsgType::kSetMode), 0);
  EXPECT_FALSE(r.of_type(MsgType::kScanBatch).empty());
  const core::proto::DecoderCounters& rx = r.c.rx_counters();
  EXPECT_EQ(rx.truncated + rx.crc_errors + rx.oversized + rx.unknown_type + rx.bad_version + rx.bad_length, 0);
  EXPECT_EQ(rx.seq_gaps, 0);
}

// Tests that set_console(true) with invalid parameters switches the output but starts no scan (nothing
// moves while the configuration is bad).
TEST(Controller, ConsoleWithInvalidParamsDoesNotScan) {
  ControllerParams p = test_params();
  p.supply_voltage_v = 0;
  Controller c(p);
  c.set_console(true);
  EXPECT_TRUE(c.console());
  EXPECT_FALSE(c.scanning());
}

// Tests the reset cause in binary mode: the MCUSR bits given to set_reset_flags reach every Telemetry
// (reset_flags), bits above WDRF are dropped, and the default is 0 (unknown).
TEST(Controller, ResetFlagsInTelemetry) {
  {
    Rig r;
    r.run_ms(100);
    ASSERT_FALSE(r.of_type(MsgType::kTelemetry).empty());
    EXPECT_EQ(r.of_type(MsgType::kTelemetry).back().telemetry.reset_flags, 0);
  }
  Rig r;
  r.c.set_reset_flags(0xF0 | core::proto::kResetWatchdog | core::proto::kResetPowerOn);
  EXPECT_EQ(r.c.reset_flags(), core::proto::kResetWatchdog | core::proto::kResetPowerOn);
  r.run_ms(200);
  const std::vector<Message> tel = r.of_type(MsgType::kTelemetry);
  ASSERT_GE(tel.size(), 3u);
  for (const Message& m : tel) EXPECT_EQ(m.telemetry.reset_flags, 0x09);
  // The boot FaultEvent still announces the reset itself.
  const std::vector<Message> ev = r.of_type(MsgType::kFaultEvent);
  ASSERT_FALSE(ev.empty());
  EXPECT_TRUE(ev.front().fault_event.raised & core::kFaultReset);
}

// Tests that the Telemetry's yaw rate is the mean of the control ticks' IMU samples since the previous
// Telemetry, the interval of its odometry increment: with the rate alternating 0 / 1 rad/s from tick to tick
// every frame reports 0.5 rad/s (± one tick of ten), where the last sample alone said 0 or 1 — the
// companion, integrating one sample per 50 ms frame, lost up to half a frame of every turn's start or end in
// heading. An IMU that is invalid in some ticks leaves them out of the mean (a frame built while it is
// invalid carries no rate).
TEST(Controller, TelemetryYawRateIsTheMeanOfTheTicksSinceTheLastFrame) {
  Rig r;
  r.run_ms(200);
  const size_t before = r.of_type(MsgType::kTelemetry).size();
  for (int i = 0; i < 200; ++i) {
    r.gyro_radps = (i % 2) ? 1.0f : 0.0f;
    r.step();
  }
  const std::vector<Message> tel = r.of_type(MsgType::kTelemetry);
  ASSERT_GE(tel.size(), before + 15);
  for (size_t k = before + 1; k < tel.size(); ++k)
    EXPECT_NEAR(tel[k].telemetry.gyro_z_mrad_s, 500, 101) << "frame " << k;
  // Ticks with the IMU invalid do not count: 1 rad/s while valid, 0 (stale or not) while invalid.
  const size_t mid = tel.size();
  for (int i = 0; i < 100; ++i) {
    r.in.imu_valid = (i % 4) != 0;
    r.gyro_radps = r.in.imu_valid ? 1.0f : 0.0f;
    r.step();
  }
  r.in.imu_valid = true;
  r.gyro_radps = 1.0f;
  r.step();
  const std::vector<Message> tel2 = r.of_type(MsgType::kTelemetry);
  ASSERT_GE(tel2.size(), mid + 8);
  int valid_frames = 0;
  for (size_t k = mid + 1; k < tel2.size(); ++k) {
    if (tel2[k].telemetry.gyro_z_mrad_s == core::proto::kNotAvailableI16) continue;  // invalid when built
    ++valid_frames;
    EXPECT_NEAR(tel2[k].telemetry.gyro_z_mrad_s, 1000, 1) << "frame " << k;
  }
  EXPECT_GE(valid_frames, 4);
}

// Tests the RAM budget on the host build (the AVR size is reported by scripts/controller-avr-size). 840 B:
// 800 until the PIDs kept 1/dt and their filter factor (12 B each) and the hold constants the braking's
// (8 B), which took two float divisions per PID and two per braking side out of every control tick
// (the worst loop at real bus timing 2,312 -> 2,180 us), and the Telemetry's yaw rate became the mean of
// the ticks' samples (8 B); the AVR's static RAM is 1,071 B of its 1,228 B goal.
TEST(Controller, FitsTheRamBudget) {
  std::printf("sizeof(core::Controller) = %zu B on this host\n", sizeof(Controller));
  EXPECT_LE(sizeof(Controller), 840u);
}

}  // namespace

namespace {
// Tests the bridge current limit against the rig's plant seen as a motor: back-EMF 1/kPlantGain V per rad/s
// (its steady state, V = ω/K), R = 1.5 Ω, two motors per bridge, a 2 A limit: |V − E| ≤ 2 A · 1.5 Ω / 2 =
// 1.5 V (19.1 duty at 12 V). Launching to 10 rad/s, then HOLD at speed (which would short or reverse at
// once), the applied voltage stays within 1.5 V (+1 duty step) of the controller's own back-EMF estimate,
// the status reports the limit, and the speed is still reached and the rover still stops. Without the limit
// the launch drives more than 2.5 V above the back-EMF.
TEST(Controller, BridgeCurrentLimitKeepsTheVoltageNearTheBackEmf) {
  ControllerParams p = test_params();
  p.bridge_current_limit_a = 2.0f;
  p.motor_resistance_ohm = 1.5f;
  p.motor_back_emf_v_per_radps = static_cast<float>(1.0 / kPlantGain);
  p.motors_per_bridge = 2;
  EXPECT_EQ(core::validate(p), core::ControllerParamError::kOk);
  Rig r(p);
  r.mode(Mode::kAuto);
  const double margin_v = 1.5 + 12.0 / 255.0 + 1e-6;
  bool limited = false;
  double worst = 0;
  auto check = [&] {
    const double e = p.motor_back_emf_v_per_radps * r.c.wheel_speed_radps(0);
    const double v = core::bridge_is_open_circuit(r.out.left) ? e : core::bridge_voltage_v(r.out.left, 12.0f);
    worst = std::max(worst, std::abs(v - e));
  };
  for (int k = 0; k < 400; ++k) {  // 1 s of AUTO at 10 rad/s
    if (k % 20 == 0) r.wheels(10, 10);
    r.step();
    check();
    const std::vector<Message> tel = r.of_type(MsgType::kTelemetry);
    if (!tel.empty() && (tel.back().telemetry.status & core::kStatusCurrentLimit)) limited = true;
  }
  EXPECT_TRUE(limited);
  EXPECT_LT(worst, margin_v);
  EXPECT_NEAR(r.omega[0], 10.0, 0.5);
  r.mode(Mode::kHold);
  for (int k = 0; k < 800; ++k) {  // 2 s of HOLD
    r.step();
    check();
  }
  EXPECT_LT(worst, margin_v);
  EXPECT_LT(std::abs(r.omega[0]), 0.5);
  // The same launch without the limit drives far more than 1.5 V above the back-EMF.
  Rig u(test_params());
  u.mode(Mode::kAuto);
  u.wheels(10, 10);
  double u_worst = 0;
  for (int k = 0; k < 60; ++k) {
    u.step();
    const double e = p.motor_back_emf_v_per_radps * u.c.wheel_speed_radps(0);
    u_worst = std::max(u_worst, std::abs(core::bridge_voltage_v(u.out.left, 12.0f) - e));
  }
  EXPECT_GT(u_worst, 2.5);
}
}  // namespace
