#include "mission/hazards.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using mission::HazardKind;
using mission::HazardSurvey;

nav::GridGeometry area() {
  nav::GridGeometry g;
  g.origin_x_m = -6;
  g.origin_y_m = -6;
  g.resolution_m = 0.2;
  g.width_cells = g.height_cells = 60;
  return g;
}

const mission::Hazard* find(const std::vector<mission::Hazard>& hs, HazardKind k) {
  for (const auto& h : hs)
    if (h.kind == k) return &h;
  return nullptr;
}

TEST(PoseHistory, InterpolatesAndClampsToItsEnds) {
  mission::PoseHistory h;
  double x, y;
  EXPECT_FALSE(h.at(0, x, y));
  h.add(0, 0, 0);
  h.add(10, 10, 0);
  h.add(5, 99, 99);  // older than the last: ignored
  ASSERT_TRUE(h.at(2.5, x, y));
  EXPECT_DOUBLE_EQ(x, 2.5);
  h.at(-1, x, y);
  EXPECT_DOUBLE_EQ(x, 0);
  h.at(20, x, y);
  EXPECT_DOUBLE_EQ(x, 10);
}

// A lawnmower drive over [−5, 5]² at 0.3 m/s, 10 Hz readings from the given fields; gas readings arrive with
// the compensator's delay (the value measured at t reaches the survey at t + delay).
template <class Gas, class Oxy, class Temp, class Dose>
HazardSurvey drive(Gas gas, Oxy oxy, Temp temp, Dose dose, uint64_t seed, double gas_delay_s = 3.0) {
  mission::HazardSurveyParams params;
  params.gas_delay_s = gas_delay_s;
  HazardSurvey s(area(), params);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  const double v = 0.3, dt = 0.1;  // gas readings arrive 3 s (30 steps) late
  double t = 0;
  std::vector<std::pair<double, double>> path;
  for (double y = -5; y <= 5.001; y += 1.0) {
    const bool east = int(std::lround(y + 5)) % 2 == 0;
    for (double k = 0; k <= 10.0 / (v * dt); ++k) {
      const double x = east ? -5 + k * v * dt : 5 - k * v * dt;
      path.emplace_back(x, y);
    }
  }
  for (std::size_t i = 0; i < path.size(); ++i, t += dt) {
    const auto [x, y] = path[i];
    s.add_pose(t, x, y);
    if (i >= 30) {
      const auto [gx, gy] = path[i - 30];  // measured delay ago
      s.add_gas(t, gas(gx, gy) + 20 * n(rng), NAN, NAN);
    }
    s.add_oxygen(t, oxy(x, y) + 0.05 * n(rng));
    s.add_temperature(t, temp(x, y) + 0.1 * n(rng));
    if (i % 10 == 9) {
      std::poisson_distribution<long> k(dose(x, y) * 2.05);  // 1 s at the default tube's 2.05 cps per µSv/h
      s.add_counts(t, 1.0, double(k(rng)));
    }
  }
  return s;
}

TEST(HazardSurvey, ReportsEverySourceWithinOneMetreAndNothingInCleanGround) {
  const double mx = 2.3, my = -1.4, ox = -3.1, oy = 2.6, hx = 1.2, hy = 3.3, rx = -2.2, ry = -2.9;
  auto gas = [&](double x, double y) { return 2.0 + 3000 * std::exp(-((x - mx) * (x - mx) + (y - my) * (y - my)) / 2.0); };
  auto oxy = [&](double x, double y) { return 20.9 - 2.5 * std::exp(-((x - ox) * (x - ox) + (y - oy) * (y - oy)) / 4.0); };
  auto temp = [&](double x, double y) { return 15 + 12 * std::exp(-((x - hx) * (x - hx) + (y - hy) * (y - hy)) / 1.0); };
  auto dose = [&](double x, double y) { return 0.1 + 10.0 / std::max(0.01, (x - rx) * (x - rx) + (y - ry) * (y - ry) + 0.01); };
  const HazardSurvey s = drive(gas, oxy, temp, dose, 1);
  const auto hs = s.report();
  struct Want {
    HazardKind k;
    double x, y;
  } wants[] = {{HazardKind::kMethane, mx, my}, {HazardKind::kOxygen, ox, oy}, {HazardKind::kTemperature, hx, hy},
               {HazardKind::kRadiation, rx, ry}};
  for (const Want& w : wants) {
    const mission::Hazard* h = find(hs, w.k);
    ASSERT_NE(h, nullptr) << mission::to_string(w.k);
    const double err = std::hypot(h->x_m - w.x, h->y_m - w.y);
    EXPECT_LT(err, 1.0) << mission::to_string(w.k);
    EXPECT_GT(h->uncertainty_m, 0.0) << mission::to_string(w.k);
    EXPECT_LT(h->uncertainty_m, 1.0) << mission::to_string(w.k);
  }
  EXPECT_EQ(find(hs, HazardKind::kCo), nullptr);

  const HazardSurvey clean = drive([](double, double) { return 2.0; }, [](double, double) { return 20.9; },
                                   [](double, double) { return 15.0; }, [](double, double) { return 0.1; }, 2);
  EXPECT_TRUE(clean.report().empty());
}

TEST(HazardSurvey, GasIsPlacedAtThePoseOfItsDelay) {
  // Readings arriving 3 s late: with the delay the peak is found at the source; placed at the arrival pose it
  // would be 0.9 m downstream along each row.
  const double mx = 0.7, my = 0.0;
  auto gas = [&](double x, double y) { return 2.0 + 3000 * std::exp(-((x - mx) * (x - mx) + (y - my) * (y - my)) / 0.5); };
  const HazardSurvey s = drive(gas, [](double, double) { return 20.9; }, [](double, double) { return 15.0; },
                               [](double, double) { return 0.1; }, 3);
  const auto hs = s.report();
  const mission::Hazard* h = find(hs, HazardKind::kMethane);
  ASSERT_NE(h, nullptr);
  EXPECT_LT(std::hypot(h->x_m - mx, h->y_m - my), 0.3) << h->x_m << ", " << h->y_m << " " << h->note;
  // The same readings placed where they arrived: the peak moves along the rows.
  const HazardSurvey late = drive(gas, [](double, double) { return 20.9; }, [](double, double) { return 15.0; },
                                  [](double, double) { return 0.1; }, 3, 0.0);
  const auto hl = late.report();
  const mission::Hazard* l = find(hl, HazardKind::kMethane);
  ASSERT_NE(l, nullptr);
  EXPECT_GT(std::hypot(l->x_m - mx, l->y_m - my), 0.4);
}

TEST(HazardSurvey, SeismicAndSlopeHazards) {
  HazardSurvey s(area());
  s.add_pose(0, 1, 2);
  s.add_pose(10, 3, 2);
  s.add_seismic(5, 0.4);
  s.add_tip_margin(2, 0.6);
  s.add_tip_margin(8, 0.3);
  const auto hs = s.report();
  const mission::Hazard* q = find(hs, HazardKind::kSeismic);
  ASSERT_NE(q, nullptr);
  EXPECT_DOUBLE_EQ(q->x_m, 2.0);
  EXPECT_TRUE(std::isinf(q->uncertainty_m));
  const mission::Hazard* sl = find(hs, HazardKind::kSlope);
  ASSERT_NE(sl, nullptr);
  EXPECT_NEAR(sl->x_m, 2.6, 1e-9);
  EXPECT_DOUBLE_EQ(sl->peak, 0.3);
}

}  // namespace

namespace {

// A methane layer whose sensor's R0 was measured in dirty air reads everything ~7× low (a 1000 ppm source
// peaks at ~150 ppm over a ~20 ppm background): the 200 ppm excess misses it, the ratio over the sensor's
// detection floor finds it; and rescale_gas (R0 corrected later) restores the excess criterion.
TEST(HazardSurvey, AMethaneLayerReadTooLowIsFoundByItsRatioAndRescaled) {
  auto run = [](double floor_ppm) {
    mission::HazardSurveyParams p;
    p.gas_delay_s = 0;
    p.methane_floor_ppm = floor_ppm;
    HazardSurvey s(area(), p);
    std::mt19937_64 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    double t = 0;
    for (double y = -5; y <= 5.001; y += 1.0)
      for (double x = -5; x <= 5.001; x += 0.03, t += 0.1) {
        s.add_pose(t, x, y);
        const double truth = 1000.0 * std::exp(-((x - 2) * (x - 2) + (y + 1) * (y + 1)) / 2.0) + 130.0;
        s.add_gas(t, std::max(0.0, truth / 6.7 + 2.0 * n(rng)), NAN, NAN);
      }
    return s;
  };
  EXPECT_EQ(find(run(0.0).report(), HazardKind::kMethane), nullptr);
  HazardSurvey s = run(16.3);  // the MQ-4 curve's floor
  const std::vector<mission::Hazard> hs = s.report();
  const mission::Hazard* h = find(hs, HazardKind::kMethane);
  ASSERT_NE(h, nullptr);
  EXPECT_LT(std::hypot(h->x_m - 2, h->y_m + 1), 0.5);
  HazardSurvey r = run(0.0);
  r.rescale_gas(HazardKind::kMethane, 6.7);
  const std::vector<mission::Hazard> hrs = r.report();
  const mission::Hazard* hr = find(hrs, HazardKind::kMethane);
  ASSERT_NE(hr, nullptr);
  EXPECT_NEAR(hr->peak, 1130.0, 150.0);
  EXPECT_THROW(r.rescale_gas(HazardKind::kOxygen, 2.0), std::invalid_argument);
}

}  // namespace

namespace {

// Tests that CO carried by a 2 cm/s draught along a drift (the steady planar plume, K₀ form, D 0.04 m²/s,
// readings on two lanes 0.5 and 1.1 m beside the source, 1 ppm noise) is reported at the source by the plume
// fit — its note says so — where the symmetric bump lies downwind; and that a round blob (the test above) keeps
// the bump (its peak is the blob's).
TEST(HazardSurvey, AGasInADraughtIsPlacedByThePlumeFit) {
  mission::HazardSurveyParams p;
  p.gas_delay_s = 0;
  HazardSurvey s(area(), p);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const double sx = 1.0, sy = -1.0, kappa = 0.02 / (2 * 0.04);  // U/(2D)
  double t = 0;
  for (const double y : {-0.5, 0.1})
    for (double x = -5; x <= 5.001; x += 0.03, t += 0.1) {
      s.add_pose(t, x, y);
      const double r = std::max(0.05, std::hypot(x - sx, y - sy));
      const double ppm = 40.0 * std::exp(kappa * (x - sx)) * std::cyl_bessel_k(0.0, kappa * r) + 0.5;
      s.add_gas(t, NAN, ppm + n(rng), NAN);
    }
  const std::vector<mission::Hazard> hs = s.report();
  const mission::Hazard* h = find(hs, HazardKind::kCo);
  ASSERT_NE(h, nullptr);
  EXPECT_LT(std::hypot(h->x_m - sx, h->y_m - sy), 0.3) << h->note;
  EXPECT_NE(h->note.find("plume fit"), std::string::npos) << h->note;
}

}  // namespace
