// Tests of sim/runner: determinism, the pipeline's outputs, collisions, and the recorded columns.
#include "sim/run/runner.h"
#include "sim/vehicle/turn.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/world/fields.h"
#include "sim/scenario/scenario.h"
#include "sim/sensors/sensor_imu.h"
#include "sim/sensors/sensor_vibration.h"

namespace {

struct Collect : sim::SimObserver {
  std::vector<sim::SimSample> samples;
  std::vector<sim::ScanRecord> scans;
  std::vector<sim::EventRecord> events;
  void on_sample(const sim::SimSample& s) override { samples.push_back(s); }
  void on_scan(const sim::ScanRecord& r) override { scans.push_back(r); }
  void on_event(const sim::EventRecord& e) override { events.push_back(e); }
};

int column(const std::string& name) {
  const auto& c = sim::sample_columns();
  for (size_t i = 0; i < c.size(); ++i)
    if (c[i] == name) return static_cast<int>(i);
  return -1;
}

// Tests that a sample has exactly as many values as there are named columns.
TEST(Runner, SampleWidthMatchesColumns) {
  const sim::Scenario s = sim::load_scenario("flat_circle");
  Collect c;
  sim::RunOptions o;
  o.duration_s = 0.2;
  sim::run_scenario(s, o, &c);
  ASSERT_FALSE(c.samples.empty());
  EXPECT_EQ(static_cast<size_t>(c.samples[0].count), sim::sample_columns().size());
  EXPECT_EQ(c.samples.size(), 1u + 10u);  // the initial state and 50 Hz over 0.2 s
}

// Tests that the same seed gives the same run and another seed other sensor noise but the same truth.
TEST(Runner, DeterministicForASeed) {
  const sim::Scenario s = sim::load_scenario("mine_gallery");
  sim::RunOptions o;
  o.duration_s = 3.0;
  Collect a, b, d;
  sim::run_scenario(s, o, &a);
  sim::run_scenario(s, o, &b);
  o.override_seed = true;
  o.seed = 99;
  sim::run_scenario(s, o, &d);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  const int gyro = column("gyro_z_radps"), x = column("x_m");
  bool noise_differs = false;
  for (size_t k = 0; k < a.samples.size(); ++k) {
    for (int i = 0; i < a.samples[k].count; ++i) {
      const double u = a.samples[k].values[i], v = b.samples[k].values[i];
      ASSERT_TRUE((std::isnan(u) && std::isnan(v)) || u == v) << sim::sample_columns()[i] << " at row " << k;
    }
    EXPECT_EQ(a.samples[k].values[x], d.samples[k].values[x]);  // the truth does not depend on the seed
    if (a.samples[k].values[gyro] != d.samples[k].values[gyro]) noise_differs = true;
  }
  EXPECT_TRUE(noise_differs);
}

// Tests the paper's circle in the simulator: speed as commanded, radius larger than kinematic.
TEST(Runner, FlatCircleTurnsWiderThanKinematics) {
  const sim::Scenario s = sim::load_scenario("flat_circle");
  Collect c;
  const sim::RunSummary r = sim::run_scenario(s, {}, &c);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_FALSE(r.tipped_over);
  // Path length ≈ v t with v = R(ωL + ωR)/2 = 0.825 m/s, less the spin-up.
  EXPECT_NEAR(r.distance_m, 0.825 * 25.0, 0.06 * 0.825 * 25.0);
  // The farthest point from the start is the circle's diameter.
  double diameter = 0;
  const int x = column("x_m"), y = column("y_m");
  for (const auto& smp : c.samples) diameter = std::fmax(diameter, std::hypot(smp.values[x], smp.values[y]));
  EXPECT_GT(diameter / 2, 1.32 * 1.3);  // skid-steer χ > 1.3
  EXPECT_LT(diameter / 2, 1.32 * 2.0);
  EXPECT_GT(c.scans.size(), 600u);      // ~28 scanner loops per second
}

// Tests that the summary's steady turn is the circle measure_turn fits to the same drive (flat_circle: 2.16 m,
// docs/vehicle-model.md §6), with a tiny residual and the yaw rate v/R; a straight drive has no turn (NaN).
TEST(Runner, SummaryFitsTheSteadyTurnOfTheSecondHalf) {
  const sim::Scenario s = sim::load_scenario("flat_circle");  // 25 s at 10 / 12 rad/s
  const sim::RunSummary r = sim::run_scenario(s, {}, nullptr);
  const sim::TurnMeasurement m = sim::measure_turn(s.vehicle, *s.ground, 10.0, 12.0, 12.5, 12.5);
  EXPECT_NEAR(r.turn_radius_m, m.radius_m, 0.01 * m.radius_m);
  EXPECT_NEAR(r.turn_radius_m, 2.16, 0.03);
  EXPECT_LT(r.turn_fit_rms_m, 0.005);
  EXPECT_NEAR(r.turn_yaw_rate_radps, m.omega_radps, 0.01 * m.omega_radps);
  const sim::Scenario straight = sim::load_scenario_text(
      "[scenario]\nname = \"straight\"\nduration_s = 10\n[terrain]\ntype = \"plane\"\n"
      "[[drive]]\nduration_s = 10\nomega_left_radps = 8\nomega_right_radps = 8\n", "straight.toml");
  const sim::RunSummary q = sim::run_scenario(straight, {}, nullptr);
  EXPECT_TRUE(std::isnan(q.turn_radius_m));
  EXPECT_TRUE(std::isnan(q.turn_yaw_rate_radps));
}

// Tests that driving into a wall is one collision, the robot does not pass through it.
TEST(Runner, WallStopsTheRobotAndCountsOneCollision) {
  const std::string toml = R"([scenario]
name = "wall"
duration_s = 6
[[obstacle]]
kind = "wall"
points = [[2.0, -5.0], [2.0, 5.0]]
[[drive]]
duration_s = 6
speed_mps = 0.6
yaw_rate_radps = 0
)";
  const sim::Scenario s = sim::load_scenario_text(toml, "wall.toml");
  Collect c;
  const sim::RunSummary r = sim::run_scenario(s, {}, &c);
  EXPECT_EQ(r.collisions, 1);
  EXPECT_LT(r.final_x_m, 2.0 - 0.35 / 2 + 0.01);  // front of the chassis at the wall
  EXPECT_GT(r.final_x_m, 2.0 - 0.35 / 2 - 0.05);
  int collisions = 0;
  for (const auto& e : c.events) collisions += e.kind == "collision";
  EXPECT_EQ(collisions, 1);
  // The scanner sees the wall: some valid returns land near x = 2.
  int near_wall = 0;
  for (const auto& sc : c.scans) near_wall += sc.valid && std::fabs(sc.hit_x_m - 2.0) < 0.1;
  EXPECT_GT(near_wall, 5);
}

// Tests that the environment reaches the sensors: the methane pocket raises the MQ-4 voltage.
TEST(Runner, GasReachesTheSensor) {
  const std::string toml = R"([scenario]
name = "gas"
duration_s = 30
[sensors.methane]
warmup_s = 1
tau_rise_s = 2
[[gas_source]]
gas = "methane"
x_m = 0.5
y_m = 0
z_m = 0.3
emission_m3_s = 0.001
)";
  const sim::Scenario s = sim::load_scenario_text(toml, "gas.toml");
  Collect c;
  const sim::RunSummary r = sim::run_scenario(s, {}, &c);
  EXPECT_GT(r.max_methane_ppm, 500.0);
  const int v = column("methane_sensor_v"), est = column("methane_estimate_ppm"), truth = column("truth_methane_ppm");
  const auto& last = c.samples.back();
  EXPECT_GT(last.values[v], 1.0);
  // After many time constants the inverted estimate is within the sensor's curve accuracy of the truth.
  EXPECT_NEAR(last.values[est] / last.values[truth], 1.0, 0.35);
}



// --- Seismic detection over whole shipped scenarios -------------------------------------------------------

namespace seismic {

// Latency bound of a trigger after the event's arrival at the rover (s): the 0.5 s STA window must fill
// enough to reach the on-ratio, then the 0.25 s confirmation (docs/sensors.md).
constexpr double kMaxLatency_s = 0.8;

std::vector<double> trigger_times(const Collect& c) {
  std::vector<double> t;
  for (const sim::EventRecord& e : c.events)
    if (e.kind == "seismic") t.push_back(e.t_s);
  return t;
}

// The embedded scenario's text without its [[seismic_event]] tables.
std::string without_events(const std::string& text) {
  std::string out;
  bool skipping = false;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    if (line.rfind("[", 0) == 0) skipping = line.rfind("[[seismic_event]]", 0) == 0;
    if (!skipping) out += line + "\n";
    start = end + 1;
  }
  return out;
}

const char* loop_name(sim::ControllerLoop loop) {
  return loop == sim::ControllerLoop::kCore ? "core" : "speed_loop";
}

// Runs s with `loop` driving the wheels for each seed and checks that every [[seismic_event]] of s
// triggers the detector between its arrival at the rover (fields' seismic_arrival_s at the rover's
// position at the origin time) and kMaxLatency_s later, and that nothing else triggers. Returns the
// latencies (s).
std::vector<double> check_every_event_detected(sim::Scenario s, sim::ControllerLoop loop, const std::string& name) {
  s.controller.loop = loop;
  const auto& events = s.fields->seismic_events();
  std::vector<double> latencies;
  for (uint64_t seed : {1u, 2u, 3u}) {
    Collect c;
    sim::RunOptions o;
    o.override_seed = true;
    o.seed = seed;
    sim::run_scenario(s, o, &c);
    const std::vector<double> triggers = trigger_times(c);
    EXPECT_EQ(triggers.size(), events.size()) << name << " " << loop_name(loop) << " seed " << seed;
    const int x = column("x_m"), y = column("y_m"), z = column("z_m");
    for (const sim::SeismicEvent& e : events) {
      // The rover's position when the wave leaves the hypocentre is good to < 1 ms at 3 km/s.
      const sim::SimSample* at = &c.samples.front();
      for (const sim::SimSample& smp : c.samples)
        if (smp.values[0] <= e.t0_s) at = &smp;
      const Eigen::Vector3d p(at->values[x], at->values[y], at->values[z]);
      const double arrival = sim::seismic_arrival_s(e, p);
      double latency = NAN;
      for (double t : triggers)
        if (t >= arrival && t <= arrival + kMaxLatency_s) latency = t - arrival;
      EXPECT_FALSE(std::isnan(latency)) << name << " " << loop_name(loop) << " seed " << seed << ": event at "
                                        << e.t0_s << " s arrives at " << arrival << " s, no trigger within "
                                        << kMaxLatency_s << " s";
      latencies.push_back(latency);
    }
  }
  return latencies;
}

void print_latencies(const std::string& what, const std::vector<double>& l) {
  double lo = INFINITY, hi = -INFINITY;
  size_t n = 0;
  for (double v : l)
    if (!std::isnan(v)) lo = std::fmin(lo, v), hi = std::fmax(hi, v), ++n;
  std::printf("seismic latency %s: %.2f-%.2f s over %zu detections of %zu\n", what.c_str(), lo, hi, n, l.size());
}

}  // namespace seismic

// Tests that every [[seismic_event]] of every shipped scenario triggers the detector once within
// kMaxLatency_s of its arrival at the rover, and that nothing else triggers, for three sensor-noise seeds,
// with the host speed loop and with core::Controller (the firmware's logic) in the loop. Before the
// separate vertical channel and the re-arming with a live ratio, both events were missed with
// --controller core: mine_gallery's burst (rover spinning) was masked by the firmware loop's horizontal
// shaking in the LTA, and mountain_slope's arrived 1.45 s after the tilt fault's roll-back, while the
// detector was still blind.
TEST(Runner, EveryScriptedSeismicEventIsDetectedInTime) {
  int events_checked = 0;
  for (sim::ControllerLoop loop : {sim::ControllerLoop::kSpeedLoop, sim::ControllerLoop::kCore}) {
    std::vector<double> all;
    for (const std::string& name : sim::embedded_scenario_names()) {
      const std::vector<double> l = seismic::check_every_event_detected(sim::load_scenario(name), loop, name);
      all.insert(all.end(), l.begin(), l.end());
    }
    events_checked += static_cast<int>(all.size());
    seismic::print_latencies(std::string("shipped, ") + seismic::loop_name(loop), all);
  }
  EXPECT_GE(events_checked, 2 * 2 * 3);  // mine_gallery and mountain_slope have one each
}

// Tests detection of events the shipped maps do not have: mine_gallery's drive with five other events —
// at other times (driving up the drift, in the mud, driving in the chamber, late in the second spin, in
// the hold), magnitudes (1.0–3.8) and distances (39 m–1.6 km; rays from 16° to 82° above the horizon) —
// each detected once within kMaxLatency_s, in both controller modes, and nothing else. With
// --controller core the hold's event (M 2.8 at 220 m, shallow) was missed while each pulse of the
// firmware's hold disarmed the detector.
TEST(Runner, SeismicEventsAtOtherTimesAndDistancesAreDetected) {
  const std::string text = seismic::without_events(sim::embedded_scenario_text("mine_gallery")) + R"(
[[seismic_event]]
time_s = 6.0
x_m = 30.0
y_m = -20.0
depth_m = 150.0
magnitude = 2.2
[[seismic_event]]
time_s = 14.0
x_m = 9.0
y_m = 30.0
depth_m = 25.0
magnitude = 1.4
[[seismic_event]]
time_s = 29.6
x_m = -300.0
y_m = 400.0
depth_m = 1500.0
magnitude = 3.8
[[seismic_event]]
time_s = 36.2
x_m = 20.0
y_m = 5.0
depth_m = 40.0
magnitude = 1.0
[[seismic_event]]
time_s = 50.0
x_m = 200.0
y_m = -100.0
depth_m = 60.0
magnitude = 2.8
)";
  const sim::Scenario s = sim::load_scenario_text(text, "mine_gallery_other_events.toml");
  ASSERT_EQ(s.fields->seismic_events().size(), 5u);
  for (sim::ControllerLoop loop : {sim::ControllerLoop::kSpeedLoop, sim::ControllerLoop::kCore}) {
    const std::vector<double> l = seismic::check_every_event_detected(s, loop, "mine_gallery, other events");
    seismic::print_latencies(std::string("other events, ") + seismic::loop_name(loop), l);
  }
}

// Tests detection in a scenario of its own: a 5 % grade, straight, an arc, a right spin, a fast leg and a
// hold, with events of other dominant frequencies (6–25 Hz) and decay times (0.5–2 s), magnitudes 1.2–3.6
// at 35 m–1.1 km — each detected once within kMaxLatency_s with both controllers, and nothing else. With
// the horizontal channel also detecting while driving, core mode fired on its own surge at 4.8 s.
TEST(Runner, SeismicEventsOfOtherFrequenciesAreDetected) {
  const std::string text = R"([scenario]
name = "grade"
duration_s = 40
seed = 11
[terrain]
type = "plane"
grade_x = 0.05
friction_coeff = 0.8
[sensors.scanner]
enabled = false
[[drive]]
duration_s = 8
speed_mps = 0.5
yaw_rate_radps = 0.0
[[drive]]
duration_s = 8
speed_mps = 0.5
yaw_rate_radps = 0.3
[[drive]]
duration_s = 4
speed_mps = 0.0
yaw_rate_radps = -0.8
[[drive]]
duration_s = 6
speed_mps = 0.7
yaw_rate_radps = 0.0
[[drive]]
duration_s = 14
hold = true
[[seismic_event]]
time_s = 5.0
x_m = 60.0
y_m = 40.0
depth_m = 90.0
magnitude = 2.0
frequency_hz = 6.0
[[seismic_event]]
time_s = 12.0
x_m = 800.0
y_m = -300.0
depth_m = 700.0
magnitude = 3.6
frequency_hz = 25.0
decay_time_s = 0.5
[[seismic_event]]
time_s = 18.0
x_m = 5.0
y_m = 20.0
depth_m = 30.0
magnitude = 1.2
frequency_hz = 12.0
[[seismic_event]]
time_s = 24.0
x_m = -100.0
y_m = 50.0
depth_m = 400.0
magnitude = 2.7
frequency_hz = 8.0
decay_time_s = 2.0
)";
  const sim::Scenario s = sim::load_scenario_text(text, "grade.toml");
  ASSERT_EQ(s.fields->seismic_events().size(), 4u);
  for (sim::ControllerLoop loop : {sim::ControllerLoop::kSpeedLoop, sim::ControllerLoop::kCore}) {
    const std::vector<double> l = seismic::check_every_event_detected(s, loop, "grade");
    seismic::print_latencies(std::string("other frequencies, ") + seismic::loop_name(loop), l);
  }
  // A shallow ray in the hold (M 2.6 at about 165 m, 7° above the horizon, 15 Hz): the host speed loop's braked
  // rover stands and its horizontal channel detects it. Not asserted with --controller core: on the grade
  // the firmware's hold switches the motors many times a second, the horizontal channel never arms, and
  // the ray's vertical part (about 0.04 m/s²) is below the vertical channel's threshold (docs/sensors.md).
  const sim::Scenario hold = sim::load_scenario_text(
      text + "[[seismic_event]]\ntime_s = 33.0\nx_m = 160.0\ny_m = 60.0\ndepth_m = 20.0\nmagnitude = 2.6\n"
             "frequency_hz = 15.0\n", "grade_hold_event.toml");
  ASSERT_EQ(hold.fields->seismic_events().size(), 5u);
  seismic::print_latencies("other frequencies with the hold's, speed_loop",
                           seismic::check_every_event_detected(hold, sim::ControllerLoop::kSpeedLoop, "grade, hold"));
}

// Measures (and prints, for docs/sensors.md) where the rover's own vibration lies in the detector's band:
// mine_gallery without its event, the IMU's accelerometer logged at its 100 Hz, each axis band-passed as
// the detector does, the mean energy of the vertical (z) and horizontal (x, y) channel per drive segment
// over its noise floor. It checks the premise of the two channels: with core::Controller the chassis shakes
// horizontally (the firmware speed loop's surge, the skid-steer spin) at several times the noise (> 3×,
// the least 4.2× in the slow leg under the firmware's 8 A bridge current limit) while the vertical channel
// stays at its floor; with the host speed loop both stay near the floor (< 3×).
TEST(Runner, OwnVibrationIsHorizontal) {
  const std::string text = seismic::without_events(sim::embedded_scenario_text("mine_gallery"));
  const sim::SeismicDetectorParams dp = sim::seismic_detector_params(sim::ImuParams{});
  const double floor_per_axis = dp.accel_noise_std_mps2 * dp.accel_noise_std_mps2 * sim::seismic_band_noise_gain(dp);
  struct Segment {
    const char* name;
    double from_s, to_s;  // whole segments, less 1.5 s after each change (the detector's settle time)
  } segments[] = {{"drive 0.6 m/s", 1.5, 25.0}, {"spin", 26.7, 28.2}, {"drive 0.4 m/s", 29.7, 31.2},
                  {"spin", 32.7, 37.6}, {"drive 0.4 m/s", 39.1, 40.6}, {"hold", 42.1, 60.0}};
  std::printf("| segment | controller | vertical / floor | horizontal / floor |\n|---|---|---|---|\n");
  for (sim::ControllerLoop loop : {sim::ControllerLoop::kSpeedLoop, sim::ControllerLoop::kCore}) {
    sim::Scenario s = sim::load_scenario_text(text, "mine_gallery");
    s.controller.loop = loop;
    s.log_rate_hz = 100.0;
    Collect c;
    sim::run_scenario(s, sim::RunOptions{}, &c);
    const int ax[3] = {column("accel_x_mps2"), column("accel_y_mps2"), column("accel_z_mps2")};
    sim::Biquad hp[3], hp2[3], lp[3];
    for (int i = 0; i < 3; ++i) {
      hp[i] = hp2[i] = sim::butterworth_highpass(dp.band_low_hz, dp.sample_rate_hz);
      lp[i] = sim::butterworth_lowpass(dp.band_high_hz, dp.sample_rate_hz);
    }
    double sum_v[6] = {}, sum_h[6] = {};
    int n[6] = {};
    bool started = false;
    for (const sim::SimSample& smp : c.samples) {
      if (!std::isfinite(smp.values[ax[0]]) || !std::isfinite(smp.values[ax[1]]) || !std::isfinite(smp.values[ax[2]]))
        continue;  // no IMU reading yet
      for (int i = 0; i < 3 && !started; ++i) hp[i].settle_to(smp.values[ax[i]]);
      started = true;
      double y[3];
      for (int i = 0; i < 3; ++i) y[i] = lp[i].step(hp2[i].step(hp[i].step(smp.values[ax[i]])));
      for (int k = 0; k < 6; ++k)
        if (smp.values[0] >= segments[k].from_s && smp.values[0] < segments[k].to_s) {
          sum_v[k] += y[2] * y[2], sum_h[k] += y[0] * y[0] + y[1] * y[1], ++n[k];
        }
    }
    for (int k = 0; k < 6; ++k) {
      ASSERT_GT(n[k], 100) << segments[k].name;
      const double v = sum_v[k] / n[k] / floor_per_axis, h = sum_h[k] / n[k] / (2.0 * floor_per_axis);
      std::printf("| %s | %s | %.1f | %.1f |\n", segments[k].name, seismic::loop_name(loop), v, h);
      EXPECT_LT(v, 1.5) << segments[k].name << " " << seismic::loop_name(loop);
      if (k == 5) continue;  // the hold: the core's hold pulses, see docs/sensors.md
      if (loop == sim::ControllerLoop::kCore) {
        EXPECT_GT(h, 3.0) << segments[k].name;
      } else {
        EXPECT_LT(h, 3.0) << segments[k].name;
      }
    }
  }
}

// Tests that the shipped scenarios with their events removed give no seismic trigger over their whole
// drive — starts, stops, spins, the ridge and the gully, the hold — with the host speed loop and with
// core::Controller in the loop. Before the fix mine_gallery gave 4.
// Tests the sensor board's own seismic trigger in the scripted runs with the controller in the loop: the
// scripted companion sends the board a motion hint with every robot telemetry, so the trigger arms while the
// rover stands; mine_gallery's rock burst gives one board trigger, and without the event none.
TEST(Runner, TheSensorBoardTriggersOnTheBurstOnly) {
  sim::Scenario s = sim::load_scenario("mine_gallery");
  s.controller.loop = sim::ControllerLoop::kCore;
  const sim::RunSummary with = sim::run_scenario(s, sim::RunOptions{}, nullptr);
  EXPECT_GT(with.board_telemetry, 500u);
  EXPECT_EQ(with.board_seismic_triggers, 1u);
  sim::Scenario quiet = sim::load_scenario_text(seismic::without_events(sim::embedded_scenario_text("mine_gallery")), "q");
  quiet.controller.loop = sim::ControllerLoop::kCore;
  EXPECT_EQ(sim::run_scenario(quiet, sim::RunOptions{}, nullptr).board_seismic_triggers, 0u);
}

TEST(Runner, NoSeismicTriggerWithoutEvents) {
  for (const std::string& name : sim::embedded_scenario_names()) {
    for (sim::ControllerLoop loop : {sim::ControllerLoop::kSpeedLoop, sim::ControllerLoop::kCore}) {
      sim::Scenario s = sim::load_scenario_text(seismic::without_events(sim::embedded_scenario_text(name)), name);
      ASSERT_TRUE(s.fields->seismic_events().empty()) << name;
      s.controller.loop = loop;
      Collect c;
      const sim::RunSummary sum = sim::run_scenario(s, sim::RunOptions{}, &c);
      EXPECT_EQ(sum.seismic_triggers, 0u) << name << " " << seismic::loop_name(loop);
      EXPECT_TRUE(seismic::trigger_times(c).empty()) << name;
    }
  }
}

}  // namespace

namespace {
// Tests that the host speed loop's `hold = true` (wheels braked) does not creep on a slope with the
// contacts' static friction (friction.stiction_time_s): 600 s on a 10 % grade and on −27 % move the rover
// < 1 mm; the regularised friction alone (the default) lets it creep 7.5 cm on 10 %.
TEST(Runner, SpeedLoopHoldDoesNotCreepOnASlope) {
  for (const double grade : {0.1, -0.27}) {
    const std::string toml = "[scenario]\nname = \"hold_slope\"\nduration_s = 600\nlog_rate_hz = 1\n[terrain]\n"
                             "type = \"plane\"\ngrade_x = " + std::to_string(grade) + "\nfriction_coeff = 0.8\n"
                             "[friction]\nstiction_time_s = 0.05\n[sensors.scanner]\nenabled = false\n[[drive]]\nduration_s = 600\nhold = true\n";
    const sim::Scenario s = sim::load_scenario_text(toml, "hold_slope.toml");
    const sim::RunSummary r = sim::run_scenario(s, {}, nullptr);
    EXPECT_LT(std::hypot(r.final_x_m, r.final_y_m), 1e-3) << "grade " << grade;
  }
}
}  // namespace

namespace {

// The turning radius vx / ω (m) of `text` driven by `loop`, from the vehicle's state averaged over the
// last second of the run.
double turning_radius(const std::string& text, sim::ControllerLoop loop) {
  sim::Scenario sc = sim::load_scenario_text(text, "radius.toml");
  sc.controller.loop = loop;
  sim::Simulation s(sc, 1);
  const int steps = static_cast<int>(std::lround(sc.duration_s / sc.step_s));
  double vx = 0, w = 0;
  int n = 0;
  for (int k = 0; k < steps; ++k) {
    s.step(nullptr);
    if (k >= steps - 1000) {
      vx += s.vehicle().state().vx_mps;
      w += s.vehicle().state().omega_radps;
      ++n;
    }
  }
  return (vx / n) / (w / n);
}

// Tests that the scenario's robot owns the parameters: a 0.30 m track (not Table 1's 0.24 m) driven
// with --controller core turns the radius the 0.30 m robot turns with the host speed loop — which has
// always used the scenario's geometry — and close to the kinematic v/ω = 0.6 m on near-isotropic-free
// ground (lateral_ratio 0.1: little scrub). Before, the companion and the controller converted the twist
// for a 0.24 m track: the core run turned 0.24/0.30 as fast, a 25 % wider circle.
TEST(Runner, CoreControllerTurnsTheRadiusOfTheScenariosTrack) {
  const std::string text =
      "[scenario]\nname = \"track\"\nduration_s = 6\n[robot]\ntrack_m = 0.30\nwidth_m = 0.30\n"
      "[controller]\nsend_gains = true\n[friction]\nlateral_ratio = 0.1\n[[drive]]\nduration_s = 6\nspeed_mps = 0.3\nyaw_rate_radps = 0.5\n";
  const double host = turning_radius(text, sim::ControllerLoop::kSpeedLoop);
  const double core = turning_radius(text, sim::ControllerLoop::kCore);
  std::printf("turning radius, track 0.30 m, v 0.3 m/s, yaw rate 0.5 rad/s: speed loop %.4f m, core %.4f m\n", host, core);
  EXPECT_NEAR(host, 0.6, 0.06);
  EXPECT_NEAR(core, host, 0.03 * host);
}

// Tests that the controller counts the scenario's encoder: with 720 edges per wheel turn (not 360) the
// core controller still holds 8 rad/s. Before, it assumed 180 counts per turn and drove at half speed.
TEST(Runner, CoreControllerUsesTheScenariosEncoder) {
  sim::Scenario sc = sim::load_scenario_text(
      "[scenario]\nname = \"enc\"\nduration_s = 3\n[controller]\ntype = \"core\"\nsend_gains = true\n"
      "[sensors.encoder]\ncounts_per_rev = 720\n[[drive]]\nduration_s = 3\nomega_left_radps = 8\nomega_right_radps = 8\n",
      "enc.toml");
  ASSERT_EQ(sc.sensors.encoder.counts_per_rev, 720);
  sim::Simulation s(sc, 1);
  s.run(sim::RunOptions{}, nullptr);
  EXPECT_NEAR(s.vehicle().state().wheel_speed_radps[0], 8.0, 0.4);
  EXPECT_NEAR(s.vehicle().state().wheel_speed_radps[2], 8.0, 0.4);
  // And an encoder the firmware's x2 decoding cannot divide is refused, naming the key.
  sc.sensors.encoder.counts_per_rev = 361;
  ASSERT_EQ(sim::controller_param_errors(sc).size(), 1u);
  EXPECT_NE(sim::controller_param_errors(sc)[0].find("sensors.encoder.counts_per_rev: 361"), std::string::npos);
  EXPECT_THROW(sim::Simulation(sc, 1), std::invalid_argument);
}

// A companion written for this test only, on the link alone (companion/, no sim/ code): AUTO and the
// host loop's PID gains (kp 2, ki 10) until acknowledged, then 6 rad/s on both sides for 1.5 s, then a
// spin in place as a twist; it records when bytes arrived.
class SpinCompanion : public companion::Companion {
 public:
  explicit SpinCompanion(const companion::RobotConfig& robot) : link_(robot) {}
  void advance(double t_s) override {
    now_s_ = t_s;
    using companion::RobotCommand;
    const bool auto_mode = link_.has_state() && link_.state().mode == core::proto::Mode::kAuto;
    if (!auto_mode && t_s - last_mode_s_ >= 0.25) {
      link_.encode(RobotCommand::set_mode(core::proto::Mode::kAuto), tx_);
      last_mode_s_ = t_s;
    }
    if (!gains_acked_ && t_s - last_gains_s_ >= 0.25) {
      link_.encode(RobotCommand::pid_gains(2.0, 10.0, 0.0), tx_);
      last_gains_s_ = t_s;
    }
    if (t_s - last_cmd_s_ >= 0.1) {
      link_.encode(t_s < 1.5 ? RobotCommand::wheel_speeds(6.0, 6.0) : RobotCommand::twist(0.0, 1.0), tx_);
      last_cmd_s_ = t_s;
    }
  }
  void take_tx(std::vector<uint8_t>& out) override {
    out.insert(out.end(), tx_.begin(), tx_.end());
    tx_.clear();
  }
  void receive(uint8_t byte, double t_s) override {
    late_ = late_ || t_s < last_rx_s_ || t_s < now_s_ - 1e-9;  // bytes in order, never before the last advance
    last_rx_s_ = t_s;
    const companion::LinkEvent e = link_.receive(byte, t_s);
    if (e == companion::LinkEvent::kTelemetry && t_s < 1.5)
      max_speed_radps_ = std::fmax(max_speed_radps_, link_.state().wheel_speed_radps[0]);
    if (e == companion::LinkEvent::kAck && link_.last_ack().acked_type == static_cast<uint8_t>(core::proto::MsgType::kSetPidGains))
      gains_acked_ = link_.last_ack().result == static_cast<uint8_t>(core::proto::AckResult::kOk);
  }
  const companion::RobotLink& link() const { return link_; }
  bool late() const { return late_; }
  bool gains_acked() const { return gains_acked_; }
  double max_speed_radps() const { return max_speed_radps_; }

 private:
  companion::RobotLink link_;
  std::vector<uint8_t> tx_;
  double now_s_ = 0, last_mode_s_ = -1e9, last_gains_s_ = -1e9, last_cmd_s_ = -1e9, last_rx_s_ = -1e9;
  double max_speed_radps_ = 0;
  bool late_ = false, gains_acked_ = false;
};

// Tests that Simulation takes its companion from outside, as it takes the controller: a test-only
// companion drives the in-process controller forward and then spins it, and sees it only through the
// link (AUTO, its wheel speeds, no frame errors).
TEST(Runner, ATestOnlyCompanionDrivesTheCoreController) {
  sim::Scenario sc = sim::load_scenario_text("[scenario]\nname = \"spin\"\nduration_s = 3\n", "spin.toml");
  sim::CoreLoopController ctl(sim::core_loop_params(sc));
  SpinCompanion comp(sim::robot_config(sc));
  sim::Simulation s(sc, 1, &ctl, &comp);
  EXPECT_EQ(s.companion(), nullptr) << "no scripted companion when one is given";
  const double yaw0 = s.vehicle().state().yaw_rad;
  for (int k = 0; k < 1500; ++k) s.step(nullptr);
  const double x_fwd = s.vehicle().state().x_m;
  EXPECT_GT(x_fwd, 0.3);
  EXPECT_GT(comp.max_speed_radps(), 5.0);
  for (int k = 0; k < 1500; ++k) s.step(nullptr);
  EXPECT_EQ(ctl.controller().mode(), core::proto::Mode::kAuto);
  EXPECT_GT(s.vehicle().state().yaw_rad - yaw0, 0.3) << "the spin turned it counter-clockwise";
  EXPECT_LT(std::hypot(s.vehicle().state().x_m - x_fwd, s.vehicle().state().y_m), 0.2) << "a spin in place, after the stop";
  ASSERT_TRUE(comp.link().has_state());
  EXPECT_EQ(comp.link().state().mode, core::proto::Mode::kAuto);
  EXPECT_GT(comp.link().health().telemetry_frames, 50u);
  EXPECT_EQ(comp.link().health().frame_errors, 0u);
  EXPECT_LT(comp.link().telemetry_age_s(3.0), 0.1);
  EXPECT_FALSE(comp.late());
  EXPECT_TRUE(comp.gains_acked());
  // A companion has nothing to talk to in the scripted mode.
  SpinCompanion idle(sim::robot_config(sc));
  EXPECT_THROW(sim::Simulation(sc, 1, nullptr, &idle), std::invalid_argument);
}

}  // namespace

namespace {

// A rover standing still for one revolution of the scanner (7 s) on flat ground with a ramp 0.8 m
// ahead climbing 0.5 m over 1 m; `extra` is appended to the scenario.
sim::Scenario ramp_scenario(const std::string& extra) {
  const std::string toml = R"([scenario]
name = "ramp_ahead"
duration_s = 7.2
[terrain]
type = "shapes"
origin_x_m = -3.0
origin_y_m = -3.0
cell_m = 0.05
cols = 141
rows = 121
[[terrain.shape]]
kind = "ramp"
x_m = 0.8
y_m = 0.0
length_m = 1.0
width_m = 3.0
rise_m = 0.5
plateau_length_m = 1.0
[[drive]]
duration_s = 7.2
hold = true
)" + extra;
  return sim::load_scenario_text(toml, "ramp_ahead.toml");
}

}  // namespace

// Tests that terrain rising into the beam returns a range, with the host loop and with core::Controller
// in the loop: the scans pointing ahead land on the ramp (the axis, 0.2 m up, meets it at x = 1.2 m),
// those pointing back over the flat ground see nothing. The thin 2D ray of before saw no terrain.
TEST(Runner, ScannerSeesTerrainRisingIntoTheBeam) {
  for (const char* controller : {"speed_loop", "core"}) {
    const sim::Scenario s = ramp_scenario(std::string("[controller]\ntype = \"") + controller + "\"\n");
    Collect c;
    sim::run_scenario(s, {}, &c);
    ASSERT_GT(c.scans.size(), 150u) << controller;
    int ahead = 0, on_ramp = 0, behind_valid = 0;
    for (const auto& sc : c.scans) {
      if (std::fabs(sc.beam_yaw_B_rad) < 0.15) {
        ++ahead;
        on_ramp += sc.valid && sc.hit_x_m > 0.8 && sc.hit_x_m < 1.3;
      }
      behind_valid += std::fabs(sc.beam_yaw_B_rad) > 2.0 && sc.valid;
    }
    EXPECT_GE(ahead, 3) << controller;  // 8 with the host loop, 4 with core (its scan is slower)
    EXPECT_EQ(on_ramp, ahead) << controller;
    EXPECT_EQ(behind_valid, 0) << controller;
  }
}

// Tests sensors.range.mount_pitch_rad on flat ground: level, the floor is never a target (grazing,
// too little signal); tilted down 0.35 rad it is, all round, nearer than h / sin(pitch) = 0.58 m.
TEST(Runner, MountPitchBringsTheFloorIntoTheBeam) {
  const std::string base = R"([scenario]
name = "floor"
duration_s = 7.2
[[drive]]
duration_s = 7.2
hold = true
)";
  Collect level, down;
  sim::run_scenario(sim::load_scenario_text(base, "floor.toml"), {}, &level);
  sim::run_scenario(sim::load_scenario_text(base + "[sensors.range]\nmount_pitch_rad = 0.35\n", "floor.toml"), {}, &down);
  ASSERT_GT(level.scans.size(), 150u);
  ASSERT_EQ(down.scans.size(), level.scans.size());
  for (const auto& sc : level.scans) EXPECT_FALSE(sc.valid);
  for (const auto& sc : down.scans) {
    EXPECT_TRUE(sc.valid);
    EXPECT_GT(sc.range_m, 0.35);
    EXPECT_LT(sc.range_m, 0.2 / std::sin(0.35));
  }
  EXPECT_THROW(sim::load_scenario_text(base + "[sensors.range]\nmount_height_m = nan\n", "floor.toml"), sim::ScenarioError);
  EXPECT_THROW(sim::load_scenario_text(base + "[sensors.range]\nfov_rad = 2\n", "floor.toml"), sim::ScenarioError);
}
