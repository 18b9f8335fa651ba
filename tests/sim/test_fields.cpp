// Tests of sim/fields: gas plumes against the closed-form solution and the PDE it solves, puff mass
// conservation, inverse-square dose, Geiger rates, oxygen displacement, temperature, sample sites and
// seismic arrival / attenuation — against hand calculations.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/world/fields.h"

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

// e^z·K₀(z) by the integral ∫₀^∞ exp(−z(cosh t − 1)) dt (trapezoid), independent of the library's K₀.
double scaled_k0_by_quadrature(double z) {
  const double h = 1e-4;
  double s = 0.5;  // t = 0 term (integrand 1) with weight 1/2
  for (int i = 1; i < 400000; ++i) {
    const double t = i * h;
    const double f = std::exp(-z * (std::cosh(t) - 1.0));
    s += f;
    if (f < 1e-18) break;
  }
  return s * h;
}

sim::GasPlume plume3d(double q, double d, Vector2d wind, double k = 0.0) {
  sim::GasPlume p;
  p.position_W_m = Vector3d(1.0, 2.0, 0.5);
  p.emission_m3_s = q;
  p.diffusivity_m2_s = d;
  p.wind_W_mps = wind;
  p.removal_rate_per_s = k;
  p.ground_reflection = false;
  return p;
}

// Tests that the 3D plume is Q/(4πDr) on the downwind axis and in still air, × exp(−U·r/D) upwind.
TEST(Fields, PlumeOnAxisMatchesFormula) {
  // Q = 1e-4 m³/s, D = 0.05 m²/s, r = 2 m: 1e-4/(4π·0.05·2) = 7.957747e-5 → 79.57747 ppm.
  const sim::GasPlume still = plume3d(1e-4, 0.05, Vector2d::Zero());
  EXPECT_NEAR(1e6 * sim::plume_fraction(still, Vector3d(3.0, 2.0, 0.5)), 79.577472, 1e-5);
  EXPECT_NEAR(1e6 * sim::plume_fraction(still, Vector3d(1.0, 2.0, 2.5)), 79.577472, 1e-5);  // isotropic
  const sim::GasPlume windy = plume3d(1e-4, 0.05, Vector2d(0.0, 0.2));
  EXPECT_NEAR(1e6 * sim::plume_fraction(windy, Vector3d(1.0, 4.0, 0.5)), 79.577472, 1e-5);  // downwind axis
  const double upwind = sim::plume_fraction(windy, Vector3d(1.0, 0.0, 0.5));
  EXPECT_NEAR(upwind / 7.9577472e-5, std::exp(-0.2 * 2.0 / 0.05), 1e-9);
  // Crosswind at r = 2: exp(−U r/(2D)).
  EXPECT_NEAR(sim::plume_fraction(windy, Vector3d(3.0, 2.0, 0.5)) / 7.9577472e-5, std::exp(-0.2 * 2.0 / 0.1), 1e-9);
  // Inside min_distance_m the value is held at min_distance_m.
  EXPECT_NEAR(sim::plume_fraction(still, Vector3d(1.01, 2.0, 0.5)), 1e-4 / (4 * kPi * 0.05 * 0.05), 1e-12);
  EXPECT_NEAR(sim::plume_fraction(still, still.position_W_m), 1e-4 / (4 * kPi * 0.05 * 0.05), 1e-12);
}

// Tests that the image source makes a floor-level source exactly twice as strong.
TEST(Fields, PlumeGroundReflectionDoublesFloorSource) {
  sim::GasPlume p = plume3d(1e-4, 0.05, Vector2d(0.3, 0.0));
  p.position_W_m.z() = 0.0;
  const Vector3d at(2.5, 2.7, 0.3);
  const double open = sim::plume_fraction(p, at);
  p.ground_reflection = true;
  EXPECT_NEAR(sim::plume_fraction(p, at), 2.0 * open, 1e-15);
}

// Tests that the 3D and planar plumes satisfy U·∇c = D∇²c − k·c away from the source (finite differences).
TEST(Fields, PlumeSolvesAdvectionDiffusion) {
  for (bool planar : {false, true}) {
    sim::GasPlume p = plume3d(2e-4, 0.05, Vector2d(0.3, 0.1), 0.02);
    p.planar = planar;
    p.mixing_height_m = 2.5;
    const double D = p.diffusivity_m2_s, k = p.removal_rate_per_s;
    const double h = 1e-3;
    for (const Vector3d& at : {Vector3d(2.3, 2.4, 0.9), Vector3d(0.2, 1.1, 0.4), Vector3d(2.0, 3.5, 1.5)}) {
      auto c = [&](const Vector3d& q) { return sim::plume_fraction(p, q); };
      const int dims = planar ? 2 : 3;
      double adv = 0.0, lap = 0.0;
      for (int a = 0; a < dims; ++a) {
        Vector3d e = Vector3d::Zero();
        e[a] = h;
        const double cp = c(at + e), cm = c(at - e), c0 = c(at);
        const double u = a < 2 ? p.wind_W_mps[a] : 0.0;
        adv += u * (cp - cm) / (2 * h);
        lap += (cp - 2 * c0 + cm) / (h * h);
      }
      const double residual = adv - D * lap + k * c(at);
      EXPECT_LT(std::abs(residual), 1e-3 * (std::abs(adv) + std::abs(D * lap)))
          << "planar " << planar << " at " << at.transpose();
    }
  }
}

// Tests that the planar plume matches (Q/H)/(2πD)·e^z·K₀(z) downwind, K₀ by independent quadrature.
TEST(Fields, PlanarPlumeMatchesBesselSolution) {
  for (double r : {0.4, 12.0}) {
    sim::GasPlume p = plume3d(1e-3, 0.05, Vector2d(0.5, 0.0));
    p.planar = true;
    p.mixing_height_m = 2.0;
    const double z = 0.5 * r / (2 * 0.05);  // 2 and 60
    const double expected = (1e-3 / 2.0) / (2 * kPi * 0.05) * scaled_k0_by_quadrature(z);
    const double got = sim::plume_fraction(p, p.position_W_m + Vector3d(r, 0.0, 7.0));  // z ignored
    EXPECT_NEAR(got / expected, 1.0, 1e-6) << "r = " << r;
  }
  // Far downwind nothing overflows.
  sim::GasPlume p = plume3d(1e-3, 0.01, Vector2d(2.0, 0.0));
  p.planar = true;
  EXPECT_TRUE(std::isfinite(sim::plume_fraction(p, p.position_W_m + Vector3d(500.0, 0.0, 0.0))));
  EXPECT_GE(sim::plume_fraction(p, p.position_W_m + Vector3d(-500.0, 3.0, 0.0)), 0.0);
}

// Riemann sum of a puff's concentration over a box (m³ of gas).
double integrate_puff(const sim::GasPuff& puff, double t, Vector3d lo, Vector3d hi, double h, bool half_weight_floor) {
  double sum = 0.0;
  const int nx = static_cast<int>(std::lround((hi.x() - lo.x()) / h));
  const int ny = static_cast<int>(std::lround((hi.y() - lo.y()) / h));
  const int nz = static_cast<int>(std::lround((hi.z() - lo.z()) / h));
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j)
      for (int l = 0; l <= nz; ++l) {
        const double w = (half_weight_floor && l == 0) ? 0.5 : 1.0;
        sum += w * sim::puff_fraction(puff, Vector3d(lo.x() + i * h, lo.y() + j * h, lo.z() + l * h), t);
      }
  return sum * h * h * h;
}

// Tests that a puff's numeric integral equals the released volume (open, floor, planar; e^(−kt) removal).
TEST(Fields, PuffConservesReleasedVolume) {
  sim::GasPuff puff;
  puff.position_W_m = Vector3d(0, 0, 0);
  puff.released_m3 = 0.02;
  puff.t0_s = 5.0;
  puff.diffusivity_m2_s = 0.05;  // σ = sqrt(2·0.05·10) = 1 m at t = 15 s
  puff.wind_W_mps = Vector2d(0.2, 0.1);
  puff.ground_reflection = false;
  const double t = 15.0;
  EXPECT_NEAR(integrate_puff(puff, t, Vector3d(-6, -6, -7), Vector3d(10, 8, 7), 0.25, false), 0.02, 1e-8);
  // Peak: at the drifted centre (2, 1, 0), M/(2πσ²)^{3/2}.
  EXPECT_NEAR(sim::puff_fraction(puff, Vector3d(2, 1, 0), t), 0.02 / std::pow(2 * kPi, 1.5), 1e-15);
  // Floor: source at z = 0.5, integrate over z ≥ 0 only.
  puff.position_W_m.z() = 0.5;
  puff.ground_reflection = true;
  EXPECT_NEAR(integrate_puff(puff, t, Vector3d(-6, -6, 0), Vector3d(10, 8, 8), 0.25, true), 0.02, 1e-8);
  // Removal.
  puff.removal_rate_per_s = 0.03;
  EXPECT_NEAR(integrate_puff(puff, t, Vector3d(-6, -6, 0), Vector3d(10, 8, 8), 0.25, true), 0.02 * std::exp(-0.3),
              1e-8);
  // Planar layer of H = 2.5 m: ∫∫c dx dy · H = M.
  puff.removal_rate_per_s = 0.0;
  puff.planar = true;
  puff.mixing_height_m = 2.5;
  double s2 = 0.0;
  const double h = 0.25;
  for (double x = -6; x <= 10; x += h)
    for (double y = -6; y <= 8; y += h) s2 += sim::puff_fraction(puff, Vector3d(x, y, 3.0), t);
  EXPECT_NEAR(s2 * h * h * 2.5, 0.02, 1e-8);
  // Nothing before the release.
  EXPECT_EQ(sim::puff_fraction(puff, puff.position_W_m, 4.9), 0.0);
  EXPECT_EQ(sim::puff_fraction(puff, puff.position_W_m, 5.0), 0.0);
}

// Tests that dose rates follow inverse-square ratios, the minimum distance, attenuation and background.
TEST(Fields, DoseRateInverseSquare) {
  sim::RadiationSource s;
  s.position_W_m = Vector3d(1, 1, 0);
  s.dose_rate_at_1m_usv_h = 40.0;
  const double d1 = sim::point_dose_rate_usv_h(s, Vector3d(2, 1, 0));
  const double d2 = sim::point_dose_rate_usv_h(s, Vector3d(1, 3, 0));
  const double d4 = sim::point_dose_rate_usv_h(s, Vector3d(1, 1, 4));
  EXPECT_DOUBLE_EQ(d1, 40.0);
  EXPECT_DOUBLE_EQ(d2 / d1, 0.25);
  EXPECT_DOUBLE_EQ(d4 / d2, 0.25);
  EXPECT_DOUBLE_EQ(sim::point_dose_rate_usv_h(s, Vector3d(1.05, 1, 0)), 40.0 / 0.01);  // held at r_min = 0.1
  s.attenuation_per_m = 0.2;
  EXPECT_NEAR(sim::point_dose_rate_usv_h(s, Vector3d(4, 1, 0)), 40.0 / 9.0 * std::exp(-0.6), 1e-12);
  sim::FieldsParams fp;
  fp.dose_background_usv_h = 0.15;
  sim::Fields f(fp);
  f.add_radiation(s);
  EXPECT_NEAR(f.dose_rate_usv_h(Vector3d(4, 1, 0)), 0.15 + 40.0 / 9.0 * std::exp(-0.6), 1e-12);
}

// Tests that the expected Geiger rate is sensitivity × dose, with the dead-time correction n/(1 + nτ).
TEST(Fields, GeigerExpectedRate) {
  EXPECT_DOUBLE_EQ(sim::geiger_expected_cps(2.0, 3.0), 6.0);
  // Dead time 100 µs at n = 1000 cps: 1000/(1 + 0.1) = 909.09…
  EXPECT_NEAR(sim::geiger_expected_cps(100.0, 10.0, 1e-4), 1000.0 / 1.1, 1e-9);
  EXPECT_EQ(sim::geiger_expected_cps(-1.0, 3.0), 0.0);
  sim::FieldsParams fp;
  fp.dose_background_usv_h = 0.1;
  const sim::Fields f(fp);
  EXPECT_NEAR(f.geiger_expected_cps_at(Vector3d(0, 0, 0), 2.9), 0.29, 1e-15);
}

// Tests that emitted methane displaces oxygen, O₂ = 20.9·(1 − x), and that a depletion spot subtracts.
TEST(Fields, OxygenDropsWhereMethaneDisplacesIt) {
  sim::Fields f;
  EXPECT_DOUBLE_EQ(f.oxygen_vol_pct(Vector3d(0, 0, 0), 0.0), 20.9);
  sim::GasPlume p = plume3d(1e-3, 0.01, Vector2d::Zero());
  f.add_plume(p);
  // c = Q/(4πDr) = 5 % at r = 1e-3/(4π·0.01·0.05).
  const double r = 1e-3 / (4 * kPi * 0.01 * 0.05);
  const Vector3d at = p.position_W_m + Vector3d(r, 0, 0);
  const sim::FieldSample s = f.sample(at, 0.0);
  EXPECT_NEAR(s.methane_ppm, 1.9 + 50000.0, 1e-6);
  EXPECT_NEAR(s.oxygen_vol_pct, 20.9 * 0.95, 1e-9);
  EXPECT_NEAR(f.oxygen_vol_pct(at, 0.0), 20.9 * 0.95, 1e-9);
  sim::OxygenDepletion d;
  d.position_W_m = Vector3d(10, 0, 0);
  d.drop_vol_pct = 4.0;
  d.sigma_m = 2.0;
  f.add_oxygen_depletion(d);
  EXPECT_NEAR(f.oxygen_vol_pct(Vector3d(12, 0, 0), 0.0),
              20.9 * (1 - sim::plume_fraction(p, Vector3d(12, 0, 0))) - 4.0 * std::exp(-0.5), 1e-9);
  d.drop_vol_pct = 50.0;
  f.add_oxygen_depletion(d);
  EXPECT_EQ(f.oxygen_vol_pct(Vector3d(10, 0, 0), 0.0), 0.0);  // never negative
}

// Tests that each gas is reported separately and sample() agrees with the per-quantity functions.
TEST(Fields, GasesAreSeparateAndSampleAgrees) {
  sim::FieldsParams fp;
  fp.co_background_ppm = 0.5;
  sim::Fields f(fp);
  sim::GasPlume co = plume3d(1e-5, 0.05, Vector2d(0.1, 0));
  co.gas = sim::Gas::kCarbonMonoxide;
  f.add_plume(co);
  sim::GasPuff h2s;
  h2s.gas = sim::Gas::kHydrogenSulfide;
  h2s.position_W_m = Vector3d(3, 3, 0);
  f.add_puff(h2s);
  const Vector3d at(2.0, 2.5, 0.3);
  const double t = 20.0;
  const sim::FieldSample s = f.sample(at, t);
  EXPECT_DOUBLE_EQ(s.methane_ppm, 1.9);
  EXPECT_NEAR(s.co_ppm, 0.5 + 1e6 * sim::plume_fraction(co, at), 1e-12);
  EXPECT_NEAR(s.h2s_ppm, 1e6 * sim::puff_fraction(h2s, at, t), 1e-12);
  EXPECT_GT(s.h2s_ppm, 0.0);
  EXPECT_DOUBLE_EQ(s.co_ppm, f.co_ppm(at, t));
  EXPECT_DOUBLE_EQ(s.h2s_ppm, f.h2s_ppm(at, t));
  EXPECT_DOUBLE_EQ(s.methane_ppm, f.methane_ppm(at, t));
  EXPECT_DOUBLE_EQ(s.temperature_c, f.temperature_c(at));
  EXPECT_DOUBLE_EQ(s.dose_rate_usv_h, f.dose_rate_usv_h(at));
  EXPECT_STREQ(sim::gas_name(sim::Gas::kHydrogenSulfide), "H2S");
}

// Tests that temperature is ambient plus the geothermal gradient with depth plus Gaussian hot spots.
TEST(Fields, TemperatureField) {
  sim::FieldsParams fp;
  fp.ambient_temperature_c = 18.0;
  fp.geothermal_gradient_c_per_m = 0.03;
  fp.geothermal_reference_z_m = 0.0;
  sim::Fields f(fp);
  EXPECT_DOUBLE_EQ(f.temperature_c(Vector3d(5, 5, 0)), 18.0);
  EXPECT_NEAR(f.temperature_c(Vector3d(5, 5, -100)), 21.0, 1e-12);  // 100 m deeper: +3 °C
  sim::HotSpot h;
  h.position_W_m = Vector3d(1, 0, 0);
  h.excess_c = 30.0;
  h.sigma_m = 0.5;
  f.add_hot_spot(h);
  EXPECT_NEAR(f.temperature_c(Vector3d(1, 0, 0)), 48.0, 1e-12);
  EXPECT_NEAR(f.temperature_c(Vector3d(1, 0.5, 0)), 18.0 + 30.0 * std::exp(-0.5), 1e-12);
}

// Tests that the site query finds the nearest site whose edge is within reach, or none.
TEST(Fields, SampleSiteWithinReach) {
  sim::Fields f;
  sim::SampleSite a;
  a.name = "puddle";
  a.kind = sim::SiteKind::kWater;
  a.position_W_m = Vector2d(5, 5);
  a.radius_m = 0.5;
  a.ph = 4.5;
  f.add_sample_site(a);
  sim::SampleSite b = a;
  b.name = "clay";
  b.kind = sim::SiteKind::kSoil;
  b.position_W_m = Vector2d(5.6, 5);
  f.add_sample_site(b);
  ASSERT_NE(f.site_within_reach(5.2, 5.0), nullptr);
  EXPECT_EQ(f.site_within_reach(5.2, 5.0)->name, "puddle");
  EXPECT_EQ(f.site_within_reach(5.4, 5.0)->name, "clay");  // both reach; clay's centre is nearer
  EXPECT_DOUBLE_EQ(f.site_within_reach(5.2, 5.0)->ph, 4.5);
  EXPECT_EQ(f.site_within_reach(7.2, 5.0, 0.5), nullptr);  // 1.6 from clay > 0.5 + 0.5
  EXPECT_NE(f.site_within_reach(7.2, 5.0, 1.2), nullptr);
  sim::SampleSite bad = a;
  bad.ph = 15;
  EXPECT_THROW(f.add_sample_site(bad), std::invalid_argument);
}

// Tests that a seismic event arrives at t₀ + R/v with the hand PGA, falling with R and rising with M.
TEST(Fields, SeismicArrivalAndAttenuation) {
  const sim::SeismicLaw law;  // log10(PGA) = 0.5 + 0.5 M − log10(R)
  sim::SeismicEvent e;
  e.t0_s = 3.0;
  e.hypocentre_W_m = Vector3d(0, 0, -300);
  e.magnitude = 2.0;
  e.wave_speed_mps = 2500.0;
  e.frequency_hz = 8.0;
  e.decay_time_s = 0.5;
  const Vector3d robot(400, 0, 0);  // R = 500 m
  EXPECT_NEAR(sim::seismic_arrival_s(e, robot), 3.2, 1e-12);
  const double pga = std::pow(10.0, 0.5 + 1.0 - std::log10(500.0));  // 0.06325 m/s²
  EXPECT_NEAR(sim::seismic_pga_mps2(law, 2.0, 500.0), pga, 1e-15);
  EXPECT_NEAR(pga, 0.0632456, 1e-6);
  EXPECT_EQ(sim::seismic_accel_mps2(e, law, robot, 3.1999).norm(), 0.0);
  EXPECT_NEAR(sim::seismic_envelope_mps2(e, law, robot, 3.2), pga, 1e-15);
  EXPECT_NEAR(sim::seismic_envelope_mps2(e, law, robot, 3.7), pga / std::exp(1.0), 1e-15);
  // A quarter period after arrival the sine peaks: |a| = PGA·e^(−(1/32)/0.5), along the ray (0.8, 0, 0.6).
  const Vector3d a = sim::seismic_accel_mps2(e, law, robot, 3.2 + 1.0 / 32.0);
  EXPECT_NEAR(a.norm(), pga * std::exp(-1.0 / 16.0), 1e-12);
  EXPECT_NEAR((a.normalized() - Vector3d(0.8, 0, 0.6)).norm(), 0.0, 1e-12);
  // Monotonic.
  double prev = std::numeric_limits<double>::infinity();
  for (double r : {10.0, 20.0, 50.0, 100.0, 1000.0, 5000.0}) {
    const double v = sim::seismic_pga_mps2(law, 2.0, r);
    EXPECT_LT(v, prev) << r;
    prev = v;
  }
  prev = 0.0;
  for (double m : {-1.0, 0.0, 1.0, 2.5, 4.0}) {
    const double v = sim::seismic_pga_mps2(law, m, 200.0);
    EXPECT_GT(v, prev) << m;
    prev = v;
  }
  // Inside R_min the PGA saturates.
  EXPECT_DOUBLE_EQ(sim::seismic_pga_mps2(law, 1.0, 1.0), sim::seismic_pga_mps2(law, 1.0, 10.0));
  EXPECT_NEAR(sim::seismic_pga_mps2(law, 1.0, 10.0), 1.0, 1e-15);
  // Through Fields.
  sim::Fields f;
  f.add_seismic_event(e);
  EXPECT_NEAR((f.ground_accel_mps2(robot, 3.2 + 1.0 / 32.0) - a).norm(), 0.0, 1e-15);
}

// Tests that machinery vibration is vertical, scales as r^(−1/2) and exists only while running.
TEST(Fields, MachineryVibration) {
  sim::VibrationSource v;
  v.position_W_m = Vector3d(0, 0, 0);
  v.accel_at_1m_mps2 = 0.8;
  v.frequency_hz = 25.0;
  v.start_s = 1.0;
  v.stop_s = 2.0;
  const double t_peak = 1.0 + 0.01;  // sin(2π·25·1.01) = sin(50.5π) = 1
  EXPECT_NEAR(sim::vibration_accel_mps2(v, Vector3d(4, 0, 0), t_peak).z(), 0.4, 1e-9);
  EXPECT_NEAR(sim::vibration_accel_mps2(v, Vector3d(1, 0, 0), t_peak).z(), 0.8, 1e-9);
  EXPECT_EQ(sim::vibration_accel_mps2(v, Vector3d(1, 0, 0), t_peak).head<2>().norm(), 0.0);
  EXPECT_EQ(sim::vibration_accel_mps2(v, Vector3d(1, 0, 0), 2.5).norm(), 0.0);
}

// Tests that invalid sources are rejected naming the field, incl. a planar plume with no steady state.
TEST(Fields, InvalidSourcesAreRejected) {
  sim::Fields f;
  sim::GasPlume p;
  p.planar = true;  // still air, no removal
  try {
    f.add_plume(p);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no steady state"), std::string::npos);
  }
  p.planar = false;
  p.diffusivity_m2_s = 0.0;
  try {
    f.add_plume(p);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gas plume: diffusivity_m2_s"), std::string::npos) << e.what();
  }
  sim::RadiationSource r;
  r.min_distance_m = 0.0;
  EXPECT_THROW(f.add_radiation(r), std::invalid_argument);
  sim::SeismicEvent e;
  e.wave_speed_mps = -1;
  EXPECT_THROW(f.add_seismic_event(e), std::invalid_argument);
  sim::FieldsParams fp;
  fp.oxygen_background_vol_pct = 120;
  EXPECT_THROW(sim::Fields{fp}, std::invalid_argument);
  EXPECT_TRUE(f.plumes().empty());
}

}  // namespace
