#include "apps/georover/campaign.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <toml++/toml.h>

#include "sim/scenario/scenario.h"
#include "sim/scenario/scenario_schema.h"

namespace georover_cli {
namespace {

struct Reader {
  std::string file;
  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& what) const {
    const int line = n ? int(n->source().begin.line) : 0;
    throw CampaignError(file + ":" + std::to_string(line) + ": " + key + ": " + what);
  }
  [[noreturn]] void fail_line(int line, const std::string& key, const std::string& what) const {
    throw CampaignError(file + ":" + std::to_string(line) + ": " + key + ": " + what);
  }
  // Keys other than those allowed are refused (a misspelling must not be ignored).
  void only(const toml::table& t, const std::string& where, std::initializer_list<const char*> keys) const {
    for (const auto& [k, v] : t) {
      bool ok = false;
      for (const char* a : keys) ok |= k.str() == a;
      if (!ok) fail(&v, where + std::string(k.str()), "unknown key (allowed: " + [&] {
        std::string s;
        for (const char* a : keys) s += (s.empty() ? "" : ", ") + std::string(a);
        return s;
      }() + ")");
    }
  }
  double number(const toml::table& t, const std::string& where, const char* key, const toml::node* parent) const {
    const toml::node* n = t.get(key);
    if (!n) fail(parent, where + key, "missing");
    std::optional<double> v = n->value<double>();
    if (!n->is_number() || !v || !std::isfinite(*v)) fail(n, where + key, "must be a finite number");
    return *v;
  }
  std::string text(const toml::table& t, const std::string& where, const char* key, const toml::node* parent, bool required) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail(parent, where + key, "missing");
      return "";
    }
    if (!n->is_string()) fail(n, where + key, "must be a string");
    return *n->value<std::string>();
  }
};

std::string column_of(const std::string& key) {
  std::string c;
  for (char ch : key) {
    if (ch == '.' || ch == '[') c += '_';
    else if (ch != ']') c += ch;
  }
  return c;
}

// One step of a dotted key: a table name, with the index of an array-of-tables element when given ("patch[1]").
struct KeyPart {
  std::string name;
  long index = -1;
};

// "terrain.patch[1].friction_coeff" → parts; an empty vector when an index is malformed.
std::vector<KeyPart> split_key(const std::string& key) {
  std::vector<KeyPart> parts;
  size_t from = 0;
  while (from <= key.size()) {
    const size_t dot = std::min(key.find('.', from), key.size());
    const std::string part = key.substr(from, dot - from);
    KeyPart kp;
    const size_t br = part.find('[');
    if (br == std::string::npos) {
      kp.name = part;
    } else {
      if (part.back() != ']' || br + 2 > part.size() - 1) return {};
      const std::string digits = part.substr(br + 1, part.size() - br - 2);
      if (digits.empty() || digits.size() > 4 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return {};
      kp.name = part.substr(0, br);
      kp.index = std::stol(digits);
    }
    if (kp.name.empty()) return {};
    parts.push_back(kp);
    from = dot + 1;
  }
  return parts;
}

// The registry's key for a key with element indices: "obstacle[2].radius_m" is "obstacle[].radius_m".
const sim::KeySpec* find_indexed_key(const std::string& key) {
  const std::vector<KeyPart> parts = split_key(key);
  if (parts.empty()) return nullptr;
  std::string generic;
  for (const KeyPart& p : parts) generic += (generic.empty() ? "" : ".") + p.name + (p.index >= 0 ? "[]" : "");
  return sim::find_key(generic);
}

// Relative file references of a base scenario (heightmaps…) made absolute from its folder, so that a variant
// written elsewhere finds them.
void absolute_paths(toml::table& t, const std::string& prefix, const std::filesystem::path& base_dir) {
  for (auto&& [k, v] : t) {
    const std::string full = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (toml::table* sub = v.as_table()) {
      absolute_paths(*sub, full, base_dir);
    } else if (toml::array* a = v.as_array(); a && a->is_array_of_tables()) {
      for (toml::node& e : *a) absolute_paths(*e.as_table(), full + "[]", base_dir);
    } else if (const sim::KeySpec* spec = sim::find_key(full); spec && spec->kind == sim::KeyKind::kPath && v.is_string()) {
      const std::filesystem::path f(*v.value<std::string>());
      if (f.is_relative()) *v.as_string() = (base_dir / f).lexically_normal().string();
    }
  }
}

bool valid_column(const std::string& c) {
  if (c.empty() || c.size() > 64 || std::isdigit(static_cast<unsigned char>(c[0]))) return false;
  for (char ch : c)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
  return true;
}

}  // namespace

CampaignSpec load_campaign(const std::string& path) {
  Reader r{path};
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const std::error_code ec;
    if (!std::filesystem::exists(path)) throw CampaignError(path + ": no such file");
    throw CampaignError(path + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  r.only(root, "", {"campaign"});
  const toml::table* c = root["campaign"].as_table();
  if (!c) r.fail_line(1, "campaign", "missing: the spec is one [campaign] table");
  r.only(*c, "campaign.", {"name", "command", "scenario", "options", "seeds", "random_seed", "random_count", "parameter", "metric", "rule"});
  CampaignSpec s;
  s.path = path;
  s.name = r.text(*c, "campaign.", "name", c, true);
  if (!valid_column(s.name)) r.fail(c->get("name"), "campaign.name", "must be letters, digits and '_' (it names the table and folder)");
  s.command = r.text(*c, "campaign.", "command", c, true);
  if (s.command != "sim" && s.command != "navigate" && s.command != "mission")
    r.fail(c->get("command"), "campaign.command", "must be one of sim, navigate, mission (got '" + s.command + "')");
  s.scenario = r.text(*c, "campaign.", "scenario", c, true);
  if (const toml::node* o = c->get("options")) {
    const toml::array* a = o->as_array();
    if (!a) r.fail(o, "campaign.options", "must be an array of strings, e.g. [\"--duration\", \"60\"]");
    for (const toml::node& e : *a) {
      if (!e.is_string()) r.fail(&e, "campaign.options", "must be an array of strings");
      const std::string v = *e.value<std::string>();
      for (const char* banned : {"--seed", "--json", "--out", "--no-log", "--serve", "--port", "--real-time"})
        if (v == banned) r.fail(&e, "campaign.options", std::string(banned) + " is the campaign's to set");
      s.options.push_back(v);
    }
  }
  if (const toml::node* n = c->get("seeds")) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer())
      r.fail(n, "campaign.seeds", "must be [FIRST, LAST], two integers");
    const int64_t f = *(*a)[0].value<int64_t>(), l = *(*a)[1].value<int64_t>();
    if (f < 0 || l < f || l - f >= 1000000) r.fail(n, "campaign.seeds", "must be 0 <= FIRST <= LAST, at most a million seeds");
    s.seed_first = uint64_t(f);
    s.seed_last = uint64_t(l);
  }
  if (const toml::node* n = c->get("random_seed")) {
    if (!n->is_integer() || *n->value<int64_t>() < 0) r.fail(n, "campaign.random_seed", "must be an integer >= 0");
    s.random_seed = uint64_t(*n->value<int64_t>());
  }
  if (const toml::node* n = c->get("random_count")) {
    if (!n->is_integer() || *n->value<int64_t>() < 1 || *n->value<int64_t>() > 100000)
      r.fail(n, "campaign.random_count", "must be an integer in [1, 100000]");
    s.random_count = int(*n->value<int64_t>());
  }
  // Parameters.
  if (const toml::node* n = c->get("parameter")) {
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables()) r.fail(n, "campaign.parameter", "must be [[campaign.parameter]] tables");
    for (const toml::node& e : *a) {
      const toml::table& t = *e.as_table();
      const std::string w = "campaign.parameter.";
      r.only(t, w, {"key", "values", "min", "max", "count", "random"});
      CampaignParameter p;
      p.key = r.text(t, w, "key", &e, true);
      p.line = int(t.get("key")->source().begin.line);
      if (p.key.find("[]") != std::string::npos && sim::find_key(p.key))
        r.fail(t.get("key"), w + "key", "'" + p.key + "' is inside an array of tables: say which element, e.g. obstacle[0].radius_m");
      const sim::KeySpec* k = find_indexed_key(p.key);
      if (!k) r.fail(t.get("key"), w + "key", "'" + p.key + "' is not a scenario key (`georover scenario keys` lists them)");
      if (k->kind != sim::KeyKind::kNumber && k->kind != sim::KeyKind::kInteger)
        r.fail(t.get("key"), w + "key", "'" + p.key + "' is not a number (only numeric keys are swept)");

      const bool integer = k->kind == sim::KeyKind::kInteger;
      const auto in_range = [&](double v, const toml::node* at, const char* what) {
        if (v < k->min || v > k->max || (integer && v != std::floor(v))) {
          std::ostringstream m;
          m << what << " " << v << " is outside " << p.key << "'s range [" << k->min << ", " << k->max << "]"
            << (integer ? " (integers)" : "");
          r.fail(at, w + std::string(what), m.str());
        }
      };
      if (const toml::node* rv = t.get("random")) {
        if (!rv->is_boolean()) r.fail(rv, w + "random", "must be true or false");
        p.random = *rv->value<bool>();
      }
      if (const toml::node* vs = t.get("values")) {
        if (p.random || t.get("min") || t.get("max") || t.get("count"))
          r.fail(vs, w + "values", "give either values, or min, max and count (and random)");
        const toml::array* va = vs->as_array();
        if (!va || va->empty()) r.fail(vs, w + "values", "must be a non-empty array of numbers");
        for (const toml::node& v : *va) {
          const std::optional<double> d = v.value<double>();
          if (!v.is_number() || !d || !std::isfinite(*d)) r.fail(&v, w + "values", "must be finite numbers");
          in_range(*d, &v, "values");
          p.values.push_back(*d);
        }
        p.count = int(p.values.size());
      } else {
        p.min = r.number(t, w, "min", &e);
        p.max = r.number(t, w, "max", &e);
        in_range(p.min, t.get("min"), "min");
        in_range(p.max, t.get("max"), "max");
        if (p.max < p.min) r.fail(t.get("max"), w + "max", "must be >= min");
        if (!p.random) {
          const toml::node* cn = t.get("count");
          if (!cn) r.fail(&e, w + "count", "missing (the grid's number of values)");
          if (!cn->is_integer() || *cn->value<int64_t>() < 1 || *cn->value<int64_t>() > 10000)
            r.fail(cn, w + "count", "must be an integer in [1, 10000]");
          p.count = int(*cn->value<int64_t>());
          for (int i = 0; i < p.count; ++i) {
            double v = p.count == 1 ? p.min : p.min + (p.max - p.min) * double(i) / double(p.count - 1);
            if (integer) v = std::round(v);
            p.values.push_back(v);
          }
        } else if (t.get("count")) {
          r.fail(t.get("count"), w + "count", "a random parameter's draws are [campaign] random_count");
        }
      }
      p.column = column_of(p.key);
      for (const CampaignParameter& q : s.parameters)
        if (q.key == p.key) r.fail(t.get("key"), w + "key", "'" + p.key + "' is swept twice");
      s.parameters.push_back(p);
    }
  }
  const bool any_random = std::any_of(s.parameters.begin(), s.parameters.end(), [](const CampaignParameter& p) { return p.random; });
  const bool any_grid = std::any_of(s.parameters.begin(), s.parameters.end(), [](const CampaignParameter& p) { return !p.random; });
  if (any_random && any_grid) r.fail(c->get("parameter"), "campaign.parameter", "all random or all grid, not both");
  s.random = any_random;
  if (s.random && s.random_count == 0) r.fail(c, "campaign.random_count", "missing: the number of random draws");
  if (!s.random && c->get("random_count")) r.fail(c->get("random_count"), "campaign.random_count", "only with random parameters");
  // Metrics and rules.
  if (const toml::node* n = c->get("metric")) {
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables()) r.fail(n, "campaign.metric", "must be [[campaign.metric]] tables");
    for (const toml::node& e : *a) {
      const toml::table& t = *e.as_table();
      r.only(t, "campaign.metric.", {"name", "json"});
      CampaignMetric m;
      m.json = r.text(t, "campaign.metric.", "json", &e, true);
      m.name = r.text(t, "campaign.metric.", "name", &e, false);
      if (m.name.empty()) m.name = column_of(m.json);
      if (!valid_column(m.name)) r.fail(&e, "campaign.metric.name", "must be letters, digits and '_' (it names a column)");
      for (const char* own : {"run", "seed", "pass", "status", "exit_code", "wall_s"})
        if (m.name == own)
          r.fail(&e, "campaign.metric.name", "'" + m.name + "' is a column of the table itself: give the metric a name, e.g. name = \"mission_" + m.name + "\"");
      for (const CampaignParameter& p : s.parameters)
        if (p.column == m.name) r.fail(&e, "campaign.metric.name", "'" + m.name + "' is a parameter's column");
      for (const CampaignMetric& q : s.metrics)
        if (q.name == m.name) r.fail(&e, "campaign.metric.name", "'" + m.name + "' twice");
      s.metrics.push_back(m);
    }
  }
  if (s.metrics.empty()) r.fail(c, "campaign.metric", "missing: at least one [[campaign.metric]] (a key of the command's --json)");
  if (const toml::node* n = c->get("rule")) {
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables()) r.fail(n, "campaign.rule", "must be [[campaign.rule]] tables");
    for (const toml::node& e : *a) {
      const toml::table& t = *e.as_table();
      r.only(t, "campaign.rule.", {"metric", "min", "max", "equals"});
      CampaignRule u;
      u.metric = r.text(t, "campaign.rule.", "metric", &e, true);
      if (std::none_of(s.metrics.begin(), s.metrics.end(), [&](const CampaignMetric& m) { return m.name == u.metric; }))
        r.fail(t.get("metric"), "campaign.rule.metric", "'" + u.metric + "' is not a [[campaign.metric]] name");
      if (t.get("min")) u.min = r.number(t, "campaign.rule.", "min", &e);
      if (t.get("max")) u.max = r.number(t, "campaign.rule.", "max", &e);
      if (t.get("equals")) u.equals = r.text(t, "campaign.rule.", "equals", &e, true);
      if (!u.min && !u.max && !u.equals) r.fail(&e, "campaign.rule", "needs min, max or equals");
      if (u.equals && (u.min || u.max)) r.fail(&e, "campaign.rule", "equals, or min/max: not both");
      s.rules.push_back(u);
    }
  }
  // The base scenario must load.
  std::string base = s.scenario;
  if (!std::filesystem::exists(std::filesystem::path(path).parent_path() / base) && !sim::embedded_scenario_text(base).empty()) {
    // an embedded scenario
  } else {
    const std::filesystem::path sp(path), bp(base);
    if (bp.is_relative()) base = (sp.parent_path() / bp).string();
    if (!std::filesystem::exists(base))
      r.fail(c->get("scenario"), "campaign.scenario", "'" + s.scenario + "' is neither an embedded scenario nor a file");
    s.scenario = base;
  }
  return s;
}

std::vector<PlannedRun> plan_campaign(const CampaignSpec& s) {
  std::vector<std::vector<double>> combos;
  if (s.random) {
    std::mt19937_64 rng(s.random_seed);
    for (int i = 0; i < s.random_count; ++i) {
      std::vector<double> v;
      for (const CampaignParameter& p : s.parameters) {
        const double u = double(rng() >> 11) * 0x1.0p-53;  // [0, 1): the same on every platform
        double x = p.min + (p.max - p.min) * u;
        const sim::KeySpec* k = find_indexed_key(p.key);
        if (k && k->kind == sim::KeyKind::kInteger) x = std::round(x);
        v.push_back(x);
      }
      combos.push_back(v);
    }
  } else {
    combos.push_back({});
    for (const CampaignParameter& p : s.parameters) {
      std::vector<std::vector<double>> next;
      for (const auto& c : combos)
        for (double v : p.values) {
          auto d = c;
          d.push_back(v);
          next.push_back(d);
        }
      combos = next;
    }
  }
  std::vector<PlannedRun> runs;
  for (const auto& c : combos)
    for (uint64_t seed = s.seed_first; seed <= s.seed_last; ++seed) runs.push_back({int(runs.size()), seed, c});
  return runs;
}

std::string campaign_variant(const std::string& base_text, const CampaignSpec& s, const PlannedRun& run) {
  toml::table t = toml::parse(base_text);
  if (std::filesystem::exists(s.scenario))  // a file (not an embedded scenario): its relative references
    absolute_paths(t, "", std::filesystem::absolute(s.scenario).parent_path());
  for (size_t i = 0; i < s.parameters.size(); ++i) {
    const std::string& key = s.parameters[i].key;
    const std::vector<KeyPart> parts = split_key(key);
    toml::table* cur = &t;
    for (size_t j = 0; j + 1 < parts.size(); ++j) {
      const KeyPart& part = parts[j];
      if (part.index < 0) {
        if (!cur->contains(part.name)) cur->insert(part.name, toml::table{});
        cur = (*cur)[part.name].as_table();
        if (!cur)
          throw CampaignError(s.path + ":" + std::to_string(s.parameters[i].line) + ": campaign.parameter.key: " + key +
                              ": the base scenario's '" + part.name + "' is not a table");
      } else {
        toml::array* a = (*cur)[part.name].as_array();
        if (!a || size_t(part.index) >= a->size() || !(*a)[size_t(part.index)].is_table())
          throw CampaignError(s.path + ":" + std::to_string(s.parameters[i].line) + ": campaign.parameter.key: " + key +
                              ": the base scenario has no " + part.name + "[" + std::to_string(part.index) + "] (it has " +
                              std::to_string(a ? a->size() : 0) + ", counted from 0)");
        cur = (*a)[size_t(part.index)].as_table();
      }
    }
    const std::string& leaf = parts.back().name;
    const sim::KeySpec* k = find_indexed_key(key);
    if (k && k->kind == sim::KeyKind::kInteger)
      cur->insert_or_assign(leaf, int64_t(std::llround(run.values[i])));
    else
      cur->insert_or_assign(leaf, run.values[i]);
  }
  std::ostringstream o;
  o << t << "\n";
  return o.str();
}

nlohmann::json json_at(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* cur = &j;
  size_t from = 0;
  while (true) {
    const size_t dot = path.find('.', from);
    const std::string part = path.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (cur->is_object()) {
      if (!cur->contains(part)) return nullptr;
      cur = &(*cur)[part];
    } else if (cur->is_array()) {
      char* end = nullptr;
      const unsigned long i = std::strtoul(part.c_str(), &end, 10);
      if (part.empty() || *end || i >= cur->size()) return nullptr;
      cur = &(*cur)[i];
    } else {
      return nullptr;
    }
    if (dot == std::string::npos) return *cur;
    from = dot + 1;
  }
}

bool campaign_passes(const CampaignSpec& s, const std::vector<nlohmann::json>& values) {
  for (const CampaignRule& u : s.rules) {
    size_t i = 0;
    while (i < s.metrics.size() && s.metrics[i].name != u.metric) ++i;
    if (i >= values.size()) return false;
    const nlohmann::json& v = values[i];
    if (u.equals) {
      if (!(v.is_string() ? v.get<std::string>() == *u.equals : v.dump() == *u.equals)) return false;
      continue;
    }
    double x;
    if (v.is_number()) x = v.get<double>();
    else if (v.is_boolean()) x = v.get<bool>() ? 1 : 0;
    else return false;
    if (!std::isfinite(x) || (u.min && x < *u.min) || (u.max && x > *u.max)) return false;
  }
  return true;
}

std::pair<double, double> wilson_interval(int k, int n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054, p = double(k) / n, z2 = z * z / n;
  const double centre = (p + z2 / 2) / (1 + z2), half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / (1 + z2);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace georover_cli
