// Tests of sim/scenario and sim/scenario_schema: shipped scenarios load; every kind of malformed input
// is reported as file:line: key: message; defaults come from the registry.
#include "sim/scenario.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

namespace {

std::string error_of(const std::string& toml, const std::string& name = "test.toml") {
  try {
    sim::load_scenario_text(toml, name);
  } catch (const sim::ScenarioError& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal = "[scenario]\nname = \"t\"\n";

// Tests that every embedded scenario loads and has what its description promises.
TEST(Scenario, EmbeddedScenariosLoad) {
  const auto names = sim::embedded_scenario_names();
  ASSERT_EQ(names.size(), 3u);
  for (const auto& n : names) EXPECT_NO_THROW(sim::load_scenario(n)) << n;
  const sim::Scenario g = sim::load_scenario("mine_gallery");
  EXPECT_GE(g.obstacles->segment_count(), 10u);
  EXPECT_GT(g.fields->methane_ppm(Eigen::Vector3d(24, 0.5, 0.3), 0.0), 100.0);
  EXPECT_GT(g.fields->sample(Eigen::Vector3d(16, 2.5, 0.3), 0.0).dose_rate_usv_h, 5.0);
  ASSERT_TRUE(g.terrain);
  EXPECT_NEAR(g.terrain->surface_at(10, 0).friction_coeff, 0.35, 1e-12);  // the mud patch
  const sim::Scenario m = sim::load_scenario("mountain_slope.toml");
  ASSERT_TRUE(m.terrain);
  EXPECT_GT(m.terrain->max_slope_deg(), 30.0);  // slopes up to tip-over
  const sim::Scenario c = sim::load_scenario("flat_circle");
  ASSERT_EQ(c.drive.size(), 1u);
  EXPECT_EQ(c.drive[0].omega_left_radps, 10.0);
  EXPECT_EQ(c.drive[0].omega_right_radps, 12.0);
}

// Tests that defaults are the registry's (and thus Table 1's).
TEST(Scenario, DefaultsComeFromTheRegistry) {
  const sim::Scenario s = sim::load_scenario_text(kMinimal, "m.toml");
  EXPECT_FLOAT_EQ(s.vehicle.robot.mass_kg, 15.0f);
  EXPECT_FLOAT_EQ(s.vehicle.robot.track_m, 0.24f);
  EXPECT_DOUBLE_EQ(s.duration_s, std::stod(sim::find_key("scenario.duration_s")->fallback));
  EXPECT_DOUBLE_EQ(s.step_s, 0.001);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_TRUE(s.drive.empty());
  // The drivetrain preset fills values the file does not give; the file overrides one of them.
  const sim::Scenario p = sim::load_scenario_text(std::string(kMinimal) + "[drivetrain]\npreset = \"paper\"\ngear_ratio = 3\n", "p.toml");
  EXPECT_FLOAT_EQ(p.vehicle.drivetrain.motor.resistance_ohm, 2.0f);
  EXPECT_FLOAT_EQ(p.vehicle.drivetrain.motor.gear_ratio, 3.0f);
}

// Tests that a misspelled key names its line and suggests the right one.
TEST(Scenario, MisspelledKeyIsRejectedWithSuggestion) {
  const std::string e = error_of(std::string(kMinimal) + "duraton_s = 3\n");
  EXPECT_EQ(e, "test.toml:3: scenario.duraton_s: unknown key (did you mean 'duration_s'?)");
  EXPECT_NE(error_of(std::string(kMinimal) + "[robott]\nmass_kg = 3\n").find("test.toml:3: robott: unknown key"), std::string::npos);
}

// Tests wrong types, ranges and choices, each with file, line and key.
TEST(Scenario, TypeRangeAndChoiceErrors) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "duration_s = \"long\"\n"), "test.toml:3: scenario.duration_s: must be a number in s");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[robot]\nmass_kg = -2\n"),
            "test.toml:4: robot.mass_kg: -2 is out of range [0.1, 1000] kg");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[terrain]\ntype = \"lava\"\n"),
            "test.toml:4: terrain.type: \"lava\" is not one of plane,heightmap,shapes");
  EXPECT_EQ(error_of(std::string(kMinimal) + "seed = 1.5\n"), "test.toml:3: scenario.seed: must be a whole number");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[robot]\ncog_offset_y_m = nan\n"), "test.toml:4: robot.cog_offset_y_m: must be finite");
}

// Tests the TOML syntax error path and a missing required table.
TEST(Scenario, SyntaxErrorAndMissingTable) {
  EXPECT_NE(error_of("[scenario\nname = 1\n").find("test.toml:1: "), std::string::npos);
  EXPECT_EQ(error_of("[robot]\nmass_kg = 3\n"), "test.toml:1: scenario: required table [scenario] is missing");
  EXPECT_EQ(error_of("[scenario]\n"), "test.toml:1: scenario.name: required key is missing");
}

// Tests errors inside arrays of tables name the element.
TEST(Scenario, ArrayElementErrors) {
  const std::string base = std::string(kMinimal) + "[[obstacle]]\nkind = \"circle\"\nradius_m = 1\n";
  EXPECT_EQ(error_of(base + "[[obstacle]]\nkind = \"polygon\"\npoints = [[0, 0], [1, 0]]\n"),
            "test.toml:8: obstacle[1].points: a polygon needs at least 3 points");
  EXPECT_EQ(error_of(base + "[[obstacle]]\nkind = \"wall\"\npoints = [[0, 0], [1]]\n"),
            "test.toml:8: obstacle[1].points: point 1 must be [x, y] with two finite numbers (m)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[drive]]\nduration_s = 1\nomega_left_radps = 3\n"),
            "test.toml:3: drive[0].omega_right_radps: required with the other wheel speed");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[drive]]\nduration_s = 1\nhold = true\nspeed_mps = 1\nyaw_rate_radps = 0\n"),
            "test.toml:4: drive[0].duration_s: give exactly one of: omega_left_radps + omega_right_radps, speed_mps + yaw_rate_radps, hold = true");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[fault]]\nsensor = \"imu_gyro\"\nkind = \"stuck\"\nstart_s = 5\nend_s = 2\n"),
            "test.toml:7: fault[0].end_s: must not be before start_s");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[gas_source]]\ngas = \"radon\"\n"),
            "test.toml:4: gas_source[0].gas: \"radon\" is not one of methane,co,h2s");
}

// Tests that a model's own rejection is positioned at the offending table.
TEST(Scenario, ModelRejectionsArePositioned) {
  // CoG outside the chassis footprint: the vehicle's validate() rejects it.
  const std::string e = error_of(std::string(kMinimal) + "[robot]\ncog_offset_x_m = 3\n");
  EXPECT_EQ(e.rfind("test.toml:3: robot: ", 0), 0u) << e;
  // A heightmap that does not exist: the path is resolved next to the scenario file.
  const std::string h = error_of(std::string(kMinimal) + "[terrain]\ntype = \"heightmap\"\nimage = \"nope.pgm\"\n", "/tmp/dir/s.toml");
  EXPECT_EQ(h.rfind("/tmp/dir/s.toml:5: terrain.image: /tmp/dir/nope.pgm: ", 0), 0u) << h;
  // A friction patch on a plane terrain.
  EXPECT_NE(error_of(std::string(kMinimal) + "[[terrain.patch]]\npolygon = [[0,0],[1,0],[1,1]]\n").find("patches need"), std::string::npos);
}

// Tests that a heightmap scenario loads a PGM next to the file.
TEST(Scenario, HeightmapFromPgm) {
  const std::string dir = ::testing::TempDir();
  {
    std::ofstream pgm(dir + "/hm.pgm");
    pgm << "P2\n3 2\n255\n0 128 255\n0 128 255\n";
  }
  {
    std::ofstream toml(dir + "/hm.toml");
    toml << kMinimal << "[terrain]\ntype = \"heightmap\"\nimage = \"hm.pgm\"\ncell_m = 1\nheight_max_m = 2\n";
  }
  const sim::Scenario s = sim::load_scenario(dir + "/hm.toml");
  ASSERT_TRUE(s.terrain);
  EXPECT_NEAR(s.terrain->height_m(2.0, 0.0), 2.0, 1e-12);
  EXPECT_NEAR(s.terrain->height_m(1.0, 0.5), 2.0 * 128 / 255, 1e-12);
}

// Tests that an unknown scenario name lists the embedded ones.
TEST(Scenario, UnknownNameListsEmbedded) {
  try {
    sim::load_scenario("no_such_world");
    FAIL();
  } catch (const sim::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("flat_circle"), std::string::npos);
  }
}

// Tests that every key the registry declares has a unit or type, a default and a meaning, and paths
// are unique.
TEST(ScenarioKeys, RegistryIsComplete) {
  std::set<std::string> seen;
  for (const auto& k : sim::scenario_keys()) {
    EXPECT_TRUE(seen.insert(k.path).second) << "duplicate " << k.path;
    EXPECT_FALSE(k.doc.empty()) << k.path;
    if (k.kind == sim::KeyKind::kNumber) {
      EXPECT_FALSE(k.unit.empty()) << k.path;
    }
    if (k.kind == sim::KeyKind::kNumber && k.fallback != "" && k.fallback != "none" && k.fallback != "preset") {
      const double v = std::stod(k.fallback);
      EXPECT_GE(v, k.min) << k.path;
      EXPECT_LE(v, k.max) << k.path;
    }
  }
}

// Tests that the README's scenario-key table is exactly the registry's (regenerate with
// `georover scenario keys`).
TEST(ScenarioKeys, ReadmeTableMatchesRegistry) {
  std::ifstream f(std::string(GEOROVER_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(f.good());
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string readme = ss.str();
  const std::string table = sim::scenario_keys_markdown();
  EXPECT_NE(readme.find(table), std::string::npos)
      << "README.md's scenario key table differs from the registry; paste the output of `georover scenario keys`";
}

}  // namespace
