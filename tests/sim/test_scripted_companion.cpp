// Tests of sim/scripted_companion: the drive's schedule, and the scripted companion driven through the
// companion::Companion interface (advance / take_tx / receive), as Simulation drives it. Its per-tick
// behaviour is tested in tests/hil/test_in_process.cpp (ScriptedCompanion.*).
#include "sim/run/scripted_companion.h"

#include <gtest/gtest.h>

#include <vector>

#include "sim/run/runner.h"

namespace {

using core::proto::Message;
using core::proto::Mode;
using core::proto::MsgType;

std::vector<sim::DriveSegment> two_segments() {
  sim::DriveSegment a;
  a.kind = sim::DriveSegment::Kind::kWheelSpeeds;
  a.duration_s = 1.0;
  a.omega_left_radps = 4;
  a.omega_right_radps = 5;
  sim::DriveSegment b;
  b.kind = sim::DriveSegment::Kind::kTwist;
  b.duration_s = 0.5;
  b.speed_mps = 0.3;
  b.yaw_rate_radps = 0.5;
  return {a, b};
}

// Tests the schedule: segment 0 from t = 0, the next once t reaches the end (at most one per advance,
// timed from that advance), then none.
TEST(DriveSchedule, SegmentsInTurnThenNone) {
  const std::vector<sim::DriveSegment> d = two_segments();
  sim::DriveSchedule s(&d);
  EXPECT_EQ(s.segment(), &d[0]);
  EXPECT_FALSE(s.advance(0.999));
  EXPECT_TRUE(s.advance(1.0));
  EXPECT_EQ(s.segment(), &d[1]);
  EXPECT_FALSE(s.advance(1.4999));
  EXPECT_TRUE(s.advance(1.6));  // late: the end of segment 1 was 1.5
  EXPECT_EQ(s.segment(), nullptr);
  EXPECT_EQ(s.index(), 2u);
  EXPECT_FALSE(s.advance(1e9));
  const std::vector<sim::DriveSegment> none;
  EXPECT_EQ(sim::DriveSchedule(&none).segment(), nullptr);
}

std::vector<Message> decode(const std::vector<uint8_t>& bytes) {
  core::proto::CommandDecoder d;
  std::vector<Message> out;
  for (uint8_t b : bytes) {
    Message m;
    if (d.feed(b, m) == core::proto::DecodeStatus::kMessage) out.push_back(m);
  }
  return out;
}

// Tests the Companion interface: advance() follows the companion's own script (wheel speeds, then the
// twist as SetTwist, then HOLD after the script), take_tx() hands the bytes over once, and the twist's
// setpoints use the robot's track (0.4 m here, not Table 1's).
TEST(ScriptedCompanion, AdvanceFollowsItsScript) {
  sim::ScriptedCompanion::Params p;
  p.scan = false;
  companion::RobotConfig robot = sim::robot_config(sim::Scenario{});
  robot.track_m = 0.4;
  sim::ScriptedCompanion c(p, robot, two_segments());
  companion::Companion& iface = c;
  std::vector<uint8_t> out;
  iface.advance(0.0);
  iface.take_tx(out);
  std::vector<Message> m = decode(out);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].type, MsgType::kSetMode);
  EXPECT_EQ(m[1].type, MsgType::kSetWheelSpeeds);
  EXPECT_EQ(m[1].set_wheel_speeds.right_crad_s, 500);
  out.clear();
  iface.take_tx(out);
  EXPECT_TRUE(out.empty()) << "taken once";
  for (double t = 0.001; t < 1.0 - 1e-9; t += 0.001) iface.advance(t);
  iface.advance(1.0);
  iface.take_tx(out);
  m = decode(out);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.back().type, MsgType::kSetTwist);
  EXPECT_EQ(m.back().set_twist.v_mm_s, 300);
  EXPECT_NEAR(c.setpoint_radps(0), (0.3 - 0.5 * 0.4 / 2) / 0.075, 1e-4);
  EXPECT_NEAR(c.setpoint_radps(1), (0.3 + 0.5 * 0.4 / 2) / 0.075, 1e-4);
  out.clear();
  iface.advance(1.5);
  iface.take_tx(out);
  m = decode(out);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.front().type, MsgType::kSetMode);
  EXPECT_EQ(m.front().set_mode.mode, static_cast<uint8_t>(Mode::kHold));
  EXPECT_EQ(c.wanted_mode(), Mode::kHold);
}

// Tests receive() with times: the telemetry's arrival time is the byte's, and its mode stops the SetMode
// repeats.
TEST(ScriptedCompanion, ReceiveKeepsTheBytesTimes) {
  sim::ScriptedCompanion::Params p;
  p.scan = false;
  sim::ScriptedCompanion c(p, sim::robot_config(sim::Scenario{}), two_segments());
  Message t{};
  t.type = MsgType::kTelemetry;
  t.telemetry.mode = static_cast<uint8_t>(Mode::kAuto);
  uint8_t buf[core::proto::kMaxWireBytes];
  const size_t n = core::proto::encode_frame(t, buf, sizeof buf);
  c.advance(0.0);
  for (size_t i = 0; i < n; ++i) c.receive(buf[i], 0.0123);
  EXPECT_DOUBLE_EQ(c.telemetry_time_s(), 0.0123);
  EXPECT_EQ(c.link().state().mode, Mode::kAuto);
  std::vector<uint8_t> out;
  c.take_tx(out);
  out.clear();
  for (double t_s = 0.001; t_s < 0.6; t_s += 0.001) c.advance(t_s);
  c.take_tx(out);
  for (const Message& m : decode(out)) EXPECT_NE(m.type, MsgType::kSetMode) << "the robot is in AUTO already";
}

}  // namespace
