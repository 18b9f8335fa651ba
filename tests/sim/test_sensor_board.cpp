// Tests of the simulated sensor board (sim/sensors/sensor_board.h) and of its bytes reaching a companion in a run.
#include "sim/sensors/sensor_board.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "companion/board_link.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"

namespace {

using core::board_proto::ProbeQuality;

// Steps a board at 1 kHz at a fixed place for duration_s, the companion's end decoding what it sends.
struct BoardBench {
  sim::Fields fields;
  sim::SimSensorBoard board;
  companion::BoardLink link;
  sim::SensorBoardTruth truth;
  double t = 0;
  explicit BoardBench(const sim::Fields& f, uint64_t seed = 1)
      : fields(f), board(sim::SimSensorBoardParams{}, &fields, seed) {}
  void run(double duration_s) {
    std::vector<uint8_t> tx;
    const long n = std::lround(duration_s * 1000);
    for (long k = 0; k < n; ++k) {
      t += 0.001;
      tx.clear();
      link.take_tx(tx);
      for (uint8_t b : tx) board.downlink(b, t);
      board.step(t, truth);
      uint8_t b;
      double tr;
      while (board.take_uplink(t, &b, &tr)) link.receive(b, tr);
    }
  }
};

sim::SampleSite water_site() {
  sim::SampleSite s;
  s.name = "drift floor water";
  s.kind = sim::SiteKind::kWater;
  s.position_W_m = Eigen::Vector2d(10.0, 0.0);
  s.ph = 4.5;
  s.conductivity_us_cm = 2200;
  s.temperature_c = 12.0;
  return s;
}

}  // namespace

// Tests the probe at a water site (mine_gallery's, at 12 °C in 18 °C air): the result arrives the
// documented 18 s after the command (lower 2 s, settle 15 s, read 1 s) and reads the site within the
// sensors' accuracy (pH ±0.1 for the DFRobot-class pH board, EC ±5 %, temperature ±0.5 °C for the DS18B20),
// flagged valid and water; the same command 2 m away from the site reads no contact.
TEST(SimSensorBoard, ProbeReadsTheSiteWithinTheSensorsAccuracy) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    sim::Fields f;
    f.add_sample_site(water_site());
    BoardBench b(f, seed);
    b.truth.position_W_m = Eigen::Vector3d(10.2, 0.1, 0.0);
    b.truth.temperature_c = 18.0;
    b.run(1.0);
    b.link.probe_sample(5);
    b.run(17.9);
    EXPECT_EQ(b.link.health().probe_results, 0u);
    EXPECT_TRUE(b.board.probe_in_sample());
    b.run(0.3);
    ASSERT_EQ(b.link.health().probe_results, 1u) << "seed " << seed;
    const companion::ProbeSample& p = b.link.last_probe();
    EXPECT_EQ(p.sample_id, 5);
    EXPECT_NEAR(p.duration_s, 18.0, 0.02);
    EXPECT_TRUE(p.valid);
    EXPECT_TRUE(p.quality & core::board_proto::kProbeWater);
    EXPECT_NEAR(p.ph, 4.5, 0.1) << "seed " << seed;
    EXPECT_NEAR(p.conductivity_us_cm, 2200, 0.05 * 2200) << "seed " << seed;
    EXPECT_NEAR(p.temperature_c, 12.0, 0.5) << "seed " << seed;
    EXPECT_GT(p.moisture_pct, 95.0);
    b.run(2.5);
    EXPECT_EQ(b.board.probe_position(), 0.0);
    EXPECT_EQ(b.link.state().probe_state, core::board_proto::ProbeState::kUp);
  }
  sim::Fields f;
  f.add_sample_site(water_site());
  BoardBench dry(f);
  dry.truth.position_W_m = Eigen::Vector3d(12.5, 0.0, 0.0);
  dry.run(0.5);
  dry.link.probe_sample(6);
  dry.run(18.5);
  ASSERT_EQ(dry.link.health().probe_results, 1u);
  EXPECT_FALSE(dry.link.last_probe().valid);
  EXPECT_TRUE(dry.link.last_probe().quality & core::board_proto::kProbeNoContact);
}

// Tests the gas cells and the INA219 through the board: O2 at 19.0 % and H2S at 12 ppm (after 90 s, seven
// H2S time constants) read within ±0.2 % and ±0.5 ppm; the battery within 4 mV and 10 mA; ten telemetry
// frames a second, none lost or malformed.
TEST(SimSensorBoard, GasAndBatteryReachTheCompanion) {
  sim::Fields f;
  BoardBench b(f);
  b.truth.oxygen_vol_pct = 19.0;
  b.truth.h2s_ppm = 12.0;
  b.truth.bus_voltage_v = 12.95;
  b.truth.bus_current_a = 2.5;
  b.run(90.0);
  const companion::BoardState& s = b.link.state();
  EXPECT_NEAR(s.o2_vol_pct, 19.0, 0.2);
  EXPECT_NEAR(s.h2s_ppm, 12.0, 0.5);
  EXPECT_NEAR(s.battery_voltage_v, 12.95, 0.004);
  EXPECT_NEAR(s.battery_current_a, 2.5, 0.01);
  EXPECT_NEAR(static_cast<double>(b.link.health().telemetry), 900.0, 2.0);
  EXPECT_EQ(b.link.health().rx.crc_errors + b.link.health().rx.truncated, 0);
  EXPECT_EQ(b.link.health().rx.seq_gaps, 0);
}

namespace {

// A companion for the test: the scenario's scripted drive, and the board's end — a motion hint from every
// new robot telemetry (setpoints, measured speeds, duty), its frames decoded.
class HintingCompanion : public companion::Companion {
 public:
  explicit HintingCompanion(const sim::Scenario& s) : inner_(params(s), sim::robot_config(s), s.drive) {}
  void advance(double t_s) override {
    inner_.advance(t_s);
    const companion::RobotLink& l = inner_.link();
    if (l.has_state() && l.state().received_s > last_hint_s_) {
      last_hint_s_ = l.state().received_s;
      board_.motion_hint_from(l.state());
    }
  }
  void take_tx(std::vector<uint8_t>& out) override { inner_.take_tx(out); }
  void receive(uint8_t byte, double t_s) override { inner_.receive(byte, t_s); }
  void receive_board(uint8_t byte, double t_s) override {
    const uint16_t before = board_.has_state() ? board_.state().seismic_events : 0;
    board_.receive(byte, t_s);
    if (board_.has_state() && board_.state().seismic_events != before) triggers_s.push_back(board_.state().last_trigger_s);
  }
  void take_board_tx(std::vector<uint8_t>& out) override { board_.take_tx(out); }
  const companion::BoardLink& board() const { return board_; }
  std::vector<double> triggers_s;  // companion time of each board trigger

 private:
  static sim::ScriptedCompanion::Params params(const sim::Scenario& s) {
    sim::ScriptedCompanion::Params cp;
    cp.command_period_s = s.controller.command_period_s;
    cp.scan = s.sensors.scanner_enabled;
    cp.send_gains = s.controller.send_gains;
    cp.kp = s.speed_loop.pid.gains.kp;
    cp.ki = s.speed_loop.pid.gains.ki;
    cp.kd = s.speed_loop.pid.gains.kd;
    return cp;
  }
  sim::ScriptedCompanion inner_;
  companion::BoardLink board_;
  double last_hint_s_ = -1;
};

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

struct BoardRun {
  std::vector<double> triggers_s;
  std::vector<double> arrivals_s;
  sim::RunSummary summary;
  uint64_t companion_telemetry = 0;
};

BoardRun run_with_board(const sim::Scenario& s, uint64_t seed) {
  sim::CoreLoopController ctl(sim::core_loop_params(s));
  HintingCompanion comp(s);
  sim::Simulation simulation(s, seed, &ctl, &comp);
  BoardRun r;
  const auto& events = s.fields->seismic_events();
  size_t next = 0;
  sim::RunOptions o;
  o.on_step = [&] {
    const sim::VehicleState& v = simulation.vehicle().state();
    while (next < events.size() && v.time_s >= events[next].t0_s) {
      r.arrivals_s.push_back(sim::seismic_arrival_s(events[next], Eigen::Vector3d(v.x_m, v.y_m, v.z_m)));
      ++next;
    }
  };
  r.summary = simulation.run(o, nullptr);
  r.triggers_s = comp.triggers_s;
  r.companion_telemetry = comp.board().health().telemetry;
  return r;
}

}  // namespace

// Tests the whole path in a run of mine_gallery with core::Controller in the loop: the board's frames
// reach the companion on their own channel (ten a second, none malformed), and its trigger — gated by the
// companion's motion hints, the board knowing the rover only through them — detects the scripted rock
// burst (M 1.5 at 35 s, while the rover spins) once, within 0.8 s of its arrival (the host detector's
// bound, tests/sim/test_runner.cpp), for three seeds; without the event it stays silent over the whole
// drive (starts, spins, the mud, the hold).
TEST(SimSensorBoard, MineGalleryBurstDetectedOnTheBoardAndNothingElse) {
  const sim::Scenario with = sim::load_scenario("mine_gallery");
  const sim::Scenario without = sim::load_scenario_text(without_events(sim::embedded_scenario_text("mine_gallery")),
                                                        "mine_gallery_no_events.toml");
  ASSERT_EQ(with.fields->seismic_events().size(), 1u);
  ASSERT_TRUE(without.fields->seismic_events().empty());
  double worst = 0;
  for (uint64_t seed : {1u, 2u, 3u}) {
    const BoardRun r = run_with_board(with, seed);
    EXPECT_NEAR(static_cast<double>(r.summary.board_telemetry), 600.0, 2.0);
    EXPECT_EQ(r.summary.board_telemetry, r.companion_telemetry);
    EXPECT_EQ(r.summary.board_frame_errors, 0u);
    EXPECT_EQ(r.summary.board_seq_gaps, 0u);
    ASSERT_EQ(r.arrivals_s.size(), 1u);
    ASSERT_EQ(r.triggers_s.size(), 1u) << "seed " << seed;
    EXPECT_EQ(r.summary.board_seismic_triggers, 1u);
    const double latency = r.triggers_s[0] - r.arrivals_s[0];
    EXPECT_GE(latency, 0.0) << "seed " << seed;
    EXPECT_LE(latency, 0.8) << "seed " << seed;
    worst = std::fmax(worst, latency);
    const BoardRun quiet = run_with_board(without, seed);
    EXPECT_TRUE(quiet.triggers_s.empty()) << "seed " << seed << ": first false trigger at "
                                          << (quiet.triggers_s.empty() ? 0.0 : quiet.triggers_s[0]) << " s";
  }
  std::printf("board seismic latency on mine_gallery: worst %.2f s over 3 seeds\n", worst);
}

// Tests that the board is absent without a controller in the loop and when [sensor_board] disables it.
TEST(SimSensorBoard, DisabledOrScriptedRunsHaveNoBoard) {
  sim::Scenario s = sim::load_scenario("mine_gallery");
  sim::Simulation scripted(s, 1);
  EXPECT_EQ(scripted.sensor_board(), nullptr);
  s.sensor_board.enabled = false;
  sim::CoreLoopController ctl(sim::core_loop_params(s));
  sim::Simulation off(s, 1, &ctl);
  EXPECT_EQ(off.sensor_board(), nullptr);
}

// Tests the board's trigger on the events the host detector's test adds to mine_gallery's drive
// (tests/sim/test_runner.cpp, SeismicEventsAtOtherTimesAndDistancesAreDetected): five events at other times
// (driving up the drift, in the mud, in the chamber, late in the second spin, in the hold), magnitudes
// 1.0–3.8 and distances 39 m–1.6 km — each detected once within 0.8 s of its arrival, nothing else.
TEST(SimSensorBoard, EventsAtOtherTimesAndDistancesAreDetectedOnTheBoard) {
  const std::string text = without_events(sim::embedded_scenario_text("mine_gallery")) + R"(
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
  double worst = 0;
  for (uint64_t seed : {1u, 2u, 3u}) {
    const BoardRun r = run_with_board(s, seed);
    ASSERT_EQ(r.arrivals_s.size(), 5u);
    EXPECT_EQ(r.triggers_s.size(), 5u) << "seed " << seed;
    for (double a : r.arrivals_s) {
      double latency = NAN;
      for (double t : r.triggers_s)
        if (t >= a && t <= a + 0.8) latency = t - a;
      EXPECT_FALSE(std::isnan(latency)) << "seed " << seed << ": event arriving at " << a << " s not detected in 0.8 s";
      if (!std::isnan(latency)) worst = std::fmax(worst, latency);
    }
  }
  std::printf("board seismic latency, mine_gallery with five other events: worst %.2f s over 3 seeds\n", worst);
}
