// Tests of companion/teleop: the keyboard's bytes (letters and ANSI arrows) become keys, keys become the twist
// and mode commands on the wire (decoded here as the robot decodes them), the emergency stop goes out at once,
// nothing is sent before the robot is heard, and quit holds the robot first.
#include "companion/teleop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using companion::KeyDecoder;
using companion::TeleopCompanion;
using companion::TeleopKey;
using companion::TeleopParams;
using core::proto::Message;
using core::proto::Mode;
using core::proto::MsgType;

companion::RobotConfig table1() { return companion::RobotConfig{0.0325, 0.2, 1920, 5.0, 1024}; }

std::vector<TeleopKey> decode(const std::string& bytes) {
  KeyDecoder d;
  std::vector<TeleopKey> out;
  for (char c : bytes) {
    const TeleopKey k = d.feed(uint8_t(c));
    if (k != TeleopKey::kNone) out.push_back(k);
  }
  return out;
}

TEST(KeyDecoder, LettersArrowsAndCtrlC) {
  EXPECT_EQ(decode("\x1b[A\x1b[B\x1b[C\x1b[D"),
            (std::vector<TeleopKey>{TeleopKey::kFaster, TeleopKey::kSlower, TeleopKey::kRight, TeleopKey::kLeft}));
  EXPECT_EQ(decode("\x1bOA"), std::vector<TeleopKey>{TeleopKey::kFaster});  // application cursor mode
  EXPECT_EQ(decode("wxads e rcq\x03"),
            (std::vector<TeleopKey>{TeleopKey::kFaster, TeleopKey::kSlower, TeleopKey::kLeft, TeleopKey::kRight, TeleopKey::kStop,
                                    TeleopKey::kEStop, TeleopKey::kEStop, TeleopKey::kEStop, TeleopKey::kResume,
                                    TeleopKey::kClearFaults, TeleopKey::kQuit, TeleopKey::kQuit}));
  // Unknown bytes and sequences are nothing; an unknown sequence does not swallow the next key.
  EXPECT_EQ(decode("z9\x1b[Zw\x1bxw"), (std::vector<TeleopKey>{TeleopKey::kFaster, TeleopKey::kFaster}));
}

TEST(TeleopParams, OutOfRangeNamesTheField) {
  TeleopParams p;
  p.max_speed_mps = NAN;
  EXPECT_THROW(companion::validate(p), std::invalid_argument);
  p = {};
  p.speed_step_mps = 0.5;  // above max_speed_mps 0.3
  try {
    companion::validate(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("speed_step_mps", 0), 0u) << e.what();
  }
  p = {};
  p.command_period_s = 0.6;  // beyond the firmware's 0.5 s command timeout
  EXPECT_THROW(companion::validate(p), std::invalid_argument);
}

// The robot's end: decodes what the companion sent.
struct Robot {
  core::proto::CommandDecoder dec;
  std::vector<Message> got;
  void take(TeleopCompanion& c) {
    std::vector<uint8_t> bytes;
    c.take_tx(bytes);
    Message m;
    for (uint8_t b : bytes)
      if (dec.feed(b, m) == core::proto::DecodeStatus::kMessage) got.push_back(m);
  }
};

// A Telemetry frame from the robot in the given mode at speed v (both wheels v / R).
std::vector<uint8_t> telemetry(Mode mode, double v_mps, uint8_t seq) {
  Message m{};
  m.type = MsgType::kTelemetry;
  m.seq = seq;
  m.telemetry.mode = uint8_t(mode);
  const int16_t w = int16_t(std::lround(100.0 * v_mps / 0.0325));
  m.telemetry.wheel_speed_crad_s[0] = m.telemetry.wheel_speed_crad_s[1] = w;
  uint8_t buf[core::proto::kMaxWireBytes];
  const size_t n = core::proto::encode_frame(m, buf, sizeof buf);
  return std::vector<uint8_t>(buf, buf + n);
}

void hear(TeleopCompanion& c, Mode mode, double v_mps, double t_s) {
  static uint8_t seq = 0;
  for (uint8_t b : telemetry(mode, v_mps, seq++)) c.receive(b, t_s);
}

TEST(TeleopCompanion, KeysBecomeTwistsInAutoAndTheEStopGoesOutAtOnce) {
  TeleopParams p;
  TeleopCompanion c(p, table1());
  Robot r;
  c.key(TeleopKey::kFaster, 0.0);
  c.advance(0.0);
  r.take(c);
  EXPECT_TRUE(r.got.empty()) << "sent before the robot was heard";
  hear(c, Mode::kHold, 0.0, 0.05);
  c.advance(0.1);
  r.take(c);
  // Gains once, then AUTO requested and the twist.
  ASSERT_EQ(r.got.size(), 3u);
  EXPECT_EQ(r.got[0].type, MsgType::kSetPidGains);
  EXPECT_EQ(r.got[1].type, MsgType::kSetMode);
  EXPECT_EQ(r.got[1].set_mode.mode, uint8_t(Mode::kAuto));
  EXPECT_EQ(r.got[2].type, MsgType::kSetTwist);
  EXPECT_EQ(r.got[2].set_twist.v_mm_s, 50);
  hear(c, Mode::kAuto, 0.05, 0.15);
  for (int i = 0; i < 10; ++i) c.key(TeleopKey::kFaster, 0.16);  // clamped at 0.3 m/s
  c.key(TeleopKey::kLeft, 0.16);
  c.key(TeleopKey::kLeft, 0.16);
  r.got.clear();
  c.advance(0.17);  // within the period: nothing
  r.take(c);
  EXPECT_TRUE(r.got.empty());
  c.advance(0.2);
  r.take(c);
  ASSERT_EQ(r.got.size(), 1u);  // in AUTO: only the twist
  EXPECT_EQ(r.got[0].set_twist.v_mm_s, 300);
  EXPECT_EQ(r.got[0].set_twist.omega_mrad_s, 400);  // left = counter-clockwise = +
  // E-stop: SetMode HOLD goes out with the key, before any advance.
  hear(c, Mode::kAuto, 0.3, 0.25);
  c.key(TeleopKey::kEStop, 0.26);
  r.got.clear();
  r.take(c);
  ASSERT_EQ(r.got.size(), 1u);
  EXPECT_EQ(r.got[0].type, MsgType::kSetMode);
  EXPECT_EQ(r.got[0].set_mode.mode, uint8_t(Mode::kHold));
  ASSERT_EQ(c.estops().size(), 1u);
  EXPECT_NEAR(c.estops()[0].speed_at_key_mps, (0.0 + 0.05 + 0.3) / 3, 0.002);  // the three Telemetry of the last second
  hear(c, Mode::kHold, 0.0, 0.3);
  EXPECT_DOUBLE_EQ(c.estops()[0].hold_seen_s, 0.3);
  // Held: no twist is sent, even after more keys, until resume.
  c.key(TeleopKey::kFaster, 0.31);
  r.got.clear();
  c.advance(0.5);
  r.take(c);
  for (const Message& m : r.got) EXPECT_NE(m.type, MsgType::kSetTwist);
  c.key(TeleopKey::kResume, 0.6);
  r.got.clear();
  c.advance(0.7);
  r.take(c);
  ASSERT_EQ(r.got.size(), 2u);
  EXPECT_EQ(r.got[0].set_mode.mode, uint8_t(Mode::kAuto));
  EXPECT_EQ(r.got[1].set_twist.v_mm_s, 0);  // resumes from a standstill
}

TEST(TeleopCompanion, QuitHoldsFirstAndFinishesWhenHoldIsSeen) {
  TeleopCompanion c(TeleopParams{}, table1());
  Robot r;
  hear(c, Mode::kAuto, 0.2, 0.0);
  c.advance(0.0);
  r.take(c);
  c.key(TeleopKey::kQuit, 0.05);
  r.got.clear();
  r.take(c);
  ASSERT_EQ(r.got.size(), 1u);
  EXPECT_EQ(r.got[0].set_mode.mode, uint8_t(Mode::kHold));
  EXPECT_FALSE(c.finished());
  hear(c, Mode::kHold, 0.0, 0.1);
  EXPECT_TRUE(c.finished());
  // A robot that never says HOLD: finished 1 s after the key anyway.
  TeleopCompanion d(TeleopParams{}, table1());
  hear(d, Mode::kAuto, 0.2, 0.0);
  d.key(TeleopKey::kQuit, 0.0);
  d.advance(0.9);
  EXPECT_FALSE(d.finished());
  d.advance(1.1);
  EXPECT_TRUE(d.finished());
}

}  // namespace
