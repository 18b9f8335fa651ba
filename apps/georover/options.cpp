#include "apps/georover/options.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

#include "sim/scenario/scenario_schema.h"

namespace georover_cli {
namespace {

// Shortest text that reads back as the same double ("0.001", "86400", "1e-05").
std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// An integer bound as int64_t; bounds beyond the type saturate (they are then no limit at all).
int64_t integer_bound(double b) {
  if (b >= 9.2233720368547758e18) return std::numeric_limits<int64_t>::max();
  if (b <= -9.2233720368547758e18) return std::numeric_limits<int64_t>::min();
  return static_cast<int64_t>(b);
}

// Which spec each option was declared with. The spec is owned by the option's validator (shared_ptr in its
// lambda), so an entry expires with its option: an address reused by a later option is never mistaken for it.
std::map<const CLI::Option*, std::weak_ptr<const NumericSpec>>& registry() {
  static std::map<const CLI::Option*, std::weak_ptr<const NumericSpec>> r;
  return r;
}

// The help text with "; default X" appended, unless it already names its default.
std::string with_default(const std::string& help, const std::string& value) {
  return help.find("default") != std::string::npos ? help : help + "; default " + value;
}

// Declares --name with the strict check; `store` receives the checked value.
CLI::Option* add_checked(CLI::App& cmd, const std::string& name, NumericSpec spec, const std::string& help,
                         std::function<void(const ParsedNumber&)> store) {
  auto owned = std::make_shared<const NumericSpec>(std::move(spec));
  CLI::Option* opt = cmd.add_option_function<std::string>(
      name,
      [owned, store = std::move(store)](const std::string& text) {
        std::string why;
        // The validator below has already accepted the text, so this parse succeeds.
        if (const auto v = parse_number(*owned, text, &why)) store(*v);
      },
      help);
  opt->type_name(owned->integer ? "INTEGER" : "NUMBER");
  CLI::Validator check(
      [owned](std::string& text) {
        std::string why;
        return parse_number(*owned, text, &why) ? std::string() : why;
      },
      range_text(*owned));  // --help shows "NUMBER:[0.001, 86400] s"
  check.name("georover-number");
  opt->check(check);
  registry()[opt] = owned;
  return opt;
}

}  // namespace

std::string range_text(const NumericSpec& s) {
  const auto bound = [&](double b) { return s.integer ? std::to_string(integer_bound(b)) : shortest(b); };
  std::string text = (s.min_exclusive ? "(" : "[") + bound(s.min) + ", " + bound(s.max) + (s.max_exclusive ? ")" : "]");
  if (!s.unit.empty() && s.unit != "-") text += " " + s.unit;
  return text;
}

std::string describe(const NumericSpec& s) { return (s.integer ? "an integer in " : "a number in ") + range_text(s); }

std::optional<ParsedNumber> parse_number(const NumericSpec& s, const std::string& text, std::string* why) {
  *why = "must be " + describe(s) + " (got '" + text + "')";
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') {  // "+2" is a number, "+-2" is not
    ++first;
    if (first != last && (*first == '-' || *first == '+')) return std::nullopt;
  }
  if (first == last) return std::nullopt;
  ParsedNumber v;
  if (s.integer) {
    const auto r = std::from_chars(first, last, v.integer);  // no overflow: result_out_of_range
    if (r.ec != std::errc() || r.ptr != last) return std::nullopt;
    const int64_t lo = integer_bound(s.min), hi = integer_bound(s.max);
    if (v.integer < lo || v.integer > hi || (s.min_exclusive && v.integer == lo) || (s.max_exclusive && v.integer == hi))
      return std::nullopt;
    v.real = static_cast<double>(v.integer);
    return v;
  }
  const auto r = std::from_chars(first, last, v.real);  // also out_of_range for 1e400 and 1e-400
  if (r.ec != std::errc() || r.ptr != last || !std::isfinite(v.real)) return std::nullopt;
  // Written so that a NaN could never pass: each test must be true to accept.
  const bool above_min = s.min_exclusive ? v.real > s.min : v.real >= s.min;
  const bool below_max = s.max_exclusive ? v.real < s.max : v.real <= s.max;
  if (!(above_min && below_max)) return std::nullopt;
  return v;
}

CLI::Option* add_number(CLI::App& cmd, const std::string& name, double* value, const NumericSpec& spec,
                        const std::string& help) {
  return add_checked(cmd, name, spec, with_default(help, shortest(*value)),
                     [value](const ParsedNumber& v) { *value = v.real; });
}

CLI::Option* add_number(CLI::App& cmd, const std::string& name, std::optional<double>* value,
                        const NumericSpec& spec, const std::string& help) {
  return add_checked(cmd, name, spec, help, [value](const ParsedNumber& v) { *value = v.real; });
}

CLI::Option* add_integer(CLI::App& cmd, const std::string& name, int* value, NumericSpec spec, const std::string& help) {
  spec.integer = true;
  if (spec.min < std::numeric_limits<int>::min() || spec.max > std::numeric_limits<int>::max())
    throw std::logic_error(name + ": range does not fit an int");
  return add_checked(cmd, name, std::move(spec), with_default(help, std::to_string(*value)),
                     [value](const ParsedNumber& v) { *value = static_cast<int>(v.integer); });
}

CLI::Option* add_integer(CLI::App& cmd, const std::string& name, std::optional<uint64_t>* value, NumericSpec spec,
                         const std::string& help) {
  spec.integer = true;
  if (spec.min < 0) throw std::logic_error(name + ": an unsigned option needs min >= 0");
  return add_checked(cmd, name, std::move(spec), help,
                     [value](const ParsedNumber& v) { *value = static_cast<uint64_t>(v.integer); });
}

const NumericSpec* numeric_spec(const CLI::Option& option) {
  const auto it = registry().find(&option);
  if (it == registry().end()) return nullptr;
  return it->second.lock().get();  // the option holds the other reference, so the pointer stays valid
}

NumericSpec scenario_key_spec(const std::string& key_path) {
  const sim::KeySpec* k = sim::find_key(key_path);
  if (!k || (k->kind != sim::KeyKind::kNumber && k->kind != sim::KeyKind::kInteger))
    throw std::logic_error("no numeric scenario key '" + key_path + "'");
  NumericSpec s;
  s.min = k->min;
  s.max = k->max;
  s.integer = k->kind == sim::KeyKind::kInteger;
  s.unit = k->unit == "-" ? "" : k->unit;
  return s;
}

}  // namespace georover_cli
