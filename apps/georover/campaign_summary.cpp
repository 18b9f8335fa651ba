#include "apps/georover/campaign_summary.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "telemetry/web_assets.h"

namespace georover_cli {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A cell as a number: NaN when empty or not entirely a number.
double number_of(const std::string& cell) {
  if (cell.empty()) return kNaN;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  return (end && *end == '\0' && std::isfinite(v)) ? v : kNaN;
}

MetricStats stats_of(const std::vector<double>& xs) {
  MetricStats m;
  double sum = 0;
  for (double x : xs)
    if (std::isfinite(x)) {
      if (m.n == 0) m.min = m.max = x;
      m.min = std::min(m.min, x);
      m.max = std::max(m.max, x);
      sum += x;
      ++m.n;
    }
  if (m.n == 0) return m;
  m.mean = sum / m.n;
  double ss = 0;
  for (double x : xs)
    if (std::isfinite(x)) ss += (x - m.mean) * (x - m.mean);
  const double half = m.n > 1 ? student_t95(m.n - 1) * std::sqrt(ss / (m.n - 1) / m.n) : 0.0;
  m.ci_lo = m.mean - half;
  m.ci_hi = m.mean + half;
  return m;
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string escape_html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

// JSON inside a <script> element: "</" must not appear in it.
std::string script_json(const nlohmann::json& j) {
  std::string s = j.dump();
  for (size_t p = s.find("</"); p != std::string::npos; p = s.find("</", p + 2)) s.replace(p, 2, "<\\/");
  return s;
}

}  // namespace

double student_t95(int dof) {
  static const double t[31] = {0,      12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                               2.201,  2.179,  2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080,
                               2.074,  2.069,  2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return kNaN;
  if (dof <= 30) return t[dof];
  const double z = 1.959964;
  return z + (t[30] - z) * 30.0 / dof;
}

CampaignSummary summarise_campaign(const CampaignSpec& spec, const std::vector<std::string>& cols,
                                   const std::vector<std::vector<std::string>>& rows) {
  const auto col = [&](const std::string& name) -> long {
    const auto it = std::find(cols.begin(), cols.end(), name);
    return it == cols.end() ? -1 : long(it - cols.begin());
  };
  CampaignSummary s;
  const long pass_col = col("pass"), seed_col = col("seed");
  std::vector<long> metric_cols, param_cols;
  for (const CampaignMetric& m : spec.metrics) {
    s.metrics.push_back(m.name);
    metric_cols.push_back(col(m.name));
  }
  for (const CampaignParameter& p : spec.parameters) param_cols.push_back(col(p.column));
  const size_t nm = spec.metrics.size();
  s.run_values.assign(nm, {});
  std::vector<std::map<std::string, int>> text(nm);
  for (const auto& r : rows) {
    const auto cell = [&](long c) -> std::string { return c >= 0 && size_t(c) < r.size() ? r[size_t(c)] : ""; };
    const int pass = cell(pass_col) == "1";
    s.passed += pass;
    ++s.runs;
    s.run_pass.push_back(pass);
    s.run_seed.push_back(number_of(cell(seed_col)));
    for (size_t k = 0; k < nm; ++k) {
      const std::string c = cell(metric_cols[k]);
      const double v = number_of(c);
      s.run_values[k].push_back(v);
      if (!std::isfinite(v) && !c.empty()) ++text[k][c];
    }
  }
  s.rate = s.runs ? double(s.passed) / s.runs : 0.0;
  std::tie(s.rate_lo, s.rate_hi) = wilson_interval(s.passed, s.runs);
  for (size_t k = 0; k < nm; ++k) {
    s.overall.push_back(stats_of(s.run_values[k]));
    s.numeric.push_back(s.overall.back().n > 0 && text[k].empty());
    if (!text[k].empty()) {
      TextCounts t{s.metrics[k], {text[k].begin(), text[k].end()}};
      std::stable_sort(t.counts.begin(), t.counts.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
      s.text.push_back(t);
    }
  }
  // Per parameter: the groups, then each group's runs.
  for (size_t pi = 0; pi < spec.parameters.size(); ++pi) {
    const CampaignParameter& p = spec.parameters[pi];
    ParameterSummary ps{p.key, p.column, p.random, {}};
    std::vector<double> x;
    for (const auto& r : rows) x.push_back(param_cols[pi] >= 0 && size_t(param_cols[pi]) < r.size() ? number_of(r[size_t(param_cols[pi])]) : kNaN);
    std::vector<int> group_of(rows.size(), -1);
    if (!p.random) {
      std::vector<double> values = p.values;
      std::sort(values.begin(), values.end());
      values.erase(std::unique(values.begin(), values.end()), values.end());
      for (double v : values) ps.groups.push_back(SummaryGroup{v, v, v, 0, 0, 0, 0, 1, {}});
      for (size_t i = 0; i < rows.size(); ++i)
        for (size_t g = 0; g < values.size(); ++g)
          if (x[i] == values[g]) group_of[i] = int(g);
    } else {
      const int bins = std::max(1, std::min(12, int(std::lround(std::sqrt(double(rows.size()))))));
      const double w = (p.max - p.min) / bins;
      for (int b = 0; b < bins; ++b) {
        const double lo = p.min + w * b, hi = b + 1 == bins ? p.max : p.min + w * (b + 1);
        ps.groups.push_back(SummaryGroup{(lo + hi) / 2, lo, hi, 0, 0, 0, 0, 1, {}});
      }
      for (size_t i = 0; i < rows.size(); ++i)
        if (std::isfinite(x[i])) group_of[i] = w > 0 ? std::clamp(int((x[i] - p.min) / w), 0, bins - 1) : 0;
    }
    for (size_t g = 0; g < ps.groups.size(); ++g) {
      SummaryGroup& G = ps.groups[g];
      std::vector<std::vector<double>> vals(nm);
      for (size_t i = 0; i < rows.size(); ++i) {
        if (group_of[i] != int(g)) continue;
        ++G.runs;
        G.passed += s.run_pass[i];
        for (size_t k = 0; k < nm; ++k) vals[k].push_back(s.run_values[k][i]);
      }
      G.rate = G.runs ? double(G.passed) / G.runs : 0.0;
      std::tie(G.rate_lo, G.rate_hi) = wilson_interval(G.passed, G.runs);
      for (size_t k = 0; k < nm; ++k) G.metrics.push_back(stats_of(vals[k]));
    }
    s.parameters.push_back(ps);
  }
  return s;
}

std::string campaign_summary_html(const CampaignSpec& spec, const CampaignSummary& s) {
  nlohmann::json d;
  d["name"] = spec.name;
  d["metrics"] = s.metrics;
  d["numeric"] = s.numeric;
  nlohmann::json params = nlohmann::json::array();
  for (const ParameterSummary& p : s.parameters) {
    nlohmann::json pj{{"key", p.key}, {"binned", p.binned}};
    nlohmann::json rate = nlohmann::json::array(), metrics = nlohmann::json::array();
    for (size_t k = 0; k < s.metrics.size(); ++k) metrics.push_back(nlohmann::json::array());
    for (const SummaryGroup& g : p.groups) {
      if (g.runs == 0) continue;
      rate.push_back({g.value, {100 * g.rate_lo, 100 * g.rate, 100 * g.rate_hi}});
      for (size_t k = 0; k < s.metrics.size(); ++k) {
        const MetricStats& m = g.metrics[k];
        if (m.n > 0) metrics[k].push_back({g.value, {m.ci_lo, m.mean, m.ci_hi}});
      }
    }
    pj["rate"] = rate;
    pj["metrics"] = metrics;
    params.push_back(pj);
  }
  d["parameters"] = params;
  nlohmann::json runs = nlohmann::json::array();
  for (size_t i = 0; i < s.run_seed.size(); ++i) {
    nlohmann::json r = nlohmann::json::array({num(s.run_seed[i]), s.run_pass[i]});
    for (size_t k = 0; k < s.metrics.size(); ++k) r.push_back(num(s.run_values[k][i]));
    runs.push_back(r);
  }
  d["runs"] = runs;

  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>campaign " + escape_html(spec.name) + "</title>\n<style>";
  h += telemetry::web_assets::join(telemetry::web_assets::kDygraphCss);
  h += "\nbody{font:14px sans-serif;margin:1.5em;max-width:1100px}table{border-collapse:collapse;margin:.5em 0}"
       "td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}th{background:#eee}"
       ".chart{width:520px;height:260px;display:inline-block;margin:8px 16px 16px 0}"
       ".pass{color:#161}.fail{color:#a11}</style>\n<script>";
  h += telemetry::web_assets::join(telemetry::web_assets::kDygraphJs);
  h += "</script></head><body>\n";
  char buf[512];
  h += "<h1>Campaign " + escape_html(spec.name) + "</h1>\n<p>" + escape_html(spec.command) + " on " + escape_html(spec.scenario) +
       ", seeds " + std::to_string(spec.seed_first) + "–" + std::to_string(spec.seed_last) + ", spec " + escape_html(spec.path) + "</p>\n";
  std::snprintf(buf, sizeof buf, "<p id=\"rate\">Passed <b>%d of %d</b> runs: <b>%.1f %%</b> (95 %% Wilson interval %.1f–%.1f %%).</p>\n",
                s.passed, s.runs, 100 * s.rate, 100 * s.rate_lo, 100 * s.rate_hi);
  h += buf;
  if (!spec.rules.empty()) {
    h += "<p>A run passes when ";
    for (size_t i = 0; i < spec.rules.size(); ++i) {
      const CampaignRule& u = spec.rules[i];
      h += (i ? ", and " : "") + escape_html(u.metric);
      if (u.equals) h += " = " + escape_html(*u.equals);
      if (u.min) h += " ≥ " + nlohmann::json(*u.min).dump();
      if (u.max) h += " ≤ " + nlohmann::json(*u.max).dump();
    }
    h += ".</p>\n";
  }
  h += "<h2>Metrics over every run</h2>\n<table id=\"overall\"><tr><th>metric</th><th>runs</th><th>mean</th><th>95 % CI of the mean</th><th>min</th><th>max</th></tr>\n";
  for (size_t k = 0; k < s.metrics.size(); ++k) {
    const MetricStats& m = s.overall[k];
    if (!s.numeric[k]) continue;
    std::snprintf(buf, sizeof buf, "<tr><th>%s</th><td>%d</td><td>%.6g</td><td>%.6g – %.6g</td><td>%.6g</td><td>%.6g</td></tr>\n",
                  escape_html(s.metrics[k]).c_str(), m.n, m.mean, m.ci_lo, m.ci_hi, m.min, m.max);
    h += buf;
  }
  h += "</table>\n";
  for (const TextCounts& t : s.text) {
    h += "<p>" + escape_html(t.metric) + ": ";
    for (size_t i = 0; i < t.counts.size(); ++i)
      h += (i ? ", " : "") + escape_html(t.counts[i].first) + " " + std::to_string(t.counts[i].second);
    h += "</p>\n";
  }
  for (const ParameterSummary& p : s.parameters) {
    h += "<h2>Against " + escape_html(p.key) + (p.binned ? " (random, in bins)" : "") + "</h2>\n<table class=\"groups\"><tr><th>" +
         escape_html(p.key) + "</th><th>runs</th><th>passed</th><th>rate (95 % CI)</th>";
    for (size_t k = 0; k < s.metrics.size(); ++k)
      if (s.numeric[k]) h += "<th>" + escape_html(s.metrics[k]) + " mean (95 % CI)</th>";
    h += "</tr>\n";
    for (const SummaryGroup& g : p.groups) {
      if (p.binned) std::snprintf(buf, sizeof buf, "<tr><td>%.4g–%.4g</td>", g.lo, g.hi);
      else std::snprintf(buf, sizeof buf, "<tr><td>%.6g</td>", g.value);
      h += buf;
      std::snprintf(buf, sizeof buf, "<td>%d</td><td>%d</td><td>%.1f %% (%.1f–%.1f)</td>", g.runs, g.passed, 100 * g.rate, 100 * g.rate_lo,
                    100 * g.rate_hi);
      h += buf;
      for (size_t k = 0; k < s.metrics.size(); ++k) {
        if (!s.numeric[k]) continue;
        const MetricStats& m = g.metrics[k];
        if (m.n == 0) h += "<td></td>";
        else {
          std::snprintf(buf, sizeof buf, "<td>%.4g (%.4g–%.4g)</td>", m.mean, m.ci_lo, m.ci_hi);
          h += buf;
        }
      }
      h += "</tr>\n";
    }
    h += "</table>\n<div class=\"charts\"></div>\n";
  }
  h += "<h2>Every run</h2><div id=\"runs\"></div>\n";
  h += "<script id=\"campaign-data\" type=\"application/json\">" + script_json(d) + "</script>\n";
  h += R"JS(<script>
(function () {
  const d = JSON.parse(document.getElementById('campaign-data').textContent);
  let drawn = 0;
  function chart(parent, rows, title, xlabel, ylabel, labels, opts) {
    const div = document.createElement('div');
    div.className = 'chart';
    parent.appendChild(div);
    new Dygraph(div, rows, Object.assign({title: title, xlabel: xlabel, ylabel: ylabel, labels: labels,
      drawPoints: true, pointSize: 3, strokeWidth: 1.5, legend: 'follow'}, opts || {}));
    ++drawn;
  }
  const holders = document.querySelectorAll('.charts');
  d.parameters.forEach(function (p, i) {
    const at = holders[i];
    if (p.rate.length) chart(at, p.rate, 'success rate', p.key, 'passed (%)', [p.key, 'passed %'],
                             {customBars: true, valueRange: [0, 100]});
    d.metrics.forEach(function (m, k) {
      if (d.numeric[k] && p.metrics[k].length)
        chart(at, p.metrics[k], m + ' (mean, 95 % CI)', p.key, m, [p.key, m], {customBars: true});
    });
  });
  const runs = document.getElementById('runs');
  d.metrics.forEach(function (m, k) {
    if (!d.numeric[k]) return;
    const rows = [];
    d.runs.forEach(function (r, i) { if (r[2 + k] !== null) rows.push([i, r[1] ? r[2 + k] : null, r[1] ? null : r[2 + k]]); });
    if (rows.length) chart(runs, rows, m + ' per run', 'run', m, ['run', 'passed', 'failed'],
                           {strokeWidth: 0, colors: ['#2a2', '#c22']});
  });
  document.body.setAttribute('data-charts', String(drawn));
})();
</script>
</body></html>
)JS";
  return h;
}

}  // namespace georover_cli
