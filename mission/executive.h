#pragma once
/// \file executive.h
/// The mission executive: a small state machine that decides what the rover does next from what the companion
/// knows — the exploration's state, the hazard readings, the seismic trigger, the battery, faults, the tip-over
/// margin and the sample points. It drives nothing itself: each call returns the state and the goal to go
/// to, and every state change is a Decision (time, from, to, reason, the readings behind it) for the log.
///
///   IDLE ──start──▶ EXPLORE ⇄ INVESTIGATE      (a reading above its warning level: sample around it until the
///                     │  ⇅        │             source's uncertainty is below investigate_done_m or the
///                     │ SAMPLE ◀──┘             investigation's time budget is spent)
///                     ▼                         SAMPLE: stop at a sample point or an anomaly, run the probe
///                  RETURN ──home──▶ DONE
///   any moving state ──seismic trigger──▶ HOLD ──quiet for quiet_s──▶ the state it left
///   any state ──tipped over / link lost for link_lost_abort_s / too many failed goals──▶ ABORT
///
/// RETURN is entered when exploration is complete, the time or energy budget is spent, the battery is low,
/// faults repeat (fault_limit within fault_window_s), or methane reaches its alarm level at the robot (it
/// withdraws from an explosive atmosphere). Every alarm-level place becomes a keep-out zone (the caller adds
/// it to the costmap ahead of the rover): the rover never drives deeper into it and explores on around it. A low tip-over margin asks the caller to back off and mark the slope (back_off).
#include <cstdint>
#include <string>
#include <vector>

namespace mission {

enum class State : uint8_t { kIdle, kExplore, kInvestigate, kSample, kReturn, kHold, kDone, kAbort };
const char* to_string(State s);

/// Warning and alarm levels (documented defaults: docs/mission.md). A reading at or above `alarm` — or, for
/// oxygen, outside the alarm band — makes the place a keep-out zone (the rover explores on around it); methane
/// at its alarm level also sends the rover home when withdraw_on_methane_alarm (an explosive atmosphere: the
/// rover's electronics are not intrinsically safe, and mining practice withdraws powered equipment there).
struct Thresholds {
  double methane_warn_ppm = 10000.0;   ///< 1.0 % vol = 20 % LEL (ppm)
  double methane_alarm_ppm = 15000.0;  ///< 1.5 % vol (ppm)
  double co_warn_ppm = 35.0;           ///< (ppm)
  double co_alarm_ppm = 200.0;         ///< (ppm)
  double h2s_warn_ppm = 10.0;          ///< (ppm)
  double h2s_alarm_ppm = 15.0;         ///< (ppm)
  double oxygen_low_vol_pct = 19.5;    ///< below: warning (% vol)
  double oxygen_high_vol_pct = 23.5;   ///< above: warning (% vol)
  double oxygen_alarm_low_vol_pct = 18.0;  ///< below: alarm (% vol)
  double dose_warn_usv_h = 5.0;        ///< (µSv/h)
  double dose_keep_out_usv_h = 100.0;  ///< the IAEA's responder cordon (µSv/h)
  double temperature_warn_c = 40.0;    ///< a hot spot worth investigating (°C)
  double tip_margin_low_rad = 0.35;    ///< back off below this worst-heading margin (rad)
  bool withdraw_on_methane_alarm = true;  ///< methane at its alarm level: return home (see above)
};

/// Budgets and timing.
struct ExecutiveParams {
  Thresholds thresholds;
  double time_budget_s = 1800.0;        ///< exploration time before RETURN (s), > 0
  double energy_budget_wh = 1e9;        ///< energy before RETURN (Wh), > 0
  double battery_return_fraction = 0.3; ///< state of charge at which it returns (-), in [0, 1]
  double quiet_s = 10.0;                ///< ground quiet this long after a seismic trigger before resuming (s), ≥ 0
  int fault_limit = 3;                  ///< faults within fault_window_s that send it home, ≥ 1
  double fault_window_s = 60.0;         ///< (s), > 0
  double investigate_done_m = 0.5;      ///< source uncertainty at which an investigation ends (m), > 0
  double investigate_budget_s = 180.0;  ///< longest investigation of one anomaly (s), > 0
  double sample_duration_s = 30.0;      ///< time the probe needs at a stop (s), ≥ 0
  double home_reached_m = 0.3;          ///< RETURN ends this close to home (m), > 0
  double link_lost_abort_s = 30.0;      ///< no telemetry this long: ABORT (s), > 0
  int failed_goal_limit = 10;           ///< consecutive unreachable goals before ABORT, ≥ 1
};

/// Empty when every field is in range, else "field: must be … (got …)".
std::string check(const ExecutiveParams& p);

/// The hazard readings at the robot now (NaN when the sensor has no valid reading).
struct Readings {
  double methane_ppm = 0.0;
  double co_ppm = 0.0;
  double h2s_ppm = 0.0;
  double oxygen_vol_pct = 20.9;
  double dose_usv_h = 0.0;
  double temperature_c = 15.0;
  double tip_margin_rad = 1.0;
};

/// What the companion knows at one step.
struct Inputs {
  double t_s = 0.0;                  ///< mission time (s)
  double x_m = 0.0, y_m = 0.0;       ///< estimated position (m)
  Readings readings;
  bool exploration_complete = false; ///< the frontier explorer found nothing reachable left
  bool seismic_trigger = false;      ///< a trigger in this step
  double battery_fraction = 1.0;     ///< state of charge estimate (-)
  double energy_used_wh = 0.0;       ///< (Wh)
  int new_faults = 0;                ///< faults raised in this step (latched bits newly set, link errors bursts)
  double telemetry_age_s = 0.0;      ///< age of the last valid telemetry (s)
  bool tipped_over = false;          ///< the robot reports tilt beyond its limit
  bool goal_failed = false;          ///< the current goal was reported unreachable in this step
  bool goal_reached = false;         ///< the current goal was reached in this step
  /// INVESTIGATE: the current source estimate's 1σ radius (m); inf while there is none.
  double source_uncertainty_m = 1e9;
  /// INVESTIGATE: no point of any ring around the anomaly is reachable in the rover's map (it lies beyond what
  /// has been explored): standing out the budget would learn nothing, exploring on may open the way.
  bool investigation_exhausted = false;
  /// An anomaly the survey sees but has not located well (below any warning level, e.g. a hot spot of a few
  /// degrees): its one-line description (empty: none) and where it seems to be. EXPLORE investigates it as it
  /// does a warning.
  std::string anomaly;
  double anomaly_x_m = 0.0, anomaly_y_m = 0.0;
  /// RETURN: the navigation reached the place it was sent to as home — home itself, or, when home is blocked
  /// in the rover's map, the nearest place to it the planner accepts.
  bool home_goal_reached = false;
  /// RETURN ends only once this is true: the caller has let the rover stand at home long enough for its
  /// localisation to settle (a scan matched against the map made on the way out).
  bool home_settled = true;
  double home_goal_offset_m = 0.0;   ///< that place's distance from home (m)
  bool sample_point_here = false;    ///< a [[mission.sample]] point (or an anomaly) is within reach now
  bool probe_done = false;           ///< the probe reported its result
};

/// A logged decision.
struct Decision {
  double t_s = 0.0;
  State from = State::kIdle, to = State::kIdle;
  std::string reason;    ///< e.g. "methane 12000 ppm ≥ warn 10000 ppm"
  Readings readings;     ///< what it saw
  double x_m = 0.0, y_m = 0.0;
};

/// What to do now.
struct Command {
  State state = State::kIdle;
  bool move = false;          ///< false: stand still (HOLD, SAMPLE, DONE, ABORT, IDLE)
  bool back_off = false;      ///< the tip-over margin is low: back off and mark the slope
  bool keep_out_here = false; ///< an alarm level at the robot: add a keep-out zone ahead of it
  bool lower_probe = false;   ///< SAMPLE: run the probe
};

class Executive {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit Executive(const ExecutiveParams& params = ExecutiveParams{});
  /// Starts the mission at home (x, y) and time t: IDLE → EXPLORE.
  void start(double t_s, double home_x_m, double home_y_m);
  /// One decision step.
  Command step(const Inputs& in);
  State state() const { return state_; }
  const std::vector<Decision>& decisions() const { return decisions_; }
  const ExecutiveParams& params() const { return p_; }
  /// Why the mission ended (DONE or ABORT), empty before.
  const std::string& end_reason() const { return end_reason_; }

 private:
  void go(State to, const Inputs& in, const std::string& why);
  bool moving_state() const;
  std::string alarm_reason(const Readings& r) const;
  std::string warning_reason(const Readings& r) const;

  ExecutiveParams p_;
  State state_ = State::kIdle;
  State resume_ = State::kExplore;  // the state HOLD returns to
  double home_x_m_ = 0, home_y_m_ = 0;
  double start_t_s_ = 0;
  double last_trigger_t_s_ = -1e300;
  double state_since_s_ = 0;
  double sample_started_s_ = 0;
  int failed_goals_ = 0;
  std::vector<double> fault_times_;
  std::vector<Decision> decisions_;
  std::string end_reason_;
  // An anomaly investigated once is not investigated again within this radius (m).
  std::vector<std::pair<double, double>> investigated_;
};

}  // namespace mission
