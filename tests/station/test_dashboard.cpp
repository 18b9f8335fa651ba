// Tests of station/dashboard: the operator's commands are parsed as strictly as the protocol decoder parses
// frames (a table of bad bodies, each refused with one line naming the field), the serve address is checked,
// and a real server on a real socket serves the page (self-contained: no script or stylesheet from the
// network), the published state and map, the event stream (≥ 5 events per second when published at 10 Hz),
// queues good commands, refuses a command without the token on a non-loopback bind, and survives a table of
// malformed and oversized requests sent as raw bytes.
#include "station/dashboard.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

namespace {

using station::OperatorCommand;
using station::parse_command;

TEST(DashboardCommand, GoodCommands) {
  std::string why;
  auto c = parse_command(R"({"command":"estop"})", &why);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(c->kind, OperatorCommand::Kind::kEStop);
  c = parse_command(R"({"command":"twist","speed_mps":0.25,"yaw_rate_radps":-0.5})", &why);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(c->kind, OperatorCommand::Kind::kTwist);
  EXPECT_DOUBLE_EQ(c->speed_mps, 0.25);
  EXPECT_DOUBLE_EQ(c->yaw_rate_radps, -0.5);
  EXPECT_TRUE(parse_command(R"({"command":"resume"})", &why));
  EXPECT_TRUE(parse_command(R"({"command":"manual"})", &why));
}

TEST(DashboardCommand, BadBodiesAreRefusedWithOneLineNamingTheField) {
  struct Case {
    const char* body;
    const char* starts;
  } cases[] = {
      {"", "the body is not JSON"},
      {"{", "the body is not JSON"},
      {"[1,2]", "the body must be a JSON object"},
      {"\"estop\"", "the body must be a JSON object"},
      {"{}", "command: must be one of"},
      {R"({"command":7})", "command: must be one of"},
      {R"({"command":"launch"})", "command: must be one of"},
      {R"({"command":"estop","extra":1})", "unknown key 'extra'"},
      {R"({"command":"twist"})", "speed_mps: must be a number in [-2, 2]"},
      {R"({"command":"twist","speed_mps":"fast","yaw_rate_radps":0})", "speed_mps: must be a number"},
      {R"({"command":"twist","speed_mps":3,"yaw_rate_radps":0})", "speed_mps: must be a number in [-2, 2]"},
      {R"({"command":"twist","speed_mps":0,"yaw_rate_radps":1e400})", "the body is not JSON"},
      {R"({"command":"twist","speed_mps":0,"yaw_rate_radps":-6})", "yaw_rate_radps: must be a number in [-5, 5]"},
      {R"({"command":"twist","speed_mps":NaN,"yaw_rate_radps":0})", "the body is not JSON"},
      {R"({"command":"twist","speed_mps":0,"yaw_rate_radps":0,"token":"x"})", "unknown key 'token'"},
  };
  for (const Case& c : cases) {
    std::string why;
    EXPECT_FALSE(parse_command(c.body, &why)) << c.body;
    EXPECT_EQ(why.rfind(c.starts, 0), 0u) << c.body << " -> " << why;
    EXPECT_EQ(why.find('\n'), std::string::npos);
  }
}

// A replay's page seeks, plays and pauses; a live run's drives the robot; neither takes the other's.
TEST(DashboardCommand, ReplayCommandsOnlyInAReplay) {
  std::string why;
  auto c = parse_command(R"({"command":"seek","t_s":12.5})", &why, true);
  ASSERT_TRUE(c) << why;
  EXPECT_EQ(c->kind, OperatorCommand::Kind::kSeek);
  EXPECT_DOUBLE_EQ(c->t_s, 12.5);
  EXPECT_TRUE(parse_command(R"({"command":"play"})", &why, true));
  EXPECT_TRUE(parse_command(R"({"command":"pause"})", &why, true));
  struct Case {
    const char* body;
    bool replay;
    const char* starts;
  } cases[] = {
      {R"({"command":"seek","t_s":1})", false, "command: must be one of estop, resume, manual, twist (got 'seek')"},
      {R"({"command":"estop"})", true, "command: must be one of seek, play, pause (this is a replay) (got 'estop')"},
      {R"({"command":"seek"})", true, "t_s: must be a number in [0, 1e+07]"},
      {R"({"command":"seek","t_s":-1})", true, "t_s: must be a number in [0, 1e+07]"},
      {R"({"command":"seek","t_s":"soon"})", true, "t_s: must be a number"},
      {R"({"command":"seek","t_s":1,"speed_mps":0})", true, "seek: takes t_s only"},
      {R"({"command":"play","t_s":1})", true, "play: takes no other key"},
  };
  for (const Case& k : cases) {
    EXPECT_FALSE(parse_command(k.body, &why, k.replay)) << k.body;
    EXPECT_EQ(why.rfind(k.starts, 0), 0u) << k.body << " -> " << why;
  }
}

TEST(DashboardServeAddress, PortsAndAddresses) {
  std::string why;
  auto a = station::parse_serve_address("8080", &why);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->address, "127.0.0.1");
  EXPECT_EQ(a->port, 8080);
  a = station::parse_serve_address("0.0.0.0:0", &why);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->address, "0.0.0.0");
  EXPECT_EQ(a->port, 0);
  a = station::parse_serve_address("[::1]:9000", &why);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->address, "::1");
  for (const char* bad : {"", "http", "70000", "-1", ":80", "host:", "8080x", "1e3"}) {
    EXPECT_FALSE(station::parse_serve_address(bad, &why)) << bad;
    EXPECT_FALSE(why.empty());
  }
}

// A new TCP connection to 127.0.0.1:port, or −1.
int connect_local(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(uint16_t(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// A raw exchange on a new TCP connection: sends bytes, returns what came back until the server closed or 2 s.
std::string raw(int port, const std::string& bytes) {
  const int fd = connect_local(port);
  if (fd < 0) return "connect failed";
  timeval tv{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t w = ::send(fd, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
    if (w <= 0) break;  // the server may close early on an oversized request
    off += size_t(w);
  }
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, size_t(n));
    if (out.size() > (1u << 22)) break;
  }
  ::close(fd);
  return out;
}

std::string request(const std::string& method, const std::string& path, const std::string& body = "",
                    const std::string& extra_headers = "") {
  std::string r = method + " " + path + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n" + extra_headers;
  if (!body.empty() || method == "POST") r += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  return r + "\r\n" + body;
}

int status_of(const std::string& response) {
  if (response.rfind("HTTP/1.1 ", 0) != 0) return -1;
  return std::atoi(response.c_str() + 9);
}

TEST(Dashboard, ServesThePageStateMapAndQueuesCommands) {
  station::Dashboard d(station::ServeAddress{"127.0.0.1", 0}, "test run");
  ASSERT_GT(d.port(), 0);
  EXPECT_TRUE(d.token().empty()) << "a loopback bind needs no token";
  EXPECT_EQ(d.url(), "http://127.0.0.1:" + std::to_string(d.port()) + "/");
  const std::string page = raw(d.port(), request("GET", "/"));
  EXPECT_EQ(status_of(page), 200);
  EXPECT_NE(page.find("E-STOP"), std::string::npos);
  EXPECT_NE(page.find("Dygraph"), std::string::npos);  // the libraries are inline
  EXPECT_EQ(page.find("<script src"), std::string::npos) << "the page loads a script from elsewhere";
  EXPECT_EQ(page.find("<link rel=\"stylesheet\""), std::string::npos);
  d.publish_state(R"({"t_s":1.5})");
  d.publish_map(R"({"grid":null})");
  EXPECT_NE(raw(d.port(), request("GET", "/api/state")).find(R"({"t_s":1.5})"), std::string::npos);
  EXPECT_NE(raw(d.port(), request("GET", "/api/map")).find(R"({"grid":null})"), std::string::npos);
  const std::string r = raw(d.port(), request("POST", "/api/command", R"({"command":"estop"})"));
  EXPECT_EQ(status_of(r), 202) << r;
  const std::string bad = raw(d.port(), request("POST", "/api/command", R"({"command":"twist","speed_mps":9,"yaw_rate_radps":0})"));
  EXPECT_EQ(status_of(bad), 400) << bad;
  EXPECT_NE(bad.find("speed_mps: must be a number in [-2, 2]"), std::string::npos) << bad;
  const std::vector<OperatorCommand> got = d.take_commands();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].kind, OperatorCommand::Kind::kEStop);
  EXPECT_TRUE(d.take_commands().empty());
  EXPECT_EQ(d.counters().rejected, 1u);
}

TEST(Dashboard, EventStreamCarriesTheStateAtThePublishedRate) {
  station::Dashboard d(station::ServeAddress{"127.0.0.1", 0}, "test run");
  std::atomic<bool> run{true};
  std::thread publisher([&] {
    for (int i = 0; run; ++i) {
      d.publish_state("{\"n\":" + std::to_string(i) + "}");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  // Reads the stream for 2 s on a raw socket.
  const int fd = connect_local(d.port());
  ASSERT_GE(fd, 0);
  const std::string req = request("GET", "/events");
  ASSERT_EQ(::send(fd, req.data(), req.size(), MSG_NOSIGNAL), ssize_t(req.size()));
  timeval tv{0, 200000};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string got;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2)) {
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n > 0) got.append(buf, size_t(n));
  }
  ::close(fd);
  run = false;
  publisher.join();
  EXPECT_NE(got.find("text/event-stream"), std::string::npos) << got.substr(0, 300);
  size_t events = 0;
  for (size_t i = got.find("event: state"); i != std::string::npos; i = got.find("event: state", i + 1)) ++events;
  std::printf("%zu state events in 2 s\n", events);
  EXPECT_GE(events, 10u) << "fewer than 5 per second";
}

// Live views hold a server thread each: past 8 the next is refused (503), and a command still gets through.
TEST(Dashboard, TooManyLiveViewsAreRefusedAndCommandsStillGetThrough) {
  station::Dashboard d(station::ServeAddress{"127.0.0.1", 0}, "test run");
  std::vector<int> streams;
  const std::string req = request("GET", "/events");
  for (int i = 0; i < 8; ++i) {
    const int fd = connect_local(d.port());
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::send(fd, req.data(), req.size(), MSG_NOSIGNAL), ssize_t(req.size()));
    streams.push_back(fd);
  }
  // The eight are being served (their headers arrive) before the ninth asks.
  for (int fd : streams) {
    timeval tv{2, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buf[256];
    EXPECT_GT(::recv(fd, buf, sizeof buf, 0), 0);
  }
  EXPECT_EQ(status_of(raw(d.port(), req)), 503);
  EXPECT_EQ(status_of(raw(d.port(), request("POST", "/api/command", R"({"command":"estop"})"))), 202);
  EXPECT_EQ(d.take_commands().size(), 1u);
  for (int fd : streams) ::close(fd);
  // Closed, they free their places (the server notices at its next write: within a second).
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  d.publish_state("{}");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int fd = connect_local(d.port());
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::send(fd, req.data(), req.size(), MSG_NOSIGNAL), ssize_t(req.size()));
  timeval tv{2, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  char buf[256];
  const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
  ::close(fd);
  ASSERT_GT(n, 0);
  EXPECT_EQ(status_of(std::string(buf, size_t(n))), 200);
}

TEST(Dashboard, ANonLoopbackBindRefusesACommandWithoutTheToken) {
  station::Dashboard d(station::ServeAddress{"0.0.0.0", 0}, "test run");
  ASSERT_EQ(d.token().size(), 32u);
  EXPECT_NE(d.url().find("#token=" + d.token()), std::string::npos);
  const std::string body = R"({"command":"estop"})";
  EXPECT_EQ(status_of(raw(d.port(), request("POST", "/api/command", body))), 403);
  EXPECT_EQ(status_of(raw(d.port(), request("POST", "/api/command", body, "X-Georover-Token: 0123\r\n"))), 403);
  EXPECT_TRUE(d.take_commands().empty());
  EXPECT_EQ(status_of(raw(d.port(), request("POST", "/api/command", body, "X-Georover-Token: " + d.token() + "\r\n"))), 202);
  EXPECT_EQ(d.take_commands().size(), 1u);
  EXPECT_EQ(d.counters().unauthorised, 2u);
  // Reading needs no token: the page, the state.
  EXPECT_EQ(status_of(raw(d.port(), request("GET", "/api/state"))), 200);
}

TEST(Dashboard, SurvivesMalformedAndOversizedRequests) {
  station::Dashboard d(station::ServeAddress{"127.0.0.1", 0}, "test run");
  d.publish_state(R"({"ok":true})");
  const std::string huge_body(1 << 20, 'x');
  const std::string huge_header = "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(200000, 'a') + "\r\n\r\n";
  struct Bad {
    const char* what;
    std::string bytes;
  } bad[] = {
      {"garbage", std::string("\x00\xff\x13garbage\r\n\r\n", 15)},
      {"no version", "GET /\r\n\r\n"},
      {"unknown method", "BREW /pot HTTP/1.1\r\nHost: x\r\n\r\n"},
      {"no such page", request("GET", "/../../etc/passwd")},
      {"oversized header", huge_header},
      {"oversized body", request("POST", "/api/command", huge_body)},
      {"body longer than said", "POST /api/command HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\n\r\n{\"command\":\"estop\"}"},
      {"lying content length", "POST /api/command HTTP/1.1\r\nHost: x\r\nContent-Length: 99999999999\r\n\r\n{}"},
      {"negative content length", "POST /api/command HTTP/1.1\r\nHost: x\r\nContent-Length: -5\r\n\r\n{}"},
      {"bad chunking", "POST /api/command HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n{}\r\n0\r\n\r\n"},
      {"binary JSON", request("POST", "/api/command", std::string("{\"command\":\"\xff\xfe\"}"))},
      {"deep JSON", request("POST", "/api/command", std::string(2000, '[') + std::string(2000, ']'))},
      {"GET with a body to a POST route", request("GET", "/api/command", "{}")},
      {"half a request", "POST /api/command HTTP/1.1\r\nHost: x\r\nContent-Len"},
  };
  for (const Bad& b : bad) {
    const std::string r = raw(d.port(), b.bytes);
    const int st = status_of(r);
    EXPECT_TRUE(st == -1 || st >= 400) << b.what << ": " << r.substr(0, 120);
    // The server still answers.
    const std::string ok = raw(d.port(), request("GET", "/api/state"));
    ASSERT_EQ(status_of(ok), 200) << "after " << b.what;
    EXPECT_NE(ok.find(R"({"ok":true})"), std::string::npos);
  }
  EXPECT_TRUE(d.take_commands().empty()) << "a bad request was taken as a command";
}

}  // namespace
