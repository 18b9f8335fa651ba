#pragma once
/// \file campaign_summary.h
/// The statistics and the HTML page of a finished campaign (`campaign-out/<name>/summary.html`): the success
/// rate with its 95 % Wilson interval, overall and against each swept parameter, and each numeric metric's mean
/// with a 95 % confidence interval of the mean (Student's t) against each parameter. A grid parameter is grouped
/// by its values; a random one into equal-width bins (√n of them, at most 12). The page is one self-contained
/// file: the data as JSON and Debian's dygraphs inlined, one chart per (parameter, quantity) with error bars.
#include <string>
#include <vector>

#include "apps/georover/campaign.h"

namespace georover_cli {

/// A numeric metric over a set of runs; n = 0 when none of them had a number.
struct MetricStats {
  int n = 0;
  double mean = 0, ci_lo = 0, ci_hi = 0;  ///< the mean and its 95 % interval (equal to the mean for n = 1)
  double min = 0, max = 0;
};

/// The runs whose parameter value fell in one group (a grid value, or a bin of a random parameter).
struct SummaryGroup {
  double value = 0;           ///< the grid value, or the bin's centre
  double lo = 0, hi = 0;      ///< the bin's edges (= value for a grid)
  int runs = 0, passed = 0;
  double rate = 0, rate_lo = 0, rate_hi = 1;  ///< passed / runs and its Wilson 95 % interval
  std::vector<MetricStats> metrics;           ///< per metric of the spec (n = 0 for a text metric)
};

struct ParameterSummary {
  std::string key, column;
  bool binned = false;  ///< a random parameter, grouped into bins
  std::vector<SummaryGroup> groups;
};

/// A text metric's values and how often each occurred (e.g. status: completed 37, timeout 2).
struct TextCounts {
  std::string metric;
  std::vector<std::pair<std::string, int>> counts;  ///< most frequent first
};

struct CampaignSummary {
  int runs = 0, passed = 0;
  double rate = 0, rate_lo = 0, rate_hi = 1;
  std::vector<std::string> metrics;       ///< the spec's metric names, in order
  std::vector<bool> numeric;              ///< per metric: it had at least one number and no text
  std::vector<MetricStats> overall;       ///< per metric, over every run
  std::vector<ParameterSummary> parameters;
  std::vector<TextCounts> text;
  /// Every run in run order: its seed, whether it passed, and each metric's number (NaN when not a number),
  /// for the page's per-run scatter.
  std::vector<double> run_seed;
  std::vector<int> run_pass;
  std::vector<std::vector<double>> run_values;  ///< [metric][run]
};

/// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom (≥ 1): tabulated to 30, then
/// interpolated in 1/dof towards the normal's 1.95996 (within 0.1 % of the exact value).
double student_t95(int dof);

/// Statistics of the table `cols` × `rows` (the CSV's cells: numbers as text, "" for null) for `spec`.
/// Rows whose status is not "ok" (the child failed to run) count as runs that did not pass.
CampaignSummary summarise_campaign(const CampaignSpec& spec, const std::vector<std::string>& cols,
                                   const std::vector<std::vector<std::string>>& rows);

/// The self-contained HTML page of the summary (no network).
std::string campaign_summary_html(const CampaignSpec& spec, const CampaignSummary& summary);

}  // namespace georover_cli
