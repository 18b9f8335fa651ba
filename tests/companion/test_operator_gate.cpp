// Tests of companion/operator_gate: between an autonomous companion and the robot, the operator's e-stop goes
// out at once and stops every motion frame of the inner companion, MANUAL replaces them with the joystick's
// twist (zero when the joystick goes quiet), the other frames pass, and AUTONOMY gives the inner companion
// the robot back. What leaves the gate is decoded as the robot decodes it.
#include "companion/operator_gate.h"

#include <gtest/gtest.h>

#include <vector>

namespace {

using companion::OperatorGate;
using companion::OperatorMode;
using companion::RobotCommand;
using core::proto::Message;
using core::proto::Mode;
using core::proto::MsgType;

companion::RobotConfig table1() { return companion::RobotConfig{0.0325, 0.2, 1920, 5.0, 1024}; }

// An autonomous companion: AUTO, then a 0.2 m/s twist and a heartbeat at every advance; counts bytes heard.
struct Autonomy : companion::Companion {
  companion::RobotLink link{table1()};
  std::vector<uint8_t> tx;
  int heard = 0;
  void advance(double) override {
    link.encode(RobotCommand::set_mode(Mode::kAuto), tx);
    link.encode(RobotCommand::twist(0.2, 0.0), tx);
    link.encode(RobotCommand::pid_gains(2, 10, 0), tx);
  }
  void take_tx(std::vector<uint8_t>& out) override {
    out.insert(out.end(), tx.begin(), tx.end());
    tx.clear();
  }
  void receive(uint8_t, double) override { ++heard; }
};

std::vector<Message> robot_gets(OperatorGate& g) {
  static core::proto::CommandDecoder dec;
  std::vector<uint8_t> bytes;
  g.take_tx(bytes);
  std::vector<Message> out;
  Message m;
  for (uint8_t b : bytes)
    if (dec.feed(b, m) == core::proto::DecodeStatus::kMessage) out.push_back(m);
  return out;
}

void hear(OperatorGate& g, Mode mode, double t_s) {
  static uint8_t seq = 0;
  Message m{};
  m.type = MsgType::kTelemetry;
  m.seq = seq++;
  m.telemetry.mode = uint8_t(mode);
  uint8_t buf[core::proto::kMaxWireBytes];
  const size_t n = core::proto::encode_frame(m, buf, sizeof buf);
  for (size_t i = 0; i < n; ++i) g.receive(buf[i], t_s);
}

int count(const std::vector<Message>& v, MsgType t) {
  int n = 0;
  for (const Message& m : v) n += m.type == t;
  return n;
}

TEST(OperatorGate, AutonomyPassesEverythingAndTheRobotReachesTheInnerCompanion) {
  Autonomy inner;
  OperatorGate g(inner, {}, table1());
  hear(g, Mode::kHold, 0.0);
  EXPECT_GT(inner.heard, 0);
  g.advance(0.1);
  const std::vector<Message> m = robot_gets(g);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].type, MsgType::kSetMode);
  EXPECT_EQ(m[1].type, MsgType::kSetTwist);
  EXPECT_EQ(m[1].set_twist.v_mm_s, 200);
  EXPECT_EQ(m[2].type, MsgType::kSetPidGains);
}

TEST(OperatorGate, EStopGoesOutAtOnceAndNoMotionFramePassesUntilResumed) {
  Autonomy inner;
  OperatorGate g(inner, {}, table1());
  hear(g, Mode::kAuto, 0.0);
  g.advance(0.05);
  robot_gets(g);
  inner.advance(0.06);  // queued by the inner companion before the key: must not overtake the HOLD
  g.set_mode(OperatorMode::kEStop, 0.07);
  std::vector<Message> m = robot_gets(g);
  ASSERT_GE(m.size(), 1u);
  EXPECT_EQ(m[0].type, MsgType::kSetMode);
  EXPECT_EQ(m[0].set_mode.mode, uint8_t(Mode::kHold));
  for (int k = 0; k < 10; ++k) {
    g.advance(0.1 + 0.1 * k);
    m = robot_gets(g);
    EXPECT_EQ(count(m, MsgType::kSetTwist), 0) << "a twist passed the e-stop";
    for (const Message& x : m)
      if (x.type == MsgType::kSetMode) {
        EXPECT_EQ(x.set_mode.mode, uint8_t(Mode::kHold));
      }
    EXPECT_GE(count(m, MsgType::kSetPidGains), 1) << "the other frames pass";
  }
  EXPECT_GT(g.frames_dropped(), 10u);
  hear(g, Mode::kHold, 1.2);
  EXPECT_DOUBLE_EQ(g.estop_s(), 0.07);
  EXPECT_DOUBLE_EQ(g.estop_hold_seen_s(), 1.2);
  g.set_mode(OperatorMode::kAutonomy, 1.3);
  g.advance(1.4);
  m = robot_gets(g);
  EXPECT_EQ(count(m, MsgType::kSetTwist), 1);
}

TEST(OperatorGate, ManualDrivesTheJoysticksTwistAndAQuietJoystickIsZero) {
  Autonomy inner;
  companion::OperatorGateParams p;
  OperatorGate g(inner, p, table1());
  hear(g, Mode::kHold, 0.0);
  g.set_mode(OperatorMode::kManual, 0.0);
  g.set_twist(0.1, 9.0, 0.0);  // the yaw rate is clamped to max_yaw_rate_radps
  g.advance(0.05);
  std::vector<Message> m = robot_gets(g);
  // The robot is in HOLD: AUTO first, then the operator's twist; the inner companion's twist is dropped.
  ASSERT_EQ(count(m, MsgType::kSetTwist), 1);
  int auto_req = 0;
  for (const Message& x : m) {
    if (x.type == MsgType::kSetTwist) {
      EXPECT_EQ(x.set_twist.v_mm_s, 100);
      EXPECT_EQ(x.set_twist.omega_mrad_s, int(p.max_yaw_rate_radps * 1000));
    }
    if (x.type == MsgType::kSetMode) {
      EXPECT_EQ(x.set_mode.mode, uint8_t(Mode::kAuto));
      ++auto_req;
    }
  }
  EXPECT_EQ(auto_req, 1) << "only the gate's own AUTO request (the inner one is dropped)";
  hear(g, Mode::kAuto, 0.1);
  g.advance(0.7);  // 0.7 s after the last joystick twist: zero
  m = robot_gets(g);
  ASSERT_EQ(count(m, MsgType::kSetTwist), 1);
  for (const Message& x : m)
    if (x.type == MsgType::kSetTwist) {
      EXPECT_EQ(x.set_twist.v_mm_s, 0);
    }
  g.set_twist(NAN, 0.0, 0.8);  // ignored
  EXPECT_THROW(OperatorGate(inner, companion::OperatorGateParams{0.6, 0.5, 0.4, 1.5}, table1()), std::invalid_argument);
}

}  // namespace
