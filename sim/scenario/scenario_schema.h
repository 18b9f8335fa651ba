#pragma once
/// \file scenario_schema.h
/// The one place where every scenario key is declared: name, type, unit, default, range and meaning.
/// The loader reads keys only through a SchemaReader, which takes defaults and ranges from here,
/// rejects unknown (e.g. misspelled) keys, and reports every problem as `file:line: key: what is wrong`.
/// The README's scenario table is generated from (and checked against) this registry.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace sim {

/// A malformed scenario: carries the file, line (0 if unknown) and key path of the first problem.
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, int line, std::string key, const std::string& what);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }
  /// What is wrong, without the "file:line: key: " prefix of what().
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string message_;
};

/// Type of a scenario value.
enum class KeyKind : uint8_t {
  kNumber,     ///< floating point (integers accepted)
  kInteger,    ///< whole number
  kBool,       ///< true / false
  kString,     ///< free text
  kChoice,     ///< one of a fixed set of words (KeySpec::choices, separated by '|')
  kPath,       ///< a file path, relative to the scenario file's folder
  kPoints,     ///< array of [x, y] pairs (m)
  kTable,      ///< a table (section) — holds other keys
  kTableArray, ///< an array of tables ([[name]]) — each element holds the keys "name[].…"
};

/// One documented scenario key. Paths use '.' between tables and "[]" for array-of-tables elements,
/// e.g. "robot.mass_kg", "obstacle[].radius_m".
struct KeySpec {
  std::string path;
  KeyKind kind;
  std::string unit;     ///< SI unit, "-" for dimensionless, "" for text/tables
  std::string fallback; ///< default as text ("" = required, "none" = optional without default)
  double min = -1e300;  ///< inclusive range for numbers/integers
  double max = 1e300;
  std::string choices;  ///< for kChoice: "a|b|c"
  std::string doc;      ///< one-line meaning
};

/// The registry of every scenario key, in documentation order.
const std::vector<KeySpec>& scenario_keys();

/// Looks a key up by path; nullptr if unknown.
const KeySpec* find_key(std::string_view path);

/// The registry as a Markdown table (| key | type | unit | default | range | meaning |).
std::string scenario_keys_markdown();

/// Reads typed values out of a parsed TOML table, validating each against the registry.
/// Every accessor marks the key as used; finish() then rejects any key that was never asked for
/// (unknown or misspelled), naming its line and the closest known key.
class SchemaReader {
 public:
  SchemaReader(std::string file, const toml::table& root);

  /// The table at `path` ("" = root), or nullptr if absent. Throws if present but not a table.
  const toml::table* table(const std::string& path) const;
  /// The elements of the array of tables at `path` (empty if absent).
  std::vector<const toml::table*> table_array(const std::string& path) const;

  /// Value of a key in table `t` (found at `table_path`), with the registry's default when absent.
  /// `spec_path` is the registry path (e.g. "obstacle[].radius_m"); `shown_path` the concrete one
  /// for messages (e.g. "obstacle[2].radius_m"). Throw ScenarioError on wrong type, range or choice.
  double number(const toml::table* t, const std::string& table_path, const std::string& key) const;
  /// Like number(), but when the key is absent returns `current` (for keys whose default comes from a
  /// preset chosen elsewhere in the file; their registry default says so).
  double number_or(const toml::table* t, const std::string& table_path, const std::string& key, double current) const;
  int64_t integer(const toml::table* t, const std::string& table_path, const std::string& key) const;
  bool boolean(const toml::table* t, const std::string& table_path, const std::string& key) const;
  std::string string(const toml::table* t, const std::string& table_path, const std::string& key) const;
  /// For kChoice keys: the chosen word.
  std::string choice(const toml::table* t, const std::string& table_path, const std::string& key) const;
  /// For kPath keys: the path resolved against the scenario's folder ("" if absent and optional).
  std::string path(const toml::table* t, const std::string& table_path, const std::string& key) const;
  /// For kPoints keys: the [x, y] pairs.
  std::vector<std::pair<double, double>> points(const toml::table* t, const std::string& table_path,
                                                const std::string& key) const;
  /// True if the key is present in t.
  bool has(const toml::table* t, const std::string& key) const;

  /// Throws a ScenarioError at the line of `key` in `t` (or of the table) with `what`.
  [[noreturn]] void fail(const toml::table* t, const std::string& table_path, const std::string& key,
                         const std::string& what) const;

  /// Walks the whole document and throws for the first key that is not in the registry.
  void check_unknown_keys() const;

  const std::string& file() const { return file_; }

 private:
  const KeySpec& spec(const std::string& table_path, const std::string& key) const;
  const toml::node* node(const toml::table* t, const std::string& key) const;
  int line_of(const toml::table* t, const std::string& key) const;
  std::string shown(const std::string& table_path, const std::string& key) const;

  std::string file_;
  std::string dir_;
  const toml::table& root_;
};

/// Parses TOML text and reports a syntax error as ScenarioError(file, line, "", description).
toml::table parse_toml(std::string_view text, const std::string& file);

/// The registry path of a concrete table path: "obstacle[3]" → "obstacle[]".
std::string generic_path(const std::string& concrete);

}  // namespace sim
