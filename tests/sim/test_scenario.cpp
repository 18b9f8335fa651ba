// Tests of sim/scenario and sim/scenario_schema: shipped scenarios load; every kind of malformed input
// is reported as file:line: key: message; defaults come from the registry.
#include "sim/scenario/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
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
  ASSERT_EQ(names.size(), 9u);
  for (const auto& n : names) EXPECT_NO_THROW(sim::load_scenario(n)) << n;
  // The navigation scenarios: a closed ring and a maze, both walled in.
  const sim::Scenario course = sim::load_scenario("closed_course");
  EXPECT_GE(course.obstacles->segment_count(), 20u);
  const sim::Scenario maze = sim::load_scenario("pillar_maze");
  EXPECT_GE(maze.obstacles->segment_count(), 8u);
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
  // The mission scenarios: each has hazards to find inside its mission area, and the sample points it names.
  for (const char* name : {"mine_mission", "gallery_loop", "hillside", "rubble_room"}) {
    const sim::Scenario ms = sim::load_scenario(name);
    EXPECT_GT(ms.mission.executive.time_budget_s, 0.0) << name;
    const auto& f = *ms.fields;
    EXPECT_GE(f.plumes().size() + f.radiation_sources().size() + f.hot_spots().size(), 2u) << name;
  }
  EXPECT_EQ(sim::load_scenario("mine_mission").mission.samples.size(), 1u);
  EXPECT_EQ(sim::load_scenario("hillside").mission.area.size(), 4u);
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
    toml << kMinimal << "[start]\nx_m = 1\ny_m = 0.5\n[terrain]\ntype = \"heightmap\"\nimage = \"hm.pgm\"\ncell_m = 1\nheight_max_m = 2\n";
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

namespace {

// Tests that a start pose whose footprint (not only its centre) overlaps an obstacle is rejected at the
// start key, naming the obstacle; every obstacle kind the loader supports is checked.
TEST(ScenarioStart, FootprintInsideAnObstacleIsRejected) {
  // Line 3 [start], 4 x_m, 5 y_m; obstacle[0] starts at line 6.
  const std::string start = std::string(kMinimal) + "[start]\nx_m = 1.0\ny_m = 0.0\n";
  // A pillar of radius 0.2 m at x = 1.3: the centre (1, 0) is 0.3 m away, outside the pillar, but the
  // chassis' front edge (x = 1 + 0.35/2 = 1.175) is inside it (1.3 − 0.2 = 1.1).
  const std::string circle = error_of(start + "[[obstacle]]\nkind = \"circle\"\nx_m = 1.3\nradius_m = 0.2\n");
  EXPECT_EQ(circle.rfind("test.toml:4: start.x_m: the robot's footprint", 0), 0u) << circle;
  EXPECT_NE(circle.find("obstacle[0] (circle, line 6)"), std::string::npos) << circle;
  // A block whose edge is 0.1 m left of the centre line: the chassis is 0.25 m wide, so it overlaps.
  const std::string block =
      error_of(start + "[[obstacle]]\nkind = \"polygon\"\npoints = [[0, 0.1], [2, 0.1], [2, 1], [0, 1]]\n");
  EXPECT_EQ(block.rfind("test.toml:4: start.x_m: the robot's footprint", 0), 0u) << block;
  EXPECT_NE(block.find("obstacle[0] (polygon, line 6)"), std::string::npos) << block;
  // A wall through the chassis, behind a harmless first obstacle: the message names the second.
  const std::string wall = error_of(start + "[[obstacle]]\nkind = \"circle\"\nx_m = 9\n"
                                            "[[obstacle]]\nkind = \"wall\"\npoints = [[0.9, -1], [0.9, 1]]\n");
  EXPECT_NE(wall.find("obstacle[1] (wall, line 9)"), std::string::npos) << wall;
  // The start key's line is given even when the [start] table does not name x_m (default 0, 0).
  const std::string dflt = error_of(std::string(kMinimal) + "[[obstacle]]\nkind = \"circle\"\nradius_m = 0.5\n");
  EXPECT_NE(dflt.find("start.x_m: the robot's footprint"), std::string::npos) << dflt;
  EXPECT_NE(dflt.find("obstacle[0] (circle, line 3)"), std::string::npos) << dflt;
  // The footprint uses the scenario's robot size and yaw: turned by 90°, a 0.35 m long chassis
  // reaches 0.175 m sideways and touches the block 0.15 m to its left...
  const std::string turned = std::string(kMinimal) + "[start]\nx_m = 1.0\nyaw_rad = 1.5707963\n";
  const std::string block_left = "[[obstacle]]\nkind = \"polygon\"\npoints = [[0, 0.15], [2, 0.15], [2, 1], [0, 1]]\n";
  EXPECT_NE(error_of(turned + block_left).find("obstacle[0]"), std::string::npos);
  // ...which it clears heading along x (half width 0.125 m), and clears as a 0.2 m long robot.
  EXPECT_EQ(error_of(std::string(kMinimal) + "[start]\nx_m = 1.0\n" + block_left), "");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[robot]\nlength_m = 0.2\naxle_base_m = 0.15\n[start]\nx_m = 1.0\nyaw_rad = 1.5707963\n" +
                     block_left),
            "");
}

// Tests that a start outside the terrain's extent is rejected at the start key, with the extent.
TEST(ScenarioStart, StartOutsideTheTerrainIsRejected) {
  // A 2 m × 1 m shapes grid from (0, 0): x 0 … 2 m, y 0 … 1 m (cell 0.1 m, 21 × 11 nodes).
  const std::string terrain =
      "[terrain]\ntype = \"shapes\"\ncell_m = 0.1\ncols = 21\nrows = 11\n[[terrain.shape]]\nkind = \"plane\"\n";
  const std::string far = error_of(std::string(kMinimal) + "[start]\nx_m = 5.0\ny_m = 0.5\n" + terrain);
  EXPECT_EQ(far.rfind("test.toml:4: start.x_m: ", 0), 0u) << far;
  EXPECT_NE(far.find("x 0 … 2 m, y 0 … 1 m"), std::string::npos) << far;
  // The centre is inside, but the chassis' side (y = 0.05 − 0.125) is not: the y key is named.
  const std::string edge = error_of(std::string(kMinimal) + "[start]\nx_m = 1.0\ny_m = 0.05\n" + terrain);
  EXPECT_EQ(edge.rfind("test.toml:5: start.y_m: ", 0), 0u) << edge;
  EXPECT_EQ(error_of(std::string(kMinimal) + "[start]\nx_m = 1.0\ny_m = 0.5\n" + terrain), "");
  // A plane has no edge.
  EXPECT_EQ(error_of(std::string(kMinimal) + "[start]\nx_m = 1e5\n"), "");
}

// Tests that the terrain grid's size limit is what the key table says (rows and cols each ≤ 5000, so
// rows × cols ≤ 25 M nodes): 5001 is out of range, not silently accepted up to the product limit.
TEST(ScenarioKeys, GridLimitIsTheTablesRange) {
  EXPECT_EQ(sim::find_key("terrain.rows")->max * sim::find_key("terrain.cols")->max, 25e6);
  const std::string e = error_of(std::string(kMinimal) + "[terrain]\ntype = \"shapes\"\nrows = 5001\ncols = 2\n"
                                                         "[[terrain.shape]]\nkind = \"plane\"\n");
  EXPECT_EQ(e, "test.toml:5: terrain.rows: 5001 is out of range [2, 5000]");
  // A caller may tighten the node limit (the fuzzer does); the message gives the limit.
  sim::LoadLimits small;
  small.max_grid_nodes = 1000;
  try {
    sim::load_scenario_text(std::string(kMinimal) + "[terrain]\ntype = \"shapes\"\nrows = 100\ncols = 100\n"
                            "[[terrain.shape]]\nkind = \"plane\"\n", "test.toml", "", small);
    FAIL();
  } catch (const sim::ScenarioError& x) {
    EXPECT_EQ(std::string(x.what()), "test.toml:5: terrain.rows: a grid of 100 × 100 nodes is more than the limit of 1000");
  }
}

// Tests that a load that may not read files rejects a path key without opening it.
TEST(ScenarioLimits, NoFileAccess) {
  sim::LoadLimits none;
  none.read_files = false;
  try {
    sim::load_scenario_text(std::string(kMinimal) + "[terrain]\ntype = \"heightmap\"\nimage = \"/dev/zero\"\n", "f.toml", "", none);
    FAIL();
  } catch (const sim::ScenarioError& x) {
    EXPECT_EQ(std::string(x.what()), "f.toml:5: terrain.image: this load may not read files");
  }
}

// Tests that a directory given as the scenario or as the heightmap says "is a directory".
TEST(Scenario, DirectoryIsNamedAsSuch) {
  const std::string dir = ::testing::TempDir() + "/scenario_dir.toml";
  std::filesystem::create_directories(dir);
  try {
    sim::load_scenario(dir);
    FAIL();
  } catch (const sim::ScenarioError& x) {
    EXPECT_EQ(std::string(x.what()), dir + ":?: is a directory, not a scenario file");
  }
  try {
    sim::load_scenario_file(dir);
    FAIL();
  } catch (const sim::ScenarioError& x) {
    EXPECT_EQ(std::string(x.what()), dir + ":?: is a directory, not a scenario file");
  }
  const std::string h = error_of(std::string(kMinimal) + "[terrain]\ntype = \"heightmap\"\nimage = \"" + dir + "\"\n");
  EXPECT_EQ(h, "test.toml:5: terrain.image: " + dir + ": is a directory, not an image file");
}

// The registry's key names: full paths ("robot.mass_kg"), their last parts ("mass_kg") and choice words.
std::set<std::string> registry_words() {
  std::set<std::string> words;
  for (const auto& k : sim::scenario_keys()) {
    std::string g = k.path;
    words.insert(g);
    const size_t dot = g.rfind('.');
    words.insert(dot == std::string::npos ? g : g.substr(dot + 1));
    std::stringstream ss(k.choices);
    for (std::string c; std::getline(ss, c, '|');) words.insert(c);
  }
  return words;
}

// Tests that every identifier-like word (snake_case, or a dotted key path) in a loader error names a
// key (or a choice) of the registry — none names a field of the C++ models the user cannot set. Each
// input below reaches a different error path of the loader and of the models behind it.
TEST(ScenarioKeys, ErrorMessagesNameOnlyRegistryKeys) {
  const std::string m = kMinimal;
  const std::vector<std::string> inputs = {
      m + "step_s = 0.01\nlog_rate_hz = 1000\n",
      m + "[robot]\ncog_offset_x_m = 3\n",
      m + "[robot]\ntrack_m = 2\n",
      m + "[robot]\naxle_base_m = 2\n",
      m + "[terrain]\ntype = \"heightmap\"\n",
      m + "[terrain]\ntype = \"shapes\"\n",
      m + "[[terrain.shape]]\nkind = \"plane\"\n",
      m + "[[terrain.patch]]\npolygon = [[0,0],[1,0],[1,1]]\n",
      m + "[terrain]\ntype = \"shapes\"\n[[terrain.shape]]\nkind = \"plane\"\n[[terrain.patch]]\npolygon = [[0,0],[1,0]]\n",
      m + "[[obstacle]]\nkind = \"polygon\"\npoints = [[0,0],[1,0],[2,0]]\n",
      m + "[[obstacle]]\nkind = \"wall\"\npoints = [[0,0]]\n",
      m + "[[gas_source]]\ngas = \"methane\"\nplanar = true\n",
      m + "[[gas_source]]\ngas = \"methane\"\nmodel = \"puff\"\nplanar = true\nmixing_height_m = 0\n",
      m + "[[fault]]\nsensor = \"range\"\nkind = \"spike\"\n",
      m + "[[fault]]\nsensor = \"range\"\nkind = \"drift\"\n",
      m + "[[fault]]\nsensor = \"imu_gyro\"\nkind = \"stuck\"\nstart_s = 5\nend_s = 2\n",
      m + "[[drive]]\nduration_s = 1\n",
      m + "[[drive]]\nduration_s = 1\nspeed_mps = 1\n",
      m + "[[drive]]\nduration_s = 1\njoystick_throttle = 1\n",
      m + "[[drive]]\nduration_s = 1\njoystick_throttle = 1\njoystick_steer = 0\nhold = true\n",
      m + "[[obstacle]]\nkind = \"circle\"\n",
      m + "[terrain]\ntype = \"shapes\"\ncols = 3\nrows = 3\n[[terrain.shape]]\nkind = \"plane\"\n",
  };
  const std::set<std::string> words = registry_words();
  const std::regex ident("[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]*\\])?(\\.[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]*\\])?)*");
  for (const std::string& in : inputs) {
    const std::string e = error_of(in);
    ASSERT_FALSE(e.empty()) << "no error for:\n" << in;
    // The part after "file:line: " (the file name has a dot and an underscore-free name).
    const std::string body = e.substr(e.find(": ") + 2);
    for (auto it = std::sregex_iterator(body.begin(), body.end(), ident); it != std::sregex_iterator(); ++it) {
      std::string w = it->str();
      const bool keyish = w.find('_') != std::string::npos || w.find('.') != std::string::npos;
      if (!keyish) continue;
      w = std::regex_replace(w, std::regex("\\[[0-9]*\\]"), "[]");
      EXPECT_TRUE(words.count(w)) << "'" << w << "' is no key of the registry, in: " << e;
    }
  }
}

// Tests that a planar plume in still air is rejected at a key the user can set, with a fix that uses
// registry keys only.
TEST(Scenario, StillAirPlanarPlumeNamesRealKeys) {
  const std::string e = error_of(std::string(kMinimal) + "[[gas_source]]\ngas = \"methane\"\nplanar = true\n");
  EXPECT_EQ(e, "test.toml:5: gas_source[0].planar: a planar plume in still air has no steady state: "
               "set wind_x_mps or wind_y_mps, or use model = \"puff\"");
}

}  // namespace

namespace {

TEST(ScenarioMission, ReadsTheAreaSamplesBudgetsAndThresholds) {
  const sim::Scenario s = sim::load_scenario_text(std::string(kMinimal) +
                                                      "[mission]\narea = [[-1, -1], [9, -1], [9, 5], [-1, 5]]\n"
                                                      "time_budget_s = 600\nmethane_warn_ppm = 5000\n"
                                                      "[[mission.sample]]\nname = \"pool\"\nx_m = 3\ny_m = 2\n"
                                                      "[[mission.sample]]\nname = \"face\"\nx_m = 7.5\ny_m = -0.5\n",
                                                  "m.toml");
  ASSERT_EQ(s.mission.area.size(), 4u);
  EXPECT_EQ(s.mission.area[1].first, 9.0);
  ASSERT_EQ(s.mission.samples.size(), 2u);
  EXPECT_EQ(s.mission.samples[1].name, "face");
  EXPECT_EQ(s.mission.samples[1].x_m, 7.5);
  EXPECT_EQ(s.mission.executive.time_budget_s, 600.0);
  EXPECT_EQ(s.mission.executive.thresholds.methane_warn_ppm, 5000.0);
  EXPECT_EQ(s.mission.executive.thresholds.methane_alarm_ppm, 15000.0);  // the default
  // Without [mission]: the executive's defaults, no area (what the walls enclose), no samples.
  const sim::Scenario d = sim::load_scenario_text(kMinimal, "d.toml");
  EXPECT_TRUE(d.mission.area.empty());
  EXPECT_EQ(d.mission.executive.time_budget_s, mission::ExecutiveParams{}.time_budget_s);
}

TEST(ScenarioMission, BadMissionKeysNameFileLineAndKey) {
  EXPECT_NE(error_of(std::string(kMinimal) + "[mission]\ntime_budget_s = nan\n").find("test.toml:4: mission.time_budget_s"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[mission]\narea = [[0, 0], [1, 1]]\n").find("mission.area: needs at least 3 points"),
            std::string::npos);
  // An alarm below its warning level.
  const std::string e = error_of(std::string(kMinimal) + "[mission]\nmethane_warn_ppm = 20000\n");
  EXPECT_NE(e.find("mission.methane_alarm_ppm"), std::string::npos) << e;
  EXPECT_NE(error_of(std::string(kMinimal) + "[[mission.sample]]\nx_m = 1\nyy_m = 2\n").find("unknown key"), std::string::npos);
}

}  // namespace
