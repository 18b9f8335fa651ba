// Tests of crosscheck/: the generated MuJoCo model (it loads, its mass and CoG are the planar model's), the
// MuJoCo steady turn (centred and off-centre CoG), slide and tip-over angles against their closed forms and the
// quasi-static Coulomb solution, planar vs MuJoCo at one turn, and
// `georover crosscheck`'s options, exit codes and JSON. Small sizes: the whole file runs in a few seconds.
#include <mujoco/mujoco.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "crosscheck/crosscheck.h"
#include "crosscheck/mujoco_model.h"
#include "tests/support/cli_run.h"

namespace {

constexpr double kDeg = M_PI / 180.0;
// Table 1 robot: a = 0.10 m, b = 0.12 m; low-speed χ of an isotropic contact (docs §6).
constexpr double kChiIsotropic = 1.0 + (0.10 / 0.12) * (0.10 / 0.12);

crosscheck::MujocoSetup mujoco_setup(double mu = 0.8) {
  crosscheck::MujocoSetup s;
  s.options.friction_coeff = mu;
  return s;
}

// Tests that the generated MJCF loads and that the MuJoCo robot has the planar model's total mass and CoG
// (payload and CoG offset included), four wheels and four actuators.
TEST(Crosscheck, MjcfLoadsWithThePlanarMassAndCog) {
  sim::VehicleParams p;
  p.payload_mass_kg = 3.0;
  p.cog_offset_x_m = 0.02;
  p.cog_offset_y_m = -0.05;
  crosscheck::MujocoRobot robot(p, crosscheck::MujocoOptions{});
  const mjModel* m = robot.model();
  EXPECT_EQ(m->nu, 4);
  EXPECT_EQ(m->nbody, 6);  // world, chassis, four wheels
  double mass = 0.0;
  for (int i = 1; i < m->nbody; ++i) mass += m->body_mass[i];
  EXPECT_NEAR(mass, 18.0, 1e-9);
  const int chassis = mj_name2id(m, mjOBJ_BODY, "chassis");
  const double* com = robot.data()->subtree_com + 3 * chassis;  // after mj_forward in reset()
  EXPECT_NEAR(com[0], 0.02, 1e-9);
  EXPECT_NEAR(com[1], -0.05, 1e-9);
  EXPECT_NEAR(com[2], double(p.robot.cog_height_m), 1e-9);
  EXPECT_NE(robot.mjcf().find("cone=\"elliptic\""), std::string::npos);
}

// Tests that invalid options are refused with a message naming the field.
TEST(Crosscheck, RejectsInvalidOptions) {
  crosscheck::MujocoOptions o;
  o.timestep_s = std::nan("");
  EXPECT_NE(crosscheck::validate(o).find("timestep_s"), std::string::npos);
  EXPECT_THROW(crosscheck::MujocoRobot(sim::VehicleParams{}, o), std::invalid_argument);
  crosscheck::CrosscheckConfig c;
  c.bisection_steps = 0;
  EXPECT_NE(crosscheck::validate(c).find("bisection_steps"), std::string::npos);
}

// Tests that a low-speed MuJoCo turn has the ICR coefficient 1 + (a/b)² = 1.694 within 2 %, and the yaw rate of
// the kinematic formula with that χ within 2 %.
TEST(Crosscheck, MujocoLowSpeedTurnHasTheAnalyticChi) {
  const crosscheck::TurnResult t = crosscheck::mujoco_turn(mujoco_setup(), 2.5, 3.0, 10.0, 3.0);
  EXPECT_NEAR(t.chi, kChiIsotropic, 0.02 * kChiIsotropic);
  const double w = 0.075 * 0.5 / (0.24 * kChiIsotropic);
  EXPECT_NEAR(t.yaw_rate_radps, w, 0.02 * w);
}

// Tests that the held MuJoCo robot slides at the friction angle atan μ within 1° (μ = 0.8 and 0.5), and stays on
// a grade 2° below it.
TEST(Crosscheck, MujocoSlideGradeIsTheFrictionAngle) {
  for (double mu : {0.8, 0.5}) {
    const crosscheck::MujocoSetup s = mujoco_setup(mu);
    const double th = crosscheck::bisect_angle_rad(
        [&](double a) { return crosscheck::mujoco_stays(s, a, false, 0.01); }, 8);
    EXPECT_NEAR(th / kDeg, std::atan(mu) / kDeg, 1.0) << "mu " << mu;
    EXPECT_TRUE(crosscheck::mujoco_stays(s, std::atan(mu) - 2.0 * kDeg, false, 0.01));
    EXPECT_FALSE(crosscheck::mujoco_stays(s, std::atan(mu) + 2.0 * kDeg, false, 0.01));
  }
}

// Tests that the MuJoCo robot with its CoG 50 mm downhill tips on the cross slope atan((b + y_c)/h) within 1°.
TEST(Crosscheck, MujocoTipAngleMatchesTheStaticLimit) {
  crosscheck::MujocoSetup s = mujoco_setup();
  s.params.payload_mass_kg = 3.0;
  s.params.cog_offset_y_m = -0.05;
  const double th =
      crosscheck::bisect_angle_rad([&](double a) { return crosscheck::mujoco_stays(s, a, true, 0.01); }, 8);
  EXPECT_NEAR(th / kDeg, std::atan((0.12 - 0.05) / 0.12) / kDeg, 1.0);
}

// Tests that planar and MuJoCo radii agree within 2 % on the 10/12 rad/s turn with the same commands.
TEST(Crosscheck, PlanarAndMujocoRadiiAgreeAtOnePoint) {
  crosscheck::PlanarSetup ps;
  const crosscheck::TurnResult p = crosscheck::planar_turn(ps, 10.0, 12.0, 3.0, 4.0);
  const crosscheck::TurnResult q = crosscheck::mujoco_turn(mujoco_setup(), 10.0, 12.0, 3.0, 4.0);
  ASSERT_TRUE(std::isfinite(p.radius_m));
  EXPECT_NEAR(p.radius_m, q.radius_m, 0.02 * q.radius_m);
  EXPECT_GT(q.radius_m, 1.5 * 1.32);  // a skid-steer turn, far from the kinematic 1.32 m
}

// Tests that the quasi-static Coulomb turn gives the closed form for a centred CoG, and that sim::Vehicle at
// ε = 1 mm/s matches it at the same ε with the CoG 40 mm forward (an independent check of the planar integrator),
// while ε → 0 moves that radius by 7 %: the reason the cross-check runs the planar model at ε = 0.01 mm/s.
TEST(Crosscheck, QuasiStaticTurnChecksThePlanarModel) {
  sim::VehicleParams p;
  const crosscheck::QuasiStaticTurn centred = crosscheck::quasi_static_turn(p, 0.8, 2.5, 3.0, 1e-7);
  ASSERT_TRUE(centred.converged);
  EXPECT_NEAR(centred.radius_m, kChiIsotropic * 0.24 * 5.5 / (2.0 * 0.5), 1e-4);
  p.cog_offset_x_m = 0.04;
  const crosscheck::QuasiStaticTurn coarse = crosscheck::quasi_static_turn(p, 0.8, 2.5, 3.0, 1e-3);
  const crosscheck::QuasiStaticTurn fine = crosscheck::quasi_static_turn(p, 0.8, 2.5, 3.0, 1e-7);
  ASSERT_TRUE(coarse.converged && fine.converged);
  crosscheck::PlanarSetup ps;
  ps.params = p;
  ps.params.friction.regularisation_mps = 1e-3;
  const crosscheck::TurnResult t = crosscheck::planar_turn(ps, 2.5, 3.0, 10.0, 4.0);
  EXPECT_NEAR(t.radius_m, coarse.radius_m, 0.005 * coarse.radius_m);
  EXPECT_GT(coarse.radius_m, 1.05 * fine.radius_m);
}

// Tests that MuJoCo (with its noslip post-solver) turns with the CoG 40 mm forward at the radius of the quasi-static
// Coulomb solution within 2 %, far from the centred 2.24 m: its friction then scales with the wheel loads.
TEST(Crosscheck, MujocoCogOffsetTurnFollowsTheLoads) {
  crosscheck::MujocoSetup s = mujoco_setup();
  s.params.cog_offset_x_m = 0.04;
  const crosscheck::TurnResult t = crosscheck::mujoco_turn(s, 2.5, 3.0, 10.0, 3.0);
  const crosscheck::QuasiStaticTurn q = crosscheck::quasi_static_turn(s.params, 0.8, 2.5, 3.0, 1e-7);
  EXPECT_NEAR(t.radius_m, q.radius_m, 0.02 * q.radius_m);
  EXPECT_LT(t.radius_m, 1.8);
}

// Tests that bad options and scenarios exit with code 2 and one line naming the option, and run nothing.
TEST(Crosscheck, CliBadInputExitsTwo) {
  for (const char* args : {"crosscheck flat_circle --mujoco-dt nan", "crosscheck flat_circle --mujoco-dt 1",
                           "crosscheck flat_circle --planar-dt inf", "crosscheck flat_circle --epsilon -1",
                           "crosscheck flat_circle --settle 0"}) {
    const georover_test::CliRunSplit r = georover_test::run_split(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("--"), std::string::npos) << r.err;
  }
  const georover_test::CliRunSplit r = georover_test::run_split("crosscheck no_such_scenario_xyz --quick");
  EXPECT_EQ(r.exit_code, 2);
  // Anisotropic friction: a valid scenario the MuJoCo model cannot represent.
  const std::string path = ::testing::TempDir() + "crosscheck_anisotropic.toml";
  {
    std::ifstream in(std::string(GEOROVER_SOURCE_DIR) + "/scenarios/flat_circle.toml");
    std::ofstream out(path);
    out << in.rdbuf() << "\n[friction]\nlateral_ratio = 0.5\n";
  }
  const georover_test::CliRunSplit an = georover_test::run_split("crosscheck '" + path + "' --quick");
  EXPECT_EQ(an.exit_code, 2) << an.err;
  EXPECT_NE(an.err.find("lateral_ratio"), std::string::npos) << an.err;
  EXPECT_EQ(std::count(an.err.begin(), an.err.end(), '\n'), 1) << an.err;
}

// Tests that without MuJoCo's noslip post-solver its soft friction ignores the wheel loads at turn slips: the
// CoG-forward turn then stays near the centred 2.24 m (why the cross-check enables noslip).
TEST(Crosscheck, MujocoWithoutNoslipIgnoresTheLoads) {
  crosscheck::MujocoSetup s = mujoco_setup();
  s.options.noslip_iterations = 0;
  s.params.cog_offset_x_m = 0.04;
  const crosscheck::TurnResult t = crosscheck::mujoco_turn(s, 2.5, 3.0, 10.0, 3.0);
  EXPECT_GT(t.radius_m, 2.0);
}

// Tests that `georover crosscheck --quick --json --out FILE` prints every row with its fields, writes the markdown
// table, and that the rows with a goal pass at the CI size (low-speed turns, slide and tip angles).
TEST(Crosscheck, CliQuickJsonHasEveryRow) {
  const std::string md_path = ::testing::TempDir() + "crosscheck_quick.md";
  std::remove(md_path.c_str());
  const georover_test::CliRunSplit r =
      georover_test::run_split("crosscheck flat_circle --quick --json --out '" + md_path + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream md(md_path);
  std::stringstream table;
  table << md.rdbuf();
  EXPECT_NE(table.str().find("| experiment | unit | planar | MuJoCo |"), std::string::npos) << table.str();
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_GE(j["rows"].size(), 6u);
  bool saw_slide = false, saw_tip = false, saw_speed = false;
  for (const auto& row : j["rows"]) {
    for (const char* key : {"experiment", "planar", "mujoco", "unit", "diff", "goal", "pass"})
      EXPECT_TRUE(row.contains(key)) << key;
    const std::string name = row["experiment"];
    saw_slide |= name.find("slide") != std::string::npos;
    saw_tip |= name.find("tip-over") != std::string::npos;
    saw_speed |= name.find("steps per second") != std::string::npos;
    if (!row["goal"].is_null()) {
      EXPECT_TRUE(row["pass"].get<bool>()) << name;
    }
  }
  EXPECT_TRUE(saw_slide && saw_tip && saw_speed);
}

}  // namespace
