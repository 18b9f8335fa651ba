#include "telemetry/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace telemetry {
namespace {

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// A "nice" tick step (1, 2 or 5 × 10^k) giving about `target` ticks over `span`.
double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::fabs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

}  // namespace

std::string render_svg(const Plot& p) {
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const Series& s : p.series)
    for (size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      xmin = std::min(xmin, s.x[k]), xmax = std::max(xmax, s.x[k]);
      ymin = std::min(ymin, s.y[k]), ymax = std::max(ymax, s.y[k]);
    }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (xmax - xmin < 1e-12) xmin -= 0.5, xmax += 0.5;
  if (ymax - ymin < 1e-12) ymin -= 0.5, ymax += 0.5;
  const double ypad = 0.05 * (ymax - ymin);
  ymin -= ypad, ymax += ypad;
  const double left = 70, right = 20, top = 36, bottom = 50;
  const double pw = p.width_px - left - right, ph = p.height_px - top - bottom;
  if (p.equal_axes) {  // grow the tighter axis so one metre is as long on both
    const double sx = (xmax - xmin) / pw, sy = (ymax - ymin) / ph;
    if (sx > sy) {
      const double c = 0.5 * (ymin + ymax), h = 0.5 * sx * ph;
      ymin = c - h, ymax = c + h;
    } else {
      const double c = 0.5 * (xmin + xmax), h = 0.5 * sy * pw;
      xmin = c - h, xmax = c + h;
    }
  }
  auto X = [&](double x) { return left + (x - xmin) / (xmax - xmin) * pw; };
  auto Y = [&](double y) { return top + (ymax - y) / (ymax - ymin) * ph; };

  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << p.width_px << "\" height=\"" << p.height_px
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << p.width_px / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">" << escape(p.title)
    << "</text>\n";
  // Grid and ticks.
  const double xs = nice_step(xmax - xmin, 8), ys = nice_step(ymax - ymin, 6);
  for (double v = std::ceil(xmin / xs) * xs; v <= xmax + 1e-9 * xs; v += xs) {
    o << "<line x1=\"" << X(v) << "\" y1=\"" << top << "\" x2=\"" << X(v) << "\" y2=\"" << top + ph
      << "\" stroke=\"#e5e5e5\"/>\n";
    o << "<text x=\"" << X(v) << "\" y=\"" << top + ph + 16 << "\" text-anchor=\"middle\">" << fmt(v) << "</text>\n";
  }
  for (double v = std::ceil(ymin / ys) * ys; v <= ymax + 1e-9 * ys; v += ys) {
    o << "<line x1=\"" << left << "\" y1=\"" << Y(v) << "\" x2=\"" << left + pw << "\" y2=\"" << Y(v)
      << "\" stroke=\"#e5e5e5\"/>\n";
    o << "<text x=\"" << left - 6 << "\" y=\"" << Y(v) + 4 << "\" text-anchor=\"end\">" << fmt(v) << "</text>\n";
  }
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#333\"/>\n";
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << p.height_px - 12 << "\" text-anchor=\"middle\">"
    << escape(p.x_label) << "</text>\n";
  o << "<text transform=\"translate(16," << top + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << escape(p.y_label) << "</text>\n";
  // Series.
  for (size_t i = 0; i < p.series.size(); ++i) {
    const Series& s = p.series[i];
    const std::string color = s.color.empty() ? kPalette[i % (sizeof kPalette / sizeof kPalette[0])] : s.color;
    o << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"1.8\""
      << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << " points=\"";
    // Thin very long series to at most ~4000 points; the plot is a picture, the CSV has every sample.
    const size_t n = std::min(s.x.size(), s.y.size());
    const size_t stride = std::max<size_t>(1, n / 4000);
    for (size_t k = 0; k < n; k += stride)
      if (std::isfinite(s.x[k]) && std::isfinite(s.y[k])) o << X(s.x[k]) << ',' << Y(s.y[k]) << ' ';
    if (n > 0 && (n - 1) % stride != 0 && std::isfinite(s.x[n - 1]) && std::isfinite(s.y[n - 1]))
      o << X(s.x[n - 1]) << ',' << Y(s.y[n - 1]);
    o << "\"/>\n";
    const double ly = top + 16 + 16.0 * double(i);
    o << "<line x1=\"" << left + pw - 190 << "\" y1=\"" << ly - 4 << "\" x2=\"" << left + pw - 165 << "\" y2=\""
      << ly - 4 << "\" stroke=\"" << color << "\" stroke-width=\"2\"" << (s.dashed ? " stroke-dasharray=\"6,4\"" : "")
      << "/>\n";
    o << "<text x=\"" << left + pw - 160 << "\" y=\"" << ly << "\">" << escape(s.label) << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

void write_svg(const Plot& plot, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  f << render_svg(plot);
  if (!f) throw std::runtime_error(path + ": write failed");
}

void write_csv(const std::string& path, const std::vector<std::string>& header,
               const std::vector<const std::vector<double>*>& columns) {
  if (header.size() != columns.size()) throw std::runtime_error(path + ": header and columns differ in count");
  const size_t n = columns.empty() ? 0 : columns[0]->size();
  for (const auto* c : columns)
    if (c->size() != n) throw std::runtime_error(path + ": columns differ in length");
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  for (size_t i = 0; i < header.size(); ++i) f << (i ? "," : "") << header[i];
  f << '\n';
  char buf[40];
  for (size_t r = 0; r < n; ++r) {
    for (size_t i = 0; i < columns.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.9g", (*columns[i])[r]);
      f << (i ? "," : "") << buf;
    }
    f << '\n';
  }
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace telemetry
