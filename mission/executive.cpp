#include "mission/executive.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "nav/param_check.h"

namespace mission {

const char* to_string(State s) {
  switch (s) {
    case State::kIdle: return "IDLE";
    case State::kExplore: return "EXPLORE";
    case State::kInvestigate: return "INVESTIGATE";
    case State::kSample: return "SAMPLE";
    case State::kReturn: return "RETURN";
    case State::kHold: return "HOLD";
    case State::kDone: return "DONE";
    case State::kAbort: return "ABORT";
  }
  return "?";
}

std::string check(const ExecutiveParams& p) {
  const Thresholds& t = p.thresholds;
  std::string e = nav::first_out_of_range({
      {"methane_warn_ppm", t.methane_warn_ppm, 0.0, 1e6},
      {"methane_alarm_ppm", t.methane_alarm_ppm, t.methane_warn_ppm, 1e6},
      {"co_warn_ppm", t.co_warn_ppm, 0.0, 1e6},
      {"co_alarm_ppm", t.co_alarm_ppm, t.co_warn_ppm, 1e6},
      {"h2s_warn_ppm", t.h2s_warn_ppm, 0.0, 1e6},
      {"h2s_alarm_ppm", t.h2s_alarm_ppm, t.h2s_warn_ppm, 1e6},
      {"oxygen_alarm_low_vol_pct", t.oxygen_alarm_low_vol_pct, 0.0, 100.0},
      {"oxygen_low_vol_pct", t.oxygen_low_vol_pct, t.oxygen_alarm_low_vol_pct, 100.0},
      {"oxygen_high_vol_pct", t.oxygen_high_vol_pct, t.oxygen_low_vol_pct, 100.0},
      {"dose_warn_usv_h", t.dose_warn_usv_h, 0.0, 1e9},
      {"dose_keep_out_usv_h", t.dose_keep_out_usv_h, t.dose_warn_usv_h, 1e9},
      {"temperature_warn_c", t.temperature_warn_c, -273.15, 1e4},
      {"tip_margin_low_rad", t.tip_margin_low_rad, 0.0, 1.6},
      {"time_budget_s", p.time_budget_s, 1e-3, 1e9},
      {"energy_budget_wh", p.energy_budget_wh, 1e-6, 1e12},
      {"battery_return_fraction", p.battery_return_fraction, 0.0, 1.0},
      {"quiet_s", p.quiet_s, 0.0, 1e6},
      {"fault_limit", double(p.fault_limit), 1, 1e6},
      {"fault_window_s", p.fault_window_s, 1e-3, 1e9},
      {"investigate_done_m", p.investigate_done_m, 1e-3, 1e3},
      {"investigate_budget_s", p.investigate_budget_s, 1e-3, 1e9},
      {"sample_duration_s", p.sample_duration_s, 0.0, 1e6},
      {"home_reached_m", p.home_reached_m, 1e-3, 1e3},
      {"link_lost_abort_s", p.link_lost_abort_s, 1e-3, 1e9},
      {"failed_goal_limit", double(p.failed_goal_limit), 1, 1e6},
  });
  return e;
}

Executive::Executive(const ExecutiveParams& params) : p_(params) {
  const std::string e = check(params);
  if (!e.empty()) throw std::invalid_argument("mission: " + e);
}

void Executive::start(double t_s, double home_x_m, double home_y_m) {
  home_x_m_ = home_x_m;
  home_y_m_ = home_y_m;
  start_t_s_ = t_s;
  Inputs in;
  in.t_s = t_s;
  in.x_m = home_x_m;
  in.y_m = home_y_m;
  go(State::kExplore, in, "mission started");
}

void Executive::go(State to, const Inputs& in, const std::string& why) {
  if (to == state_) return;
  Decision d;
  d.t_s = in.t_s;
  d.from = state_;
  d.to = to;
  d.reason = why;
  d.readings = in.readings;
  d.x_m = in.x_m;
  d.y_m = in.y_m;
  decisions_.push_back(d);
  state_ = to;
  state_since_s_ = in.t_s;
  if (to == State::kDone || to == State::kAbort) end_reason_ = why;
}

bool Executive::moving_state() const {
  return state_ == State::kExplore || state_ == State::kInvestigate || state_ == State::kReturn;
}

namespace {
std::string fmt(const char* what, double v, const char* unit, const char* rel, const char* level, double lim) {
  std::ostringstream s;
  s << what << " " << v << " " << unit << " " << rel << " " << level << " " << lim << " " << unit;
  return s.str();
}
}  // namespace

std::string Executive::alarm_reason(const Readings& r) const {
  const Thresholds& t = p_.thresholds;
  // NaN compares false: a sensor without a reading raises nothing here (its fault is reported elsewhere).
  if (r.methane_ppm >= t.methane_alarm_ppm) return fmt("methane", r.methane_ppm, "ppm", ">=", "alarm", t.methane_alarm_ppm);
  if (r.co_ppm >= t.co_alarm_ppm) return fmt("CO", r.co_ppm, "ppm", ">=", "alarm", t.co_alarm_ppm);
  if (r.h2s_ppm >= t.h2s_alarm_ppm) return fmt("H2S", r.h2s_ppm, "ppm", ">=", "alarm", t.h2s_alarm_ppm);
  if (r.oxygen_vol_pct < t.oxygen_alarm_low_vol_pct)
    return fmt("oxygen", r.oxygen_vol_pct, "%vol", "<", "alarm", t.oxygen_alarm_low_vol_pct);
  if (r.dose_usv_h >= t.dose_keep_out_usv_h) return fmt("dose rate", r.dose_usv_h, "uSv/h", ">=", "keep-out", t.dose_keep_out_usv_h);
  return {};
}

std::string Executive::warning_reason(const Readings& r) const {
  const Thresholds& t = p_.thresholds;
  if (r.methane_ppm >= t.methane_warn_ppm) return fmt("methane", r.methane_ppm, "ppm", ">=", "warn", t.methane_warn_ppm);
  if (r.co_ppm >= t.co_warn_ppm) return fmt("CO", r.co_ppm, "ppm", ">=", "warn", t.co_warn_ppm);
  if (r.h2s_ppm >= t.h2s_warn_ppm) return fmt("H2S", r.h2s_ppm, "ppm", ">=", "warn", t.h2s_warn_ppm);
  if (r.oxygen_vol_pct < t.oxygen_low_vol_pct) return fmt("oxygen", r.oxygen_vol_pct, "%vol", "<", "warn", t.oxygen_low_vol_pct);
  if (r.oxygen_vol_pct > t.oxygen_high_vol_pct) return fmt("oxygen", r.oxygen_vol_pct, "%vol", ">", "warn", t.oxygen_high_vol_pct);
  if (r.dose_usv_h >= t.dose_warn_usv_h) return fmt("dose rate", r.dose_usv_h, "uSv/h", ">=", "warn", t.dose_warn_usv_h);
  if (r.temperature_c >= t.temperature_warn_c) return fmt("temperature", r.temperature_c, "C", ">=", "warn", t.temperature_warn_c);
  return {};
}

Command Executive::step(const Inputs& in) {
  Command cmd;
  if (state_ == State::kIdle || state_ == State::kDone || state_ == State::kAbort) {
    cmd.state = state_;
    return cmd;
  }
  std::ostringstream why;
  // ABORT: what the rover cannot recover from by itself.
  if (in.tipped_over) {
    go(State::kAbort, in, "tipped over");
  } else if (in.telemetry_age_s >= p_.link_lost_abort_s) {
    why.str("");
    why << "no telemetry for " << in.telemetry_age_s << " s (limit " << p_.link_lost_abort_s << " s)";
    go(State::kAbort, in, why.str());
  } else {
    if (in.goal_failed) ++failed_goals_;
    if (in.goal_reached) failed_goals_ = 0;
    if (failed_goals_ >= p_.failed_goal_limit) {
      why.str("");
      why << failed_goals_ << " goals in a row unreachable";
      go(State::kAbort, in, why.str());
    }
  }
  if (state_ == State::kAbort) {
    cmd.state = state_;
    return cmd;
  }

  for (int i = 0; i < in.new_faults; ++i) fault_times_.push_back(in.t_s);
  fault_times_.erase(std::remove_if(fault_times_.begin(), fault_times_.end(),
                                    [&](double t) { return t < in.t_s - p_.fault_window_s; }),
                     fault_times_.end());

  // Seismic: stand still until the ground has been quiet for quiet_s.
  if (in.seismic_trigger) {
    last_trigger_t_s_ = in.t_s;
    if (moving_state()) {
      resume_ = state_;
      go(State::kHold, in, "seismic trigger: stand still until the ground is quiet");
    }
  }
  if (state_ == State::kHold && in.t_s - last_trigger_t_s_ >= p_.quiet_s) {
    why.str("");
    why << "ground quiet for " << p_.quiet_s << " s";
    go(resume_, in, why.str());
  }

  const std::string alarm = alarm_reason(in.readings);
  cmd.keep_out_here = !alarm.empty();
  cmd.back_off = in.readings.tip_margin_rad < p_.thresholds.tip_margin_low_rad;

  const bool out_bound = state_ == State::kExplore || state_ == State::kInvestigate || state_ == State::kSample;
  if (out_bound) {
    std::ostringstream r;
    const bool withdraw = p_.thresholds.withdraw_on_methane_alarm && in.readings.methane_ppm >= p_.thresholds.methane_alarm_ppm;
    if (withdraw) {
      r << alarm << ": explosive atmosphere, withdraw home";
    } else if (in.t_s - start_t_s_ >= p_.time_budget_s) {
      r << "time budget " << p_.time_budget_s << " s spent";
    } else if (in.energy_used_wh >= p_.energy_budget_wh) {
      r << "energy budget " << p_.energy_budget_wh << " Wh spent";
    } else if (in.battery_fraction <= p_.battery_return_fraction) {
      r << "battery at " << in.battery_fraction * 100.0 << " % (return at " << p_.battery_return_fraction * 100.0 << " %)";
    } else if (int(fault_times_.size()) >= p_.fault_limit) {
      r << fault_times_.size() << " faults within " << p_.fault_window_s << " s";
    }
    if (!r.str().empty()) go(State::kReturn, in, r.str());
  }

  switch (state_) {
    case State::kExplore: {
      if (in.exploration_complete) {
        go(State::kReturn, in, "exploration complete: no reachable frontier left");
        break;
      }
      if (in.sample_point_here) {
        resume_ = State::kExplore;
        sample_started_s_ = in.t_s;
        go(State::kSample, in, "sample point reached");
        break;
      }
      const std::string warn = warning_reason(in.readings);
      auto seen = [&](double x, double y) {
        return std::any_of(investigated_.begin(), investigated_.end(),
                           [&](const auto& p) { return std::hypot(p.first - x, p.second - y) < 2.0; });
      };
      if (!warn.empty() && !seen(in.x_m, in.y_m)) {
        investigated_.emplace_back(in.x_m, in.y_m);
        go(State::kInvestigate, in, warn + ": investigate");
      } else if (!in.anomaly.empty() && !seen(in.anomaly_x_m, in.anomaly_y_m)) {
        investigated_.emplace_back(in.anomaly_x_m, in.anomaly_y_m);
        go(State::kInvestigate, in, in.anomaly + ": investigate");
      }
      break;
    }
    case State::kInvestigate: {
      if (in.source_uncertainty_m <= p_.investigate_done_m) {
        why.str("");
        why << "source located within " << in.source_uncertainty_m << " m";
        go(State::kExplore, in, why.str());
      } else if (in.t_s - state_since_s_ >= p_.investigate_budget_s) {
        why.str("");
        why << "investigation budget " << p_.investigate_budget_s << " s spent (uncertainty " << in.source_uncertainty_m << " m)";
        go(State::kExplore, in, why.str());
      } else if (in.investigation_exhausted) {
        go(State::kExplore, in, "no point around the anomaly is reachable in the map yet: explore on");
      } else if (in.sample_point_here) {
        resume_ = State::kInvestigate;
        sample_started_s_ = in.t_s;
        go(State::kSample, in, "sample point reached");
      }
      break;
    }
    case State::kSample: {
      if (in.probe_done) {
        go(resume_ == State::kHold ? State::kExplore : resume_, in, "sample taken");
      } else if (in.t_s - sample_started_s_ >= 2.0 * p_.sample_duration_s + 5.0) {
        why.str("");
        why << "probe gave no result within " << 2.0 * p_.sample_duration_s + 5.0 << " s";
        go(resume_ == State::kHold ? State::kExplore : resume_, in, why.str());
      }
      break;
    }
    case State::kReturn: {
      const double d = std::hypot(in.x_m - home_x_m_, in.y_m - home_y_m_);
      if (d <= p_.home_reached_m && in.home_settled) {
        why.str("");
        why << "home reached (" << d << " m)";
        go(State::kDone, in, why.str());
      } else if (in.home_goal_reached && in.home_goal_offset_m > 0 && in.home_settled) {
        why.str("");
        why << "home is blocked in the map: stopped " << d << " m from it, at the nearest place the planner accepts";
        go(State::kDone, in, why.str());
      }
      break;
    }
    default:
      break;
  }
  cmd.state = state_;
  cmd.move = state_ == State::kExplore || state_ == State::kInvestigate || state_ == State::kReturn;
  cmd.lower_probe = state_ == State::kSample;
  return cmd;
}

}  // namespace mission
