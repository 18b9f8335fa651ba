// Tests of apps/georover/progress: the progress bar's text while running and when done.
#include "apps/georover/progress.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace {

using georover_cli::format_clock;
using georover_cli::format_progress;

// Tests that the running bar shows the fraction, the simulated time and the ETA from the mean rate so far.
TEST(Progress, RunningBarHasTimeAndEta) {
  // 8 of 20 simulated seconds took 2 wall seconds: 4 s/s, so 12 s left take 3 s.
  EXPECT_EQ(format_progress(8.0, 20.0, 2.0, false),
            "  [################                        ]  40 %    8.0 / 20.0 s  ETA 0:03");
  // No rate yet.
  EXPECT_EQ(format_progress(0.0, 20.0, 0.0, false),
            "  [                                        ]   0 %    0.0 / 20.0 s  ETA --:--");
  // Slow runs: 1 of 3600 s in 2 s leaves 7198 s = 1:59:58.
  EXPECT_NE(format_progress(1.0, 3600.0, 2.0, false).find("ETA 1:59:58"), std::string::npos);
}

// Tests the bar in counted things (a campaign's runs): 100 of 1000 runs in 20 s leave 900 in 180 s.
TEST(Progress, BarInRunsCountsWholeRuns) {
  EXPECT_EQ(format_progress(100.0, 1000.0, 20.0, false, "runs"),
            "  [####                                    ]  10 %  100 / 1000 runs  ETA 3:00");
  EXPECT_EQ(format_progress(1000.0, 1000.0, 1900.0, true, "runs"),
            "  [########################################] 100 %  1000 runs in 31:40");
}

// Tests that the finished bar is full and shows the final time, also when the run stopped early.
TEST(Progress, FinishedBarIsFull) {
  EXPECT_EQ(format_progress(20.0, 20.0, 5.2, true),
            "  [########################################] 100 %  20.0 s simulated in 0:05");
  EXPECT_EQ(format_progress(12.3, 20.0, 65.0, true),
            "  [########################################] 100 %  12.3 s simulated in 1:05");
}

// Tests the clock format and its guards.
TEST(Progress, ClockFormat) {
  EXPECT_EQ(format_clock(7.4), "0:07");
  EXPECT_EQ(format_clock(725), "12:05");
  EXPECT_EQ(format_clock(3723), "1:02:03");
  EXPECT_EQ(format_clock(NAN), "--:--");
  EXPECT_EQ(format_clock(-1), "--:--");
}

// Tests that the bar object ends on one full line after its updates, and draws nothing without a stream.
TEST(Progress, BarEndsFull) {
  char* text = nullptr;
  size_t size = 0;
  std::FILE* f = open_memstream(&text, &size);
  ASSERT_NE(f, nullptr);
  {
    georover_cli::ProgressBar bar(f);
    bar.update(5.0, 10.0);
    bar.finish(10.0);
  }
  std::fclose(f);
  const std::string out(text, size);
  std::free(text);
  const size_t last = out.rfind('\r');
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(out.substr(last + 1, 50), "  [########################################] 100 %");
  EXPECT_EQ(out.back(), '\n');
  georover_cli::ProgressBar silent(nullptr);
  silent.update(1, 2);
  silent.finish(2);  // no crash, nothing to check
}

}  // namespace
