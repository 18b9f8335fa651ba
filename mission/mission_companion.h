#pragma once
/// \file mission_companion.h
/// mission::MissionCompanion — the companion of `georover mission`: it explores a bounded area on its own,
/// measures every hazard quantity where it was, decides what to do from the readings, comes home and hands
/// over what it found. It composes the navigation companion (nav::NavigateCompanion, given goals as it
/// goes), the frontier explorer, the hazard survey, the mission executive and the sensor board's link, and
/// like them it sees the robot and the board only through their serial protocols (never sim/).
///
/// Per robot Telemetry: the MQ-4/MQ-7 voltages go through their datasheet curves (R0 calibrated in clean air
/// at the start, after the heaters' warm-up) and the lag compensator; the Geiger counter's increments, the
/// temperature, the pose and the tip-over margin go into the survey. Per board telemetry: oxygen, H2S,
/// battery (coulomb-counted state of charge, energy) and the seismic trigger's event counter.
///
/// Every decision_period_s the executive steps on what is known; its state sets what the navigation does:
///  - start: the rover stands at home while the gas heaters warm up and R0 is measured (and the navigation
///    makes its first scan), then EXPLORE;
///  - EXPLORE: an unsampled [[mission.sample]] point the costmap can reach is driven to first; otherwise the
///    frontier explorer's goal (re-chosen every frontier_period_s; a new goal cancels the old one; a goal
///    the navigation reports unreachable, timed out or stuck is blacklisted). No reachable frontier left
///    twice in a row, complete_confirm_s apart: exploration complete;
///  - INVESTIGATE: rings of points around the anomaly (the place the warning reading came from, gas readings
///    placed lag-compensated) are visited, nearest first, while the survey's estimate of that source has an
///    uncertainty above the executive's investigate_done_m;
///  - SAMPLE: the rover holds and the probe is lowered; its result is kept with the place;
///  - HOLD (seismic): the navigation is paused;
///  - RETURN: home is the goal; DONE / ABORT: the rover holds.
/// An alarm at the rover puts a keep-out disc ahead of it (the way it was going) into the costmap; a low
/// tip-over margin cancels the goal and keeps the slope ahead out. Every state change (the executive's) and
/// every action (a goal chosen, a zone kept out, a goal given up, a sample taken) is logged with its time,
/// reason and the readings behind it.
#include <cmath>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "companion/board_link.h"
#include "companion/companion.h"
#include "mission/executive.h"
#include "mission/hazards.h"
#include "mission/spec.h"
#include "nav/frontier.h"
#include "nav/navigate.h"
#include "survey/dose.h"
#include "survey/gas.h"

namespace mission {

struct MissionParams {
  nav::NavigateParams nav;            ///< the navigation (its start is home; its map bounds the area by default)
  MissionSpec spec;                   ///< area, sample points, executive settings
  HazardSurveyParams hazards;
  nav::FrontierParams frontier;
  survey::MqCurve methane_curve = survey::mq4_methane_curve();  ///< on gas channel 0
  survey::MqCurve co_curve = survey::mq7_co_curve();            ///< on gas channel 1
  double gas_warmup_s = 60.0;         ///< the MQ heaters' warm-up: readings before it are not used (s), ≥ 0
  double r0_calibration_s = 5.0;      ///< R0 is measured over this long after the warm-up, standing at home (s), > 0
  /// R0 measured at the start is raised when the rover meets cleaner air: the clean-air R0 of the sensing
  /// resistance low-passed over r0_track_smoothing_s, once it exceeds the current R0 by r0_track_step
  /// (a fraction; 0: never). Not with R0 given beforehand.
  double r0_track_smoothing_s = 10.0, r0_track_step = 0.05;
  double gas_stuck_s = 20.0;          ///< a gas channel at the same ADC count this long is flagged stuck (s), > 0
  double gas_smoothing_s = 1.5;       ///< the lag compensator's smoothing (s), > 0
  /// R0 of each MQ channel measured beforehand in clean air (Ω); NaN: measured at the start, which assumes the
  /// air at home is clean.
  double methane_r0_ohm = NAN, co_r0_ohm = NAN;
  /// First-order time constants of the slower sensors (their datasheets or a step test) and the smoothing of
  /// their lag compensation (s): a reading is placed where the rover was 2 × smoothing earlier.
  double temperature_tau_s = 20.0, temperature_smoothing_s = 4.0;
  double oxygen_tau_s = 6.5, h2s_tau_s = 13.0, cell_smoothing_s = 1.5;
  survey::GeigerTube tube;
  double dose_window_s = 4.0;         ///< the dose rate the executive sees is counted over this long (s), > 0
  double battery_capacity_ah = 6.0;   ///< for the state of charge (A·h), > 0
  double initial_state_of_charge = 1.0;  ///< at the start (-), in [0, 1]
  double tipped_over_tilt_rad = 1.0;  ///< a measured tilt beyond this is a rover on its side: ABORT (rad)
  double decision_period_s = 0.5;     ///< executive step period (s), > 0
  double frontier_period_s = 2.0;     ///< frontier re-choice period (s), > 0
  double complete_confirm_s = 6.0;    ///< "no frontier left" must hold this long (s), ≥ 0
  double frontier_goal_timeout_s = 150.0;  ///< per frontier or investigation goal (s), > 0
  double return_goal_timeout_s = 600.0;    ///< per attempt to reach home (s), > 0
  double sample_reach_m = 0.3;        ///< a sample point is reached this close (m), > 0
  /// A board trigger counts when its peak acceleration is at least seismic_floor_factor times the 90th
  /// percentile of the board's peaks over the seismic_floor_window_s before it (the rover's own shaking); 0: all.
  double seismic_floor_factor = 2.0, seismic_floor_window_s = 30.0;
  /// Corrupt frames over each link_window_s: more than link_log_fraction of the frames is logged, more than
  /// link_fault_fraction counts as a fault (s, -, -).
  double link_window_s = 10.0, link_log_fraction = 0.02, link_fault_fraction = 0.25;
  double standing_radps = 0.2;        ///< the probe is lowered once both sides turn slower than this (rad/s), > 0
  int sample_attempts = 3;            ///< attempts to reach a sample point before it is given up, ≥ 1
  double investigate_ring_m = 1.0;    ///< first ring radius around an anomaly (m), > 0
  int investigate_ring_points = 6;    ///< points per ring, ≥ 3
  double keep_out_ahead_m = 0.8;      ///< an alarm's keep-out disc is centred this far ahead (m), > 0
  double keep_out_radius_m = 0.55;    ///< ... with this radius (m), > 0
  /// Home this many tries in a row out of the planner's reach while the rover stands within home_search_m +
  /// home_reached_m of it: it stops there (DONE says how far from home) instead of aborting, ≥ 1.
  int home_attempts = 3;
  double home_settle_s = 10.0;        ///< the rover stands this long at home before it is done (s), ≥ 0
  double home_search_m = 1.0;         ///< home blocked in the map: the nearest acceptable place this close (m), ≥ 0
  double report_period_s = 5.0;       ///< the survey's report (the radiation fit) is recomputed this often (s), > 0
};

/// Empty when every field is in range, else "field: must be … (got …)".
std::string check(const MissionParams& p);

/// One soil/water sample with the place it was taken.
struct SampleRecord {
  std::string name;                   ///< the [[mission.sample]] name or "anomaly: …"
  double x_m = 0, y_m = 0;            ///< where the rover stood (own estimate) (m)
  double t_s = 0;
  companion::ProbeSample probe;       ///< valid == false when the probe gave no valid result
  bool taken = false;                 ///< the probe reported (valid or not)
  bool given_up = false;              ///< the point could not be reached
  std::string reason;
};

/// A decision for the log: an executive state change (from != to) or an action in a state (from == to).
struct DecisionRecord {
  double t_s = 0;
  std::string from, to, reason;
  Readings readings;
  double x_m = 0, y_m = 0;
};

/// The readings at the rover now, and what the survey uses.
struct MissionReadings {
  Readings at_robot;                  ///< as the executive sees them
  double methane_raw_ppm = 0, co_raw_ppm = 0;  ///< before the lag compensation
  double battery_voltage_v = NAN, battery_current_a = NAN, state_of_charge = 1, energy_used_wh = 0;
  double accel_rms_mps2 = NAN;
  double temperature_compensated_c = NAN;  ///< the survey's value (lag compensated)
  bool gas_ready = false;             ///< warmed up and R0 calibrated
  double methane_r0_ohm = NAN, co_r0_ohm = NAN;
};

class MissionCompanion : public companion::Companion {
 public:
  /// Throws std::invalid_argument for invalid params (check, nav::validate, the executive's check).
  MissionCompanion(const MissionParams& params, const companion::RobotConfig& robot);
  ~MissionCompanion() override;

  void advance(double t_s) override;
  void take_tx(std::vector<uint8_t>& out) override;
  void receive(uint8_t byte, double t_s) override;
  void receive_board(uint8_t byte, double t_s) override;
  void take_board_tx(std::vector<uint8_t>& out) override;

  /// DONE or ABORT.
  bool finished() const;
  /// The operator took the robot (a ground station's e-stop or MANUAL, companion::OperatorGate): while held,
  /// the executive does not step and the navigation is paused (it keeps mapping and localising); released,
  /// both go on from where the rover then is. Each change is logged as a decision with the reason.
  void set_operator_hold(bool held, double t_s, const std::string& reason);
  bool operator_hold() const { return operator_hold_; }
  State state() const { return exec_.state(); }
  const Executive& executive() const { return exec_; }
  const nav::NavigateCompanion& navigation() const { return *nav_; }
  nav::NavigateCompanion& navigation() { return *nav_; }
  const HazardSurvey& survey() const { return survey_; }
  const companion::BoardLink& board() const { return board_; }
  const MissionReadings& readings() const { return readings_; }
  /// The hazards as of the last report (recomputed every report_period_s, and by refresh_report()).
  const std::vector<Hazard>& hazards() const { return hazards_; }
  void refresh_report();
  const std::vector<SampleRecord>& samples() const { return samples_; }
  /// Every decision and action so far (the executive's state changes merged with the actions, by time).
  const std::vector<DecisionRecord>& decisions() const { return decisions_; }
  /// Decisions since the last call (for a log written as it goes).
  std::vector<DecisionRecord> take_new_decisions();
  /// The navigator's events (plans failed, back-offs, slips, safety stops, relocalisations) since the last call,
  /// for the mission's log (`nav_events`); at most the newest 10,000 are kept between calls.
  std::vector<nav::NavEvent> take_nav_events();
  const std::vector<nav::Polygon>& keep_out_zones() const { return keep_out_; }
  const nav::Polygon& area() const { return area_; }
  /// Frontier clusters at the last choice, and how many goals were blacklisted.
  std::size_t frontier_clusters() const { return last_step_.clusters; }
  std::size_t frontier_blacklisted() const { return explorer_.blacklist_size(); }
  bool exploration_complete() const { return complete_; }
  /// The explored (known) area of the map inside the exploration area (m²).
  double explored_area_m2() const;
  int goals_given() const { return goals_given_; }

 private:
  enum class Task : uint8_t { kNone, kFrontier, kSample, kInvestigate, kHome, kEscape };
  void on_telemetry(double t_s);
  void on_board_telemetry(double t_s);
  void on_fault_event(double t_s);
  void decide(double t_s);
  void act(const Command& c, double t_s);
  void log_action(double t_s, const std::string& reason);
  void give_goal(Task task, const nav::PointXY& p, double timeout_s, const std::string& why);
  void drop_goal(const std::string& why);
  void check_goal(double t_s, double dt_s);
  bool reachable(const nav::PointXY& p) const;
  const std::vector<float>& travel() const;
  int next_sample() const;
  void start_investigation(double t_s);
  void next_investigation_point(double t_s);
  double source_uncertainty_m() const;
  void keep_out_ahead(double t_s, const std::string& why);
  void radiation_keep_out(double t_s);
  void go_home(double t_s, const std::string& why);

  MissionParams p_;
  std::vector<nav::NavEvent> nav_events_;
  std::unique_ptr<nav::NavigateCompanion> nav_;
  companion::BoardLink board_;
  nav::FrontierExplorer explorer_;
  HazardSurvey survey_;
  Executive exec_;
  survey::MqCurve curves_[2];
  std::unique_ptr<survey::MqChannel> gas_[2];
  std::unique_ptr<survey::MqR0Calibration> r0_cal_[2];
  std::unique_ptr<survey::LagCompensator> temperature_lag_, oxygen_lag_, h2s_lag_;
  survey::PulseCounter geiger_;
  std::vector<std::pair<double, uint32_t>> recent_counts_;  // (t, pulses) over dose_window_s
  nav::Polygon area_;
  mutable std::vector<uint8_t> area_mask_;  // explored_area_m2()'s cells of the area, made at its first call
  std::vector<nav::Polygon> keep_out_;
  std::vector<std::pair<double, double>> radiation_zones_;
  MissionReadings readings_;
  std::vector<Hazard> hazards_;
  std::vector<SampleRecord> samples_;
  std::vector<int> sample_attempts_;
  std::vector<DecisionRecord> decisions_;
  std::size_t decisions_taken_ = 0, exec_decisions_seen_ = 0;

  double now_s_ = 0;
  bool operator_hold_ = false, nav_paused_before_hold_ = false;
  bool started_ = false;
  double t0_s_ = 0;
  bool mission_started_ = false;
  uint64_t fault_events_seen_ = 0;
  uint64_t telemetry_seen_ = 0, board_telemetry_seen_ = 0, triggers_seen_ = 0;
  double last_board_s_ = -1;
  double last_decision_s_ = -1e300, last_frontier_s_ = -1e300, last_report_s_ = -1e300;
  double no_frontier_since_s_ = -1;
  bool complete_ = false;
  nav::ExplorationStep last_step_;
  uint16_t faults_latched_ = 0, board_faults_latched_ = 0;
  int pending_faults_ = 0;
  double link_window_start_s_ = 0;
  uint64_t link_errors_at_ = 0, link_ok_at_ = 0;
  bool pending_trigger_ = false;
  std::deque<std::pair<double, double>> accel_peaks_;  // (t, board peak acceleration)
  double trigger_s_ = -1e300;  // board time of the pending trigger, on the caller's clock
  double charge_used_ah_ = 0;
  double max_tilt_rad_ = 0, tilt_now_rad_ = NAN;
  uint64_t bin_counts_ = 0;
  double bin_start_s_ = -1;
  uint16_t stuck_adc_[2] = {0xFFFF, 0xFFFF};
  double stuck_since_s_[2] = {0, 0};
  bool gas_stuck_[2] = {false, false};
  bool track_r0_ = false;
  double rs_lp_[2] = {0, 0}, rs_t_[2] = {-1, -1};
  uint64_t frame_errors_seen_ = 0;
  // The navigation goal the mission gave.
  Task task_ = Task::kNone;
  int nav_goal_ = -1;
  nav::PointXY task_goal_;
  double task_timeout_s_ = 0, task_active_s_ = 0;
  int goals_given_ = 0;
  mutable std::vector<float> travel_;
  mutable double travel_s_ = -1e300;
  nav::PointXY home_, home_goal_;
  bool home_goal_reached_ = false;
  double home_since_s_ = -1;
  int home_failures_ = 0;
  bool home_stopped_short_ = false;
  nav::PointXY last_passable_;
  bool has_passable_ = false;
  double last_passable_check_s_ = -1e300;
  int task_sample_ = -1;
  bool goal_failed_ = false, goal_reached_ = false;
  // Investigation.
  HazardKind inv_kind_ = HazardKind::kMethane;
  nav::PointXY inv_centre_;
  std::vector<nav::PointXY> inv_points_;
  int inv_ring_ = 0;
  bool inv_exhausted_ = false;  ///< no ring point left to drive to
  struct Investigated {
    HazardKind kind;
    double x_m, y_m;
  };
  std::vector<Investigated> investigated_;
  int pending_anomaly_ = -1;  // hazards_ index of the anomaly offered to the executive this step
  // Sampling.
  bool probe_requested_ = false, probe_done_ = false;
  int probe_refusals_ = 0;
  uint8_t probe_id_ = 0;
  int sampling_index_ = -1;   // samples_ index being sampled
  State last_state_ = State::kIdle;
  double last_backoff_s_ = -1e300;
};

}  // namespace mission
