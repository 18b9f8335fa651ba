#include "sim/scenario/scenario_schema.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace sim {

ScenarioError::ScenarioError(std::string file, int line, std::string key, const std::string& what)
    : std::runtime_error(file + ":" + (line > 0 ? std::to_string(line) : std::string("?")) + ": " +
                         (key.empty() ? std::string() : key + ": ") + what),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      message_(what) {}

std::string generic_path(const std::string& concrete) {
  std::string out;
  for (size_t i = 0; i < concrete.size(); ++i) {
    out += concrete[i];
    if (concrete[i] == '[') {
      while (i + 1 < concrete.size() && concrete[i + 1] != ']') ++i;
    }
  }
  return out;
}

const KeySpec* find_key(std::string_view path) {
  for (const KeySpec& k : scenario_keys())
    if (k.path == path) return &k;
  return nullptr;
}

namespace {

const char* kind_name(KeyKind k) {
  switch (k) {
    case KeyKind::kNumber: return "number";
    case KeyKind::kInteger: return "integer";
    case KeyKind::kBool: return "bool";
    case KeyKind::kString: return "string";
    case KeyKind::kChoice: return "choice";
    case KeyKind::kPath: return "path";
    case KeyKind::kPoints: return "[[x, y], …]";
    case KeyKind::kTable: return "table";
    case KeyKind::kTableArray: return "array of tables";
  }
  return "?";
}

std::string fmt_num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// The closest registered sibling key name of `path` (same parent table), or "".
std::string suggestion(const std::string& generic) {
  const size_t dot = generic.rfind('.');
  const std::string parent = dot == std::string::npos ? "" : generic.substr(0, dot);
  const std::string leaf = dot == std::string::npos ? generic : generic.substr(dot + 1);
  std::string best;
  size_t best_d = std::max<size_t>(3, leaf.size() / 3) + 1;
  for (const KeySpec& k : scenario_keys()) {
    const size_t kd = k.path.rfind('.');
    const std::string kparent = kd == std::string::npos ? "" : k.path.substr(0, kd);
    if (kparent != parent) continue;
    const std::string kleaf = kd == std::string::npos ? k.path : k.path.substr(kd + 1);
    const size_t d = edit_distance(leaf, kleaf);
    if (d < best_d) best_d = d, best = kleaf;
  }
  return best;
}

std::string join(const std::string& table_path, const std::string& key) {
  if (key.empty()) return table_path;
  return table_path.empty() ? key : table_path + "." + key;
}

}  // namespace

std::string scenario_keys_markdown() {
  std::ostringstream o;
  o << "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
  for (const KeySpec& k : scenario_keys()) {
    if (k.kind == KeyKind::kTable) continue;
    std::string range;
    if (k.kind == KeyKind::kNumber || k.kind == KeyKind::kInteger) {
      const bool lo = k.min > -1e299, hi = k.max < 1e299;
      if (lo && hi) range = fmt_num(k.min) + " … " + fmt_num(k.max);
      else if (lo) range = "≥ " + fmt_num(k.min);
      else if (hi) range = "≤ " + fmt_num(k.max);
    } else if (k.kind == KeyKind::kChoice) {
      range = k.choices;
      std::replace(range.begin(), range.end(), '|', ',');
      range = "one of " + range;
    }
    const std::string def = k.fallback.empty() ? "required" : k.fallback;
    o << "| `" << k.path << "` | " << kind_name(k.kind) << " | " << (k.unit.empty() ? "" : k.unit) << " | " << def
      << " | " << range << " | " << k.doc << " |\n";
  }
  return o.str();
}

toml::table parse_toml(std::string_view text, const std::string& file) {
  try {
    return toml::parse(text, std::string_view(file));
  } catch (const toml::parse_error& e) {
    throw ScenarioError(file, static_cast<int>(e.source().begin.line), "", std::string(e.description()));
  }
}

SchemaReader::SchemaReader(std::string file, const toml::table& root) : file_(std::move(file)), root_(root) {
  dir_ = std::filesystem::path(file_).parent_path().string();
}

std::string SchemaReader::shown(const std::string& table_path, const std::string& key) const {
  return join(table_path, key);
}

const KeySpec& SchemaReader::spec(const std::string& table_path, const std::string& key) const {
  const std::string g = generic_path(join(table_path, key));
  const KeySpec* s = find_key(g);
  // A key the code asks for but the registry lacks is a programming error, not bad input.
  if (!s) throw std::logic_error("scenario key not in registry: " + g);
  return *s;
}

const toml::node* SchemaReader::node(const toml::table* t, const std::string& key) const {
  return t ? t->get(key) : nullptr;
}

int SchemaReader::line_of(const toml::table* t, const std::string& key) const {
  if (t) {
    if (const toml::node* n = t->get(key)) return static_cast<int>(n->source().begin.line);
    return static_cast<int>(t->source().begin.line);
  }
  return 0;
}

void SchemaReader::fail(const toml::table* t, const std::string& table_path, const std::string& key,
                        const std::string& what) const {
  throw ScenarioError(file_, line_of(t, key), shown(table_path, key), what);
}

bool SchemaReader::has(const toml::table* t, const std::string& key) const { return node(t, key) != nullptr; }

const toml::table* SchemaReader::table(const std::string& path) const {
  if (path.empty()) return &root_;
  const toml::node* n = root_.at_path(path).node();
  if (!n) return nullptr;
  if (!n->is_table())
    throw ScenarioError(file_, static_cast<int>(n->source().begin.line), path, "must be a table ([" + path + "])");
  return n->as_table();
}

std::vector<const toml::table*> SchemaReader::table_array(const std::string& path) const {
  std::vector<const toml::table*> out;
  const toml::node* n = root_.at_path(path).node();
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables())
    throw ScenarioError(file_, static_cast<int>(n->source().begin.line), path,
                        "must be an array of tables ([[" + path + "]])");
  for (const toml::node& e : *a) out.push_back(e.as_table());
  return out;
}

double SchemaReader::number(const toml::table* t, const std::string& tp, const std::string& key) const {
  const KeySpec& s = spec(tp, key);
  const toml::node* n = node(t, key);
  double v;
  if (!n) {
    if (s.fallback.empty()) fail(t, tp, key, "required key is missing");
    v = std::stod(s.fallback);
  } else if (auto f = n->value<double>(); f && (n->is_floating_point() || n->is_integer())) {
    v = *f;
  } else {
    fail(t, tp, key, std::string("must be a number") + (s.unit.empty() || s.unit == "-" ? "" : " in " + s.unit));
  }
  if (!std::isfinite(v)) fail(t, tp, key, "must be finite");
  if (v < s.min || v > s.max)
    fail(t, tp, key, fmt_num(v) + " is out of range [" + (s.min > -1e299 ? fmt_num(s.min) : "-inf") + ", " +
                         (s.max < 1e299 ? fmt_num(s.max) : "inf") + "]" +
                         (s.unit.empty() || s.unit == "-" ? "" : " " + s.unit));
  return v;
}

double SchemaReader::number_or(const toml::table* t, const std::string& tp, const std::string& key,
                               double current) const {
  return has(t, key) ? number(t, tp, key) : current;
}

int64_t SchemaReader::integer(const toml::table* t, const std::string& tp, const std::string& key) const {
  const KeySpec& s = spec(tp, key);
  const toml::node* n = node(t, key);
  int64_t v;
  if (!n) {
    if (s.fallback.empty()) fail(t, tp, key, "required key is missing");
    v = std::stoll(s.fallback);
  } else if (n->is_integer()) {
    v = *n->value<int64_t>();
  } else {
    fail(t, tp, key, "must be a whole number");
  }
  if (double(v) < s.min || double(v) > s.max)
    fail(t, tp, key, std::to_string(v) + " is out of range [" + fmt_num(s.min) + ", " + fmt_num(s.max) + "]");
  return v;
}

bool SchemaReader::boolean(const toml::table* t, const std::string& tp, const std::string& key) const {
  const KeySpec& s = spec(tp, key);
  const toml::node* n = node(t, key);
  if (!n) {
    if (s.fallback.empty()) fail(t, tp, key, "required key is missing");
    return s.fallback == "true";
  }
  if (!n->is_boolean()) fail(t, tp, key, "must be true or false");
  return *n->value<bool>();
}

std::string SchemaReader::string(const toml::table* t, const std::string& tp, const std::string& key) const {
  const KeySpec& s = spec(tp, key);
  const toml::node* n = node(t, key);
  if (!n) {
    if (s.fallback.empty()) fail(t, tp, key, "required key is missing");
    return s.fallback == "none" ? std::string() : s.fallback;
  }
  if (!n->is_string()) fail(t, tp, key, "must be a string");
  return *n->value<std::string>();
}

std::string SchemaReader::choice(const toml::table* t, const std::string& tp, const std::string& key) const {
  const KeySpec& s = spec(tp, key);
  const std::string v = string(t, tp, key);
  std::stringstream ss(s.choices);
  for (std::string c; std::getline(ss, c, '|');)
    if (c == v) return v;
  std::string list = s.choices;
  std::replace(list.begin(), list.end(), '|', ',');
  fail(t, tp, key, "\"" + v + "\" is not one of " + list);
}

std::string SchemaReader::path(const toml::table* t, const std::string& tp, const std::string& key) const {
  const std::string v = string(t, tp, key);
  if (v.empty()) return v;
  const std::filesystem::path p(v);
  return p.is_absolute() || dir_.empty() ? v : (std::filesystem::path(dir_) / p).string();
}

std::vector<std::pair<double, double>> SchemaReader::points(const toml::table* t, const std::string& tp,
                                                            const std::string& key) const {
  const KeySpec& s = spec(tp, key);
  const toml::node* n = node(t, key);
  std::vector<std::pair<double, double>> out;
  if (!n) {
    if (s.fallback.empty()) fail(t, tp, key, "required key is missing");
    return out;
  }
  const toml::array* a = n->as_array();
  if (!a) fail(t, tp, key, "must be an array of [x, y] pairs (m)");
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::array* p = (*a)[i].as_array();
    auto num = [&](size_t j) -> std::optional<double> {
      if (!p || p->size() != 2) return std::nullopt;
      const toml::node& e = (*p)[j];
      if (!(e.is_floating_point() || e.is_integer())) return std::nullopt;
      const double v = *e.value<double>();
      return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
    };
    const auto x = num(0), y = num(1);
    if (!x || !y)
      throw ScenarioError(file_, static_cast<int>((*a)[i].source().begin.line), shown(tp, key),
                          "point " + std::to_string(i) + " must be [x, y] with two finite numbers (m)");
    out.emplace_back(*x, *y);
  }
  return out;
}

namespace {

void walk(const std::string& file, const toml::table& t, const std::string& path) {
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    const std::string full = join(path, key);
    const std::string g = generic_path(full);
    const KeySpec* s = find_key(g);
    const int line = static_cast<int>(k.source().begin.line);
    if (!s) {
      const std::string hint = suggestion(g);
      throw ScenarioError(file, line, full, hint.empty() ? "unknown key" : "unknown key (did you mean '" + hint + "'?)");
    }
    if (s->kind == KeyKind::kTable) {
      if (!v.is_table()) throw ScenarioError(file, line, full, "must be a table ([" + full + "])");
      walk(file, *v.as_table(), full);
    } else if (s->kind == KeyKind::kTableArray) {
      const toml::array* a = v.as_array();
      if (!a || !a->is_array_of_tables())
        throw ScenarioError(file, line, full, "must be an array of tables ([[" + full + "]])");
      for (size_t i = 0; i < a->size(); ++i) walk(file, *(*a)[i].as_table(), full + "[" + std::to_string(i) + "]");
    } else if (v.is_table()) {
      throw ScenarioError(file, line, full, std::string("must be a ") + kind_name(s->kind) + ", not a table");
    }
  }
}

}  // namespace

void SchemaReader::check_unknown_keys() const { walk(file_, root_, ""); }

}  // namespace sim
