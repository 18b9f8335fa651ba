// Tests of `georover odometry` (apps/georover/cmd_odometry.cpp) as a user runs it (the CLI binary): the
// closed-course comparison of issue 10 §1 over several seeds, and the refusal of bad options.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "tests/support/cli_run.h"

namespace {

namespace fs = std::filesystem;

#define REQUIRE_CLI() \
  if (!fs::exists(GEOROVER_CLI)) GTEST_SKIP() << "georover not built: " << GEOROVER_CLI

// The README's route round closed_course (start frame), clear of the pillars and the boulder.
const char* kRoute = "--waypoints '25.8,0.2 25.8,19.7 -1.8,19.7 -1.8,0.2 0,0'";

struct Lap {
  std::string status;
  double distance_m = 0;
  int collisions = -1;
  std::map<std::string, double> error_m;
};

Lap run_lap(uint64_t seed, const std::string& extra = "") {
  const georover_test::CliRunSplit r = georover_test::run_split("odometry closed_course " + std::string(kRoute) + " --json --seed " +
                                                                std::to_string(seed) + extra);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  Lap lap;
  if (r.exit_code != 0) return lap;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  lap.status = j["status"];
  lap.distance_m = j["distance_m"];
  lap.collisions = j["truth"]["collisions"];
  for (const auto& e : j["estimators"]) lap.error_m[e["name"]] = e["error_m"];
  std::printf("seed %llu: %.1f m; wheels %.3f, +slip %.3f, +gyro %.3f, +gyro+slip %.3f, +map %.3f m\n",
              static_cast<unsigned long long>(seed), lap.distance_m, lap.error_m["wheels"], lap.error_m["wheels+slip"],
              lap.error_m["wheels+gyro"], lap.error_m["wheels+gyro+slip"], lap.error_m["wheels+gyro+slip+map"]);
  return lap;
}

// Tests issue 10 §1's first goal on the shipped closed course (a lap of about 94 m, in process, bounded by
// the command's own time limit): on each of three seeds the lap is driven without a collision, and the final
// position error with the slip model is at least 3 times smaller than with ideal differential-drive
// odometry — the slip model alone (no gyro) and with the gyro.
TEST(Odometry, ClosedCourseSlipModelIsThreeTimesBetterThanIdealOdometry) {
  REQUIRE_CLI();
  for (uint64_t seed : {11u, 1u, 2u}) {
    Lap lap = run_lap(seed);
    EXPECT_EQ(lap.status, "done") << seed;
    EXPECT_EQ(lap.collisions, 0) << seed;
    EXPECT_GT(lap.distance_m, 90.0) << seed;
    EXPECT_GE(lap.error_m["wheels"], 3 * lap.error_m["wheels+slip"]) << seed;
    EXPECT_GE(lap.error_m["wheels"], 3 * lap.error_m["wheels+gyro+slip"]) << seed;
  }
}

// Tests issue 10 §1's second goal — with map correction ≤ 0.3 m after the lap — on closed_course seeds 11 and
// 1–5: measured 0.005–0.076 m (README "Odometry"; 0.033 / 0.092 m mean / max over 19 laps of seeds 1–20).
TEST(Odometry, ClosedCourseMapCorrectionWithin30cm) {
  REQUIRE_CLI();
  for (uint64_t seed : {11u, 1u, 2u, 3u, 4u, 5u}) {
    Lap lap = run_lap(seed);
    EXPECT_LE(lap.error_m["wheels+gyro+slip+map"], 0.3) << seed;
  }
}

// Tests that the map's correction does not lead the estimate off on a slower lap, where consecutive sweeps
// overlap (seeds 11, 1, 2 at 0.2 m/s): the lap is driven without a collision and the map-corrected error stays
// within 0.3 m (measured 0.09, 0.06, 0.16 m). With the driving sweeps' fixes applied as full pose fixes one
// changed the gyro bias through its correlation with the position and the estimate left the gallery (2.98,
// 3.57 and 0.82 m; seed 1 touched a wall and timed out); as position fixes 1.25 / 2.26 m mean / max on seeds
// 11, 1–5 (README "Odometry").
TEST(Odometry, ClosedCourseSlowLapStaysOnTheMap) {
  REQUIRE_CLI();
  for (uint64_t seed : {11u, 1u, 2u}) {
    Lap lap = run_lap(seed, " --speed 0.2");
    EXPECT_EQ(lap.status, "done") << seed;
    EXPECT_EQ(lap.collisions, 0) << seed;
    EXPECT_LE(lap.error_m["wheels+gyro+slip+map"], 0.3) << seed;
  }
}

// Tests the skid-turn slide model of the odometry EKF (docs/estimation.md) against the simulator: on a
// plane with a 10 % cross-fall a square route with a spin at every corner (two laps, about 24 m, 16 quarter
// or three-eighth turns) is driven; every skid turn slides the rover down the fall line, which the wheels do
// not see. The gyro + slip-model estimate ends within 1.0 m of the truth on ground of friction 0.55 and 0.8
// (without the slide model, measured: 2.13 m and 1.70 m).
TEST(Odometry, SkidTurnsOnACrossFallSlideDownhillAndTheEkfFollows) {
  REQUIRE_CLI();
  for (const char* mu : {"0.55", "0.8"}) {
    const fs::path file = fs::temp_directory_path() / (std::string("georover_crossfall_") + mu + ".toml");
    {
      std::FILE* f = std::fopen(file.c_str(), "w");
      ASSERT_NE(f, nullptr);
      std::fprintf(f,
                   "[scenario]\nname = \"crossfall\"\nduration_s = 20\nseed = 31\n[controller]\nsend_gains = true\n"
                   "[start]\nx_m = 0.8\ny_m = 0.6\n[terrain]\ntype = \"plane\"\ngrade_y = 0.10\nfriction_coeff = %s\n"
                   "rolling_resistance_coeff = 0.06\n",
                   mu);
      std::fclose(f);
    }
    const georover_test::CliRunSplit r = georover_test::run_split(
        "odometry " + file.string() +
        " --waypoints '1.5,0 1.5,1.5 0,1.5 0,0 1.5,1.5 1.5,0 0,1.5 0,0' --laps 2 --json --no-map");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["distance_m"].get<double>(), 20.0) << mu;
    double gyro_slip = -1;
    for (const auto& e : j["estimators"])
      if (e["name"] == "wheels+gyro+slip") gyro_slip = e["error_m"];
    std::printf("friction %s: %.1f m driven, wheels+gyro+slip %.3f m off\n", mu, j["distance_m"].get<double>(), gyro_slip);
    EXPECT_GE(gyro_slip, 0.0) << mu;
    EXPECT_LT(gyro_slip, 1.0) << mu;
    fs::remove(file);
  }
}

// Tests that bad routes and options are one line on stderr, nothing on stdout, exit 2, and nothing runs.
TEST(Odometry, BadOptionsExit2) {
  REQUIRE_CLI();
  for (const char* args :
       {"odometry closed_course", "odometry closed_course --waypoints ''", "odometry closed_course --waypoints 1",
        "odometry closed_course --waypoints 1,2,3", "odometry closed_course --waypoints a,b",
        "odometry closed_course --waypoints nan,0", "odometry closed_course --waypoints '1,0 2,inf'",
        "odometry closed_course --waypoints 1e5,0", "odometry closed_course --waypoints 1,0 --laps 0",
        "odometry closed_course --waypoints 1,0 --speed 0", "odometry closed_course --waypoints 1,0 --seed -1",
        "odometry closed_course --waypoints 1,0 --calibration /nonexistent/cal.toml",
        "odometry closed_course --waypoints 1,0 --controller speed_loop",
        "odometry closed_course --waypoints 1,0 --firmware x.elf", "odometry no_such_scenario --waypoints 1,0"}) {
    const georover_test::CliRunSplit r = georover_test::run_split(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
  EXPECT_EQ(georover_test::run_split("odometry closed_course --waypoints '1,0 2,nan'").err,
            "georover odometry: --waypoints: '2,nan': y must be a number in [-10000, 10000] m (got 'nan')\n");
}

}  // namespace
