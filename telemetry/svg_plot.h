#pragma once
/// \file svg_plot.h
/// Minimal, dependency-free line plots written as standalone SVG files (axes, ticks, labels, legend).
#include <string>
#include <vector>

namespace telemetry {

/// One polyline of a plot.
struct Series {
  std::string label;      ///< legend text
  std::vector<double> x;  ///< abscissae (same length as y)
  std::vector<double> y;  ///< ordinates
  std::string color = ""; ///< CSS colour; empty = automatic palette
  bool dashed = false;
};

/// A 2-D line plot.
struct Plot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  bool equal_axes = false;  ///< same scale on x and y (for trajectories)
  int width_px = 720;
  int height_px = 440;
};

/// Renders the plot as an SVG document. Non-finite points are skipped; an empty plot still renders axes.
std::string render_svg(const Plot& plot);

/// Writes render_svg(plot) to `path`; throws std::runtime_error naming the path if it cannot.
void write_svg(const Plot& plot, const std::string& path);

/// Writes columns as CSV with a header row; all columns must have the same length (throws otherwise,
/// or if the file cannot be written).
void write_csv(const std::string& path, const std::vector<std::string>& header,
               const std::vector<const std::vector<double>*>& columns);

}  // namespace telemetry
