#include "apps/georover/dashboard_feed.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/georover/commands.h"
#include "core/protocol.h"
#include "telemetry/base64.h"

namespace georover_cli {
namespace {

constexpr double kPi = 3.14159265358979323846;

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json fault_names(uint16_t bits) {
  static const std::pair<uint16_t, const char*> kNames[] = {
      {core::proto::kFaultCommandTimeout, "command timeout"}, {core::proto::kFaultTilt, "tilt"},
      {core::proto::kFaultStallLeft, "stall left"},           {core::proto::kFaultStallRight, "stall right"},
      {core::proto::kFaultImuInvalid, "IMU invalid"},         {core::proto::kFaultImuStuck, "IMU stuck"},
      {core::proto::kFaultRangeTimeout, "ranger timeout"},    {core::proto::kFaultGasAdcRange, "gas ADC range"},
      {core::proto::kFaultEncoderJump, "encoder jump"},       {core::proto::kFaultLoopOverrun, "loop overrun"},
      {core::proto::kFaultTemperatureInvalid, "temperature invalid"}, {core::proto::kFaultReset, "reset"},
      {core::proto::kFaultConfig, "config"}};
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [bit, name] : kNames)
    if (bits & bit) out.push_back(name);
  return out;
}

// A gauge: value, its scale, and its level against the warning and alarm thresholds (NaN: none).
nlohmann::json gauge(const char* name, const char* unit, double v, double lo, double hi, double warn = NAN, double alarm = NAN,
                     int digits = 2, bool low_is_bad = false) {
  std::string level;
  if (std::isfinite(v)) {
    const auto beyond = [&](double th) { return std::isfinite(th) && (low_is_bad ? v <= th : v >= th); };
    level = beyond(alarm) ? "alarm" : beyond(warn) ? "warn" : "";
  }
  return {{"name", name}, {"unit", unit}, {"value", num(v)}, {"lo", lo}, {"hi", hi}, {"level", level}, {"digits", digits}};
}

}  // namespace

nlohmann::json mission_gauges(const mission::Readings& q, double battery_v, double battery_a, double soc,
                              const mission::Thresholds& th) {
  nlohmann::json g = nlohmann::json::array();
  g.push_back(gauge("methane", "ppm", q.methane_ppm, 0, 1.3 * th.methane_alarm_ppm, th.methane_warn_ppm, th.methane_alarm_ppm, 0));
  g.push_back(gauge("CO", "ppm", q.co_ppm, 0, 1.3 * th.co_alarm_ppm, th.co_warn_ppm, th.co_alarm_ppm, 1));
  g.push_back(gauge("H2S", "ppm", q.h2s_ppm, 0, 1.3 * th.h2s_alarm_ppm, th.h2s_warn_ppm, th.h2s_alarm_ppm, 1));
  g.push_back(gauge("O2", "% vol", q.oxygen_vol_pct, 15, 25, th.oxygen_low_vol_pct, th.oxygen_alarm_low_vol_pct, 2, true));
  g.push_back(gauge("dose rate", "uSv/h", q.dose_usv_h, 0, 1.2 * th.dose_keep_out_usv_h, th.dose_warn_usv_h, th.dose_keep_out_usv_h, 2));
  g.push_back(gauge("tip margin", "deg", q.tip_margin_rad * 180 / kPi, 0, 60, th.tip_margin_low_rad * 180 / kPi * 1.5,
                    th.tip_margin_low_rad * 180 / kPi, 1, true));
  g.push_back(gauge("battery", "V", battery_v, 10, 15, NAN, NAN, 2));
  g.push_back(gauge("current", "A", battery_a, 0, 5, NAN, NAN, 2));
  g.push_back(gauge("charge", "%", 100 * soc, 0, 100, 30, 15, 0, true));
  return g;
}

DashboardFeed::DashboardFeed(station::Dashboard& dash, companion::OperatorGate& gate, nav::NavigateCompanion& nav,
                             mission::MissionCompanion* mission, bool real, std::vector<nav::NavGoal> goals)
    : dash_(dash), gate_(gate), nav_(nav), mission_(mission), real_(real), goals_(std::move(goals)) {
  next_state_ = next_map_ = std::chrono::steady_clock::now();
}

void DashboardFeed::hold(bool held, double t_s, const char* why) {
  if (mission_)
    mission_->set_operator_hold(held, t_s, why);
  else
    nav_.set_paused(held);  // the goal's timeout waits too
}

void DashboardFeed::tick(double t_s) {
  for (const station::OperatorCommand& c : dash_.take_commands()) {
    using K = station::OperatorCommand::Kind;
    switch (c.kind) {
      case K::kEStop:
        gate_.set_mode(companion::OperatorMode::kEStop, t_s);
        hold(true, t_s, "emergency stop from the dashboard: HOLD");
        break;
      case K::kManual:
        gate_.set_mode(companion::OperatorMode::kManual, t_s);
        hold(true, t_s, "MANUAL from the dashboard: the operator drives");
        break;
      case K::kResume:
        gate_.set_mode(companion::OperatorMode::kAutonomy, t_s);
        hold(false, t_s, "autonomy resumed from the dashboard");
        break;
      case K::kTwist: gate_.set_twist(c.speed_mps, c.yaw_rate_radps, t_s); break;
      case K::kSeek:
      case K::kPlay:
      case K::kPause: break;  // a replay's: a live run's server refuses them
    }
  }
  const nav::Pose2d p = nav_.pose();
  if (track_.empty() || std::hypot(p.x_m - track_.back().first, p.y_m - track_.back().second) >= 0.05)
    track_.emplace_back(float(p.x_m), float(p.y_m));
  const auto now = std::chrono::steady_clock::now();
  if (now >= next_state_) {
    next_state_ = now + std::chrono::microseconds(int64_t(1e6 / state_hz));
    dash_.publish_state(state_json(t_s));
  }
  if (now >= next_map_) {
    next_map_ = now + std::chrono::microseconds(int64_t(1e6 * map_period_s));
    dash_.publish_map(map_json());
  }
}

void DashboardFeed::publish(double t_s) {
  dash_.publish_state(state_json(t_s));
  dash_.publish_map(map_json());
}

std::string DashboardFeed::state_json(double t_s) const {
  nlohmann::json j;
  j["t_s"] = t_s;
  j["real"] = real_;
  const nav::Pose2d p = nav_.pose();
  j["pose"] = {{"x_m", p.x_m}, {"y_m", p.y_m}, {"yaw_rad", p.yaw_rad}};
  const companion::RobotLink& link = nav_.link();
  nlohmann::json gauges = nlohmann::json::array();
  if (link.has_state()) {
    const companion::RobotState& s = link.state();
    j["robot"] = {{"mode", companion::mode_name(s.mode)},           {"faults", fault_names(s.faults_latched)},
                  {"faults_active", s.faults_active},    {"speed_mps", s.body_speed_mps},
                  {"yaw_rate_radps", s.body_yaw_rate_radps}, {"tilt_rad", num(s.tilt_rad)},
                  {"wheel_speed_radps", {s.wheel_speed_radps[0], s.wheel_speed_radps[1]}}};
    gauges.push_back(gauge("speed", "m/s", s.body_speed_mps, -0.5, 0.5));
    gauges.push_back(gauge("yaw rate", "rad/s", s.body_yaw_rate_radps, -1.5, 1.5));
    gauges.push_back(gauge("tilt", "deg", std::isfinite(s.tilt_rad) ? s.tilt_rad * 180 / kPi : NAN, 0, 30, 20, 30, 1));
    gauges.push_back(gauge("wheel L", "rad/s", s.wheel_speed_radps[0], -15, 15, NAN, NAN, 1));
    gauges.push_back(gauge("wheel R", "rad/s", s.wheel_speed_radps[1], -15, 15, NAN, NAN, 1));
    gauges.push_back(gauge("temperature", "C", s.temperature_c, -10, 60, 40, NAN, 1));
  } else {
    j["robot"] = nullptr;
  }
  j["link"] = {{"telemetry_frames", link.health().telemetry_frames}, {"frame_errors", link.health().frame_errors},
               {"age_s", num(link.telemetry_age_s(t_s))}};
  j["operator"] = {{"mode", companion::to_string(gate_.mode())},
                   {"estop_s", gate_.estop_s() >= 0 ? nlohmann::json(gate_.estop_s()) : nlohmann::json(nullptr)},
                   {"estop_hold_seen_s", gate_.estop_hold_seen_s() >= 0 ? nlohmann::json(gate_.estop_hold_seen_s()) : nlohmann::json(nullptr)},
                   {"frames_dropped", gate_.frames_dropped()}};
  if (mission_) {
    const mission::MissionCompanion& m = *mission_;
    j["state"] = mission::to_string(m.state());
    j["explored_m2"] = m.explored_area_m2();
    const mission::MissionReadings& r = m.readings();
    const mission::Readings& q = r.at_robot;
    const mission::Thresholds& th = m.executive().params().thresholds;
    j["readings"] = {{"methane_ppm", num(q.methane_ppm)}, {"co_ppm", num(q.co_ppm)},       {"h2s_ppm", num(q.h2s_ppm)},
                     {"oxygen_vol_pct", num(q.oxygen_vol_pct)}, {"dose_usv_h", num(q.dose_usv_h)},
                     {"temperature_c", num(q.temperature_c)},   {"tip_margin_rad", num(q.tip_margin_rad)},
                     {"battery_v", num(r.battery_voltage_v)},   {"battery_a", num(r.battery_current_a)},
                     {"soc", num(r.state_of_charge)},           {"energy_wh", num(r.energy_used_wh)}};
    for (const nlohmann::json& g : mission_gauges(q, r.battery_voltage_v, r.battery_current_a, r.state_of_charge, th)) gauges.push_back(g);
    gauges.push_back(gauge("vibration", "m/s2 RMS", r.accel_rms_mps2, 0, 2, NAN, NAN, 3));
    const std::vector<mission::DecisionRecord>& d = m.decisions();
    nlohmann::json jd = nlohmann::json::array();
    for (size_t i = d.size() > 25 ? d.size() - 25 : 0; i < d.size(); ++i)
      jd.push_back({{"t_s", d[i].t_s}, {"from", d[i].from}, {"to", d[i].to}, {"reason", d[i].reason}});
    j["decisions"] = jd;
    j["decisions_total"] = d.size();
    j["hazards"] = m.hazards().size();
  } else {
    const int k = nav_.active_goal();
    j["state"] = nav_.finished() ? "DONE" : k >= 0 ? "GOAL " + std::to_string(k + 1) + "/" + std::to_string(goals_.size()) : "SCAN";
    if (k >= 0 && size_t(k) < goals_.size()) j["goal"] = {{"x_m", goals_[size_t(k)].x_m}, {"y_m", goals_[size_t(k)].y_m}};
    nlohmann::json jd = nlohmann::json::array();
    for (size_t i = 0; i < nav_.goals().size() && i < goals_.size(); ++i) {
      const nav::GoalResult& r = nav_.goals()[i];
      if (r.end_s >= 0)
        jd.push_back({{"t_s", r.end_s}, {"from", "GOAL " + std::to_string(i + 1)}, {"to", nav::to_string(r.status)}, {"reason", r.reason}});
    }
    j["decisions"] = jd;
    j["decisions_total"] = jd.size();
  }
  j["gauges"] = gauges;
  return j.dump();
}

std::string DashboardFeed::map_json() const {
  const nav::OccupancyGrid& g = nav_.grid();
  const nav::GridGeometry& geo = g.geometry();
  std::string cells;
  cells.reserve(size_t(geo.width_cells) * size_t(geo.height_cells));
  for (int cy = 0; cy < geo.height_cells; ++cy)
    for (int cx = 0; cx < geo.width_cells; ++cx) cells += char('0' + int(g.state(cx, cy)));
  nlohmann::json j;
  j["grid"] = {{"ox", geo.origin_x_m}, {"oy", geo.origin_y_m}, {"r", geo.resolution_m}, {"w", geo.width_cells},
               {"h", geo.height_cells}, {"cells", cells}};
  nlohmann::json tr = nlohmann::json::array();
  for (const auto& q : track_) tr.push_back({std::round(q.first * 1000) / 1000, std::round(q.second * 1000) / 1000});
  j["track"] = tr;
  nlohmann::json zones = nlohmann::json::array(), hz = nlohmann::json::array();
  if (mission_) {
    for (const nav::Polygon& z : mission_->keep_out_zones()) {
      nlohmann::json poly = nlohmann::json::array();
      for (const nav::PointXY& q : z.vertices) poly.push_back({q.x_m, q.y_m});
      zones.push_back(poly);
    }
    for (const mission::Hazard& h : mission_->hazards())
      hz.push_back({{"kind", mission::to_string(h.kind)}, {"x_m", h.x_m}, {"y_m", h.y_m}, {"peak", h.peak}, {"unit", h.unit},
                    {"uncertainty_m", num(h.uncertainty_m)}});
  }
  j["keep_out"] = zones;
  j["hazards"] = hz;
  // The hazard layers (the survey's kernel means where its confidence is ≥ 0.1), coarsened 4× for the page.
  nlohmann::json layers = nlohmann::json::array();
  if (mission_) {
    struct L {
      mission::HazardKind k;
      const char *name, *unit;
    };
    for (const L& l : {L{mission::HazardKind::kMethane, "methane", "ppm"}, L{mission::HazardKind::kCo, "CO", "ppm"},
                       L{mission::HazardKind::kH2s, "H2S", "ppm"}, L{mission::HazardKind::kOxygen, "oxygen", "% vol"},
                       L{mission::HazardKind::kTemperature, "temperature", "C"}}) {
      const survey::KernelMap& km = mission_->survey().layer(l.k);
      const nav::GridGeometry& kg = km.grid();
      const int f = 4, w = kg.width_cells / f, h = kg.height_cells / f;
      std::vector<float> v(size_t(w) * size_t(h), NAN);
      for (int cy = 0; cy < h; ++cy)
        for (int cx = 0; cx < w; ++cx)
          if (km.confidence(f * cx, f * cy) >= 0.1) v[size_t(cy) * size_t(w) + size_t(cx)] = float(km.mean(f * cx, f * cy));
      layers.push_back({{"name", l.name}, {"unit", l.unit},
                        {"grid", {{"ox", kg.origin_x_m}, {"oy", kg.origin_y_m}, {"r", f * kg.resolution_m}, {"w", w}, {"h", h}}},
                        {"v", telemetry::f32_base64(v)}});
    }
  }
  j["layers"] = layers;
  return j.dump();
}

nlohmann::json ServedRun::summary() const {
  if (!dash) return nullptr;
  const station::Dashboard::Counters c = dash->counters();
  return {{"url", dash->url()},
          {"requests", c.requests},
          {"commands", c.commands},
          {"rejected", c.rejected},
          {"unauthorised", c.unauthorised},
          {"event_streams", c.sse_clients},
          {"operator_mode", companion::to_string(gate->mode())},
          {"estop_s", gate->estop_s() >= 0 ? nlohmann::json(gate->estop_s()) : nlohmann::json(nullptr)},
          {"estop_hold_seen_s", gate->estop_hold_seen_s() >= 0 ? nlohmann::json(gate->estop_hold_seen_s()) : nlohmann::json(nullptr)}};
}

bool serve_run(const std::string& serve, const char* who, const std::string& title, companion::Companion& inner,
               nav::NavigateCompanion& nav, mission::MissionCompanion* mission, const companion::RobotConfig& robot, bool real,
               const std::vector<nav::NavGoal>& goals, int* exit_code, ServedRun* out) {
  out->driven = &inner;
  if (serve.empty()) return true;
  std::string why;
  const std::optional<station::ServeAddress> where = station::parse_serve_address(serve, &why);
  if (!where) {
    std::cerr << who << ": --serve: " << why << "\n";
    *exit_code = kExitBadInput;
    return false;
  }
  try {
    out->dash = std::make_unique<station::Dashboard>(*where, title);
  } catch (const std::runtime_error& e) {
    std::cerr << who << ": " << e.what() << "\n";
    *exit_code = kExitBadInput;
    return false;
  }
  out->gate = std::make_unique<companion::OperatorGate>(inner, companion::OperatorGateParams{}, robot);
  out->driven = out->gate.get();
  out->feed = std::make_unique<DashboardFeed>(*out->dash, *out->gate, nav, mission, real, goals);
  std::fprintf(stderr, "%s: dashboard at %s%s\n", who, out->dash->url().c_str(),
               out->dash->token().empty() ? "" : (" (commands need the token " + out->dash->token() + ")").c_str());
  std::fflush(stderr);
  return true;
}

}  // namespace georover_cli
