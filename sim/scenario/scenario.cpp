#include "sim/scenario/scenario.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sim {

// Defined in the generated embedded_scenarios.cpp (from scenarios/*.toml).
struct EmbeddedScenario {
  const char* name;
  const char* text;
};
extern const EmbeddedScenario kEmbeddedScenarios[];
extern const size_t kEmbeddedScenarioCount;

namespace {

std::string at(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

// Converts a model constructor's std::invalid_argument / runtime_error into a positioned error.
template <typename Fn>
auto positioned(const SchemaReader& r, const toml::table* t, const std::string& tp, const std::string& key, Fn&& fn)
    -> decltype(fn()) {
  try {
    return fn();
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::exception& e) {
    r.fail(t, tp, key, e.what());
  }
}

void load_scenario_section(const SchemaReader& r, Scenario& s) {
  const toml::table* t = r.table("scenario");
  if (!t) throw ScenarioError(r.file(), 1, "scenario", "required table [scenario] is missing");
  s.name = r.string(t, "scenario", "name");
  if (s.name.empty()) r.fail(t, "scenario", "name", "must not be empty");
  s.description = r.string(t, "scenario", "description");
  s.duration_s = r.number(t, "scenario", "duration_s");
  s.step_s = r.number(t, "scenario", "step_s");
  s.seed = static_cast<uint64_t>(r.integer(t, "scenario", "seed"));
  s.log_rate_hz = r.number(t, "scenario", "log_rate_hz");
  if (s.log_rate_hz * s.step_s > 1.0 + 1e-9) r.fail(t, "scenario", "log_rate_hz", "must not exceed 1/step_s");

  const toml::table* st = r.table("start");
  s.start_x_m = r.number(st, "start", "x_m");
  s.start_y_m = r.number(st, "start", "y_m");
  s.start_yaw_rad = r.number(st, "start", "yaw_rad");
  s.start_soc = r.number(st, "start", "soc");
}

void load_robot(const SchemaReader& r, Scenario& s) {
  const toml::table* t = r.table("robot");
  core::RobotParams& p = s.vehicle.robot;
  p.mass_kg = static_cast<core::real>(r.number(t, "robot", "mass_kg"));
  p.width_m = static_cast<core::real>(r.number(t, "robot", "width_m"));
  p.length_m = static_cast<core::real>(r.number(t, "robot", "length_m"));
  p.track_m = static_cast<core::real>(r.number(t, "robot", "track_m"));
  p.wheel_radius_m = static_cast<core::real>(r.number(t, "robot", "wheel_radius_m"));
  p.wheel_width_m = static_cast<core::real>(r.number(t, "robot", "wheel_width_m"));
  p.axle_base_m = static_cast<core::real>(r.number(t, "robot", "axle_base_m"));
  p.cog_height_m = static_cast<core::real>(r.number(t, "robot", "cog_height_m"));
  s.vehicle.payload_mass_kg = r.number(t, "robot", "payload_kg");
  s.vehicle.cog_offset_x_m = r.number(t, "robot", "cog_offset_x_m");
  s.vehicle.cog_offset_y_m = r.number(t, "robot", "cog_offset_y_m");

  const toml::table* d = r.table("drivetrain");
  DrivetrainParams& dt = s.vehicle.drivetrain;
  dt = r.choice(d, "drivetrain", "preset") == "paper" ? DrivetrainParams::paper_motor() : DrivetrainParams::gearmotor_12v();
  auto f = [&](const char* key, core::real& field) {
    field = static_cast<core::real>(r.number_or(d, "drivetrain", key, field));
  };
  f("resistance_ohm", dt.motor.resistance_ohm);
  f("inductance_h", dt.motor.inductance_h);
  f("back_emf_vs_per_rad", dt.motor.back_emf_vs_per_rad);
  f("torque_nm_per_a", dt.motor.torque_nm_per_a);
  f("rotor_inertia_kgm2", dt.motor.inertia_kgm2);
  f("viscous_nms_per_rad", dt.motor.viscous_nms_per_rad);
  f("gear_ratio", dt.motor.gear_ratio);
  dt.wheel_inertia_kgm2 = r.number_or(d, "drivetrain", "wheel_inertia_kgm2", dt.wheel_inertia_kgm2);

  const toml::table* fr = r.table("friction");
  s.vehicle.friction.regularisation_mps = r.number(fr, "friction", "regularisation_mps");
  s.vehicle.friction.lateral_ratio = r.number(fr, "friction", "lateral_ratio");
  s.vehicle.friction.stiction_time_s = r.number(fr, "friction", "stiction_time_s");

  const toml::table* b = r.table("battery");
  s.vehicle.battery.capacity_ah = r.number(b, "battery", "capacity_ah");
  s.vehicle.battery.internal_resistance_ohm = r.number(b, "battery", "internal_resistance_ohm");
  s.vehicle.battery.quiescent_current_a = r.number(b, "battery", "quiescent_current_a");

  const std::string why = validate(s.vehicle);
  if (!why.empty()) r.fail(t, "robot", "", why);

  const toml::table* dr = r.table("driver");
  BridgeDriverParams& bd = s.driver;
  bd.enabled = r.boolean(dr, "driver", "enabled");
  bd.current_limit_a = r.number(dr, "driver", "current_limit_a");
  bd.on_resistance_ohm = r.number(dr, "driver", "on_resistance_ohm");
  bd.thermal_resistance_c_per_w = r.number(dr, "driver", "thermal_resistance_c_per_w");
  bd.thermal_capacitance_j_per_c = r.number(dr, "driver", "thermal_capacitance_j_per_c");
  bd.shutdown_c = r.number(dr, "driver", "shutdown_c");
  bd.hysteresis_c = r.number(dr, "driver", "hysteresis_c");
  const std::string why_driver = validate(bd);
  if (!why_driver.empty()) r.fail(dr, "driver", "", why_driver);

  const toml::table* c = r.table("controller");
  s.speed_loop.pid.gains.kp = static_cast<core::real>(r.number(c, "controller", "kp"));
  s.speed_loop.pid.gains.ki = static_cast<core::real>(r.number(c, "controller", "ki"));
  s.speed_loop.pid.gains.kd = static_cast<core::real>(r.number(c, "controller", "kd"));
  s.speed_loop.mode = r.choice(c, "controller", "mode") == "per_wheel" ? SpeedLoopMode::kPerWheel : SpeedLoopMode::kPerSide;
  s.controller.loop = r.choice(c, "controller", "type") == "core" ? ControllerLoop::kCore : ControllerLoop::kSpeedLoop;
  s.controller.loop_period_s = r.number(c, "controller", "loop_period_s");
  s.controller.command_period_s = r.number(c, "controller", "command_period_s");
  s.controller.baud = r.number(c, "controller", "baud");
  s.controller.byte_error_rate = r.number(c, "controller", "byte_error_rate");
  s.controller.send_gains = r.boolean(c, "controller", "send_gains");

  const toml::table* sb = r.table("sensor_board");
  s.sensor_board.enabled = r.boolean(sb, "sensor_board", "enabled");
  s.sensor_board.telemetry_period_s = r.number(sb, "sensor_board", "telemetry_period_s");
  s.sensor_board.baud = r.number(sb, "sensor_board", "baud");
}

TerrainShape load_shape(const SchemaReader& r, const toml::table* t, const std::string& tp) {
  const std::string kind = r.choice(t, tp, "kind");
  auto n = [&](const char* key) { return r.number(t, tp, key); };
  if (kind == "plane") return PlaneShape{n("height_m"), n("grade_x"), n("grade_y")};
  if (kind == "ramp")
    return RampShape{n("x_m"), n("y_m"), n("yaw_rad"), n("length_m"), n("width_m"), n("rise_m"), n("plateau_length_m")};
  if (kind == "hill") return GaussianHillShape{n("x_m"), n("y_m"), n("peak_m"), n("sigma_x_m"), n("sigma_y_m"), n("yaw_rad")};
  if (kind == "ridge") return GaussianRidgeShape{n("x0_m"), n("y0_m"), n("x1_m"), n("y1_m"), n("height_m"), n("sigma_m")};
  return ValleyShape{n("x0_m"), n("y0_m"), n("x1_m"), n("y1_m"), n("depth_m"), n("half_width_m")};
}

void load_terrain(const SchemaReader& r, Scenario& s, const LoadLimits& limits) {
  const toml::table* t = r.table("terrain");
  const std::string tp = "terrain";
  const std::string type = r.choice(t, tp, "type");
  const Surface surface{r.number(t, tp, "friction_coeff"), r.number(t, tp, "rolling_resistance_coeff")};
  const auto patches = r.table_array("terrain.patch");
  const auto shapes = r.table_array("terrain.shape");
  if (type == "plane") {
    if (!patches.empty()) r.fail(patches[0], at("terrain.patch", 0), "polygon", "patches need terrain.type heightmap or shapes");
    if (!shapes.empty()) r.fail(shapes[0], at("terrain.shape", 0), "kind", "shapes need terrain.type = \"shapes\"");
    s.ground = std::make_shared<PlaneGround>(surface.friction_coeff, surface.rolling_resistance_coeff,
                                             r.number(t, tp, "grade_x"), r.number(t, tp, "grade_y"));
    return;
  }
  std::shared_ptr<Terrain> terrain;
  if (type == "heightmap") {
    if (!r.has(t, "image")) r.fail(t, tp, "image", "terrain.type = \"heightmap\" needs an image file");
    if (!limits.read_files) r.fail(t, tp, "image", "this load may not read files");
    const std::string image = r.path(t, tp, "image");
    if (image.empty()) r.fail(t, tp, "image", "terrain.type = \"heightmap\" needs an image file");
    const double hmin = r.number(t, tp, "height_min_m"), hmax = r.number(t, tp, "height_max_m");
    terrain = positioned(r, t, tp, "image", [&] {
      return std::make_shared<Terrain>(Terrain::from_pgm(image, r.number(t, tp, "origin_x_m"), r.number(t, tp, "origin_y_m"),
                                                         r.number(t, tp, "cell_m"), hmin, hmax, surface));
    });
  } else {
    if (shapes.empty()) r.fail(t, tp, "type", "terrain.type = \"shapes\" needs at least one [[terrain.shape]]");
    std::vector<TerrainShape> list;
    for (size_t i = 0; i < shapes.size(); ++i) list.push_back(load_shape(r, shapes[i], at("terrain.shape", i)));
    GridSpec g;
    g.origin_x_m = r.number(t, tp, "origin_x_m");
    g.origin_y_m = r.number(t, tp, "origin_y_m");
    g.cell_m = r.number(t, tp, "cell_m");
    g.rows = static_cast<int>(r.integer(t, tp, "rows"));
    g.cols = static_cast<int>(r.integer(t, tp, "cols"));
    if (double(g.rows) * g.cols > limits.max_grid_nodes) {
      std::ostringstream o;
      o << "a grid of " << g.rows << " × " << g.cols << " nodes is more than the limit of " << limits.max_grid_nodes;
      r.fail(t, tp, "rows", o.str());
    }
    terrain = positioned(r, t, tp, "type", [&] { return std::make_shared<Terrain>(Terrain::from_shapes(g, list, surface)); });
  }
  for (size_t i = 0; i < patches.size(); ++i) {
    const std::string pp = at("terrain.patch", i);
    const auto poly = r.points(patches[i], pp, "polygon");
    if (poly.size() < 3) r.fail(patches[i], pp, "polygon", "needs at least 3 points");
    std::vector<Vec2> v;
    for (const auto& q : poly) v.emplace_back(q.first, q.second);
    const Surface ps{r.number(patches[i], pp, "friction_coeff"), r.number(patches[i], pp, "rolling_resistance_coeff")};
    positioned(r, patches[i], pp, "polygon", [&] { return terrain->paint_polygon(v, ps); });
  }
  s.terrain = terrain;
  s.ground = terrain;
}

void load_obstacles(const SchemaReader& r, Scenario& s) {
  s.obstacles = std::make_shared<Obstacles>();
  const auto list = r.table_array("obstacle");
  for (size_t i = 0; i < list.size(); ++i) {
    const toml::table* t = list[i];
    const std::string tp = at("obstacle", i);
    const std::string kind = r.choice(t, tp, "kind");
    if (kind == "circle") {
      const Vec2 c(r.number(t, tp, "x_m"), r.number(t, tp, "y_m"));
      const double radius = r.number(t, tp, "radius_m");
      positioned(r, t, tp, "radius_m", [&] { return s.obstacles->add_circle(c, radius); });
      continue;
    }
    const auto pts = r.points(t, tp, "points");
    std::vector<Vec2> v;
    for (const auto& q : pts) v.emplace_back(q.first, q.second);
    if (kind == "polygon") {
      if (v.size() < 3) r.fail(t, tp, "points", "a polygon needs at least 3 points");
      positioned(r, t, tp, "points", [&] { return s.obstacles->add_polygon(v); });
    } else {
      if (v.size() < 2) r.fail(t, tp, "points", "a wall needs at least 2 points");
      const bool closed = r.boolean(t, tp, "closed");
      positioned(r, t, tp, "points", [&] { return s.obstacles->add_wall(v, closed); });
    }
  }
  s.obstacles->build_index();
}

void load_fields(const SchemaReader& r, Scenario& s) {
  const toml::table* t = r.table("fields");
  FieldsParams fp;
  fp.methane_background_ppm = r.number(t, "fields", "methane_background_ppm");
  fp.co_background_ppm = r.number(t, "fields", "co_background_ppm");
  fp.h2s_background_ppm = r.number(t, "fields", "h2s_background_ppm");
  fp.oxygen_background_vol_pct = r.number(t, "fields", "oxygen_background_vol_pct");
  fp.dose_background_usv_h = r.number(t, "fields", "dose_background_usv_h");
  fp.ambient_temperature_c = r.number(t, "fields", "ambient_temperature_c");
  fp.geothermal_gradient_c_per_m = r.number(t, "fields", "geothermal_gradient_c_per_m");
  s.fields = positioned(r, t, "fields", "", [&] { return std::make_shared<Fields>(fp); });

  const auto gases = r.table_array("gas_source");
  for (size_t i = 0; i < gases.size(); ++i) {
    const toml::table* g = gases[i];
    const std::string tp = at("gas_source", i);
    const std::string name = r.choice(g, tp, "gas");
    const Gas gas = name == "methane" ? Gas::kMethane : name == "co" ? Gas::kCarbonMonoxide : Gas::kHydrogenSulfide;
    const Eigen::Vector3d pos(r.number(g, tp, "x_m"), r.number(g, tp, "y_m"), r.number(g, tp, "z_m"));
    const Eigen::Vector2d wind(r.number(g, tp, "wind_x_mps"), r.number(g, tp, "wind_y_mps"));
    if (r.choice(g, tp, "model") == "plume") {
      GasPlume p;
      p.gas = gas, p.position_W_m = pos, p.wind_W_mps = wind;
      p.emission_m3_s = r.number(g, tp, "emission_m3_s");
      p.diffusivity_m2_s = r.number(g, tp, "diffusivity_m2_s");
      p.planar = r.boolean(g, tp, "planar");
      p.mixing_height_m = r.number(g, tp, "mixing_height_m");
      // The model's own check names its removal rate, which no key sets: say what the user can change.
      if (p.planar && wind.norm() == 0.0)
        r.fail(g, tp, "planar", "a planar plume in still air has no steady state: set wind_x_mps or wind_y_mps, or use model = \"puff\"");
      positioned(r, g, tp, "model", [&] { s.fields->add_plume(p); });
    } else {
      GasPuff p;
      p.gas = gas, p.position_W_m = pos, p.wind_W_mps = wind;
      p.released_m3 = r.number(g, tp, "released_m3");
      p.t0_s = r.number(g, tp, "release_time_s");
      p.diffusivity_m2_s = r.number(g, tp, "diffusivity_m2_s");
      p.planar = r.boolean(g, tp, "planar");
      p.mixing_height_m = r.number(g, tp, "mixing_height_m");
      positioned(r, g, tp, "model", [&] { s.fields->add_puff(p); });
    }
  }
  const auto o2 = r.table_array("oxygen_depletion");
  for (size_t i = 0; i < o2.size(); ++i) {
    const std::string tp = at("oxygen_depletion", i);
    OxygenDepletion d;
    d.position_W_m = Eigen::Vector3d(r.number(o2[i], tp, "x_m"), r.number(o2[i], tp, "y_m"), 0.0);
    d.drop_vol_pct = r.number(o2[i], tp, "drop_vol_pct");
    d.sigma_m = r.number(o2[i], tp, "sigma_m");
    positioned(r, o2[i], tp, "sigma_m", [&] { s.fields->add_oxygen_depletion(d); });
  }
  const auto rad = r.table_array("radiation_source");
  for (size_t i = 0; i < rad.size(); ++i) {
    const std::string tp = at("radiation_source", i);
    RadiationSource q;
    q.position_W_m = Eigen::Vector3d(r.number(rad[i], tp, "x_m"), r.number(rad[i], tp, "y_m"), r.number(rad[i], tp, "z_m"));
    q.dose_rate_at_1m_usv_h = r.number(rad[i], tp, "dose_rate_at_1m_usv_h");
    q.attenuation_per_m = r.number(rad[i], tp, "attenuation_per_m");
    positioned(r, rad[i], tp, "dose_rate_at_1m_usv_h", [&] { s.fields->add_radiation(q); });
  }
  const auto hot = r.table_array("hot_spot");
  for (size_t i = 0; i < hot.size(); ++i) {
    const std::string tp = at("hot_spot", i);
    HotSpot h;
    h.position_W_m = Eigen::Vector3d(r.number(hot[i], tp, "x_m"), r.number(hot[i], tp, "y_m"), 0.0);
    h.excess_c = r.number(hot[i], tp, "excess_c");
    h.sigma_m = r.number(hot[i], tp, "sigma_m");
    positioned(r, hot[i], tp, "sigma_m", [&] { s.fields->add_hot_spot(h); });
  }
  const auto sites = r.table_array("sample_site");
  for (size_t i = 0; i < sites.size(); ++i) {
    const std::string tp = at("sample_site", i);
    SampleSite site;
    site.name = r.string(sites[i], tp, "name");
    site.kind = r.choice(sites[i], tp, "kind") == "water" ? SiteKind::kWater : SiteKind::kSoil;
    site.position_W_m = Eigen::Vector2d(r.number(sites[i], tp, "x_m"), r.number(sites[i], tp, "y_m"));
    site.radius_m = r.number(sites[i], tp, "radius_m");
    site.ph = r.number(sites[i], tp, "ph");
    site.moisture_pct = r.number(sites[i], tp, "moisture_pct");
    site.conductivity_us_cm = r.number(sites[i], tp, "conductivity_us_cm");
    site.temperature_c = r.number(sites[i], tp, "temperature_c");
    positioned(r, sites[i], tp, "name", [&] { s.fields->add_sample_site(site); });
    s.sample_sites.push_back(site);
  }
  if (const toml::table* m = r.table("mission")) {
    mission::ExecutiveParams& e = s.mission.executive;
    mission::Thresholds& th = e.thresholds;
    if (r.has(m, "area")) {
      s.mission.area = r.points(m, "mission", "area");
      if (s.mission.area.size() < 3) r.fail(m, "mission", "area", "needs at least 3 points");
    }
    e.time_budget_s = r.number(m, "mission", "time_budget_s");
    e.energy_budget_wh = r.number(m, "mission", "energy_budget_wh");
    e.battery_return_fraction = r.number(m, "mission", "battery_return_fraction");
    e.quiet_s = r.number(m, "mission", "quiet_s");
    e.investigate_done_m = r.number(m, "mission", "investigate_done_m");
    e.investigate_budget_s = r.number(m, "mission", "investigate_budget_s");
    e.sample_duration_s = r.number(m, "mission", "sample_duration_s");
    th.methane_warn_ppm = r.number(m, "mission", "methane_warn_ppm");
    th.methane_alarm_ppm = r.number(m, "mission", "methane_alarm_ppm");
    th.co_warn_ppm = r.number(m, "mission", "co_warn_ppm");
    th.co_alarm_ppm = r.number(m, "mission", "co_alarm_ppm");
    th.h2s_warn_ppm = r.number(m, "mission", "h2s_warn_ppm");
    th.h2s_alarm_ppm = r.number(m, "mission", "h2s_alarm_ppm");
    th.oxygen_low_vol_pct = r.number(m, "mission", "oxygen_low_vol_pct");
    th.oxygen_high_vol_pct = r.number(m, "mission", "oxygen_high_vol_pct");
    th.oxygen_alarm_low_vol_pct = r.number(m, "mission", "oxygen_alarm_low_vol_pct");
    th.dose_warn_usv_h = r.number(m, "mission", "dose_warn_usv_h");
    th.dose_keep_out_usv_h = r.number(m, "mission", "dose_keep_out_usv_h");
    // Levels that contradict each other (an alarm below its warning) are an error at the alarm key.
    const std::string bad = mission::check(e);
    if (!bad.empty()) {
      const std::string key = bad.substr(0, bad.find(':'));
      r.fail(m, "mission", key, bad.substr(bad.find(':') + 2));
    }
  }
  const auto mission_samples = r.table_array("mission.sample");
  for (size_t i = 0; i < mission_samples.size(); ++i) {
    const std::string tp = at("mission.sample", i);
    mission::SamplePoint q;
    q.name = r.string(mission_samples[i], tp, "name");
    q.x_m = r.number(mission_samples[i], tp, "x_m");
    q.y_m = r.number(mission_samples[i], tp, "y_m");
    s.mission.samples.push_back(q);
  }
  const auto quakes = r.table_array("seismic_event");
  for (size_t i = 0; i < quakes.size(); ++i) {
    const std::string tp = at("seismic_event", i);
    SeismicEvent e;
    e.t0_s = r.number(quakes[i], tp, "time_s");
    e.hypocentre_W_m = Eigen::Vector3d(r.number(quakes[i], tp, "x_m"), r.number(quakes[i], tp, "y_m"),
                                       -r.number(quakes[i], tp, "depth_m"));
    e.magnitude = r.number(quakes[i], tp, "magnitude");
    e.frequency_hz = r.number(quakes[i], tp, "frequency_hz");
    e.decay_time_s = r.number(quakes[i], tp, "decay_time_s");
    positioned(r, quakes[i], tp, "time_s", [&] { s.fields->add_seismic_event(e); });
  }
  const auto vib = r.table_array("vibration_source");
  for (size_t i = 0; i < vib.size(); ++i) {
    const std::string tp = at("vibration_source", i);
    VibrationSource v;
    v.position_W_m = Eigen::Vector3d(r.number(vib[i], tp, "x_m"), r.number(vib[i], tp, "y_m"), 0.0);
    v.accel_at_1m_mps2 = r.number(vib[i], tp, "accel_at_1m_mps2");
    v.frequency_hz = r.number(vib[i], tp, "frequency_hz");
    positioned(r, vib[i], tp, "frequency_hz", [&] { s.fields->add_vibration(v); });
  }
}

void load_sensors(const SchemaReader& r, Scenario& s) {
  SensorSuite& q = s.sensors;
  q.methane = mq4_methane_params();
  q.co = mq7_co_params();
  q.h2s = mq136_h2s_params();
  const toml::table* e = r.table("sensors.encoder");
  q.encoder.counts_per_rev = r.integer(e, "sensors.encoder", "counts_per_rev");
  q.encoder.rate_hz = r.number(e, "sensors.encoder", "rate_hz");
  q.encoder.missed_count_probability = r.number(e, "sensors.encoder", "missed_count_probability");
  const toml::table* i = r.table("sensors.imu");
  q.imu.rate_hz = r.number(i, "sensors.imu", "rate_hz");
  q.imu.gyro_noise_std_radps = r.number(i, "sensors.imu", "gyro_noise_std_radps");
  q.imu.gyro_bias_radps.z() = r.number(i, "sensors.imu", "gyro_bias_z_radps");
  q.imu.accel_noise_std_mps2 = r.number(i, "sensors.imu", "accel_noise_std_mps2");
  const toml::table* rg = r.table("sensors.range");
  q.scanner.ranger.max_range_m = r.number(rg, "sensors.range", "max_range_m");
  q.scanner.ranger.timing_budget_s = r.number(rg, "sensors.range", "timing_budget_s");
  q.scanner.ranger.sigma_fraction_at_max = r.number(rg, "sensors.range", "sigma_fraction_at_max");
  q.scanner.ranger.fov_rad = r.number(rg, "sensors.range", "fov_rad");
  q.scanner.ranger.cone_rays = static_cast<int>(r.integer(rg, "sensors.range", "cone_rays"));
  q.scanner.ranger.return_share = r.number(rg, "sensors.range", "return_share");
  q.range_mount.x_m = r.number(rg, "sensors.range", "mount_x_m");
  q.range_mount.height_m = r.number(rg, "sensors.range", "mount_height_m");
  q.range_mount.pitch_rad = r.number(rg, "sensors.range", "mount_pitch_rad");
  q.scanner.maxdist_mm = static_cast<uint16_t>(std::lround(q.scanner.ranger.max_range_m * 1000.0));
  const toml::table* sc = r.table("sensors.scanner");
  q.scanner_enabled = r.boolean(sc, "sensors.scanner", "enabled");
  q.scanner.stepper.full_steps_per_rev = static_cast<int>(r.integer(sc, "sensors.scanner", "steps_per_rev"));
  q.scanner.stepper.step_half_period_s = r.number(sc, "sensors.scanner", "step_half_period_s");
  auto mq = [&](const char* name, MqParams& p) {
    const std::string tp = std::string("sensors.") + name;
    const toml::table* t = r.table(tp);
    p.tau_rise_s = r.number(t, tp, "tau_rise_s");
    p.warmup_s = r.number(t, tp, "warmup_s");
  };
  mq("methane", q.methane);
  mq("co", q.co);
  mq("h2s", q.h2s);
  const toml::table* g = r.table("sensors.geiger");
  q.geiger.sensitivity_cps_per_usv_h = r.number(g, "sensors.geiger", "sensitivity_cps_per_usv_h");
  q.geiger.background_cps = r.number(g, "sensors.geiger", "background_cps");
  q.geiger.dead_time_s = r.number(g, "sensors.geiger", "dead_time_s");
  const toml::table* tt = r.table("sensors.temperature");
  q.temperature.tau_s = r.number(tt, "sensors.temperature", "tau_s");
  q.temperature.rate_hz = r.number(tt, "sensors.temperature", "rate_hz");

  const auto faults = r.table_array("fault");
  for (size_t k = 0; k < faults.size(); ++k) {
    const toml::table* f = faults[k];
    const std::string tp = at("fault", k);
    const std::string sensor = r.choice(f, tp, "sensor");
    FaultConfig* cfg = sensor == "encoder"       ? &q.encoder.faults
                       : sensor == "imu_gyro"    ? &q.imu.gyro_faults
                       : sensor == "imu_accel"   ? &q.imu.accel_faults
                       : sensor == "range"       ? &q.scanner.ranger.faults
                       : sensor == "methane"     ? &q.methane.faults
                       : sensor == "co"          ? &q.co.faults
                       : sensor == "h2s"         ? &q.h2s.faults
                       : sensor == "geiger"      ? &q.geiger.faults
                                                 : &q.temperature.faults;
    const std::string kind = r.choice(f, tp, "kind");
    const TimeWindow w{r.number(f, tp, "start_s"), r.number(f, tp, "end_s")};
    if (w.end_s < w.start_s) r.fail(f, tp, "end_s", "must not be before start_s");
    const double probability = r.number(f, tp, "probability");
    const double magnitude = r.number(f, tp, "magnitude");
    if (kind == "dropout") {
      if (probability > 0) cfg->dropout_probability = probability;
      else cfg->dropout.push_back(w);
    } else if (kind == "stuck") {
      cfg->stuck.push_back(w);
    } else if (kind == "nan") {
      cfg->nan.push_back(w);
    } else if (kind == "spike") {
      if (!(probability > 0) || !(magnitude > 0)) r.fail(f, tp, "kind", "a spike fault needs probability > 0 and magnitude > 0");
      cfg->spike_probability = probability;
      cfg->spike_magnitude = magnitude;
    } else {
      if (!(magnitude > 0)) r.fail(f, tp, "magnitude", "a drift fault needs magnitude > 0 (units per second)");
      cfg->bias_drift_per_s = magnitude;
      cfg->bias_drift_start_s = w.start_s;
    }
    positioned(r, f, tp, "sensor", [&] {
      validate(*cfg, sensor.c_str());
      return 0;
    });
  }
}

void load_drive(const SchemaReader& r, Scenario& s) {
  const auto segs = r.table_array("drive");
  for (size_t i = 0; i < segs.size(); ++i) {
    const toml::table* t = segs[i];
    const std::string tp = at("drive", i);
    DriveSegment d;
    d.duration_s = r.number(t, tp, "duration_s");
    d.line = static_cast<int>(t->source().begin.line);
    const bool wheels = r.has(t, "omega_left_radps") || r.has(t, "omega_right_radps");
    const bool twist = r.has(t, "speed_mps") || r.has(t, "yaw_rate_radps");
    const bool hold = r.boolean(t, tp, "hold");
    const bool stick = r.has(t, "joystick_throttle") || r.has(t, "joystick_steer");
    const int kinds = int(wheels) + int(twist) + int(hold);
    if (stick && kinds > 0)
      r.fail(t, tp, r.has(t, "joystick_throttle") ? "joystick_throttle" : "joystick_steer",
             "a joystick (MANUAL) segment takes no wheel speeds, twist or hold");
    if (!stick && kinds != 1)
      r.fail(t, tp, "duration_s",
             std::string("give exactly one of: omega_left_radps + omega_right_radps, speed_mps + yaw_rate_radps, hold = true") +
                 (kinds == 0 ? ", joystick_throttle + joystick_steer" : ""));
    if (wheels) {
      if (!r.has(t, "omega_left_radps") || !r.has(t, "omega_right_radps"))
        r.fail(t, tp, r.has(t, "omega_left_radps") ? "omega_right_radps" : "omega_left_radps", "required with the other wheel speed");
      d.kind = DriveSegment::Kind::kWheelSpeeds;
      d.omega_left_radps = r.number(t, tp, "omega_left_radps");
      d.omega_right_radps = r.number(t, tp, "omega_right_radps");
    } else if (twist) {
      if (!r.has(t, "speed_mps") || !r.has(t, "yaw_rate_radps"))
        r.fail(t, tp, r.has(t, "speed_mps") ? "yaw_rate_radps" : "speed_mps", "required with the other twist component");
      d.kind = DriveSegment::Kind::kTwist;
      d.speed_mps = r.number(t, tp, "speed_mps");
      d.yaw_rate_radps = r.number(t, tp, "yaw_rate_radps");
    } else if (stick) {
      if (!r.has(t, "joystick_throttle") || !r.has(t, "joystick_steer"))
        r.fail(t, tp, r.has(t, "joystick_throttle") ? "joystick_steer" : "joystick_throttle", "required with the other stick axis");
      d.kind = DriveSegment::Kind::kJoystick;
      d.joystick_throttle = r.number(t, tp, "joystick_throttle");
      d.joystick_steer = r.number(t, tp, "joystick_steer");
    } else {
      d.kind = DriveSegment::Kind::kHold;
    }
    s.drive.push_back(d);
  }
}

// Rejects a start pose the run cannot begin from: the chassis footprint overlapping an obstacle (the
// first step would throw the rover out sideways) or leaving the terrain's grid (its height would be
// held at the edge value). The error is at the start key (its table's line when the key is not given,
// else the obstacle's or the terrain's line).
void check_start(const SchemaReader& r, const Scenario& s) {
  const toml::table* st = r.table("start");
  OrientedRect foot;
  foot.center_W = Vec2(s.start_x_m, s.start_y_m);
  foot.yaw_rad = s.start_yaw_rad;
  foot.length_m = s.vehicle.robot.length_m;
  foot.width_m = s.vehicle.robot.width_m;
  auto fail = [&](const char* key, int fallback_line, const std::string& what) {
    int line = fallback_line;
    if (st) line = static_cast<int>((st->get(key) ? st->get(key)->source() : st->source()).begin.line);
    throw ScenarioError(r.file(), line, std::string("start.") + key, what);
  };
  std::ostringstream pose;
  pose << "the robot's footprint (" << foot.length_m << " × " << foot.width_m << " m at x " << s.start_x_m << ", y "
       << s.start_y_m << ", yaw " << s.start_yaw_rad << " rad)";
  if (s.terrain) {
    const double c = std::cos(foot.yaw_rad), sn = std::sin(foot.yaw_rad);
    const double hx = 0.5 * (std::fabs(c) * foot.length_m + std::fabs(sn) * foot.width_m);
    const double hy = 0.5 * (std::fabs(sn) * foot.length_m + std::fabs(c) * foot.width_m);
    const Terrain& g = *s.terrain;
    const bool x_out = s.start_x_m - hx < g.min_x_m() || s.start_x_m + hx > g.max_x_m();
    const bool y_out = s.start_y_m - hy < g.min_y_m() || s.start_y_m + hy > g.max_y_m();
    if (x_out || y_out) {
      std::ostringstream o;
      o << pose.str() << " reaches beyond the terrain's extent x " << g.min_x_m() << " … " << g.max_x_m() << " m, y "
        << g.min_y_m() << " … " << g.max_y_m() << " m";
      const toml::table* tt = r.table("terrain");
      fail(x_out ? "x_m" : "y_m", tt ? static_cast<int>(tt->source().begin.line) : 0, o.str());
    }
  }
  const Contact c = s.obstacles->penetration(foot);
  if (c.colliding) {
    const auto list = r.table_array("obstacle");
    const size_t i = static_cast<size_t>(c.obstacle_id);  // ids are given in the order of [[obstacle]]
    const int line = i < list.size() ? static_cast<int>(list[i]->source().begin.line) : 0;
    const std::string kind = i < list.size() ? r.choice(list[i], at("obstacle", i), "kind") : "?";
    std::ostringstream o;
    o << pose.str() << " overlaps " << at("obstacle", i) << " (" << kind << ", line " << line << ") by " << c.depth_m
      << " m";
    fail("x_m", line, o.str());
  }
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ScenarioError(path, 0, "", "is a directory, not a scenario file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ScenarioError(path, 0, "", "cannot open the scenario file");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

Scenario load_scenario_text(const std::string& text, const std::string& source, const std::string& base_dir,
                            const LoadLimits& limits) {
  const toml::table root = parse_toml(text, source);
  // Paths resolve against base_dir: hand the reader a file name inside it.
  const std::string file_for_paths =
      base_dir.empty() ? source : (std::filesystem::path(base_dir) / std::filesystem::path(source).filename()).string();
  SchemaReader r(source, root);
  SchemaReader rp(file_for_paths, root);
  r.check_unknown_keys();
  Scenario s;
  s.source = source;
  load_scenario_section(r, s);
  load_robot(r, s);
  load_terrain(base_dir.empty() ? r : rp, s, limits);
  load_obstacles(r, s);
  check_start(r, s);
  load_fields(r, s);
  load_sensors(r, s);
  load_drive(r, s);
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  return load_scenario_text(read_file(path), path, "");
}

std::vector<std::string> embedded_scenario_names() {
  std::vector<std::string> out;
  for (size_t i = 0; i < kEmbeddedScenarioCount; ++i) out.emplace_back(kEmbeddedScenarios[i].name);
  return out;
}

std::string embedded_scenario_text(const std::string& name) {
  for (size_t i = 0; i < kEmbeddedScenarioCount; ++i)
    if (name == kEmbeddedScenarios[i].name) return kEmbeddedScenarios[i].text;
  return "";
}

Scenario load_scenario(const std::string& file_or_name) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(file_or_name, ec) || std::filesystem::is_directory(file_or_name, ec))
    return load_scenario_file(file_or_name);
  std::string name = file_or_name;
  if (name.size() > 5 && name.compare(name.size() - 5, 5, ".toml") == 0) name.resize(name.size() - 5);
  const std::string text = embedded_scenario_text(name);
  if (!text.empty()) return load_scenario_text(text, "<embedded>/" + name + ".toml", "");
  std::string known;
  for (const auto& n : embedded_scenario_names()) known += (known.empty() ? "" : ", ") + n;
  throw ScenarioError(file_or_name, 0, "", "no such file, and no embedded scenario of that name (embedded: " + known + ")");
}

}  // namespace sim
