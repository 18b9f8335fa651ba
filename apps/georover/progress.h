#pragma once
/// \file progress.h
/// The progress bar `georover sim` and `georover hil` draw on a terminal: bar, percentage, simulated time and
/// an estimate of the wall-clock time left, from the rate so far. The text is a pure function (tested); the
/// command decides whether to draw at all (only when stderr is a terminal).
#include <chrono>
#include <cstdio>
#include <string>

namespace georover_cli {

/// One state of the bar, without the leading '\r':
/// "  [################                        ]  40 %   8.0 / 20.0 s  ETA 0:03" while running (`done` false;
/// "ETA --:--" before any rate is known), and, when `done`, a full bar with the final simulated time (also
/// when the run stopped before total_s) and the wall time it took:
/// "  [########################################] 100 %  20.0 s simulated in 0:05".
/// `t_s` is clamped to [0, total_s]; `wall_s` is the wall-clock time since the start (s).
/// With `unit` (e.g. "runs", for `georover campaign`) the counts are whole things of that unit instead of
/// simulated seconds: "  [####  ]  10 %  100 / 1000 runs  ETA 3:10", done "… 100 %  1000 runs in 31:40".
std::string format_progress(double t_s, double total_s, double wall_s, bool done, const char* unit = nullptr);

/// A duration for people: "0:07", "12:05", "1:02:03" (rounded to whole seconds; "--:--" if not finite or < 0).
std::string format_clock(double seconds);

/// Draws the bar on `out` (nullptr: draws nothing). Not thread-safe; one run per bar.
class ProgressBar {
 public:
  /// `unit`: count things of that unit (format_progress), e.g. "runs"; nullptr: simulated seconds.
  explicit ProgressBar(std::FILE* out, const char* unit = nullptr);
  /// Redraws the bar at simulated time `t_s` of `total_s` (s).
  void update(double t_s, double total_s);
  /// Ends the bar full, with the final simulated time `t_s` (s), also when the run ended early, and a newline.
  void finish(double t_s);
  /// Ends the line without completing the bar (the run failed); nothing if nothing was drawn.
  void cancel();

 private:
  double wall_s() const;
  std::FILE* out_;
  const char* unit_;
  std::chrono::steady_clock::time_point start_;
  double total_s_ = 0;
  bool drawn_ = false;
};

}  // namespace georover_cli
