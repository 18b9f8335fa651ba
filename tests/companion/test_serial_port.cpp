// Tests of companion::SerialPort and companion::run_over_port on a real pseudo-terminal pair (openpty): the
// port under test opens the slave end by its path, as it opens /dev/ttyACM0; the test plays the robot on
// the master end with frames from core::proto's encoder. The companion in the runner tests is a recording
// stand-in (a mock inside a unit test): the runner's job is the link, not the driving.
#include "companion/port_runner.h"
#include "companion/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/protocol.h"

namespace {

struct Pty {
  int master = -1;
  std::string slave_path;
  int slave_keep = -1;  // the slave held open so that the master sees no hang-up before the port opens
  Pty() {
    int s = -1;
    char name[128] = {0};
    if (::openpty(&master, &s, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    slave_path = name;
    slave_keep = s;
    ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  }
  ~Pty() {
    close_master();
    if (slave_keep >= 0) ::close(slave_keep);
  }
  void close_master() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  void write(const std::vector<uint8_t>& b) const { ASSERT_EQ(::write(master, b.data(), b.size()), ssize_t(b.size())); }
  std::vector<uint8_t> read_for(int ms) const {
    std::vector<uint8_t> out;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < end) {
      uint8_t buf[256];
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) out.insert(out.end(), buf, buf + n);
      else std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return out;
  }
};

std::vector<uint8_t> telemetry_frame(uint8_t seq) {
  core::proto::Message m{};
  m.type = core::proto::MsgType::kTelemetry;
  m.seq = seq;
  std::memset(&m.telemetry, 0, sizeof m.telemetry);
  std::vector<uint8_t> out(core::proto::kMaxWireBytes);
  out.resize(core::proto::encode_frame(m, out.data(), out.size()));
  return out;
}

TEST(SerialPort, BadPathBadBaudAndNotATtyAreClearErrors) {
  try {
    companion::SerialPort p("/dev/georover-no-such-port", 115200);
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/georover-no-such-port: open: No such file or directory"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(companion::SerialPort("/dev/null", 12345), std::invalid_argument);
  try {
    companion::SerialPort p("/dev/null", 115200);
    FAIL() << "opened /dev/null as a serial port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a serial device"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(companion::is_supported_baud(115200));
  EXPECT_FALSE(companion::is_supported_baud(0));
}

// Tests that the port is raw 8N1 at the baud asked, and that bytes go both ways unchanged (0x00, 0x0A, 0x0D,
// 0x11/0x13 — what a cooked tty would eat or translate — included).
TEST(SerialPort, IsRaw8N1AndPassesEveryByteBothWays) {
  Pty pty;
  companion::SerialPort port(pty.slave_path, 115200);
  ASSERT_TRUE(port.is_open());
  termios tio{};
  ASSERT_EQ(::tcgetattr(pty.slave_keep, &tio), 0);
  EXPECT_EQ(::cfgetospeed(&tio), speed_t(B115200));
  EXPECT_EQ(::cfgetispeed(&tio), speed_t(B115200));
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG), 0u);
  EXPECT_EQ(tio.c_iflag & (IXON | IXOFF | ICRNL | INLCR), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);
  EXPECT_EQ(tio.c_cflag & CSIZE, tcflag_t(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);

  std::vector<uint8_t> all(256);
  for (int i = 0; i < 256; ++i) all[size_t(i)] = uint8_t(i);
  pty.write(all);
  std::vector<uint8_t> got;
  for (int i = 0; i < 50 && got.size() < all.size(); ++i) ASSERT_TRUE(port.read_some(got, 20));
  EXPECT_EQ(got, all);
  ASSERT_TRUE(port.write_all(all.data(), all.size(), 200));
  EXPECT_EQ(pty.read_for(100), all);
  std::vector<uint8_t> none;
  EXPECT_TRUE(port.read_some(none, 5));
  EXPECT_TRUE(none.empty());
}

// Tests that the far end going away (the master closed: what a pty gives when its robot exits, EIO as from
// an unplugged USB port) is reported once as a lost link, with the port closed and a reason.
TEST(SerialPort, FarEndClosingIsALostLink) {
  Pty pty;
  companion::SerialPort port(pty.slave_path, 115200);
  ::close(pty.slave_keep);
  pty.slave_keep = -1;
  pty.close_master();
  std::vector<uint8_t> got;
  bool ok = true;
  for (int i = 0; i < 20 && ok; ++i) ok = port.read_some(got, 10);
  EXPECT_FALSE(ok);
  EXPECT_FALSE(port.is_open());
  EXPECT_FALSE(port.last_error().empty());
  EXPECT_FALSE(port.reopen()) << "the pty's slave is gone with its master";
}

// A stand-in companion: records what it receives, sends one byte pattern per advance.
struct RecordingCompanion : companion::Companion {
  std::vector<uint8_t> received;
  int advances = 0;
  void advance(double) override { ++advances; }
  void take_tx(std::vector<uint8_t>& out) override {
    static const uint8_t kHeartbeat[] = {0x11, 0x22, 0x00};
    out.insert(out.end(), kHeartbeat, kHeartbeat + 3);
  }
  void receive(uint8_t b, double) override { received.push_back(b); }
};

// Tests the runner's link rules: nothing is written before the robot's first Telemetry (an Uno in its
// bootloader would take the bytes as an upload), everything the companion sends after it goes out, every
// byte from the robot reaches the companion, and the run stops when asked.
TEST(PortRunner, SendsNothingBeforeTheFirstTelemetryThenRelaysBothWays) {
  Pty pty;
  companion::SerialPort port(pty.slave_path, 115200);
  RecordingCompanion comp;
  std::atomic<int> phase{0};
  std::vector<uint8_t> before, after;
  std::thread robot([&] {
    before = pty.read_for(150);  // the "bootloader": silent
    pty.write(telemetry_frame(1));
    phase = 1;
    after = pty.read_for(150);
    phase = 2;
  });
  companion::PortRunParams pp;
  pp.first_telemetry_timeout_s = 2.0;
  std::vector<std::string> events;
  const companion::PortRunResult r = companion::run_over_port(
      comp, port, pp, [&](double) { return phase.load() == 2; },
      [&](double, const char* kind, const std::string&) { events.push_back(kind); });
  robot.join();
  EXPECT_EQ(r.end, companion::PortRunEnd::kStopped);
  EXPECT_TRUE(before.empty()) << before.size() << " bytes went out before the robot spoke";
  ASSERT_GE(after.size(), 3u);
  EXPECT_EQ(after[0], 0x11);
  EXPECT_EQ(r.telemetry_frames, 1u);
  EXPECT_EQ(comp.received, telemetry_frame(1));
  EXPECT_EQ(r.bytes_rx, telemetry_frame(1).size());
  EXPECT_GE(r.bytes_tx, after.size());
  EXPECT_GT(comp.advances, 10);
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events[0], "link_open");
  EXPECT_EQ(events[1], "telemetry");
}

// Tests that a robot that never speaks ends the run with one clear line after the timeout.
TEST(PortRunner, NoTelemetryEndsWithAClearMessage) {
  Pty pty;
  companion::SerialPort port(pty.slave_path, 115200);
  RecordingCompanion comp;
  companion::PortRunParams pp;
  pp.first_telemetry_timeout_s = 0.3;
  const companion::PortRunResult r = companion::run_over_port(comp, port, pp, nullptr, nullptr);
  EXPECT_EQ(r.end, companion::PortRunEnd::kNoTelemetry);
  EXPECT_NE(r.message.find("no Telemetry from the robot within 0.3 s"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(pty.slave_path), std::string::npos) << r.message;
  EXPECT_GE(r.wall_s, 0.3);
  EXPECT_LT(r.wall_s, 2.0);
  EXPECT_EQ(r.bytes_tx, 0u);
}

// Tests that the robot going away mid-run is logged as a lost link, that the companion keeps being advanced
// while the port is gone, and that the run ends as "link lost" after the reconnect timeout.
TEST(PortRunner, LostLinkIsRetriedThenGivenUp) {
  auto pty = std::make_unique<Pty>();
  companion::SerialPort port(pty->slave_path, 115200);
  RecordingCompanion comp;
  std::thread robot([&] {
    pty->write(telemetry_frame(7));
    pty->read_for(100);
    ::close(pty->slave_keep);
    pty->slave_keep = -1;
    pty->close_master();  // unplugged
  });
  companion::PortRunParams pp;
  pp.reconnect_period_s = 0.05;
  pp.reconnect_timeout_s = 0.4;
  std::vector<std::string> events;
  int advances_when_lost = -1;
  const companion::PortRunResult r = companion::run_over_port(comp, port, pp, nullptr,
                                                              [&](double, const char* kind, const std::string&) {
                                                                events.push_back(kind);
                                                                if (std::string(kind) == "link_lost") advances_when_lost = comp.advances;
                                                              });
  robot.join();
  EXPECT_EQ(r.end, companion::PortRunEnd::kLinkLost);
  EXPECT_EQ(r.link_losses, 1);
  EXPECT_EQ(r.reconnects, 0);
  EXPECT_NE(r.message.find("the robot has been gone for"), std::string::npos) << r.message;
  ASSERT_GE(advances_when_lost, 0);
  EXPECT_GT(comp.advances, advances_when_lost + 3) << "the companion must go on being advanced without its robot";
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[2], "link_lost");
}

TEST(PortRunner, ValidateNamesTheField) {
  companion::PortRunParams p;
  p.tick_s = 0;
  EXPECT_THROW(companion::validate(p), std::invalid_argument);
  try {
    companion::validate(p);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tick_s"), std::string::npos);
  }
}

}  // namespace
