#include "apps/georover/progress.h"

#include <algorithm>
#include <cmath>

namespace georover_cli {
namespace {
constexpr int kBarWidth = 40;
}

std::string format_clock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long long s = std::llround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
  return buf;
}

std::string format_progress(double t_s, double total_s, double wall_s, bool done, const char* unit) {
  const double total = total_s > 0 ? total_s : 0.0;
  const double t = std::clamp(std::isfinite(t_s) ? t_s : 0.0, 0.0, total);
  const double fraction = done ? 1.0 : (total > 0 ? t / total : 0.0);
  const int filled = static_cast<int>(kBarWidth * fraction);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kBarWidth, ' ');
  char buf[160];
  if (unit && done) {
    std::snprintf(buf, sizeof buf, "  [%s] 100 %%  %.0f %s in %s", bar.c_str(), t, unit, format_clock(wall_s).c_str());
  } else if (unit) {
    const double left_s = t > 0 && wall_s > 0 ? (total - t) * wall_s / t : NAN;
    std::snprintf(buf, sizeof buf, "  [%s] %3d %%  %.0f / %.0f %s  ETA %s", bar.c_str(), static_cast<int>(100.0 * fraction), t, total,
                  unit, format_clock(left_s).c_str());
  } else if (done) {
    std::snprintf(buf, sizeof buf, "  [%s] 100 %%  %.1f s simulated in %s", bar.c_str(), t, format_clock(wall_s).c_str());
  } else {
    // Time left at the mean rate so far (simulated seconds per wall second).
    const double left_s = t > 0 && wall_s > 0 ? (total - t) * wall_s / t : NAN;
    std::snprintf(buf, sizeof buf, "  [%s] %3d %%  %5.1f / %.1f s  ETA %s", bar.c_str(),
                  static_cast<int>(100.0 * fraction), t, total, format_clock(left_s).c_str());
  }
  return buf;
}

ProgressBar::ProgressBar(std::FILE* out, const char* unit) : out_(out), unit_(unit), start_(std::chrono::steady_clock::now()) {}

double ProgressBar::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::update(double t_s, double total_s) {
  total_s_ = total_s;
  if (!out_) return;
  // Padding overwrites what a longer previous line left behind.
  std::fprintf(out_, "\r%s   ", format_progress(t_s, total_s, wall_s(), false, unit_).c_str());
  std::fflush(out_);
  drawn_ = true;
}

void ProgressBar::finish(double t_s) {
  if (!out_) return;
  const double total = std::max(total_s_, t_s);
  std::fprintf(out_, "\r%s   \n", format_progress(t_s, total, wall_s(), true, unit_).c_str());
  std::fflush(out_);
  drawn_ = false;
}

void ProgressBar::cancel() {
  if (!out_ || !drawn_) return;
  std::fprintf(out_, "\n");
  drawn_ = false;
}

}  // namespace georover_cli
