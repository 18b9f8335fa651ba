#pragma once
// Helpers shared by the HIL tests: the bridge's own test firmware (tests/hil/fw/testfw.c, built here with
// avr-gcc on first use) and the georover firmware .elf (built by CMake when firmware/ exists).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "hil/avr.h"
#include "hil/uart_link.h"
#include "sim/run/runner.h"

namespace hil_test {

/// Path of the test firmware, compiled from tests/hil/fw/testfw.c into a folder next to the test binary
/// when missing or older than its source ("" if avr-gcc failed; the reason is in *error).
inline std::string test_firmware(std::string* error = nullptr) {
  namespace fs = std::filesystem;
  static std::string cached, cached_error;
  static bool tried = false;
  if (tried) {
    if (error) *error = cached_error;
    return cached;
  }
  tried = true;
  const fs::path src = fs::path(GEOROVER_SOURCE_DIR) / "tests/hil/fw/testfw.c";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path dir = (ec ? fs::temp_directory_path() : exe.parent_path()) / "hil-testfw";
  const fs::path elf = dir / "testfw.elf";
  fs::create_directories(dir, ec);
  const bool fresh = fs::exists(elf, ec) && fs::last_write_time(elf, ec) >= fs::last_write_time(src, ec);
  if (!fresh) {
    // Build into a private file, then rename: parallel test processes never see half an elf.
    const fs::path tmp = dir / ("testfw." + std::to_string(::getpid()) + ".elf");
    const std::string cmd = "avr-gcc -mmcu=atmega328p -DF_CPU=16000000UL -Os -std=gnu11 -Wall -Wextra -o '" + tmp.string() +
                            "' '" + src.string() + "' 2>&1";
    std::string out;
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
      char buf[256];
      while (std::fgets(buf, sizeof buf, p)) out += buf;
      const int rc = ::pclose(p);
      if (rc != 0) {
        cached_error = "avr-gcc failed (" + std::to_string(rc) + "): " + out;
        if (error) *error = cached_error;
        return cached;
      }
    } else {
      cached_error = "cannot run avr-gcc";
      if (error) *error = cached_error;
      return cached;
    }
    fs::rename(tmp, elf, ec);
    if (ec) {
      cached_error = "cannot place " + elf.string() + ": " + ec.message();
      if (error) *error = cached_error;
      return cached;
    }
  }
  cached = elf.string();
  return cached;
}

/// Path of the georover firmware .elf if it exists ("" otherwise).
inline std::string georover_firmware() {
#ifdef GEOROVER_DEFAULT_FIRMWARE
  std::error_code ec;
  if (std::filesystem::exists(GEOROVER_DEFAULT_FIRMWARE, ec)) return GEOROVER_DEFAULT_FIRMWARE;
#endif
  return "";
}

/// The test firmware on a chip with a UART link, collecting what it sends.
struct TestRig {
  std::unique_ptr<hil::Avr> avr;
  std::unique_ptr<hil::UartLink> link;
  std::vector<uint8_t> rx;           // bytes from the firmware
  std::vector<uint64_t> rx_cycles;   // and the cycle of each

  explicit TestRig(const std::string& elf, const hil::AvrParams& params = hil::AvrParams{}) {
    avr = std::make_unique<hil::Avr>(elf, params);
    link = std::make_unique<hil::UartLink>(*avr);
    link->on_receive([this](uint8_t b, uint64_t c) {
      rx.push_back(b);
      rx_cycles.push_back(c);
    });
  }
  void send(const std::vector<uint8_t>& bytes) { link->send(bytes.data(), bytes.size()); }
  /// Runs for ms of simulated time.
  void run_ms(double ms) { ASSERT_TRUE(avr->run_until(avr->cycle() + avr->cycle_at(ms * 1e-3))) << avr->state_name(); }
  /// Runs until at least n bytes have arrived since `from` (or max_ms passed); true if they did.
  bool wait_rx(size_t from, size_t n, double max_ms = 200) {
    const uint64_t end = avr->cycle() + avr->cycle_at(max_ms * 1e-3);
    while (rx.size() < from + n && avr->cycle() < end) {
      if (!avr->run_until(avr->cycle() + 1600)) return false;
    }
    return rx.size() >= from + n;
  }
  /// Sends a command and returns the n-byte reply (empty on timeout).
  std::vector<uint8_t> transact(const std::vector<uint8_t>& cmd, size_t n, double max_ms = 200) {
    const size_t from = rx.size();
    send(cmd);
    if (!wait_rx(from, n, max_ms)) return {};
    return std::vector<uint8_t>(rx.begin() + static_cast<long>(from), rx.begin() + static_cast<long>(from + n));
  }
};

/// Records the pose of every log sample (t, x, y, yaw) and the events.
struct Track : sim::SimObserver {
  struct Pose {
    double t, x, y, yaw, vx;
  };
  std::vector<Pose> poses;
  std::vector<sim::EventRecord> events;
  void on_sample(const sim::SimSample& s) override {
    poses.push_back({s.values[0], s.values[1], s.values[2], s.values[4], s.values[7]});
  }
  void on_event(const sim::EventRecord& e) override { events.push_back(e); }
  /// The pose nearest to time t.
  Pose at(double t) const {
    Pose best = poses.front();
    for (const Pose& p : poses)
      if (std::abs(p.t - t) < std::abs(best.t - t)) best = p;
    return best;
  }
};

/// Least-squares circle through the (x, y) of poses with t0 ≤ t ≤ t1 (Kåsa's algebraic fit: minimises
/// Σ (x² + y² − 2ax − 2by − c)², solved by Cramer's rule). Returns {a, b, radius}.
inline std::array<double, 3> fit_circle(const std::vector<Track::Pose>& poses, double t0, double t1) {
  double s[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, r[3] = {0, 0, 0};
  for (const Track::Pose& p : poses) {
    if (p.t < t0 || p.t > t1) continue;
    const double row[3] = {2 * p.x, 2 * p.y, 1}, z = p.x * p.x + p.y * p.y;
    for (int i = 0; i < 3; ++i) {
      r[i] += row[i] * z;
      for (int j = 0; j < 3; ++j) s[i][j] += row[i] * row[j];
    }
  }
  auto det = [](const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  const double d = det(s);
  double sol[3];
  for (int k = 0; k < 3; ++k) {
    double m[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = j == k ? r[i] : s[i][j];
    sol[k] = det(m) / d;
  }
  return {sol[0], sol[1], std::sqrt(sol[2] + sol[0] * sol[0] + sol[1] * sol[1])};
}

inline uint16_t u16(const std::vector<uint8_t>& b, size_t i) { return static_cast<uint16_t>(b[i] | b[i + 1] << 8); }
inline uint32_t u32(const std::vector<uint8_t>& b, size_t i) { return u16(b, i) | static_cast<uint32_t>(u16(b, i + 2)) << 16; }

}  // namespace hil_test

/// Skips the test, loudly, when the georover firmware has not been built; else declares `fw` = its path.
#define HIL_REQUIRE_FIRMWARE(fw)                                                                                 \
  const std::string fw = hil_test::georover_firmware();                                                          \
  if (fw.empty()) {                                                                                              \
    std::fprintf(stderr, "\n*** HIL: the georover firmware .elf is missing (build the `firmware` target); "      \
                         "SKIPPING a test that CI must run ***\n\n");                                            \
    GTEST_SKIP() << "georover firmware .elf not built";                                                          \
  }

/// Declares `fw` = the test firmware's path, failing the test if it cannot be built.
#define HIL_REQUIRE_TEST_FIRMWARE(fw)                                                                            \
  std::string fw##_error;                                                                                        \
  const std::string fw = hil_test::test_firmware(&fw##_error);                                                   \
  ASSERT_FALSE(fw.empty()) << fw##_error;
