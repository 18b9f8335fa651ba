// Tests of `georover flash` (apps/georover/cmd_flash.cpp) as a user runs it: the avrdude command line for an
// Uno's bootloader, the checks before it runs, and the real exec path — with --avrdude pointing at a script
// that records its arguments (no Uno on a CI machine; the bootloader's side is avrdude's, not ours).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

#define REQUIRE_CLI() \
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built: " << GEOROVER_CLI

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("georover_test_flash_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path fake_hex(const fs::path& d) {
  const fs::path h = d / "fw.hex";
  std::ofstream(h.string()) << ":00000001FF\n";
  return h;
}

TEST(Flash, DryRunPrintsTheUnoBootloadersAvrdudeLine) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("dry");
  const fs::path hex = fake_hex(d);
  const georover_test::CliRunSplit r = georover_test::run_split("flash --dry-run --hex " + hex.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "avrdude -p atmega328p -c arduino -P /dev/ttyACM0 -b 115200 -D -U flash:w:" + hex.string() + ":i\n");
  const georover_test::CliRunSplit o =
      georover_test::run_split("flash --dry-run --port /dev/ttyUSB1 --baud 57600 --hex " + hex.string());
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(o.out, "avrdude -p atmega328p -c arduino -P /dev/ttyUSB1 -b 57600 -D -U flash:w:" + hex.string() + ":i\n");
}

// Tests that the default .hex is the one this build made (the firmware target is part of every build).
TEST(Flash, DefaultHexIsTheBuiltFirmware) {
  REQUIRE_CLI();
  const georover_test::CliRunSplit r = georover_test::run_split("flash --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string prefix = "flash:w:";
  const size_t at = r.out.find(prefix);
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string path = r.out.substr(at + prefix.size(), r.out.rfind(":i") - at - prefix.size());
  EXPECT_TRUE(fs::exists(path)) << path;
  EXPECT_EQ(fs::path(path).filename(), "georover.hex");
}

TEST(Flash, MissingHexOrPortIsOneLineAndExit2) {
  REQUIRE_CLI();
  const georover_test::CliRunSplit h = georover_test::run_split("flash --dry-run --hex /nonexistent/fw.hex");
  EXPECT_EQ(h.exit_code, 2);
  EXPECT_EQ(h.err, "georover flash: --hex: /nonexistent/fw.hex: no such file (build it: make firmware)\n");
  const fs::path d = temp_dir("port");
  const georover_test::CliRunSplit p =
      georover_test::run_split("flash --port /dev/georover-no-such-port --hex " + fake_hex(d).string());
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_EQ(p.err, "georover flash: --port: /dev/georover-no-such-port: No such file or directory (is the Uno plugged in?)\n");
}

// Tests the exec path: the arguments reach the program exactly, its failure is reported as exit 1 with
// one line, and a missing program says how to install it.
TEST(Flash, RunsAvrdudeWithTheArgumentsAndReportsItsExit) {
  REQUIRE_CLI();
  const fs::path d = temp_dir("exec");
  const fs::path hex = fake_hex(d);
  const fs::path script = d / "fake-avrdude";
  const fs::path args = d / "args.txt";
  std::ofstream(script.string()) << "#!/bin/sh\nfor a in \"$@\"; do echo \"$a\"; done > " << args.string() << "\nexit ${FAKE_EXIT:-0}\n";
  fs::permissions(script, fs::perms::owner_all);
  const std::string base = "flash --port /dev/null --hex " + hex.string() + " --avrdude " + script.string();
  const georover_test::CliRunSplit ok = georover_test::run_split(base);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  std::ifstream in(args.string());
  std::stringstream got;
  got << in.rdbuf();
  EXPECT_EQ(got.str(), "-p\natmega328p\n-c\narduino\n-P\n/dev/null\n-b\n115200\n-D\n-U\nflash:w:" + hex.string() + ":i\n");
  const georover_test::CliRun fail = georover_test::run_through_shell("FAKE_EXIT=3 " + std::string(GEOROVER_CLI) + " " + base + " 2>&1");
  EXPECT_EQ(fail.exit_code, 1);
  EXPECT_EQ(fail.out, "georover flash: avrdude failed (exit 3): the Uno was not programmed\n");
  const georover_test::CliRunSplit none =
      georover_test::run_split("flash --port /dev/null --hex " + hex.string() + " --avrdude /nonexistent/avrdude");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("not found (install it: apt-get install avrdude"), std::string::npos) << none.err;
}

}  // namespace
