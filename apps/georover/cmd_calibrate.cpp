// georover calibrate — drive the calibration pattern with nav::CalibrationCompanion (companion layer) and
// write the fitted slip model and gyro bias; the figures that need the simulator's truth are computed here.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "apps/georover/controller_arg.h"
#include "apps/georover/options.h"
#include "apps/georover/scenario_arg.h"
#include "apps/georover/stop_signals.h"
#include "apps/georover/port_arg.h"
#include "core/kinematics.h"
#include "nav/calibration.h"
#include "nav/calibration_run.h"
#include "sim/run/runner.h"
#include "sim/scenario/scenario.h"
#ifdef GEOROVER_HAVE_HIL
#include "hil/flashed_params.h"
#include "hil/hil_controller.h"
#endif

namespace georover_cli {
namespace {

struct CalibrateArgs {
  std::string scenario;
  std::string controller = "core";
  std::string out = "calibration.toml";
  std::string firmware;
  std::optional<uint64_t> seed;
  bool json = false;
  std::string port;  // a real robot's serial port; empty: the simulator
  int baud = 115200;
};

// The simulator's own χ over the part of the pattern whose gyro readings the fit uses (the companion's
// gyro_in_fit()): the yaw increments of 1 s windows of the truth against the ideal differential-drive
// increments of the true wheel angles (mean of each side's two wheels), least squares through the origin,
// Δψ = u/χ — the model nav::fit_calibration fits to the telemetry.
class TruthChi {
 public:
  TruthChi(double wheel_radius_m, double track_m) : r_(wheel_radius_m), c_(track_m) {}
  void sample(const sim::VehicleState& v, bool recording, double t_s) {
    const double left = 0.5 * (v.wheel_angle_rad[core::kFrontLeft] + v.wheel_angle_rad[core::kRearLeft]);
    const double right = 0.5 * (v.wheel_angle_rad[core::kFrontRight] + v.wheel_angle_rad[core::kRearRight]);
    const double u = r_ * (right - left) / c_;
    if (recording && !open_) {
      open_ = true;
      u0_ = u, yaw0_ = v.yaw_rad, t0_ = t_s;
    }
    if (!open_) return;
    if (!recording || t_s - t0_ >= 1.0 - 1e-9) {
      const double du = u - u0_, dpsi = v.yaw_rad - yaw0_;
      su2_ += du * du;
      supsi_ += du * dpsi;
      open_ = recording;
      u0_ = u, yaw0_ = v.yaw_rad, t0_ = t_s;
    }
  }
  double chi() const { return supsi_ > 0 ? su2_ / supsi_ : NAN; }

 private:
  double r_, c_;
  bool open_ = false;
  double u0_ = 0, yaw0_ = 0, t0_ = 0, su2_ = 0, supsi_ = 0;
};

nlohmann::json num_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

void register_calibrate(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* cmd = app.add_subcommand("calibrate",
                                 "Drive the calibration pattern (stand still, spins and arcs both ways) and fit the "
                                 "skid-steer slip model (chi) and the gyro bias into a calibration file");
  cmd->add_option("scenario", a->scenario, "Scenario file, or the name of an embedded one (e.g. flat_circle)")->required();
  cmd->add_option("--controller", a->controller,
                  "What the calibration companion talks to: core (core::Controller in process, default) or hil (the "
                  "firmware .elf in simavr)")
      ->check(CLI::IsMember({"core", "hil"}));
  cmd->add_option("--out", a->out, "Calibration file to write (default calibration.toml in the current folder)");
  const std::string def = default_firmware();
  cmd->add_option("--firmware", a->firmware,
                  "Firmware .elf for --controller hil" + (def.empty() ? std::string() : std::string("; default: ") + def));
  add_integer(*cmd, "--seed", &a->seed, scenario_key_spec("scenario.seed"), "Seed of the sensor noise; default: the scenario's");
  cmd->add_flag("--json", a->json, "Print the result as JSON");
  add_port_options(*cmd, &a->port, &a->baud,
                   "Calibrate a real robot on this serial port (e.g. /dev/ttyACM0, or the path `georover hil --pty` prints) "
                   "at wall-clock pace instead of the simulator; the simulator's truth (chi, collisions) is then absent (null)");
  cmd->callback([a, exit_code] {
    const char* who = "georover calibrate";
    sim::Scenario sc;
    try {
      sc = load_scenario_arg(a->scenario, who);
    } catch (const sim::ScenarioError& e) {
      std::cerr << who << ": " << e.what() << "\n";
      *exit_code = kExitBadInput;
      return;
    }
    if (a->out.empty()) {
      std::cerr << who << ": --out: must name a file\n";
      *exit_code = kExitBadInput;
      return;
    }
    const bool real = !a->port.empty();
    std::unique_ptr<companion::SerialPort> port;
    std::unique_ptr<sim::RobotController> ctl;
    if (real) {
      port = open_port_arg(a->port, a->baud, who, "--port", exit_code);
      if (!port) return;
    } else {
      ctl = make_controller(sc, a->controller, a->firmware, who, exit_code);
      if (!ctl) return;
    }
#ifdef GEOROVER_HAVE_HIL
    hil::HilController* hil_ctl = dynamic_cast<hil::HilController*>(ctl.get());
#endif

    // The companion gets what a companion of this robot is configured with: its link constants and, as the
    // scripted companion, the scenario's command period, scan and PID gains.
    nav::CalibrationRunParams cp;
    cp.command_period_s = sc.controller.command_period_s;
    cp.send_gains = true;  // always, as navigate (navigate_params_for)
    cp.kp = sc.speed_loop.pid.gains.kp;
    cp.ki = sc.speed_loop.pid.gains.ki;
    cp.kd = sc.speed_loop.pid.gains.kd;
    const companion::RobotConfig robot = sim::robot_config(sc);
    nav::CalibrationCompanion comp(cp, robot);
    const uint64_t seed = a->seed.value_or(sc.seed);
    std::unique_ptr<sim::Simulation> simulation;
    if (!real) simulation = std::make_unique<sim::Simulation>(sc, seed, ctl.get(), &comp);

    // The longest the pattern can take: the wait for the scan, every phase at its limit, a margin.
    double bound_s = cp.scan_wait_max_s + 5.0;
    for (const nav::CalibrationPhase& ph : comp.pattern())
      bound_s += ph.kind == nav::CalibrationPhase::Kind::kStill ? ph.duration_s : ph.max_duration_s;
    TruthChi truth(robot.wheel_radius_m, robot.track_m);
    double max_from_start_m = real ? NAN : 0;
    const double x0 = real ? 0 : simulation->vehicle().state().x_m, y0 = real ? 0 : simulation->vehicle().state().y_m;
    double t_s = 0;
    sim::RunOptions opt;
    opt.duration_s = bound_s;
    opt.on_step = [&] {
      t_s += sc.step_s;
      const sim::VehicleState& v = simulation->vehicle().state();
      truth.sample(v, comp.gyro_in_fit(), t_s);
      max_from_start_m = std::fmax(max_from_start_m, std::hypot(v.x_m - x0, v.y_m - y0));
    };
    const StopSignals stop_signals;
    opt.stop_requested = [&] { return comp.finished() || StopSignals::signal() != 0; };
    sim::RunSummary s;
    companion::PortRunResult link_run;
    if (real) {
      companion::PortRunParams pp;
      pp.max_duration_s = bound_s;
      link_run = companion::run_over_port(comp, *port, pp, [&](double) { return opt.stop_requested(); },
                                          [&](double, const char* kind, const std::string& detail) {
                                            if (!a->json) std::fprintf(stderr, "  %s: %s\n", kind, detail.c_str());
                                          });
      s.sim_time_s = s.wall_s = link_run.wall_s;
    } else {
      s = simulation->run(opt, nullptr);
    }
    const bool link_failed =
        real && link_run.end != companion::PortRunEnd::kStopped && link_run.end != companion::PortRunEnd::kDurationLimit;
    const int stopped_by = StopSignals::signal();
    const nav::CalibrationRunResult& r = comp.result();

    bool written = false;
    std::string write_error;
    if (r.status == nav::CalibrationStatus::kDone && !stopped_by) {
      try {
        nav::write_calibration(a->out, r.calibration);
        written = true;
      } catch (const nav::CalibrationError& e) {
        write_error = e.what();
      }
    }
    const double true_bias = sc.sensors.imu.gyro_bias_radps.z();
    const double true_chi = truth.chi();
    const nav::Calibration& c = r.calibration;
    const bool ok = r.status == nav::CalibrationStatus::kDone;
    nlohmann::json j;
    j["status"] = stopped_by ? "interrupted" : link_failed && !ok ? "link_failed" : nav::to_string(r.status);
    j["message"] = stopped_by ? std::string(stopped_by == SIGINT ? "SIGINT" : "SIGTERM") : link_failed && !ok ? link_run.message : r.message;
    j["scenario"] = sc.name;
    j["controller"] = real ? "port" : a->controller;
    j["seed"] = seed;
    j["chi"] = ok ? num_or_null(c.chi) : nlohmann::json(nullptr);
    j["chi_sigma"] = ok ? num_or_null(c.chi_sigma) : nlohmann::json(nullptr);
    j["gyro_bias_radps"] = ok ? num_or_null(c.gyro_bias_radps) : nlohmann::json(nullptr);
    j["gyro_bias_sigma_radps"] = ok ? num_or_null(c.gyro_bias_sigma_radps) : nlohmann::json(nullptr);
    j["rms_residual_radps"] = ok ? num_or_null(c.rms_residual_radps) : nlohmann::json(nullptr);
    j["samples"] = r.samples.size();
    j["standing_bias_radps"] = r.standing_bias_radps;
    j["scan_points"] = r.scan_points;
    j["nearest_point_m"] = num_or_null(r.nearest_point_m);
    j["pattern_s"] = r.pattern_end_s >= 0 ? nlohmann::json(r.pattern_end_s - r.pattern_start_s) : nlohmann::json(nullptr);
    j["file"] = written ? nlohmann::json(a->out) : nlohmann::json(nullptr);
    j["sim_time_s"] = s.sim_time_s;
    j["wall_s"] = s.wall_s;
    if (real) {
      j["truth"] = nullptr;  // a real robot: nothing of the simulator's truth
      j["port"] = a->port;
      j["link"] = link_json(link_run);
    } else {
      j["truth"] = {{"chi", num_or_null(true_chi)},
                    {"gyro_bias_radps", true_bias},
                    {"collisions", s.collisions},
                    {"max_distance_from_start_m", max_from_start_m}};
    }
#ifdef GEOROVER_HAVE_HIL
    if (hil_ctl) j["firmware_halted"] = hil_ctl->stats().halted;
#endif
    if (!write_error.empty()) {
      std::cerr << who << ": " << write_error << "\n";
      *exit_code = kExitFailure;
      return;
    }
    if (!ok && !stopped_by) {
      // Not calibrated: one line saying why, nothing on stdout (exit 3 when this place or robot cannot be
      // calibrated as asked, 1 when the run failed).
      const bool infeasible = r.status == nav::CalibrationStatus::kAreaBlocked ||
                              r.status == nav::CalibrationStatus::kNoScan || r.status == nav::CalibrationStatus::kStopped;
      std::cerr << who << ": " << (link_failed ? "link failed: " + link_run.message
                                   : r.status == nav::CalibrationStatus::kRunning
                                        ? "the pattern did not finish within " + std::to_string(bound_s) + " s"
                                        : nav::to_string(r.status) + std::string(": ") + r.message)
                << "\n";
      *exit_code = infeasible ? kExitInfeasible : kExitFailure;
      return;
    }
    if (a->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      if (real)
        std::printf("robot on %s (scenario %s describes it)\n", a->port.c_str(), sc.name.c_str());
      else
        std::printf("scenario %s (%s), seed %llu, controller %s\n", sc.name.c_str(), sc.source.c_str(),
                    static_cast<unsigned long long>(seed), a->controller.c_str());
      std::printf("  status          %s: %s\n", j["status"].get<std::string>().c_str(), j["message"].get<std::string>().c_str());
      if (ok) {
        if (real) {
          std::printf("  chi             %.4f +- %.4f (1 sigma)\n", c.chi, c.chi_sigma);
          std::printf("  gyro bias       %.5f +- %.5f rad/s (1 sigma)\n", c.gyro_bias_radps, c.gyro_bias_sigma_radps);
        } else {
          std::printf("  chi             %.4f +- %.4f (1 sigma); simulator's truth %.4f\n", c.chi, c.chi_sigma, true_chi);
          std::printf("  gyro bias       %.5f +- %.5f rad/s (1 sigma); scenario's %.5f rad/s\n", c.gyro_bias_radps,
                      c.gyro_bias_sigma_radps, true_bias);
        }
        std::printf("  fit residual    %.4f rad/s RMS over 1 s windows, %lld samples\n", c.rms_residual_radps,
                    static_cast<long long>(c.samples));
      }
      if (real)
        std::printf("  pattern         %.1f s on the robot; %llu scan points, nearest %.2f m; link: %d losses, %d reconnects\n",
                    r.pattern_end_s >= 0 ? r.pattern_end_s - r.pattern_start_s : s.sim_time_s,
                    static_cast<unsigned long long>(r.scan_points), r.nearest_point_m, link_run.link_losses, link_run.reconnects);
      else
        std::printf("  pattern         %.1f s simulated in %.2f s wall; at most %.2f m from the start; %d collisions; "
                    "%llu scan points, nearest %.2f m\n",
                    r.pattern_end_s >= 0 ? r.pattern_end_s - r.pattern_start_s : s.sim_time_s, s.wall_s, max_from_start_m,
                    s.collisions, static_cast<unsigned long long>(r.scan_points), r.nearest_point_m);
      if (written) std::printf("  written         %s\n", a->out.c_str());
    }
    std::fflush(stdout);
    if (stopped_by) {
      *exit_code = 128 + stopped_by;
      return;
    }
    *exit_code = kExitOk;
  });
}

}  // namespace georover_cli
