// Tests of telemetry/svg_plot: the SVG is well formed and the CSV writer checks its input.
#include "telemetry/svg_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace {

// Tests that a plot renders one polyline per series, escapes text and skips non-finite points.
TEST(SvgPlot, RendersSeries) {
  telemetry::Plot p{"a < b & c", "t (s)", "y", {}, false, 400, 300};
  p.series.push_back({"one", {0, 1, 2}, {0, 1, 4}});
  p.series.push_back({"two", {0, 1, 2}, {1, NAN, 3}, "", true});
  const std::string svg = telemetry::render_svg(p);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("a &lt; b &amp; c"), std::string::npos);
  size_t count = 0;
  for (size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) ++count;
  EXPECT_EQ(count, 2u);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

// Tests that an empty plot still renders.
TEST(SvgPlot, EmptyPlotRenders) {
  const std::string svg = telemetry::render_svg(telemetry::Plot{});
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

// Tests that the CSV has a header and rows and rejects ragged columns.
TEST(SvgPlot, CsvWriter) {
  const std::string path = ::testing::TempDir() + "/georover_test.csv";
  const std::vector<double> a{1, 2}, b{3.5, 4.25}, c{1};
  telemetry::write_csv(path, {"a", "b"}, {&a, &b});
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "a,b\n1,3.5\n2,4.25\n");
  EXPECT_THROW(telemetry::write_csv(path, {"a", "c"}, {&a, &c}), std::runtime_error);
  EXPECT_THROW(telemetry::write_csv("/proc/nope/x.csv", {"a"}, {&a}), std::runtime_error);
}

}  // namespace
