#include "mission/mission_companion.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace mission {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

struct Range {
  const char* name;
  double v, lo, hi;
};

std::string check_ranges(std::initializer_list<Range> rs) {
  for (const Range& r : rs)
    if (!(r.v >= r.lo && r.v <= r.hi)) {
      std::ostringstream s;
      s << r.name << ": must be a number in [" << r.lo << ", " << r.hi << "] (got " << r.v << ")";
      return s.str();
    }
  return {};
}

nav::Polygon disc(double x, double y, double r, int n = 12) {
  nav::Polygon p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    p.vertices.push_back(nav::PointXY{x + r * std::cos(a), y + r * std::sin(a)});
  }
  return p;
}

// The hazard layers' cells: the map's area at twice its cell size, at least 0.1 m (a layer is smooth at its
// kernel's scale).
nav::GridGeometry survey_grid(const nav::GridGeometry& map) {
  const double res = std::max(0.1, 2 * map.resolution_m);
  return nav::grid_from_bounds(map.origin_x_m, map.origin_y_m, map.origin_x_m + map.width_cells * map.resolution_m,
                               map.origin_y_m + map.height_cells * map.resolution_m, res);
}

const char* task_name(int t) {
  static const char* names[] = {"none", "frontier", "sample", "investigate", "home", "escape"};
  return names[t];
}

}  // namespace

std::string check(const MissionParams& p) {
  std::string e = check_ranges({{"gas_warmup_s", p.gas_warmup_s, 0, 3600},
                                {"r0_calibration_s", p.r0_calibration_s, 0.5, 600},
                                {"gas_stuck_s", p.gas_stuck_s, 1, 3600},
                                {"r0_track_smoothing_s", p.r0_track_smoothing_s, 0.1, 600},
                                {"r0_track_step", p.r0_track_step, 0, 10},
                                {"temperature_tau_s", p.temperature_tau_s, 0, 600},
                                {"temperature_smoothing_s", p.temperature_smoothing_s, 0.05, 60},
                                {"oxygen_tau_s", p.oxygen_tau_s, 0, 600},
                                {"h2s_tau_s", p.h2s_tau_s, 0, 600},
                                {"cell_smoothing_s", p.cell_smoothing_s, 0.05, 60},
                                {"initial_state_of_charge", p.initial_state_of_charge, 0, 1},
                                {"tipped_over_tilt_rad", p.tipped_over_tilt_rad, 0.1, 1.6},
                                {"gas_smoothing_s", p.gas_smoothing_s, 0.05, 60},
                                {"dose_window_s", p.dose_window_s, 0.5, 600},
                                {"battery_capacity_ah", p.battery_capacity_ah, 0.01, 1000},
                                {"decision_period_s", p.decision_period_s, 0.01, 10},
                                {"frontier_period_s", p.frontier_period_s, 0.1, 60},
                                {"complete_confirm_s", p.complete_confirm_s, 0, 600},
                                {"frontier_goal_timeout_s", p.frontier_goal_timeout_s, 1, 86400},
                                {"return_goal_timeout_s", p.return_goal_timeout_s, 1, 86400},
                                {"sample_reach_m", p.sample_reach_m, 0.05, 5},
                                {"standing_radps", p.standing_radps, 0.01, 5},
                                {"link_window_s", p.link_window_s, 1, 600},
                                {"link_log_fraction", p.link_log_fraction, 0, 1},
                                {"link_fault_fraction", p.link_fault_fraction, 0, 1},
                                {"seismic_floor_factor", p.seismic_floor_factor, 0, 100},
                                {"seismic_floor_window_s", p.seismic_floor_window_s, 3, 600},
                                {"sample_attempts", double(p.sample_attempts), 1, 100},
                                {"investigate_ring_m", p.investigate_ring_m, 0.1, 20},
                                {"investigate_ring_points", double(p.investigate_ring_points), 3, 64},
                                {"keep_out_ahead_m", p.keep_out_ahead_m, 0.1, 20},
                                {"keep_out_radius_m", p.keep_out_radius_m, 0.05, 20},
                                {"report_period_s", p.report_period_s, 0.1, 600},
                                {"home_search_m", p.home_search_m, 0, 5},
                                {"home_settle_s", p.home_settle_s, 0, 600},
                                {"home_attempts", double(p.home_attempts), 1, 100}});
  if (!e.empty()) return e;
  for (const auto& [name, v] : {std::pair<const char*, double>{"methane_r0_ohm", p.methane_r0_ohm}, {"co_r0_ohm", p.co_r0_ohm}})
    if (!std::isnan(v) && !(v >= 1 && v <= 1e8)) return std::string(name) + ": must be a number in [1, 1e8] ohm or unset (got " + std::to_string(v) + ")";
  if (!(p.keep_out_ahead_m - p.keep_out_radius_m >= 0.5 * std::hypot(p.nav.costmap.footprint_length_m, p.nav.costmap.footprint_width_m)))
    return "keep_out_ahead_m: must leave the rover's footprint outside the disc (ahead − radius ≥ half its diagonal)";
  e = survey::check(p.methane_curve);
  if (!e.empty()) return "methane_curve." + e;
  e = survey::check(p.co_curve);
  if (!e.empty()) return "co_curve." + e;
  e = survey::check(p.tube);
  if (!e.empty()) return "tube." + e;
  e = nav::check(p.frontier);
  if (!e.empty()) return "frontier." + e;
  e = check(p.spec.executive);
  if (!e.empty()) return e;
  for (const SamplePoint& s : p.spec.samples)
    if (!std::isfinite(s.x_m) || !std::isfinite(s.y_m)) return "samples: '" + s.name + "' must have a finite position";
  return {};
}

MissionCompanion::MissionCompanion(const MissionParams& params, const companion::RobotConfig& robot)
    : p_(params),
      explorer_([&] {
        nav::FrontierParams f = params.frontier;
        // The explorer's goals must be goals the planner accepts.
        f.blocked_cost = params.nav.planner.blocked_cost;
        f.cost_weight = params.nav.planner.cost_weight;
        return f;
      }()),
      survey_(survey_grid(params.nav.map), params.hazards),
      exec_(params.spec.executive) {
  const std::string e = check(params);
  if (!e.empty()) throw std::invalid_argument("mission: " + e);
  p_.nav.goal_timeout_s = std::max(p_.frontier_goal_timeout_s, p_.return_goal_timeout_s) + 60.0;
  nav_ = std::make_unique<nav::NavigateCompanion>(p_.nav, robot, std::vector<nav::NavGoal>{});
  curves_[0] = p_.methane_curve;
  curves_[1] = p_.co_curve;
  for (int i = 0; i < 2; ++i) r0_cal_[i] = std::make_unique<survey::MqR0Calibration>(curves_[i]);
  p_.hazards.gas_delay_s = 2.0 * p_.gas_smoothing_s;
  p_.hazards.methane_floor_ppm = survey::mq_detection_floor_ppm(p_.methane_curve);
  p_.hazards.co_floor_ppm = survey::mq_detection_floor_ppm(p_.co_curve);
  p_.hazards.temperature_delay_s = 2.0 * p_.temperature_smoothing_s;
  p_.hazards.oxygen_delay_s = p_.hazards.h2s_delay_s = 2.0 * p_.cell_smoothing_s;
  temperature_lag_ = std::make_unique<survey::LagCompensator>(p_.temperature_tau_s, p_.temperature_tau_s, p_.temperature_smoothing_s);
  oxygen_lag_ = std::make_unique<survey::LagCompensator>(p_.oxygen_tau_s, p_.oxygen_tau_s, p_.cell_smoothing_s);
  h2s_lag_ = std::make_unique<survey::LagCompensator>(p_.h2s_tau_s, p_.h2s_tau_s, p_.cell_smoothing_s);
  survey_ = HazardSurvey(survey_grid(p_.nav.map), p_.hazards);
  if (p_.spec.area.size() >= 3) {
    for (const auto& v : p_.spec.area) area_.vertices.push_back(nav::PointXY{v.first, v.second});
  } else {
    const nav::GridGeometry& g = p_.nav.map;
    const double x0 = g.origin_x_m, y0 = g.origin_y_m;
    const double x1 = x0 + g.width_cells * g.resolution_m, y1 = y0 + g.height_cells * g.resolution_m;
    area_.vertices = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  }
  for (const SamplePoint& s : p_.spec.samples) {
    SampleRecord r;
    r.name = s.name;
    r.x_m = s.x_m;
    r.y_m = s.y_m;
    samples_.push_back(r);
    sample_attempts_.push_back(0);
  }
}

MissionCompanion::~MissionCompanion() = default;

bool MissionCompanion::finished() const { return exec_.state() == State::kDone || exec_.state() == State::kAbort; }

void MissionCompanion::take_tx(std::vector<uint8_t>& out) { nav_->take_tx(out); }
void MissionCompanion::take_board_tx(std::vector<uint8_t>& out) { board_.take_tx(out); }

void MissionCompanion::receive(uint8_t byte, double t_s) {
  nav_->receive(byte, t_s);
  const uint64_t n = nav_->link().health().telemetry_frames;
  if (n != telemetry_seen_) {
    telemetry_seen_ = n;
    on_telemetry(t_s);
  }
  if (nav_->link().fault_events() != fault_events_seen_) {
    fault_events_seen_ = nav_->link().fault_events();
    on_fault_event(t_s);
  }
}

void MissionCompanion::receive_board(uint8_t byte, double t_s) {
  board_.receive(byte, t_s);
  if (board_.health().telemetry != board_telemetry_seen_) {
    board_telemetry_seen_ = board_.health().telemetry;
    on_board_telemetry(t_s);
  }
}

// --- readings ------------------------------------------------------------------------------------------------

void MissionCompanion::on_telemetry(double t_s) {
  const companion::RobotState& r = nav_->link().state();
  if (!started_) {
    started_ = true;
    t0_s_ = t_s;
  }
  const nav::Pose2d q = nav_->pose();
  survey_.add_pose(t_s, q.x_m, q.y_m);
  board_.motion_hint_from(r);

  // Gas: warm-up, then R0 in clean air standing at home, then curves and lag compensation.
  const double since = t_s - t0_s_;
  if (!readings_.gas_ready && std::isfinite(p_.methane_r0_ohm) && std::isfinite(p_.co_r0_ohm) && since >= p_.gas_warmup_s) {
    gas_[0] = std::make_unique<survey::MqChannel>(curves_[0], p_.methane_r0_ohm, p_.gas_smoothing_s);
    gas_[1] = std::make_unique<survey::MqChannel>(curves_[1], p_.co_r0_ohm, p_.gas_smoothing_s);
    readings_.methane_r0_ohm = p_.methane_r0_ohm;
    readings_.co_r0_ohm = p_.co_r0_ohm;
    readings_.gas_ready = true;
    log_action(t_s, "gas sensors warmed up; R0 as calibrated beforehand");
  }
  if (!readings_.gas_ready) {
    if (since >= p_.gas_warmup_s && since < p_.gas_warmup_s + p_.r0_calibration_s) {
      for (int i = 0; i < 2; ++i) r0_cal_[i]->add(r.gas_v[i]);
    } else if (since >= p_.gas_warmup_s + p_.r0_calibration_s && !gas_[0]) {
      for (int i = 0; i < 2; ++i) {
        const double r0 = r0_cal_[i]->r0_ohm();
        if (std::isfinite(r0) && r0 > 0) gas_[i] = std::make_unique<survey::MqChannel>(curves_[i], r0, p_.gas_smoothing_s);
      }
      readings_.methane_r0_ohm = gas_[0] ? gas_[0]->r0_ohm() : NAN;
      readings_.co_r0_ohm = gas_[1] ? gas_[1]->r0_ohm() : NAN;
      readings_.gas_ready = true;
      track_r0_ = p_.r0_track_step > 0;
      std::ostringstream s;
 s << "gas R0 calibrated over " << p_.r0_calibration_s << " s: MQ-4 " << readings_.methane_r0_ohm
        << " ohm, MQ-7 " << readings_.co_r0_ohm << " ohm (assumes the air at home is clean)";
      if (!gas_[0] || !gas_[1]) s << " (a channel without a valid R0 is not used)";
      log_action(t_s, s.str());
    }
  }
  double ppm[2] = {NAN, NAN};
  for (int i = 0; i < 2; ++i) {
    if (!gas_[i]) continue;
    // A stuck channel (the same count far longer than its noise allows) is flagged and not used.
    if (r.gas_adc[i] == stuck_adc_[i]) {
      if (t_s - stuck_since_s_[i] >= p_.gas_stuck_s && !gas_stuck_[i]) {
        gas_stuck_[i] = true;
        log_action(t_s, fmt(i == 0 ? "methane sensor (MQ-4) stuck at ADC %.0f for %.0f s: flagged, its readings are not used"
                                   : "CO sensor (MQ-7) stuck at ADC %.0f for %.0f s: flagged, its readings are not used",
                            r.gas_adc[i], t_s - stuck_since_s_[i]));
      }
    } else {
      if (gas_stuck_[i]) log_action(t_s, i == 0 ? "methane sensor moving again: used again" : "CO sensor moving again: used again");
      gas_stuck_[i] = false;
      stuck_adc_[i] = r.gas_adc[i];
      stuck_since_s_[i] = t_s;
    }
    // R0 measured at the start assumed clean air there; cleaner air met later (a higher Rs, smoothed) raises it,
    // and what was measured so far is rescaled with it.
    const double rs = survey::mq_rs_ohm(curves_[i], r.gas_v[i]);
    if (track_r0_ && !gas_stuck_[i] && std::isfinite(rs) && rs > 0) {
      const double a = std::min(1.0, std::max(0.0, t_s - rs_t_[i]) / p_.r0_track_smoothing_s);
      rs_lp_[i] = rs_t_[i] < 0 ? rs : rs_lp_[i] + a * (rs - rs_lp_[i]);
      rs_t_[i] = t_s;
      const double r0_clean = rs_lp_[i] / curves_[i].clean_air_ratio;
      if (r0_clean > gas_[i]->r0_ohm() * (1.0 + p_.r0_track_step)) {
        const double old = gas_[i]->r0_ohm();
        const double f = gas_[i]->set_r0_ohm(r0_clean);
        survey_.rescale_gas(i == 0 ? HazardKind::kMethane : HazardKind::kCo, f);
        (i == 0 ? readings_.methane_r0_ohm : readings_.co_r0_ohm) = r0_clean;
        log_action(t_s, fmt(i == 0 ? "cleaner air than at home: MQ-4 R0 %.0f -> %.0f ohm, methane readings so far x %.3g"
                                   : "cleaner air than at home: MQ-7 R0 %.0f -> %.0f ohm, CO readings so far x %.3g",
                            old, r0_clean, f));
      }
    }
    const double c = gas_[i]->add(t_s, r.gas_v[i]);
    if (!gas_stuck_[i] && std::isfinite(c)) ppm[i] = c;
  }
  readings_.methane_raw_ppm = gas_[0] ? gas_[0]->raw_ppm() : NAN;
  readings_.co_raw_ppm = gas_[1] ? gas_[1]->raw_ppm() : NAN;
  readings_.at_robot.methane_ppm = ppm[0];
  readings_.at_robot.co_ppm = ppm[1];
  if (std::isfinite(ppm[0]) || std::isfinite(ppm[1])) survey_.add_gas(t_s, ppm[0], ppm[1], NAN);

  // Radiation: pulses binned per second for the source fit; a window for the dose rate at the robot.
  const uint32_t pulses = geiger_.add(r.geiger_counts);
  recent_counts_.emplace_back(t_s, pulses);
  while (!recent_counts_.empty() && recent_counts_.front().first < t_s - p_.dose_window_s) recent_counts_.erase(recent_counts_.begin());
  bin_counts_ += pulses;
  if (bin_start_s_ < 0) bin_start_s_ = t_s;
  if (t_s - bin_start_s_ >= 1.0) {
    survey_.add_counts(t_s, t_s - bin_start_s_, double(bin_counts_));
    bin_counts_ = 0;
    bin_start_s_ = t_s;
  }
  if (recent_counts_.size() >= 2) {
    uint64_t k = 0;
    for (size_t i = 1; i < recent_counts_.size(); ++i) k += recent_counts_[i].second;
    const double dur = recent_counts_.back().first - recent_counts_.front().first;
    if (dur > 0.5 * p_.dose_window_s) readings_.at_robot.dose_usv_h = survey::dose_from_counts(p_.tube, k, dur).dose_usv_h;
  }

  // Temperature, attitude.
  // Where the rover last stood on ground the planner accepts (once a second).
  if (t_s - last_passable_check_s_ >= 1.0 && nav_->costmap().geometry().width_cells > 0) {
    last_passable_check_s_ = t_s;
    if (nav_->costmap().cost_at(nav::PointXY{q.x_m, q.y_m}) < p_.nav.planner.blocked_cost) {
      last_passable_ = nav::PointXY{q.x_m, q.y_m};
      has_passable_ = true;
    }
  }
  // Temperature through the probe's lag compensation (in kelvin: the compensator clamps at 0).
  readings_.at_robot.temperature_c = r.temperature_c;
  if (std::isfinite(r.temperature_c)) {
    const double tc = temperature_lag_->add(t_s, r.temperature_c + 273.15) - 273.15;
    readings_.temperature_compensated_c = tc;
    survey_.add_temperature(t_s, tc);
  }
  const double margin = nav_->tip_margin_rad();
  readings_.at_robot.tip_margin_rad = std::isfinite(margin) ? margin : 1.0;
  survey_.add_tip_margin(t_s, margin);
  if (std::isfinite(r.tilt_rad)) max_tilt_rad_ = std::max(max_tilt_rad_, r.tilt_rad);
  tilt_now_rad_ = r.tilt_rad;

}

void MissionCompanion::on_fault_event(double t_s) {
  // Each fault the robot raises once the mission runs counts towards the executive's fault limit (the
  // start's own — the reset, sensors not yet valid — do not).
  const uint16_t raised = nav_->link().last_fault_event().raised;
  if (!mission_started_ || raised == 0) return;
  int n = 0;
  for (uint16_t b = raised; b; b &= uint16_t(b - 1)) ++n;
  pending_faults_ += n;
  char buf[96];
  std::snprintf(buf, sizeof buf, "robot raised fault bits 0x%04x", unsigned(raised));
  log_action(t_s, buf);
}

void MissionCompanion::on_board_telemetry(double t_s) {
  const companion::BoardState& b = board_.state();
  readings_.at_robot.oxygen_vol_pct = b.o2_vol_pct;
  readings_.at_robot.h2s_ppm = b.h2s_ppm;
  if (std::isfinite(b.o2_vol_pct)) survey_.add_oxygen(t_s, oxygen_lag_->add(t_s, b.o2_vol_pct));
  if (std::isfinite(b.h2s_ppm)) survey_.add_h2s(t_s, h2s_lag_->add(t_s, b.h2s_ppm));
  readings_.battery_voltage_v = b.battery_voltage_v;
  readings_.battery_current_a = b.battery_current_a;
  readings_.accel_rms_mps2 = b.accel_rms_mps2;
  if (last_board_s_ >= 0 && std::isfinite(b.battery_current_a) && std::isfinite(b.battery_voltage_v)) {
    const double dt = std::min(t_s - last_board_s_, 1.0);
    charge_used_ah_ += b.battery_current_a * dt / 3600.0;
    readings_.energy_used_wh += b.battery_voltage_v * b.battery_current_a * dt / 3600.0;
    readings_.state_of_charge = std::clamp(p_.initial_state_of_charge - charge_used_ah_ / p_.battery_capacity_ah, 0.0, 1.0);
  }
  last_board_s_ = t_s;
  const uint16_t newly = uint16_t(b.faults_latched & ~board_faults_latched_);
  board_faults_latched_ = b.faults_latched;
  if (mission_started_ && newly) {
    for (uint16_t f = newly; f; f &= uint16_t(f - 1)) ++pending_faults_;
    char buf[96];
    std::snprintf(buf, sizeof buf, "sensor board latched fault bits 0x%04x", unsigned(newly));
    log_action(t_s, buf);
  }
  if (std::isfinite(b.accel_peak_mps2)) {
    accel_peaks_.emplace_back(t_s, b.accel_peak_mps2);
    while (!accel_peaks_.empty() && accel_peaks_.front().first < t_s - p_.seismic_floor_window_s) accel_peaks_.pop_front();
  }
  if (board_.health().triggers_seen != triggers_seen_) {
    triggers_seen_ = board_.health().triggers_seen;
    // The rover's own shaking where it stands (its brakes catching it on a slope, the scanner) sets a floor:
    // a trigger whose peak does not stand out of the peaks of the seconds before it is not the ground's.
    std::vector<double> before;
    for (const auto& a : accel_peaks_)
      if (a.first < b.last_trigger_s - 2.0) before.push_back(a.second);
    double floor = INFINITY;  // in the first seconds there is no floor yet: not trusted
    if (before.size() >= 20) {
      const size_t k = size_t(0.9 * double(before.size() - 1));
      std::nth_element(before.begin(), before.begin() + long(k), before.end());
      floor = before[k];
    }
    if (p_.seismic_floor_factor > 0 && !(b.accel_peak_mps2 >= p_.seismic_floor_factor * floor)) {
      log_action(t_s, fmt("seismic trigger at %.2f s ignored: its peak %.3f m/s2 is below %.1f x the rover's own shaking "
                          "(%.3f m/s2, 90th percentile of the 30 s before)",
                          b.last_trigger_s, b.accel_peak_mps2, p_.seismic_floor_factor, floor));
      return;
    }
    survey_.add_seismic(b.last_trigger_s, b.accel_peak_mps2);
    // A trigger stops the rover while the ground may still shake (one reported late is not news).
    if (t_s - b.last_trigger_s < p_.spec.executive.quiet_s) pending_trigger_ = true, trigger_s_ = b.last_trigger_s;
    log_action(t_s, fmt("seismic trigger at %.2f s, peak %.3f m/s2", b.last_trigger_s, b.accel_peak_mps2));
  }
  for (const companion::ProbeSample& s : board_.take_probe_results()) {
    if (sampling_index_ >= 0 && s.sample_id == probe_id_) {
      SampleRecord& r = samples_[size_t(sampling_index_)];
      r.probe = s;
      r.taken = true;
      r.t_s = t_s;
      const nav::Pose2d q = nav_->pose();
      r.x_m = q.x_m;
      r.y_m = q.y_m;
      probe_done_ = true;
      std::ostringstream m;
      m << "sample '" << r.name << "' " << (s.valid ? "taken" : "INVALID") << ": moisture " << s.moisture_pct << " %, pH " << s.ph
        << ", conductivity " << s.conductivity_us_cm << " uS/cm, " << s.temperature_c << " C, " << s.duration_s << " s";
      log_action(t_s, m.str());
    }
  }
}

// --- decisions -----------------------------------------------------------------------------------------------

void MissionCompanion::log_action(double t_s, const std::string& reason) {
  DecisionRecord d;
  d.t_s = t_s;
  d.from = d.to = to_string(exec_.state());
  d.reason = reason;
  d.readings = readings_.at_robot;
  const nav::Pose2d q = nav_->pose();
  d.x_m = q.x_m;
  d.y_m = q.y_m;
  decisions_.push_back(d);
}

std::vector<nav::NavEvent> MissionCompanion::take_nav_events() {
  std::vector<nav::NavEvent> out;
  out.swap(nav_events_);
  return out;
}

std::vector<DecisionRecord> MissionCompanion::take_new_decisions() {
  std::vector<DecisionRecord> out(decisions_.begin() + long(decisions_taken_), decisions_.end());
  decisions_taken_ = decisions_.size();
  return out;
}

void MissionCompanion::refresh_report() {
  // A field's extremum lies where the rover's map knows free ground.
  const nav::OccupancyGrid& grid = nav_->grid();
  hazards_ = survey_.report([&grid](double x, double y) {
    nav::CellXY c;
    return grid.geometry().cell_of(x, y, c) && grid.state(c.cx, c.cy) == nav::CellState::kFree;
  });
  last_report_s_ = now_s_;
}

double MissionCompanion::explored_area_m2() const {
  const nav::OccupancyGrid& g = nav_->grid();
  const nav::GridGeometry& gg = g.geometry();
  if (area_mask_.size() != gg.cell_count()) area_mask_ = nav::polygon_mask(gg, area_, false);
  int64_t n = 0;
  for (int cy = 0; cy < gg.height_cells; ++cy)
    for (int cx = 0; cx < gg.width_cells; ++cx)
      if (area_mask_[gg.index(cx, cy)] && g.state(cx, cy) != nav::CellState::kUnknown) ++n;
  return double(n) * gg.resolution_m * gg.resolution_m;
}

bool MissionCompanion::reachable(const nav::PointXY& p) const {
  const nav::Costmap& c = nav_->costmap();
  nav::CellXY cell;
  if (!c.geometry().cell_of(p.x_m, p.y_m, cell)) return false;
  if (c.cost(cell.cx, cell.cy) >= p_.nav.planner.blocked_cost) return false;
  if (nav_->grid().state(cell.cx, cell.cy) != nav::CellState::kFree) return false;
  return std::isfinite(travel()[c.geometry().index(cell.cx, cell.cy)]);
}

const std::vector<float>& MissionCompanion::travel() const {
  // One wavefront per decision step (every candidate goal of the step reads it).
  if (travel_s_ != now_s_ || travel_.size() != nav_->costmap().data().size()) {
    const nav::Pose2d q = nav_->pose();
    // The explorer's weights (the planner's), so that find_frontiers can take these costs as its own.
    travel_ = nav::travel_costs(nav_->costmap(), nav::PointXY{q.x_m, q.y_m}, explorer_.params().cost_weight,
                                explorer_.params().blocked_cost);
    travel_s_ = now_s_;
  }
  return travel_;
}

int MissionCompanion::next_sample() const {
  const nav::Pose2d q = nav_->pose();
  int best = -1;
  double best_d = kInf;
  for (size_t i = 0; i < samples_.size(); ++i) {
    const SampleRecord& s = samples_[i];
    if (s.taken || s.given_up) continue;
    const double d = std::hypot(s.x_m - q.x_m, s.y_m - q.y_m);
    if (d < best_d && reachable(nav::PointXY{s.x_m, s.y_m})) best = int(i), best_d = d;
  }
  return best;
}

void MissionCompanion::give_goal(Task task, const nav::PointXY& p, double timeout_s, const std::string& why) {
  if (nav_->active_goal() >= 0) nav_->cancel_goal("the mission chose another goal");
  task_ = task;
  task_goal_ = p;
  task_timeout_s_ = timeout_s;
  task_active_s_ = 0;
  nav_goal_ = nav_->add_goal(nav::NavGoal{p.x_m, p.y_m, NAN});
  ++goals_given_;
  std::ostringstream s;
  s << task_name(int(task)) << " goal (" << p.x_m << ", " << p.y_m << "): " << why;
  log_action(now_s_, s.str());
}

void MissionCompanion::drop_goal(const std::string& why) {
  if (task_ == Task::kNone) return;
  if (nav_goal_ >= 0 && nav_->active_goal() == nav_goal_) nav_->cancel_goal(why);
  task_ = Task::kNone;
  nav_goal_ = -1;
}

void MissionCompanion::check_goal(double t_s, double dt_s) {
  if (task_ == Task::kNone || nav_goal_ < 0) return;
  if (!nav_->paused() && nav_->active_goal() == nav_goal_) task_active_s_ += dt_s;
  const nav::GoalResult& r = nav_->goals()[size_t(nav_goal_)];
  nav::GoalStatus st = r.status;
  std::string reason = r.reason;
  if ((st == nav::GoalStatus::kActive || st == nav::GoalStatus::kPending) && task_active_s_ > task_timeout_s_) {
    nav_->cancel_goal(fmt("not reached in %.0f s (mission's limit for this goal)", task_timeout_s_));
    st = nav::GoalStatus::kTimeout;
    reason = fmt("not reached in %.0f s", task_timeout_s_);
  }
  if (st == nav::GoalStatus::kActive || st == nav::GoalStatus::kPending) return;
  const Task task = task_;
  task_ = Task::kNone;
  nav_goal_ = -1;
  if (st == nav::GoalStatus::kCancelled) return;
  const bool ok = st == nav::GoalStatus::kReached;
  if (ok) {
    goal_reached_ = true;
  } else {
    // A frontier or an investigation point the rover cannot reach is the explorer's business (blacklisted,
    // retried when the map changes); the executive counts the goals the mission needs: home and samples.
    goal_failed_ = goal_failed_ || task == Task::kHome || task == Task::kSample;
    std::ostringstream s;
    s << task_name(int(task)) << " goal (" << task_goal_.x_m << ", " << task_goal_.y_m << ") " << nav::to_string(st) << ": " << reason;
    log_action(t_s, s.str());
  }
  if (task == Task::kHome && ok) home_goal_reached_ = true, home_failures_ = 0;
  if (task == Task::kHome && !ok) ++home_failures_;
  switch (task) {
    case Task::kFrontier:
      if (!ok) explorer_.report_unreachable(nav_->grid(), task_goal_);
      break;
    case Task::kSample:
      if (!ok && task_sample_ >= 0 && ++sample_attempts_[size_t(task_sample_)] >= p_.sample_attempts) {
        samples_[size_t(task_sample_)].given_up = true;
        samples_[size_t(task_sample_)].reason = "not reached in " + std::to_string(p_.sample_attempts) + " attempts: " + reason;
        log_action(t_s, "sample '" + samples_[size_t(task_sample_)].name + "' given up: " + samples_[size_t(task_sample_)].reason);
      }
      break;
    case Task::kInvestigate:
    case Task::kHome:
    case Task::kEscape:
    case Task::kNone:
      break;
  }
}

double MissionCompanion::source_uncertainty_m() const {
  double best = kInf;
  for (const Hazard& h : hazards_)
    if (h.kind == inv_kind_ && std::hypot(h.x_m - inv_centre_.x_m, h.y_m - inv_centre_.y_m) < 4.0) best = std::min(best, h.uncertainty_m);
  return best;
}

void MissionCompanion::start_investigation(double t_s) {
  if (pending_anomaly_ >= 0 && size_t(pending_anomaly_) < hazards_.size()) {
    // The survey's anomaly: its kind, around its estimate.
    const Hazard& h = hazards_[size_t(pending_anomaly_)];
    inv_kind_ = h.kind;
    inv_centre_ = nav::PointXY{h.x_m, h.y_m};
    investigated_.push_back(Investigated{h.kind, h.x_m, h.y_m});
    inv_ring_ = 0;
    inv_exhausted_ = false;
    inv_points_.clear();
    std::ostringstream s;
    s << "investigate the " << to_string(inv_kind_) << " anomaly around (" << h.x_m << ", " << h.y_m << ")";
    log_action(t_s, s.str());
    return;
  }
  const Readings& r = readings_.at_robot;
  const Thresholds& th = p_.spec.executive.thresholds;
  // The kind the executive's warning was about (its order), and where the reading came from.
  double delay = 0;
  if (r.methane_ppm >= th.methane_warn_ppm) inv_kind_ = HazardKind::kMethane, delay = p_.hazards.gas_delay_s;
  else if (r.co_ppm >= th.co_warn_ppm) inv_kind_ = HazardKind::kCo, delay = p_.hazards.gas_delay_s;
  else if (r.h2s_ppm >= th.h2s_warn_ppm) inv_kind_ = HazardKind::kH2s;
  else if (r.oxygen_vol_pct < th.oxygen_low_vol_pct || r.oxygen_vol_pct > th.oxygen_high_vol_pct) inv_kind_ = HazardKind::kOxygen;
  else if (r.dose_usv_h >= th.dose_warn_usv_h) inv_kind_ = HazardKind::kRadiation, delay = 0.5 * p_.dose_window_s;
  else inv_kind_ = HazardKind::kTemperature;
  double x = 0, y = 0;
  if (!survey_.poses().at(t_s - delay, x, y)) {
    const nav::Pose2d q = nav_->pose();
    x = q.x_m, y = q.y_m;
  }
  inv_centre_ = nav::PointXY{x, y};
  investigated_.push_back(Investigated{inv_kind_, x, y});
  inv_ring_ = 0;
  inv_exhausted_ = false;
  inv_points_.clear();
  refresh_report();
  std::ostringstream s;
  s << "investigate " << to_string(inv_kind_) << " around (" << x << ", " << y << ")";
  log_action(t_s, s.str());
}

void MissionCompanion::next_investigation_point(double t_s) {
  // The survey's current estimate of the source, when it has one, is the ring's centre.
  for (const Hazard& h : hazards_)
    if (h.kind == inv_kind_ && std::hypot(h.x_m - inv_centre_.x_m, h.y_m - inv_centre_.y_m) < 4.0 && std::isfinite(h.uncertainty_m))
      inv_centre_ = nav::PointXY{h.x_m, h.y_m};
  while (true) {
    while (!inv_points_.empty()) {
      const nav::Pose2d q = nav_->pose();
      auto it = std::min_element(inv_points_.begin(), inv_points_.end(), [&](const nav::PointXY& a, const nav::PointXY& b) {
        return std::hypot(a.x_m - q.x_m, a.y_m - q.y_m) < std::hypot(b.x_m - q.x_m, b.y_m - q.y_m);
      });
      const nav::PointXY p = *it;
      inv_points_.erase(it);
      if (reachable(p)) {
        give_goal(Task::kInvestigate, p, p_.frontier_goal_timeout_s,
                  std::string("sampling around the ") + to_string(inv_kind_) + " anomaly");
        return;
      }
    }
    if (inv_ring_ >= 3) {
      // Every ring point visited or out of the planner's reach: the executive explores on.
      inv_exhausted_ = true;
      return;
    }
    ++inv_ring_;
    const double rad = p_.investigate_ring_m * (0.5 + 0.5 * inv_ring_);
    const int n = p_.investigate_ring_points + 2 * (inv_ring_ - 1);
    for (int i = 0; i < n; ++i) {
      const double a = 2 * kPi * (i + 0.5 * (inv_ring_ - 1)) / n;
      inv_points_.push_back(nav::PointXY{inv_centre_.x_m + rad * std::cos(a), inv_centre_.y_m + rad * std::sin(a)});
    }
    if (inv_ring_ == 1) inv_points_.push_back(inv_centre_);
    (void)t_s;
  }
}

void MissionCompanion::keep_out_ahead(double t_s, const std::string& why) {
  const nav::Pose2d q = nav_->pose();
  // Only what lies ahead of a rover moving on: a standing or turning rover would ring itself with zones.
  if (std::fabs(nav_->last_command().v_mps) < 0.02) return;
  for (const nav::Polygon& z : keep_out_)
    if (!z.vertices.empty()) {
      double cx = 0, cy = 0;
      for (const nav::PointXY& v : z.vertices) cx += v.x_m, cy += v.y_m;
      cx /= double(z.vertices.size()), cy /= double(z.vertices.size());
      if (std::hypot(cx - q.x_m, cy - q.y_m) < p_.keep_out_ahead_m + p_.keep_out_radius_m) return;  // one is there
    }
  // The direction it was going: its heading, or back along the path when reversing.
  const double dir = nav_->last_command().v_mps < 0 ? q.yaw_rad + kPi : q.yaw_rad;
  const double cx = q.x_m + p_.keep_out_ahead_m * std::cos(dir), cy = q.y_m + p_.keep_out_ahead_m * std::sin(dir);
  for (const nav::Polygon& z : keep_out_)
    if (nav::point_in_polygon(z, nav::PointXY{cx, cy})) return;  // already kept out
  keep_out_.push_back(disc(cx, cy, p_.keep_out_radius_m));
  nav_->add_keep_out(keep_out_.back());
  std::ostringstream s;
  s << why << ": keep-out zone r " << p_.keep_out_radius_m << " m at (" << cx << ", " << cy << ")";
  log_action(t_s, s.str());
}

void MissionCompanion::go_home(double t_s, const std::string& why) {
  // Home, or — when the map now puts home in an obstacle's reach — the nearest cell within home_search_m the
  // planner accepts and the rover can reach.
  nav_->refresh_costmap();
  travel_s_ = -1e300;
  home_goal_ = home_;
  const nav::Costmap& c = nav_->costmap();
  if (c.cost_at(home_) >= p_.nav.planner.blocked_cost) {
    const nav::GridGeometry& g = c.geometry();
    const std::vector<float>& cost = travel();
    double best = INFINITY;
    const int r = int(std::ceil(p_.home_search_m / g.resolution_m));
    nav::CellXY h;
    if (g.cell_of(home_.x_m, home_.y_m, h))
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int cx = h.cx + dx, cy = h.cy + dy;
          if (!g.contains(cx, cy) || c.cost(cx, cy) >= p_.nav.planner.blocked_cost || !std::isfinite(cost[g.index(cx, cy)])) continue;
          const nav::PointXY p = g.center(cx, cy);
          const double d = std::hypot(p.x_m - home_.x_m, p.y_m - home_.y_m);
          if (d <= p_.home_search_m && d < best) best = d, home_goal_ = p;
        }
    if (std::isfinite(best))
      log_action(t_s, fmt("home (%.2f, %.2f) is blocked in the map: going to the nearest reachable place, %.2f m from it",
                          home_.x_m, home_.y_m, best));
  }
  give_goal(Task::kHome, home_goal_, p_.return_goal_timeout_s, why);
}

void MissionCompanion::radiation_keep_out(double t_s) {
  // A located gamma source: the disc inside which its dose rate (D1 / r²) exceeds the keep-out level, grown by
  // the position's uncertainty, is kept out — once the rover stands outside it.
  const double keep = p_.spec.executive.thresholds.dose_keep_out_usv_h;
  if (!(keep > 0)) return;
  for (const Hazard& h : hazards_) {
    if (h.kind != HazardKind::kRadiation || !(h.uncertainty_m <= p_.spec.executive.investigate_done_m) || !(h.peak > 0)) continue;
    const double r = std::sqrt(h.peak / keep) + h.uncertainty_m;
    bool have = false;
    for (const auto& z : radiation_zones_) have = have || std::hypot(z.first - h.x_m, z.second - h.y_m) < 0.5;
    if (have) continue;
    const nav::Pose2d q = nav_->pose();
    const double clearance = 0.5 * std::hypot(p_.nav.costmap.footprint_length_m, p_.nav.costmap.footprint_width_m);
    if (std::hypot(q.x_m - h.x_m, q.y_m - h.y_m) < r + clearance) continue;
    radiation_zones_.emplace_back(h.x_m, h.y_m);
    keep_out_.push_back(disc(h.x_m, h.y_m, r, 16));
    nav_->add_keep_out(keep_out_.back());
    std::ostringstream m;
    m << "gamma source located at (" << h.x_m << ", " << h.y_m << "), " << h.peak << " uSv/h at 1 m: keep-out r " << r
      << " m (dose rate above " << keep << " uSv/h inside)";
    log_action(t_s, m.str());
  }
}

void MissionCompanion::advance(double t_s) {
  const double dt = started_ ? std::max(0.0, t_s - now_s_) : 0.0;
  now_s_ = t_s;
  nav_->advance(t_s);
  // The navigator's plans and events are drained (they would pile up over a long mission); its relocalisations
  // against the map made at the start go into the decision log.
  for (const nav::PlanRecord& pr : nav_->take_plans()) {
    // Each plan as a line of the log: status, why, length and the first points (the rest of the way follows).
    std::ostringstream m;
    m << pr.status << " (" << pr.reason << "), " << std::fixed << std::setprecision(2) << pr.length_m << " m:";
    for (size_t i = 0; i < pr.path.size() && i < 6; ++i) m << " (" << pr.path[i].x_m << ", " << pr.path[i].y_m << ")";
    if (pr.path.size() > 6) m << " …";
    if (nav_events_.size() >= 10000) nav_events_.erase(nav_events_.begin(), nav_events_.begin() + 1000);
    nav_events_.push_back(nav::NavEvent{pr.t_s, "plan", m.str()});
  }
  for (nav::NavEvent& ev : nav_->take_events()) {
    if (ev.kind == "relocalised" || ev.kind == "anchor")
      log_action(ev.t_s, ev.kind == "relocalised" ? "relocalised " + ev.detail : ev.detail);
    if (nav_events_.size() >= 10000) nav_events_.erase(nav_events_.begin(), nav_events_.begin() + 1000);
    nav_events_.push_back(std::move(ev));
  }
  check_goal(t_s, dt);
  if (!started_) return;
  if (!mission_started_) {
    if (readings_.gas_ready && t_s - t0_s_ >= p_.nav.initial_scan_s) {
      mission_started_ = true;
      const nav::Pose2d q = nav_->pose();
      home_ = nav::PointXY{q.x_m, q.y_m};
      exec_.start(t_s, q.x_m, q.y_m);
      last_state_ = exec_.state();
    }
    return;
  }
  if (operator_hold_) return;  // the operator has the robot: the executive waits
  if (t_s - last_decision_s_ >= p_.decision_period_s - 1e-9) {
    last_decision_s_ = t_s;
    decide(t_s);
  }
}

void MissionCompanion::set_operator_hold(bool held, double t_s, const std::string& reason) {
  if (held == operator_hold_) return;
  operator_hold_ = held;
  if (held) {
    nav_paused_before_hold_ = nav_->paused();
    nav_->set_paused(true);
  } else {
    nav_->set_paused(nav_paused_before_hold_);
    last_decision_s_ = t_s;  // the next decision a period from now, on fresh readings
  }
  log_action(t_s, "operator: " + reason);
}

void MissionCompanion::decide(double t_s) {
  if (t_s - last_report_s_ >= p_.report_period_s) refresh_report();
  Inputs in;
  in.t_s = t_s;
  const nav::Pose2d q = nav_->pose();
  in.x_m = q.x_m;
  in.y_m = q.y_m;
  in.readings = readings_.at_robot;
  in.exploration_complete = complete_;
  in.seismic_trigger = pending_trigger_ && t_s - trigger_s_ < p_.spec.executive.quiet_s;
  pending_trigger_ = false;
  in.battery_fraction = readings_.state_of_charge;
  in.energy_used_wh = readings_.energy_used_wh;
  in.new_faults = pending_faults_;
  pending_faults_ = 0;
  in.telemetry_age_s = nav_->link().telemetry_age_s(t_s);
  // Link quality over the last link_window_s: a loss rate above link_log_fraction is logged, above
  // link_fault_fraction it counts as a fault (repeated, the executive sends the rover home).
  if (t_s - link_window_start_s_ >= p_.link_window_s) {
    const companion::LinkHealth& h = nav_->link().health();
    const uint64_t errors = h.frame_errors - link_errors_at_, good = h.frames_ok - link_ok_at_;
    const double lost = errors + good > 0 ? double(errors) / double(errors + good) : 0.0;
    if (lost > p_.link_log_fraction) {
      const bool fault = lost > p_.link_fault_fraction;
      log_action(t_s, fmt(fault ? "link: %.0f of %.0f frames dropped in %.0f s (corrupt): counted as a fault"
                                : "link: %.0f of %.0f frames dropped in %.0f s (corrupt); the navigation goes on",
                          double(errors), double(errors + good), p_.link_window_s));
      if (fault) ++in.new_faults;
    }
    link_errors_at_ = h.frame_errors;
    link_ok_at_ = h.frames_ok;
    link_window_start_s_ = t_s;
  }
  in.tipped_over = std::isfinite(tilt_now_rad_) && tilt_now_rad_ > p_.tipped_over_tilt_rad;
  in.goal_failed = goal_failed_;
  in.goal_reached = goal_reached_;
  goal_failed_ = goal_reached_ = false;
  in.source_uncertainty_m = exec_.state() == State::kInvestigate ? source_uncertainty_m() : kInf;
  in.investigation_exhausted = exec_.state() == State::kInvestigate && task_ == Task::kNone && inv_exhausted_;
  in.sample_point_here = false;
  if (task_ == Task::kSample && task_sample_ >= 0) {
    const SampleRecord& s = samples_[size_t(task_sample_)];
    in.sample_point_here = !s.taken && std::hypot(s.x_m - q.x_m, s.y_m - q.y_m) <= p_.sample_reach_m;
  }
  in.probe_done = probe_done_;
  // At home, the rover stands home_settle_s (scans matched against the map made on the way out) before the
  // executive may call it done; a corrected estimate farther than home_reached_m sends it on again.
  const double home_d = std::hypot(q.x_m - home_.x_m, q.y_m - home_.y_m);
  if (exec_.state() == State::kReturn && task_ == Task::kNone && home_d <= p_.spec.executive.home_reached_m + 0.2) {
    if (home_since_s_ < 0) {
      home_since_s_ = t_s;
      nav_->set_paused(true);
      nav_->set_relocalise_every_sweep(true);
      log_action(t_s, fmt("at home by the estimate (%.2f m): standing %.0f s to let the localisation settle", home_d,
                          p_.home_settle_s));
    }
  } else if (home_since_s_ >= 0 && task_ == Task::kNone && !home_stopped_short_) {
    home_since_s_ = -1;
    nav_->set_paused(false);
    nav_->set_relocalise_every_sweep(false);
  }
  in.home_settled = home_since_s_ >= 0 && t_s - home_since_s_ >= p_.home_settle_s;
  in.home_goal_reached = home_goal_reached_;
  in.home_goal_offset_m = std::hypot(home_goal_.x_m - home_.x_m, home_goal_.y_m - home_.y_m);
  home_goal_reached_ = false;
  // An anomaly the survey has not located well enough, not yet investigated.
  pending_anomaly_ = -1;
  // A sample point the rover is driving to is taken first: the anomaly waits (it stays pending).
  if (exec_.state() == State::kExplore && task_ != Task::kSample) {
    for (size_t i = 0; i < hazards_.size() && pending_anomaly_ < 0; ++i) {
      const Hazard& h = hazards_[i];
      if (h.kind == HazardKind::kSeismic || h.kind == HazardKind::kSlope) continue;
      if (!(h.uncertainty_m > p_.spec.executive.investigate_done_m) && std::isfinite(h.uncertainty_m)) continue;
      const bool done = std::any_of(investigated_.begin(), investigated_.end(), [&](const Investigated& v) {
        return v.kind == h.kind && std::hypot(v.x_m - h.x_m, v.y_m - h.y_m) < 2.0;
      });
      if (done) continue;
      pending_anomaly_ = int(i);
      std::ostringstream a;
      a << to_string(h.kind) << " anomaly near (" << h.x_m << ", " << h.y_m << "): peak " << h.peak << " " << h.unit
        << ", located only within " << h.uncertainty_m << " m";
      in.anomaly = a.str();
      in.anomaly_x_m = h.x_m;
      in.anomaly_y_m = h.y_m;
    }
  }
  const Command c = exec_.step(in);
  // The executive's state changes join the log.
  const std::vector<Decision>& ed = exec_.decisions();
  for (; exec_decisions_seen_ < ed.size(); ++exec_decisions_seen_) {
    const Decision& d = ed[exec_decisions_seen_];
    decisions_.push_back(DecisionRecord{d.t_s, to_string(d.from), to_string(d.to), d.reason, d.readings, d.x_m, d.y_m});
  }
  act(c, t_s);
}

void MissionCompanion::act(const Command& c, double t_s) {
  const State s = c.state, was = last_state_;
  last_state_ = s;
  // Leaving a state.
  if (s != was) {
    if (was == State::kHold || was == State::kSample) nav_->set_paused(false);
    if (was == State::kSample) {
      if (sampling_index_ >= 0 && !samples_[size_t(sampling_index_)].taken) {
        samples_[size_t(sampling_index_)].given_up = true;
        samples_[size_t(sampling_index_)].reason = "the probe gave no result";
      }
      board_.probe_raise();
      sampling_index_ = -1;
      probe_done_ = false;
    }
    if (was == State::kInvestigate && s != State::kSample && s != State::kHold) {
      drop_goal("investigation over");
      if (inv_kind_ == HazardKind::kTemperature) {
        // A hot spot is sampled where the survey places it.
        refresh_report();
        for (const Hazard& h : hazards_)
          if (h.kind == HazardKind::kTemperature) {
            SampleRecord r;
            r.name = "anomaly: hot spot";
            r.x_m = h.x_m;
            r.y_m = h.y_m;
            samples_.push_back(r);
            sample_attempts_.push_back(0);
            log_action(t_s, fmt("hot spot at (%.2f, %.2f): sample it", h.x_m, h.y_m));
          }
      }
    }
    // Entering a state.
    switch (s) {
      case State::kHold:
        nav_->set_paused(true);
        break;
      case State::kSample: {
        nav_->set_paused(true);
        sampling_index_ = task_ == Task::kSample ? task_sample_ : -1;
        if (sampling_index_ < 0) {
          SampleRecord r;
          r.name = "anomaly";
          const nav::Pose2d q = nav_->pose();
          r.x_m = q.x_m, r.y_m = q.y_m;
          samples_.push_back(r);
          sample_attempts_.push_back(0);
          sampling_index_ = int(samples_.size()) - 1;
        }
        drop_goal("sampling");
        probe_done_ = false;
        probe_requested_ = false;
        probe_refusals_ = 0;
        break;
      }
      case State::kInvestigate:
        drop_goal("investigate");
        start_investigation(t_s);
        break;
      case State::kReturn:
        drop_goal("return home");
        go_home(t_s, "going home");
        break;
      case State::kDone:
      case State::kAbort:
        drop_goal(to_string(s));
        nav_->set_paused(true);
        break;
      default:
        break;
    }
  }
  if (c.keep_out_here && s != State::kReturn) keep_out_ahead(t_s, "alarm level at the rover");
  radiation_keep_out(t_s);
  if (c.back_off && c.move && t_s - last_backoff_s_ > 10.0) {
    last_backoff_s_ = t_s;
    keep_out_ahead(t_s, fmt("tip-over margin %.2f rad below %.2f rad: back off, the slope ahead is kept out",
                            readings_.at_robot.tip_margin_rad, p_.spec.executive.thresholds.tip_margin_low_rad));
    if (task_ != Task::kHome) {
      if (task_ == Task::kFrontier) explorer_.report_unreachable(nav_->grid(), task_goal_);
      drop_goal("slope");
    }
  }

  switch (s) {
    case State::kExplore: {
      if (task_ == Task::kFrontier && nav_->costmap().cost_at(task_goal_) >= p_.nav.planner.blocked_cost) {
        // What the scanner saw since put the frontier's goal in an obstacle's reach: choose again now.
        explorer_.report_unreachable(nav_->grid(), task_goal_);
        drop_goal("frontier goal now blocked");
        log_action(t_s, fmt("frontier goal (%.2f, %.2f) blocked by what the rover has seen since: choose another",
                            task_goal_.x_m, task_goal_.y_m));
      }
      if (t_s - last_frontier_s_ < p_.frontier_period_s && task_ != Task::kNone) break;
      if (task_ == Task::kSample) break;
      last_frontier_s_ = t_s;
      nav_->refresh_costmap();
      travel_s_ = -1e300;
      const int k = next_sample();
      if (k >= 0) {
        task_sample_ = k;
        give_goal(Task::kSample, nav::PointXY{samples_[size_t(k)].x_m, samples_[size_t(k)].y_m}, p_.frontier_goal_timeout_s,
                  "sample point '" + samples_[size_t(k)].name + "' is reachable");
        break;
      }
      const nav::Pose2d q = nav_->pose();
      last_step_ = explorer_.step(nav_->grid(), nav_->costmap(), area_, nav::PointXY{q.x_m, q.y_m}, &travel());
      if (last_step_.kind == nav::ExplorationStep::Kind::kComplete && last_step_.unreachable > 0 &&
          nav_->costmap().cost_at(nav::PointXY{q.x_m, q.y_m}) >= p_.nav.planner.blocked_cost) {
        // Every frontier unreachable from a cell the planner will not start from (a slope measured too steep
        // under the rover, an obstacle's reach): that says where the rover stands, not that nothing is left.
        // Back to where it last stood on passable ground, then choose again.
        no_frontier_since_s_ = -1;
        if (task_ == Task::kNone && has_passable_)
          give_goal(Task::kEscape, last_passable_, p_.frontier_goal_timeout_s,
                    "the rover stands where the planner cannot start: back to the last passable place");
        break;
      }
      if (last_step_.kind == nav::ExplorationStep::Kind::kComplete) {
        if (no_frontier_since_s_ < 0) no_frontier_since_s_ = t_s;
        if (t_s - no_frontier_since_s_ >= p_.complete_confirm_s && !complete_) {
          complete_ = true;
          log_action(t_s, "no reachable frontier left: " + last_step_.reason);
        }
        break;
      }
      no_frontier_since_s_ = -1;
      complete_ = false;
      if (last_step_.new_goal || task_ == Task::kNone)
        give_goal(Task::kFrontier, last_step_.goal, p_.frontier_goal_timeout_s, last_step_.reason);
      break;
    }
    case State::kInvestigate:
      if (task_ == Task::kNone) next_investigation_point(t_s);
      break;
    case State::kSample: {
      // The board refuses a sample while a wheel turns: the command goes out once the rover stands.
      for (const core::board_proto::Ack& a : board_.take_acks())
        if (a.acked_type == uint8_t(core::board_proto::BoardMsgType::kProbeCommand) &&
            a.result != uint8_t(core::board_proto::BoardAckResult::kOk) && probe_requested_) {
          probe_requested_ = false;
          ++probe_refusals_;
          log_action(t_s, a.result == uint8_t(core::board_proto::BoardAckResult::kRefused) ? "probe command refused: retry"
                                                                                          : "probe command rejected (bad value)");
        }
      const companion::RobotState& r = nav_->link().state();
      const bool standing = nav_->link().has_state() && std::fabs(r.wheel_speed_radps[0]) < p_.standing_radps &&
                            std::fabs(r.wheel_speed_radps[1]) < p_.standing_radps;
      if (!probe_requested_ && standing && sampling_index_ >= 0 && probe_refusals_ < 10) {
        probe_requested_ = true;
        probe_id_ = uint8_t(probe_id_ + 1);
        board_.probe_sample(probe_id_);
        log_action(t_s, "probe lowered for sample '" + samples_[size_t(sampling_index_)].name + "'");
      }
      break;
    }
    case State::kReturn:
      if (task_ == Task::kNone) {
        const double d = std::hypot(nav_->pose().x_m - home_.x_m, nav_->pose().y_m - home_.y_m);
        if (home_failures_ >= p_.home_attempts && d <= p_.home_search_m + p_.spec.executive.home_reached_m) {
          // Home stays out of the planner's reach a few metres' worth of tries running, yet the rover stands
          // within reach of it: it stops here rather than abort the mission.
          const nav::Pose2d q = nav_->pose();
          home_goal_ = nav::PointXY{q.x_m, q.y_m};
          home_goal_reached_ = true;
          home_since_s_ = t_s - p_.home_settle_s;
          home_stopped_short_ = true;
          nav_->set_paused(true);
          log_action(t_s, fmt("home not reachable in the map after %.0f tries: stopping %.2f m from it", double(home_failures_), d));
          break;
        }
        const bool settled = home_since_s_ >= 0 && t_s - home_since_s_ >= p_.home_settle_s;
        if (d > p_.spec.executive.home_reached_m && (home_since_s_ < 0 || settled)) {
          if (home_since_s_ >= 0) {
            home_since_s_ = -1;
            nav_->set_paused(false);
            nav_->set_relocalise_every_sweep(false);
          }
          go_home(t_s, fmt("home is %.2f m away: try again", d));
        }
      }
      break;
    default:
      break;
  }
}

}  // namespace mission
