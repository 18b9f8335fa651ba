// Tests of sim/sensor_vibration: ring buffer, window sums, RMS/peak of |f| − g, and STA/LTA.
#include "sim/sensors/sensor_vibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include "sim/world/fields.h"
#include "sim/sensors/sensor_common.h"
#include "sim/sensors/sensor_imu.h"

namespace {

using Eigen::Vector3d;
constexpr double kG = 9.80665;
constexpr double kTwoPi = 6.283185307179586476925;

// Tests FIFO order, eviction once full, and bounds checking.
TEST(SensorVibration, RingBufferFifo) {
  sim::RingBuffer b(3);
  bool ev = true;
  b.push(1.0, &ev);
  EXPECT_FALSE(ev);
  b.push(2.0);
  b.push(3.0);
  EXPECT_TRUE(b.full());
  EXPECT_EQ(b.push(4.0, &ev), 1.0);
  EXPECT_TRUE(ev);
  EXPECT_EQ(b.at(0), 2.0);
  EXPECT_EQ(b.at(2), 4.0);
  EXPECT_THROW(b.at(3), std::out_of_range);
  EXPECT_THROW(sim::RingBuffer(0), std::invalid_argument);
  b.clear();
  EXPECT_EQ(b.size(), 0u);
}

// Tests that the running window sum equals a direct sum of the last N values after many pushes.
TEST(SensorVibration, WindowSumMatchesDirectSum) {
  sim::WindowSum w(7);
  sim::SensorRandom r(1);
  std::vector<double> all;
  for (int i = 0; i < 10005; ++i) {
    const double x = 1e6 * r.uniform() - 5e5;
    all.push_back(x);
    w.push(x);
  }
  double direct = 0.0;
  for (std::size_t i = all.size() - 7; i < all.size(); ++i) direct += all[i];
  EXPECT_NEAR(w.sum(), direct, 1e-6);
}

// Tests RMS and peak for vertical sinusoidal vibration: RMS = A/√2 over whole periods, peak = A.
TEST(SensorVibration, RmsAndPeakOfVerticalSine) {
  sim::VibrationParams p;
  p.window_samples = 100;  // 1 s at 100 Hz = 5 periods of 5 Hz
  sim::VibrationMonitor m(p);
  const double a = 0.8;
  for (int k = 0; k < 300; ++k) {
    const double t = 0.01 * k;
    EXPECT_TRUE(m.push(Vector3d(0.0, 0.0, kG + a * std::sin(kTwoPi * 5.0 * t))));
  }
  EXPECT_TRUE(m.window_full());
  EXPECT_NEAR(m.rms_mps2(), a / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(m.peak_mps2(), a, 1e-9);  // sample at t = 0.05 + 0.2 j hits the crest
  // After the vibration stops, the window empties of it.
  for (int k = 0; k < 100; ++k) m.push(Vector3d(0.0, 0.0, kG));
  EXPECT_NEAR(m.rms_mps2(), 0.0, 1e-9);
  EXPECT_EQ(m.peak_mps2(), 0.0);
}

// Tests that magnitude-minus-gravity sees a lateral shake only at second order: √(g² + A²) − g.
TEST(SensorVibration, LateralShakeIsSecondOrder) {
  sim::VibrationMonitor m(sim::VibrationParams{});
  m.push(Vector3d(1.0, 0.0, kG));
  EXPECT_NEAR(m.peak_mps2(), std::sqrt(kG * kG + 1.0) - kG, 1e-12);  // 0.0508 m/s² for 1 m/s²
  EXPECT_FALSE(m.push(Vector3d(std::nan(""), 0.0, kG)));             // skipped
  EXPECT_EQ(m.samples(), 1u);
  EXPECT_THROW(sim::VibrationMonitor(sim::VibrationParams{0, kG}), std::invalid_argument);
}

// Feeds 100 Hz noise (σ) with an optional burst and returns the first trigger time (−1 if none).
double first_trigger(sim::StaLtaTrigger& tr, double seconds, double sigma, double burst_start, double burst_len,
                     double burst_amp, uint64_t seed, double* release_s = nullptr) {
  sim::SensorRandom r(seed);
  double first = -1.0;
  bool was_on = false;
  for (int k = 0; k < static_cast<int>(seconds * 100.0); ++k) {
    const double t = 0.01 * k;
    double x = r.gaussian(sigma);
    if (t >= burst_start && t < burst_start + burst_len) x += burst_amp * std::sin(kTwoPi * 8.0 * t);
    const bool on = tr.push(x);
    if (on && first < 0) first = t;
    if (was_on && !on && release_s != nullptr && *release_s < 0) *release_s = t;
    was_on = on;
  }
  return first;
}

// Tests that STA/LTA triggers on a synthetic quake inside the event window, and releases after it.
TEST(SensorStaLta, TriggersOnSyntheticEvent) {
  sim::StaLtaTrigger tr(sim::StaLtaParams{});  // 0.5 s / 10 s, on 4, off 1.5
  double release = -1.0;
  const double t_on = first_trigger(tr, 120.0, 0.02, 60.0, 3.0, 0.5, 3, &release);
  EXPECT_GE(t_on, 60.0);
  EXPECT_LT(t_on, 60.5);  // within the short window of the onset
  EXPECT_EQ(tr.events(), 1u);
  EXPECT_GT(release, 63.0);
  EXPECT_LT(release, 80.0);
  EXPECT_FALSE(tr.triggered());
}

// Tests that STA/LTA stays quiet on 30 minutes of stationary Gaussian noise.
TEST(SensorStaLta, QuietOnNoise) {
  sim::StaLtaTrigger tr(sim::StaLtaParams{});
  EXPECT_LT(first_trigger(tr, 1800.0, 0.02, 0.0, 0.0, 0.0, 4), 0.0);
  EXPECT_EQ(tr.events(), 0u);
  EXPECT_GT(tr.ratio(), 0.3);  // the ratio is alive (≈ 1), not stuck at 0
  EXPECT_LT(tr.ratio(), 3.0);
}

// Tests that the trigger is silent until both windows are full, then compares the STA with the LTA of the
// samples before it (a delayed LTA): the onset does not raise the LTA it is compared with.
TEST(SensorStaLta, WaitsForLongWindow) {
  sim::StaLtaParams p;
  p.sample_rate_hz = 10.0;
  p.sta_window_s = 1.0;
  p.lta_window_s = 5.0;
  sim::StaLtaTrigger tr(p);
  EXPECT_EQ(tr.sta_samples(), 10u);
  EXPECT_EQ(tr.lta_samples(), 50u);
  // 50 samples of 1 then 10 of 10: nothing happens until the 60th sample fills the LTA.
  for (int k = 0; k < 59; ++k) {
    EXPECT_FALSE(tr.push(k < 50 ? 1.0 : 10.0));
    EXPECT_EQ(tr.ratio(), 0.0);
  }
  // On energy x²: STA = 10·100/10 = 100, LTA = 50·1/50 = 1: ratio 100. (An LTA that overlapped the STA
  // would be (40·1 + 10·100)/50 = 20.8, ratio 4.8.)
  EXPECT_TRUE(tr.push(10.0));
  EXPECT_NEAR(tr.ratio(), 100.0, 1e-9);
  EXPECT_TRUE(tr.rising_edge());
  tr.reset();
  EXPECT_FALSE(tr.triggered());
  EXPECT_EQ(tr.ratio(), 0.0);
  EXPECT_EQ(tr.events(), 1u);
}

// Tests that with an LTA floor the ratio is live once the LTA holds one STA length, and that the floor
// bounds the denominator: a silent input then a small step gives STA/floor, not infinity.
TEST(SensorStaLta, FloorBoundsTheLta) {
  sim::StaLtaParams p;
  p.sample_rate_hz = 10.0;
  p.sta_window_s = 1.0;
  p.lta_window_s = 5.0;
  p.lta_floor = 0.25;
  sim::StaLtaTrigger tr(p);
  for (int k = 0; k < 19; ++k) tr.push(0.0);
  EXPECT_EQ(tr.ratio(), 0.0);  // LTA holds 9 < 10 samples
  tr.push(0.0);
  EXPECT_EQ(tr.ratio(), 0.0);  // live: 0 / max(0, 0.25)
  for (int k = 0; k < 10; ++k) tr.push(0.8);
  EXPECT_NEAR(tr.ratio(), 0.64 / 0.25, 1e-12);  // 2.56 < 4: no trigger
  EXPECT_FALSE(tr.triggered());
}

// Tests that inconsistent parameters are rejected.
TEST(SensorStaLta, BadParamsRejected) {
  sim::StaLtaParams p;
  p.lta_window_s = 0.2;  // shorter than STA
  EXPECT_THROW(sim::StaLtaTrigger{p}, std::invalid_argument);
  p = sim::StaLtaParams{};
  p.on_ratio = 1.0;  // below off
  EXPECT_THROW(sim::StaLtaTrigger{p}, std::invalid_argument);
  p = sim::StaLtaParams{};
  p.sta_window_s = 0.001;  // rounds to 0 samples at 100 Hz
  EXPECT_THROW(sim::StaLtaTrigger{p}, std::invalid_argument);
  p = sim::StaLtaParams{};
  p.lta_floor = -1.0;
  EXPECT_THROW(sim::StaLtaTrigger{p}, std::invalid_argument);
}

// --- Band-pass -----------------------------------------------------------------------------------------

std::complex<double> response(const sim::Biquad& q, double f_hz, double rate_hz) {
  const std::complex<double> z1 = std::polar(1.0, -kTwoPi * f_hz / rate_hz);  // z^-1
  return (q.b0 + q.b1 * z1 + q.b2 * z1 * z1) / (1.0 + q.a1 * z1 + q.a2 * z1 * z1);
}

// Tests the Butterworth sections: unit gain in the pass band, −3 dB at the cutoff, 0 at the other end,
// and −40 dB/decade (a factor 1/100 a decade away).
TEST(SensorBandPass, ButterworthResponses) {
  const sim::Biquad lp = sim::butterworth_lowpass(10.0, 100.0), hp = sim::butterworth_highpass(5.0, 100.0);
  EXPECT_NEAR(std::abs(response(lp, 0.0, 100.0)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(response(lp, 10.0, 100.0)), 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(std::abs(response(lp, 50.0, 100.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(response(hp, 0.0, 100.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(response(hp, 5.0, 100.0)), 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(std::abs(response(hp, 50.0, 100.0)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(response(hp, 0.5, 100.0)), 0.01, 0.001);
  EXPECT_THROW(sim::butterworth_lowpass(50.0, 100.0), std::invalid_argument);
  EXPECT_THROW(sim::butterworth_highpass(0.0, 100.0), std::invalid_argument);
  // settle_to: a constant input gives its steady output at once.
  sim::Biquad q = lp;
  q.settle_to(9.8);
  EXPECT_NEAR(q.step(9.8), 9.8, 1e-12);
  q = hp;
  q.settle_to(9.8);
  EXPECT_NEAR(q.step(9.8), 0.0, 1e-12);
}

// --- Seismic detector ----------------------------------------------------------------------------------

// A standing or driving rover's accelerometer: gravity on z, optional extra specific force, white noise of
// the detector's modelled σ on each axis; returns the time of the first trigger (−1 if none).
struct Feed {
  sim::SeismicDetector det;
  sim::SensorRandom rng;
  double t = 0.0;
  explicit Feed(const sim::SeismicDetectorParams& p = sim::SeismicDetectorParams{}, uint64_t seed = 7) : det(p), rng(seed) {}
  double run(double seconds, const std::function<Vector3d(double)>& extra, double cmd = 0.0, double measured = 0.0,
             bool powered = false) {
    double first = -1.0;
    const double sigma = det.params().accel_noise_std_mps2;
    for (int k = 0, n = static_cast<int>(std::lround(seconds * 100.0)); k < n; ++k, t += 0.01) {
      const Vector3d f = Vector3d(0, 0, kG) + extra(t) +
                         Vector3d(rng.gaussian(sigma), rng.gaussian(sigma), rng.gaussian(sigma));
      det.push(f.x(), f.y(), f.z(), cmd, cmd, measured, powered);
      if (det.rising_edge() && first < 0) first = t;
    }
    return first;
  }
};
Vector3d quiet(double) { return Vector3d::Zero(); }
// A decaying 10 Hz sine from t_a on z (the fields' event shape), amplitude a (m/s²), τ = 1 s.
std::function<Vector3d(double)> burst(double t_a, double a, double f_hz = 10.0) {
  return [=](double t) {
    return t < t_a ? Vector3d::Zero() : Vector3d(0, 0, a * std::exp(-(t - t_a)) * std::sin(kTwoPi * f_hz * (t - t_a)));
  };
}

// Tests that the LTA floor is the band-passed energy of the modelled noise: pure noise averages to it.
TEST(SeismicDetector, NoiseFloorIsTheBandPassedNoiseEnergy) {
  sim::SeismicDetectorParams p;
  const double gain = sim::seismic_band_noise_gain(p);
  // A 5–40 Hz band of a 0–50 Hz white noise keeps roughly 35/50 of its power; the filter slopes add a bit.
  EXPECT_GT(gain, 0.6);
  EXPECT_LT(gain, 0.85);
  sim::SeismicDetector det(p);
  EXPECT_NEAR(det.noise_energy_per_axis_mps2_sq(), p.accel_noise_std_mps2 * p.accel_noise_std_mps2 * gain, 1e-15);
  // Measured: 10 minutes of standing noise never trigger, and the ratio hovers near 1.
  Feed feed(p, 11);
  EXPECT_LT(feed.run(600.0, quiet), 0.0);
  EXPECT_GT(feed.det.ratio(), 0.6);
  EXPECT_LT(feed.det.ratio(), 1.6);
}

// Tests that a standing rover detects a 0.2 m/s² 10 Hz burst (its STA over the first 0.5 s is about 7× the
// band-passed noise energy of 0.0014 (m/s²)²) within 0.8 s of its arrival, and releases afterwards.
TEST(SeismicDetector, DetectsABurstWhileStanding) {
  Feed feed;
  const double t_on = feed.run(30.0, burst(20.0, 0.2));
  EXPECT_GE(t_on, 20.0);
  EXPECT_LE(t_on, 20.8);
  EXPECT_EQ(feed.det.events(), 1u);
  EXPECT_FALSE(feed.det.triggered());
}

// Tests that the rover's own start — a 2 m/s² surge with the command — never triggers: the command
// disarms at once, and the detector re-arms settle_s after the commands stop changing.
TEST(SeismicDetector, OwnAccelerationIsGatedOut) {
  Feed feed;
  EXPECT_LT(feed.run(15.0, quiet), 0.0);
  EXPECT_TRUE(feed.det.armed());
  // The command steps to 8 rad/s; the chassis surges for 0.4 s (broadband: a step of specific force).
  const double start = feed.t;
  EXPECT_LT(feed.run(0.4, [](double) { return Vector3d(2.0, 0, 0); }, 8.0, 4.0), 0.0);
  EXPECT_FALSE(feed.det.armed());
  EXPECT_LT(feed.run(1.0, quiet, 8.0, 8.0), 0.0);
  EXPECT_FALSE(feed.det.armed());  // 1.0 s < settle_s = 1.5 s after the measured speed stopped changing
  EXPECT_LT(feed.run(1.0, quiet, 8.0, 8.0), 0.0);
  EXPECT_TRUE(feed.det.armed());
  EXPECT_FALSE(feed.det.standing());
  // Driving steadily, a strong burst is still detected (at the higher driving on-ratio).
  const double t_on = feed.run(5.0, burst(feed.t + 1.0, 0.3), 8.0, 8.0);
  EXPECT_GT(t_on, start + 3.4);
  EXPECT_EQ(feed.det.events(), 1u);
}

// Tests that a knock — a sudden 3 m/s² step of specific force while the wheels stand and the commands are
// 0 (a slide, a bump) — is vetoed as the rover's own motion; without the veto and the confirmation time
// the same knock triggers.
TEST(SeismicDetector, KnockIsVetoed) {
  auto knock = [](double t) { return t < 12.0 ? Vector3d::Zero() : Vector3d(3.0, 0, 0); };
  Feed with;
  EXPECT_LT(with.run(20.0, knock), 0.0);
  sim::SeismicDetectorParams p;
  p.own_motion_mps2 = 1e9;
  p.confirm_s = 0.0;
  Feed without(p);
  EXPECT_GE(without.run(20.0, knock), 12.0);
}

// Tests that powered motors (a hold controller pushing against a slope) are not "standing": switching them
// on disarms the horizontal channel at once (motor torque shakes the chassis in the plane of the wheels)
// but not the vertical one, the horizontal channel re-arms settle_s later, and the on-ratio is the driving
// one. Before, each switch of a motor emptied both channels: the firmware's hold, which pulses the motors
// every 0.2 s, kept the detector disarmed for 90 % of mine_gallery's hold.
TEST(SeismicDetector, PoweredMotorsAreNotStanding) {
  Feed feed;
  feed.run(15.0, quiet);
  EXPECT_TRUE(feed.det.armed());
  EXPECT_TRUE(feed.det.horizontal_armed());
  EXPECT_TRUE(feed.det.standing());
  feed.run(0.01, quiet, 0.0, 0.0, true);
  EXPECT_TRUE(feed.det.armed());
  EXPECT_FALSE(feed.det.horizontal_armed());
  EXPECT_FALSE(feed.det.standing());
  feed.run(1.6, quiet, 0.0, 0.0, true);
  EXPECT_TRUE(feed.det.horizontal_armed());
  EXPECT_FALSE(feed.det.standing());
}

// Tests that a still rover whose hold controller pulses the motors (10 ms every 0.2 s, each a 0.3 m/s²
// jolt along x) neither triggers on the jolts nor misses a 0.2 m/s² vertical burst among them (within
// 0.8 s). Before, each pulse disarmed both channels and the burst was missed.
TEST(SeismicDetector, HoldPulsesDoNotBlindTheVerticalChannel) {
  auto pulsing = [](double t) { return std::fmod(t, 0.2) < 0.01 - 1e-9; };
  auto run = [&](Feed& feed, double seconds, const std::function<Vector3d(double)>& extra) {
    double first = -1.0;
    for (int k = 0, n = static_cast<int>(std::lround(seconds * 100.0)); k < n; ++k) {
      const double t = feed.t;
      const bool on = pulsing(t);
      const double r = feed.run(0.01, [&](double u) { return Vector3d(extra(u) + Vector3d(on ? 0.3 : 0.0, 0, 0)); }, 0.0,
                                0.0, on);
      if (r >= 0.0 && first < 0.0) first = r;
    }
    return first;
  };
  Feed quiet_hold;
  EXPECT_LT(run(quiet_hold, 60.0, quiet), 0.0);
  Feed feed;
  const double t_on = run(feed, 30.0, burst(20.0, 0.2));
  EXPECT_GE(t_on, 20.0);
  EXPECT_LE(t_on, 20.8);
  EXPECT_EQ(feed.det.events(), 1u);
}

// A decaying 10 Hz sine from t_a along `direction` (unit), amplitude a (m/s²), τ = 1 s.
std::function<Vector3d(double)> burst_along(double t_a, double a, const Vector3d& direction) {
  return [=](double t) {
    return t < t_a ? Vector3d::Zero() : Vector3d(direction * a * std::exp(-(t - t_a)) * std::sin(kTwoPi * 10.0 * (t - t_a)));
  };
}
// The firmware speed loop's chassis shaking while the rover drives (--controller core): in the plane of
// the wheels, at the event band — surge along x of ±0.35 m/s² at 8 Hz and a lateral ±0.15 m/s² at 9.5 Hz.
Vector3d drive_shake(double t) {
  return Vector3d(0.35 * std::sin(kTwoPi * 8.0 * t), 0.15 * std::sin(kTwoPi * 9.5 * t + 1.0), 0.0);
}

// Tests that horizontal shaking of the rover's own drive at the event's frequency, 40× the noise energy,
// neither triggers by itself (60 s) nor masks a 0.2 m/s² vertical burst, detected within 0.8 s: the
// vertical channel has its own LTA. With one channel for all three axes the burst's STA/LTA stayed near 1.3.
TEST(SeismicDetector, HorizontalShakingDoesNotMaskAVerticalBurst) {
  Feed quiet_drive;
  EXPECT_LT(quiet_drive.run(60.0, drive_shake, 8.0, 8.0), 0.0);
  Feed feed;
  const auto shake_and_burst = [b = burst(20.0, 0.2)](double t) { return Vector3d(drive_shake(t) + b(t)); };
  const double t_on = feed.run(30.0, shake_and_burst, 8.0, 8.0);
  EXPECT_GE(t_on, 20.0);
  EXPECT_LE(t_on, 20.8);
  EXPECT_EQ(feed.det.events(), 1u);
}

// Tests that horizontal shaking that grows after a start — the firmware loop's surge building up over 4 s
// to ±0.35 m/s² at 8 Hz — does not trigger over 30 s of driving: the horizontal channel detects only on a
// still rover. When it detected while driving too, its LTA (from the settle time) was outgrown and it fired.
TEST(SeismicDetector, GrowingOwnShakingWhileDrivingDoesNotTrigger) {
  Feed feed;
  feed.run(15.0, quiet);
  const double start = feed.t;
  const auto growing = [start](double t) {
    return Vector3d(0.35 * std::fmin(1.0, (t - start) / 4.0) * std::sin(kTwoPi * 8.0 * t), 0.0, 0.0);
  };
  EXPECT_LT(feed.run(30.0, growing, 8.0, 8.0), 0.0);
  EXPECT_TRUE(feed.det.armed());
  EXPECT_FALSE(feed.det.horizontal_armed());
}

// Tests that a horizontal burst (a shallow ray) is detected by the horizontal channel on a standing rover.
TEST(SeismicDetector, DetectsAHorizontalBurstWhileStanding) {
  Feed feed;
  const double t_on = feed.run(30.0, burst_along(20.0, 0.2, Vector3d(0.6, 0.8, 0.0)));
  EXPECT_GE(t_on, 20.0);
  EXPECT_LE(t_on, 20.8);
  EXPECT_EQ(feed.det.events(), 1u);
  EXPECT_GT(feed.det.ratio_horizontal(), 0.0);
}

// Tests that the detector is live when it arms: a burst that arrives 1.6 s after the rover started
// (settle_s = 1.5 s) triggers within 0.8 s. When the STA/LTA were emptied at arming, the ratio was blind
// until 2.5 s after the start.
TEST(SeismicDetector, LiveWhenItArms) {
  Feed feed;
  feed.run(15.0, quiet);
  const double start = feed.t;
  const double t_on = feed.run(5.0, burst(start + 1.6, 0.3), 8.0, 8.0);
  EXPECT_GE(t_on, start + 1.6);
  EXPECT_LE(t_on, start + 1.6 + 0.8);
  EXPECT_EQ(feed.det.events(), 1u);
}

// Tests that bad parameters are rejected with the field named.
TEST(SeismicDetector, BadParamsRejected) {
  auto bad = [](auto edit) {
    sim::SeismicDetectorParams p;
    edit(p);
    EXPECT_THROW(sim::SeismicDetector{p}, std::invalid_argument);
  };
  bad([](auto& p) { p.band_high_hz = 50.0; });  // at Nyquist
  bad([](auto& p) { p.band_low_hz = 45.0; });   // above the high edge
  bad([](auto& p) { p.accel_noise_std_mps2 = -1.0; });
  bad([](auto& p) { p.settle_s = -1.0; });
  bad([](auto& p) { p.driving_on_ratio = 1.0; });  // below off_ratio
  bad([](auto& p) { p.own_motion_mps2 = 0.0; });
}

// --- Smallest detectable magnitude (docs/sensors.md) -----------------------------------------------------

// The smallest magnitude (0.1 steps) whose event, directly below a standing (or steadily driving) rover at
// hypocentral distance d (or level with it, behind it: a horizontal ray), is detected within 2 s of
// arrival with no earlier trigger, for each of 5 IMU noise seeds. The rover's accelerometer is the sim::Imu
// with its default (MPU-6050) parameters.
double smallest_magnitude(double distance_m, bool driving, bool horizontal_ray = false) {
  const sim::ImuParams imu_p;
  const sim::SeismicLaw law;
  for (double m = -2.0; m <= 6.0 + 1e-9; m += 0.1) {
    bool all = true;
    for (uint64_t seed = 1; seed <= 5 && all; ++seed) {
      sim::Imu imu(imu_p, seed, 20);
      sim::SeismicDetector det(sim::seismic_detector_params(imu_p));
      sim::SeismicEvent e;
      e.hypocentre_W_m = horizontal_ray ? Eigen::Vector3d(-distance_m, 0, 0) : Eigen::Vector3d(0, 0, -distance_m);
      e.magnitude = m;
      e.t0_s = 14.0 - distance_m / e.wave_speed_mps;  // arrival at 14 s
      const double cmd = driving ? 8.0 : 0.0;
      double first = -1.0;
      for (int k = 0; k <= 1600; ++k) {
        const double t = 0.01 * k;
        sim::ImuTruth truth;
        truth.specific_force_B_mps2 += sim::seismic_accel_mps2(e, law, Eigen::Vector3d::Zero(), t);
        if (!imu.step(t, truth)) continue;
        const Vector3d& f = imu.reading().accel_mps2;
        det.push(f.x(), f.y(), f.z(), cmd, cmd, cmd, driving);
        if (det.rising_edge() && first < 0) first = t;
      }
      all = first >= 14.0 && first <= 16.0;
    }
    if (all) return std::round(m * 10.0) / 10.0;
  }
  return NAN;
}

// Tests (and prints, for docs/sensors.md) the detection table; checks two of its cells. Regenerate with
//   build/release/tests/test_sim --gtest_filter=SeismicDetector.DetectionTable
TEST(SeismicDetector, DetectionTable) {
  std::printf("| hypocentral distance | smallest M, standing | PGA at that M | smallest M, driving steadily | "
              "smallest M, horizontal ray, standing |\n");
  std::printf("|---|---|---|---|---|\n");
  const sim::SeismicLaw law;
  double m100 = NAN, m1000 = NAN;
  for (double d : {10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0}) {
    const double standing = smallest_magnitude(d, false), driving = smallest_magnitude(d, true);
    const double horizontal = smallest_magnitude(d, false, true);
    std::printf("| %.0f m | %.1f | %.3f m/s² | %.1f | %.1f |\n", d, standing, sim::seismic_pga_mps2(law, standing, d),
                driving, horizontal);
    if (d == 100.0) m100 = standing;
    if (d == 1000.0) m1000 = standing;
  }
  // The cells quoted in docs/sensors.md.
  EXPECT_NEAR(m100, 0.9, 0.05);
  EXPECT_NEAR(m1000, 2.9, 0.05);
}

}  // namespace
