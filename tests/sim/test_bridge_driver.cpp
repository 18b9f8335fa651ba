// Tests of sim/bridge_driver: the side's H-bridge limits its output current (driving and braking), heats
// to thermal shutdown, opens its outputs and recovers; and the same in whole runs with core::Controller in
// the loop. Expected values are worked out by hand in the comments (docs/vehicle-model.md, "Motor driver").
#include "sim/vehicle/bridge_driver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace {

constexpr double kDt = 1e-3;

// A 1000 kg robot: 12 V gives 4.8 N·m per wheel (G Kt U / R = 50·0.012·12/1.5), 256 N in all against
// 1000 kg, so in the first 0.1 s the body reaches 2.6 cm/s and the back-EMF stays under 0.1 V: the rotor is
// practically locked and each motor draws its stall current U/R = 8 A (7.4 A: four stalled motors pull the
// bus below 12 V through the battery's 0.08 Ω).
sim::VehicleParams heavy_robot() {
  sim::VehicleParams p;
  p.payload_mass_kg = 985.0;
  return p;
}

// Steps a vehicle at 12 V on both sides for n steps, the left side through `driver` when given; returns
// the largest |output current| of the left side (FL + RL, A).
double locked_start_peak(sim::Vehicle& v, sim::BridgeDriver* driver, int n, double* end_current = nullptr) {
  double peak = 0.0;
  for (int k = 0; k < n; ++k) {
    sim::VehicleInput in;
    in.voltage_v = {12.0, 12.0, 12.0, 12.0};
    const double i0 = v.state().motor_current_a[0] + v.state().motor_current_a[1];
    if (driver) driver->actuate(in, false, v.state());
    v.step(in, kDt);
    const double i1 = v.state().motor_current_a[0] + v.state().motor_current_a[1];
    if (driver) driver->heat(i0, i1, 25.0);
    peak = std::fmax(peak, std::fabs(i1));
  }
  if (end_current) *end_current = v.state().motor_current_a[0] + v.state().motor_current_a[1];
  return peak;
}

// Tests a locked-rotor start at 12 V: without a driver each motor draws the stall current, 7.4 A (15 A per
// side); through the driver the side's output current rises to the 5 A limit and stays there (within 1 %)
// while the other side, straight on the bus, still draws 16 A.
TEST(BridgeDriver, LockedRotorStartStaysAtTheLimit) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::Vehicle ideal(heavy_robot(), flat);
  EXPECT_GT(locked_start_peak(ideal, nullptr, 100), 14.5);
  EXPECT_GT(ideal.state().motor_current_a[0], 7.2);

  sim::Vehicle v(heavy_robot(), flat);
  sim::BridgeDriver left(sim::BridgeDriverParams{}, heavy_robot(), 0, 1, 25.0, kDt);
  double end = 0.0;
  const double peak = locked_start_peak(v, &left, 100, &end);
  EXPECT_LE(peak, 5.0 * 1.01);
  EXPECT_NEAR(end, 5.0, 0.05);
  EXPECT_TRUE(left.limiting());
  EXPECT_GT(v.state().motor_current_a[2] + v.state().motor_current_a[3], 14.5) << "the right side has no driver here";
  // The limit shares the 5 A between the two motors alike.
  EXPECT_NEAR(v.state().motor_current_a[0], v.state().motor_current_a[1], 0.05);
}

// Tests braking from speed with full reverse: at 10.7 rad/s (0.8 m/s) the back-EMF is Ke G ω = 6.42 V, so
// −12 V drives (−12 − 6.42)/1.5 = −12.3 A per motor (10.7 A with the bus sag); through the driver the side's current stays within
// the 5 A limit, and so does the shorted brake (V = 0: −4.3 A per motor, −8.6 A per side).
TEST(BridgeDriver, FullReverseAndShortBrakeStayWithinTheLimit) {
  for (const double brake_v : {-12.0, 0.0}) {
    const sim::PlaneGround flat(0.8, 0.02);
    sim::Vehicle v(sim::VehicleParams{}, flat);
    sim::VehicleState s0 = v.state();
    s0.vx_mps = 10.7 * v.wheel_radius_m();
    s0.wheel_speed_radps = {10.7, 10.7, 10.7, 10.7};
    v.set_state(s0);
    sim::BridgeDriver left(sim::BridgeDriverParams{}, sim::VehicleParams{}, 0, 1, 25.0, kDt);
    sim::BridgeDriver right(sim::BridgeDriverParams{}, sim::VehicleParams{}, 2, 3, 25.0, kDt);
    double peak = 0.0, peak_ideal_motor = 0.0;
    sim::Vehicle ideal(sim::VehicleParams{}, flat);
    ideal.set_state(v.state());
    for (int k = 0; k < 300; ++k) {
      sim::VehicleInput in;
      in.voltage_v = {brake_v, brake_v, brake_v, brake_v};
      ideal.step(in, kDt);
      peak_ideal_motor = std::fmax(peak_ideal_motor, std::fabs(ideal.state().motor_current_a[0]));
      left.actuate(in, false, v.state());
      right.actuate(in, false, v.state());
      v.step(in, kDt);
      peak = std::fmax(peak, std::fabs(left.output_current_a(v.state())));
      peak = std::fmax(peak, std::fabs(right.output_current_a(v.state())));
    }
    EXPECT_GT(peak_ideal_motor, brake_v < 0 ? 10.0 : 4.0) << brake_v << " V";
    EXPECT_LE(peak, 5.0 * 1.01) << brake_v << " V";
    EXPECT_GT(peak, 4.9) << brake_v << " V";
    EXPECT_LT(v.state().vx_mps, 0.8 * 0.6) << "still braking at " << brake_v << " V";
  }
}

// Tests the thermal shutdown with hand numbers: 5 A through R_on = 0.3 Ω is 7.5 W, so the junction heads
// for 25 + 7.5·100 = 775 °C with τ = R_th C_th = 10 s and reaches 150 °C after 10 ln(750/625) = 1.823 s;
// the outputs then open (a commanded 12 V becomes each motor's back-EMF: no current flows), nothing is
// dissipated and the junction cools toward 25 °C, back to 120 °C after 10 ln(125/95) = 2.744 s (+ 5 ms for
// the last heating step's overshoot, 62.5 °C/s · 1 ms), when the outputs come back.
TEST(BridgeDriver, OverloadHeatsToShutdownOpensAndRecovers) {
  const sim::PlaneGround flat(0.8, 0.02);
  sim::Vehicle v(sim::VehicleParams{}, flat);
  sim::VehicleState s0 = v.state();
  s0.wheel_speed_radps = {3.0, 3.0, 3.0, 3.0};
  s0.motor_current_a = {2.5, 2.5, 2.5, 2.5};
  v.set_state(s0);
  sim::BridgeDriver d(sim::BridgeDriverParams{}, sim::VehicleParams{}, 0, 1, 25.0, kDt);
  int k = 0;
  while (!d.shutdown() && k < 10000) {
    d.heat(5.0, 5.0, 25.0);
    ++k;
  }
  EXPECT_NEAR(k * kDt, 10.0 * std::log(750.0 / 625.0), 1.5e-3);
  EXPECT_EQ(d.shutdowns(), 1u);
  EXPECT_GE(d.junction_c(), 150.0);

  sim::VehicleInput in;
  in.voltage_v = {12.0, 12.0, 12.0, 12.0};
  d.actuate(in, false, v.state());
  const double emf_v = 0.012 * 50.0 * 3.0;
  EXPECT_NEAR(in.voltage_v[0], emf_v, 1e-6);
  EXPECT_NEAR(in.voltage_v[1], emf_v, 1e-6);
  EXPECT_EQ(in.voltage_v[2], 12.0) << "the other side's wheels are not this driver's";
  for (int s = 0; s < 20; ++s) {  // 20 ms = 20 L/R: the open motors' current has died out
    sim::VehicleInput open;
    open.voltage_v = {12.0, 12.0, 0.0, 0.0};
    d.actuate(open, false, v.state());
    v.step(open, kDt);
  }
  EXPECT_LT(std::fabs(d.output_current_a(v.state())), 0.01);

  int cool = 0;
  while (d.shutdown() && cool < 10000) {
    d.heat(5.0, 5.0, 25.0);  // whatever current is reported, open outputs dissipate nothing
    ++cool;
  }
  EXPECT_NEAR(cool * kDt, 10.0 * std::log(125.0 / 95.0), 6e-3);
  EXPECT_LE(d.junction_c(), 120.0);
  sim::VehicleInput again;
  again.voltage_v = {1.0, 1.0, 0.0, 0.0};
  d.actuate(again, false, v.state());
  EXPECT_EQ(again.voltage_v[0], 1.0) << "recovered: the command passes again";
}

// Tests that a disabled driver passes every command and never shuts down, while its junction is still
// computed (the comparison runs report it).
TEST(BridgeDriver, DisabledIsAnIdealBridge) {
  sim::BridgeDriverParams p;
  p.enabled = false;
  const sim::PlaneGround flat(0.8, 0.02);
  sim::Vehicle v(heavy_robot(), flat);
  sim::BridgeDriver d(p, heavy_robot(), 0, 1, 25.0, kDt);
  EXPECT_GT(locked_start_peak(v, &d, 100), 14.5);
  for (int k = 0; k < 5000; ++k) d.heat(16.0, 16.0, 25.0);
  EXPECT_FALSE(d.shutdown());
  EXPECT_GT(d.junction_c(), 150.0);
}

// Tests the parameter checks and the constructor's preconditions.
TEST(BridgeDriver, BadParameters) {
  sim::BridgeDriverParams p;
  EXPECT_EQ(sim::validate(p), "");
  p.current_limit_a = 0;
  EXPECT_NE(sim::validate(p).find("driver.current_limit_a"), std::string::npos);
  p = sim::BridgeDriverParams{};
  p.hysteresis_c = 0;
  EXPECT_NE(sim::validate(p).find("driver.hysteresis_c"), std::string::npos);
  p = sim::BridgeDriverParams{};
  p.thermal_capacitance_j_per_c = NAN;
  EXPECT_NE(sim::validate(p).find("driver.thermal_capacitance_j_per_c"), std::string::npos);
  EXPECT_THROW(sim::BridgeDriver(p, sim::VehicleParams{}, 0, 1, 25.0, kDt), std::invalid_argument);
  EXPECT_THROW(sim::BridgeDriver(sim::BridgeDriverParams{}, sim::VehicleParams{}, 1, 1, 25.0, kDt), std::invalid_argument);
  EXPECT_THROW(sim::BridgeDriver(sim::BridgeDriverParams{}, sim::VehicleParams{}, 0, 1, 25.0, 0.0), std::invalid_argument);
}

// Tests the [driver] keys: defaults are the model's, values are read, and a bad one is a positioned error.
TEST(BridgeDriver, ScenarioKeys) {
  const sim::Scenario d = sim::load_scenario_text("[scenario]\nname = \"d\"\n", "d.toml");
  EXPECT_FALSE(d.driver.enabled);  // off by default until the braking is retuned under the limit (README)
  EXPECT_EQ(d.driver.current_limit_a, sim::BridgeDriverParams{}.current_limit_a);
  EXPECT_EQ(d.driver.shutdown_c, sim::BridgeDriverParams{}.shutdown_c);
  const sim::Scenario s = sim::load_scenario_text(
      "[scenario]\nname = \"d\"\n[driver]\nenabled = true\ncurrent_limit_a = 3.5\nhysteresis_c = 10\n", "d.toml");
  EXPECT_TRUE(s.driver.enabled);
  EXPECT_EQ(s.driver.current_limit_a, 3.5);
  EXPECT_EQ(s.driver.hysteresis_c, 10.0);
  try {
    sim::load_scenario_text("[scenario]\nname = \"d\"\n[driver]\ncurrent_limit_a = -1\n", "d.toml");
    ADD_FAILURE() << "no error";
  } catch (const sim::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("d.toml:4: driver.current_limit_a"), std::string::npos) << e.what();
  }
}

// Runs core::Controller in process on flat μ = 0.8 ground: `drive_s` at 10.7 rad/s both sides from rest
// (0.8 m/s), then HOLD; returns the largest |output current| of either side (A) during the start (first
// 1 s) and after HOLD, the time HOLD took to stand (< 2 cm/s) and the run's summary.
struct HoldRun {
  double start_peak_a = 0, hold_peak_a = 0, stand_s = -1;
  sim::RunSummary summary;
};
HoldRun hold_from_0p8(bool driver_enabled) {
  const std::string toml =
      std::string("[scenario]\nname = \"hold_0p8\"\nduration_s = 4\nseed = 7\n[terrain]\ntype = \"plane\"\nfriction_coeff = 0.8\n"
                  "[sensors.scanner]\nenabled = false\n[controller]\ntype = \"core\"\nsend_gains = true\n[driver]\nenabled = ") +
      (driver_enabled ? "true" : "false") +
      "\n[[drive]]\nduration_s = 2\nomega_left_radps = 10.7\nomega_right_radps = 10.7\n[[drive]]\nduration_s = 2\nhold = true\n";
  const sim::Scenario sc = sim::load_scenario_text(toml, "hold_0p8.toml");
  // HOLD's active braking at a fixed full reverse (hold_brake_current_a = 0): what the driver must limit.
  sim::CoreLoopParams lp = sim::core_loop_params(sc);
  lp.controller.hold_brake_current_a = 0;
  lp.controller.bridge_current_limit_a = 0;  // the firmware's own limit off: the driver model alone limits
  sim::CoreLoopController ctl(lp);
  sim::Simulation s(sc, sc.seed, &ctl);
  HoldRun r;
  auto side_peak = [&] {
    const sim::VehicleState& v = s.vehicle().state();
    return std::fmax(std::fabs(v.motor_current_a[0] + v.motor_current_a[1]), std::fabs(v.motor_current_a[2] + v.motor_current_a[3]));
  };
  while (s.vehicle().state().time_s < 2.0 - 1e-9) {
    s.step(nullptr);
    if (s.vehicle().state().time_s <= 1.0) r.start_peak_a = std::fmax(r.start_peak_a, side_peak());
  }
  EXPECT_GT(s.vehicle().state().vx_mps, 0.7);
  while (s.vehicle().state().time_s < 4.0 - 1e-9) {
    s.step(nullptr);
    r.hold_peak_a = std::fmax(r.hold_peak_a, side_peak());
    if (std::fabs(s.vehicle().state().vx_mps) >= 0.02) r.stand_s = -1;
    else if (r.stand_s < 0) r.stand_s = s.vehicle().state().time_s - 2.0;
  }
  r.summary = s.summary();
  return r;
}

// Tests a start from rest and HOLD from 0.8 m/s with core::Controller in the loop: with the ideal bridge
// (driver.enabled = false, the simulator before the driver model) a side draws more than 7 A on the start
// and more than 15 A in HOLD's braking at a fixed full reverse (hold_brake_current_a = 0); through the drivers both stay within the 5 A limit
// (1 % for the one-step prediction), the rover still stands, and the summary reports the peaks.
TEST(BridgeDriver, CoreLoopStartAndHoldStayWithinTheLimit) {
  const HoldRun ideal = hold_from_0p8(false);
  EXPECT_GT(ideal.start_peak_a, 7.0);
  EXPECT_GT(ideal.hold_peak_a, 15.0);
  const HoldRun r = hold_from_0p8(true);
  EXPECT_LE(r.start_peak_a, 5.0 * 1.01);
  EXPECT_LE(r.hold_peak_a, 5.0 * 1.01);
  EXPECT_GT(r.stand_s, 0.0) << "HOLD still stops the rover";
  for (int d = 0; d < 2; ++d) {
    EXPECT_LE(r.summary.driver_peak_current_a[d], 5.0 * 1.01);
    EXPECT_GT(r.summary.driver_peak_current_a[d], 4.5);
    EXPECT_GT(ideal.summary.driver_peak_current_a[d], 15.0);
  }
  EXPECT_GT(r.summary.driver_current_limit_s, 0.0);
  EXPECT_GT(r.summary.driver_peak_junction_c, 25.0);
  std::printf("core loop, 0.8 m/s: side peak %.2f A on the start, %.2f A in HOLD (ideal bridge %.2f / %.2f A); "
              "HOLD stands after %.3f s (ideal %.3f s); limiting %.3f s, peak junction %.1f C, %llu shutdowns\n",
              r.start_peak_a, r.hold_peak_a, ideal.start_peak_a, ideal.hold_peak_a, r.stand_s, ideal.stand_s,
              r.summary.driver_current_limit_s, r.summary.driver_peak_junction_c,
              static_cast<unsigned long long>(r.summary.driver_thermal_shutdowns));
}

}  // namespace

namespace {

// Tests a sustained overload in a whole run: core::Controller holding the 15 kg rover on a 27 % grade needs
// 38 N along the slope, 1.2 A per motor, 2.4 A per side, i.e. 0.3·2.4² = 1.7 W and a junction heading for
// 15 + 173 °C > 150 °C: the drivers trip, the outputs open (the side's current dies out while the rover
// starts to roll), and after cooling by the 30 °C hysteresis they come back and brake again. With
// driver.enabled = false the same run holds the rover (< 1 cm).
TEST(BridgeDriver, HoldOnASteepSlopeOverheatsTheDrivers) {
  auto toml = [](bool enabled) {
    return std::string("[scenario]\nname = \"hold_27\"\nduration_s = 20\nseed = 5\n[terrain]\ntype = \"plane\"\ngrade_x = 0.27\n"
                       "friction_coeff = 0.8\n[friction]\nstiction_time_s = 0.05\n[sensors.scanner]\nenabled = false\n"
                       "[controller]\ntype = \"core\"\nsend_gains = true\n[driver]\nenabled = ") +
           (enabled ? "true" : "false") + "\n[[drive]]\nduration_s = 20\nhold = true\n";
  };
  const sim::Scenario sc = sim::load_scenario_text(toml(true), "hold_27.toml");
  sim::Simulation s(sc, sc.seed);
  bool open_seen = false;
  double open_current_a = 1e9;
  // 20 s: the drivers first trip after ~12.8 s (with the hill hold's 14 duty/(m/s²) feedforward), and each
  // open spell must have ended inside the run for its length to be measured.
  for (int k = 0; k < 20000; ++k) {
    s.step(nullptr);
    const sim::VehicleState& v = s.vehicle().state();
    // 20 ms after a trip (20 L/R) the open outputs carry nothing, unless the back-EMF exceeds the bus.
    if (s.summary().driver_shutdown_s > 0.04 && !open_seen) {
      open_seen = true;
      open_current_a = std::fabs(v.motor_current_a[0] + v.motor_current_a[1]);
    }
  }
  const sim::RunSummary& r = s.summary();
  EXPECT_GE(r.driver_thermal_shutdowns, 2u) << "each driver trips";
  // Each open spell lasts until the junction has cooled from 150 to 120 °C toward the 15 °C ambient:
  // τ ln(135/105) = 2.51 s; the two drivers together at least that once each, and both came back.
  EXPECT_GE(r.driver_shutdown_s, 2 * 2.51 * 0.98);
  EXPECT_LE(r.driver_shutdown_s, 2.51 * static_cast<double>(r.driver_thermal_shutdowns) * 1.02);
  EXPECT_GE(r.driver_peak_junction_c, 150.0);
  EXPECT_LT(r.driver_peak_junction_c, 151.0);
  EXPECT_TRUE(open_seen);
  EXPECT_LT(open_current_a, 0.01);
  EXPECT_LT(s.vehicle().state().x_m, -0.05) << "the open drivers let the rover roll down";

  const sim::Scenario ideal = sim::load_scenario_text(toml(false), "hold_27.toml");
  const sim::RunSummary q = sim::run_scenario(ideal, sim::RunOptions{}, nullptr);
  EXPECT_EQ(q.driver_thermal_shutdowns, 0u);
  EXPECT_LT(std::hypot(q.final_x_m, q.final_y_m), 0.01);
  std::printf("27 %% hold, 20 s: %llu driver trips, %.2f s open (both drivers), final x %.3f m; ideal bridge %.4f m, "
              "junction would reach %.0f C\n",
              static_cast<unsigned long long>(r.driver_thermal_shutdowns), r.driver_shutdown_s, s.vehicle().state().x_m, q.final_x_m,
              q.driver_peak_junction_c);
}

}  // namespace
