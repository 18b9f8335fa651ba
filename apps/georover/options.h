#pragma once
/// \file options.h
/// The one place where the CLI's numeric options are declared and checked. Every number a user types goes
/// through add_number() or add_integer(): the text is parsed strictly (the whole text, finite, no overflow)
/// and checked against the option's range, and a bad value fails the parse with one line naming the option
/// and its range, e.g. "--duration: must be a number in [0.001, 86400] s (got 'nan')" (exit code 2).
/// Each option remembers its range (numeric_spec()), so a test can enumerate them all.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

namespace georover_cli {

/// The allowed values of a numeric option.
struct NumericSpec {
  double min = 0;              ///< lower bound (in the option's unit)
  double max = 0;              ///< upper bound (in the option's unit)
  bool min_exclusive = false;  ///< true: min itself is not allowed
  bool max_exclusive = false;  ///< true: max itself is not allowed
  bool integer = false;        ///< whole numbers only (stored as int64_t; bounds must be exact in a double)
  std::string unit;            ///< printed after the range, e.g. "s", "rad/s"; "" for none
};

/// The range alone: "[0.001, 86400] s", "(0, 10] m" (shown in --help).
std::string range_text(const NumericSpec& spec);

/// The range as a user reads it: "a number in [0.001, 86400] s", "an integer in [0, 9000000000000000000]",
/// "a number in (0, 10] m".
std::string describe(const NumericSpec& spec);

/// A checked value: `real` always, `integer` too for integer specs.
struct ParsedNumber {
  double real = 0;
  int64_t integer = 0;
};

/// Parses `text` strictly against `spec`: the whole text must be one number ("1e3", "-2.5"; for integers
/// only digits with an optional sign), finite, representable (no overflow), and inside the range. Returns the
/// value, or std::nullopt and sets `*why` to "must be <describe(spec)> (got '<text>')".
std::optional<ParsedNumber> parse_number(const NumericSpec& spec, const std::string& text, std::string* why);

/// A real-valued option --name bound to `*value` (its current value is the default shown in --help).
CLI::Option* add_number(CLI::App& cmd, const std::string& name, double* value, const NumericSpec& spec,
                        const std::string& help);
/// The same for an option without a default: `*value` stays empty unless the option is given.
CLI::Option* add_number(CLI::App& cmd, const std::string& name, std::optional<double>* value,
                        const NumericSpec& spec, const std::string& help);
/// An integer option (spec.integer is forced to true).
CLI::Option* add_integer(CLI::App& cmd, const std::string& name, int* value, NumericSpec spec, const std::string& help);
/// An integer option without a default (spec.integer is forced to true; spec.min must be ≥ 0).
CLI::Option* add_integer(CLI::App& cmd, const std::string& name, std::optional<uint64_t>* value, NumericSpec spec,
                         const std::string& help);

/// The range an option was declared with through add_number()/add_integer(), or nullptr for any other option.
const NumericSpec* numeric_spec(const CLI::Option& option);

/// Ranges shared by several subcommands.
inline const NumericSpec kStepTargetSpec{0.01, 1000.0, false, false, false, "rad/s"};  ///< a motor speed step
inline const NumericSpec kSupplySpec{0.1, 1000.0, false, false, false, "V"};           ///< a supply voltage

/// The spec of a scenario key's number or integer (sim/scenario/scenario_keys.cpp) — for CLI options that override
/// that key, so that both accept the same values. Throws std::logic_error for an unknown key.
NumericSpec scenario_key_spec(const std::string& key_path);

}  // namespace georover_cli
