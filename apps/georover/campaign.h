#pragma once
/// \file campaign.h
/// `georover campaign SPEC.toml`: one base scenario, one command (sim, navigate or mission with its options),
/// parameters swept over any numeric scenario key (a grid of values, or uniform random draws with a seed) and
/// seeds; per run the metrics taken from the command's --json and pass/fail rules on them. The plan is a pure
/// function of the spec (run i is the same run whatever the number of workers), so a killed campaign resumes by
/// skipping the runs its table already holds.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

namespace georover_cli {

/// A malformed spec: what() is "file:line: key: what is wrong".
class CampaignError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CampaignParameter {
  /// A numeric scenario key, e.g. "terrain.friction_coeff", or one of an array-of-tables element, with its index
  /// counted from 0: "terrain.patch[0].friction_coeff", "obstacle[2].radius_m".
  std::string key;
  std::vector<double> values; ///< the grid's values (given, or min…max in count steps); empty when random
  bool random = false;        ///< uniform draws in [min, max]
  double min = 0, max = 0;
  int count = 0;              ///< grid points, or draws
  std::string column;         ///< its column in the table (key with '.' and '[' → '_', ']' dropped)
  int line = 0;               ///< the spec line of its key (for errors found when the variant is made)
};

struct CampaignMetric {
  std::string name;  ///< its column
  std::string json;  ///< a path into the command's --json: "max_tilt_deg", "goals.0.status", "link.reconnects"
};

struct CampaignRule {
  std::string metric;
  std::optional<double> min, max;      ///< a number in [min, max]
  std::optional<std::string> equals;   ///< or a text equal to this (e.g. "reached", "completed")
};

struct CampaignSpec {
  std::string path;      ///< the spec file
  std::string name;      ///< [campaign] name: the output folder's and table's name
  std::string command;   ///< sim | navigate | mission
  std::string scenario;  ///< an embedded name or a file (relative paths from the spec's folder)
  std::vector<std::string> options;  ///< more options of the command, e.g. ["--duration", "60"]
  uint64_t seed_first = 1, seed_last = 1;
  uint64_t random_seed = 1;  ///< for random parameters
  bool random = false;       ///< the parameters are drawn (count runs), not a grid
  int random_count = 0;
  std::vector<CampaignParameter> parameters;
  std::vector<CampaignMetric> metrics;
  std::vector<CampaignRule> rules;
};

/// Reads and checks a spec (every number against its key's range). Throws CampaignError.
CampaignSpec load_campaign(const std::string& path);

/// One run of the plan: its index, seed and one value per parameter (in the spec's order).
struct PlannedRun {
  int index = 0;
  uint64_t seed = 1;
  std::vector<double> values;
};

/// Every run, in a fixed order: the parameters' grid (first parameter slowest) or the random draws, each
/// with every seed.
std::vector<PlannedRun> plan_campaign(const CampaignSpec& spec);

/// The base scenario's text with the run's parameter values set (TOML written by toml++); a base scenario from a
/// file has its relative file references (heightmaps) made absolute, so the variant loads from any folder.
/// Throws CampaignError ("file:line: key: …") when an indexed key's element is not in the base scenario.
std::string campaign_variant(const std::string& base_text, const CampaignSpec& spec, const PlannedRun& run);

/// The value at a dotted path of a JSON document ("goals.0.status"); null when absent.
nlohmann::json json_at(const nlohmann::json& j, const std::string& path);

/// Whether a run's metrics pass every rule (a missing or null metric fails its rule).
bool campaign_passes(const CampaignSpec& spec, const std::vector<nlohmann::json>& metric_values);

/// The Wilson score interval of k successes in n trials at 95 % (lo, hi); (0, 1) when n is 0.
std::pair<double, double> wilson_interval(int k, int n);

}  // namespace georover_cli
