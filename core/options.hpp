// Options described once. Every options struct (IkOptions, ControllerOptions, each searcher's
// options, the fit settings, the arm's default lengths) has, next to it, a function
//     template <class V, class O> void describe_options(V& v, O& o)     (O: the struct, or const)
// that hands each field to the visitor `v` with its name, unit, bounds and help text:
//     v.real(o.jt_gain, {"jt_gain", "1/(s·m²)", "JT gain λ", Range::positive()});
// Everything that reads or writes options walks that description: range checks in validate(), the
// study file reader (TOML), the archive's writer and reader, the command line's flags and the
// option tables of docs/options.md (`synergy options`), so a new field is one line.
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace synergy {

/// Bounds of a numeric field, each end closed or open.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  static Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }

  /// Finite and within the bounds.
  bool contains(double x) const;
  /// "in (0, 1]", "> 0", ">= 1", "any finite value".
  std::string text() const;
};

/// What a field is.
struct OptionInfo {
  const char* name;       ///< snake_case: the TOML key, the archive attribute, the flag --name-with-dashes
  const char* unit = "";  ///< SI unit ("m", "rad/s", "1/s"); empty when dimensionless
  const char* help = "";
  Range range{};          ///< numeric fields only
  bool in_study = true;   ///< false: not settable from a study file (e.g. the rate, which is the capture's)
};

enum class OptionType { Real, Integer, Boolean, Choice };
std::string_view option_type_name(OptionType type);

/// A field's description without the struct: for documentation and generic readers.
struct OptionSpec {
  std::string name, unit, help;
  OptionType type = OptionType::Real;
  Range range;
  std::vector<std::string> choices;  ///< Choice fields: the names, in enum order
  bool in_study = true;
  std::string default_text;          ///< the default, as a study file writes it
};

/// A value of any field type; a choice field's value is its name.
using OptionValue = std::variant<double, std::int64_t, bool, std::string>;
/// Field name → value.
using OptionValues = std::map<std::string, OptionValue, std::less<>>;

/// The value as a study file writes it: numbers exactly (shortest round trip), true/false, "name".
std::string option_value_text(const OptionValue& value);
/// A command-line KEY=VALUE's value typed as a study file would spell it: true/false, an integer,
/// a number, otherwise text (a choice); the option's description then checks it.
OptionValue option_value_from_text(const std::string& text);

namespace detail {

/// The enum's names as given to choice().
using ChoiceNames = std::span<const char* const>;

struct SpecCollector {
  std::vector<OptionSpec> specs;
  template <class D>
  void real(const D& x, const OptionInfo& i) {
    add(i, OptionType::Real, {}, option_value_text(static_cast<double>(x)));
  }
  template <class N>
  void integer(const N& x, const OptionInfo& i) {
    add(i, OptionType::Integer, {}, std::to_string(x));
  }
  void boolean(const bool& x, const OptionInfo& i) { add(i, OptionType::Boolean, {}, x ? "true" : "false"); }
  template <class E>
  void choice(const E& x, const OptionInfo& i, ChoiceNames names) {
    add(i, OptionType::Choice, names, "\"" + std::string(names[static_cast<std::size_t>(x)]) + "\"");
  }
  void add(const OptionInfo& i, OptionType type, ChoiceNames names, std::string default_text);
};

struct RangeChecker {
  std::string error;
  template <class D>
  void real(const D& x, const OptionInfo& i) {
    check(static_cast<double>(x), i);
  }
  template <class N>
  void integer(const N& x, const OptionInfo& i) {
    check(static_cast<double>(x), i);
  }
  void boolean(const bool&, const OptionInfo&) {}
  template <class E>
  void choice(const E& x, const OptionInfo& i, ChoiceNames names) {
    const auto k = static_cast<std::size_t>(x);
    if (error.empty() && k >= names.size())
      error = std::string(i.name) + ": " + std::to_string(k) + ": not one of the choices";
  }
  void check(double x, const OptionInfo& i);
};

struct ValueCollector {
  OptionValues values;
  template <class D>
  void real(const D& x, const OptionInfo& i) {
    values[i.name] = static_cast<double>(x);
  }
  template <class N>
  void integer(const N& x, const OptionInfo& i) {
    values[i.name] = static_cast<std::int64_t>(x);
  }
  void boolean(const bool& x, const OptionInfo& i) { values[i.name] = x; }
  template <class E>
  void choice(const E& x, const OptionInfo& i, ChoiceNames names) {
    values[i.name] = std::string(names[static_cast<std::size_t>(x)]);
  }
};

/// Sets the fields named in `values`; the first problem (wrong type, out of range, unknown choice)
/// goes to `error` as "name: problem". Keys are checked by assign_options.
struct ValueAssigner {
  const OptionValues& values;
  std::string error;
  std::vector<std::string> known;
  template <class D>
  void real(D& x, const OptionInfo& i) {
    known.emplace_back(i.name);
    const OptionValue* v = find(i);
    if (!v) return;
    double d = 0;
    if (const double* p = std::get_if<double>(v)) d = *p;
    else if (const std::int64_t* n = std::get_if<std::int64_t>(v)) d = static_cast<double>(*n);
    else return fail(i, "expected a number");
    if (!i.range.contains(d)) return fail(i, option_value_text(d) + ": must be " + i.range.text());
    x = static_cast<D>(d);
  }
  template <class N>
  void integer(N& x, const OptionInfo& i) {
    known.emplace_back(i.name);
    const OptionValue* v = find(i);
    if (!v) return;
    std::int64_t n = 0;
    if (const std::int64_t* p = std::get_if<std::int64_t>(v)) n = *p;
    else if (const double* d = std::get_if<double>(v); d && std::isfinite(*d) && *d == std::floor(*d) &&
                                                         std::abs(*d) < 9e15)
      n = static_cast<std::int64_t>(*d);
    else return fail(i, "expected an integer");
    if (!i.range.contains(static_cast<double>(n)) || n < std::numeric_limits<N>::min() ||
        n > std::numeric_limits<N>::max())
      return fail(i, std::to_string(n) + ": must be " + i.range.text());
    x = static_cast<N>(n);
  }
  void boolean(bool& x, const OptionInfo& i) {
    known.emplace_back(i.name);
    const OptionValue* v = find(i);
    if (!v) return;
    if (const bool* b = std::get_if<bool>(v)) x = *b;
    else fail(i, "expected true or false");
  }
  template <class E>
  void choice(E& x, const OptionInfo& i, ChoiceNames names) {
    known.emplace_back(i.name);
    const OptionValue* v = find(i);
    if (!v) return;
    const std::string* s = std::get_if<std::string>(v);
    if (!s) return fail(i, "expected one of " + choice_list(names));
    for (std::size_t k = 0; k < names.size(); ++k)
      if (*s == names[k]) {
        x = static_cast<E>(k);
        return;
      }
    fail(i, "'" + *s + "' is not one of " + choice_list(names));
  }
  const OptionValue* find(const OptionInfo& i) const;
  void fail(const OptionInfo& i, const std::string& what);
  static std::string choice_list(ChoiceNames names);
};

}  // namespace detail

/// Every described field of T, with the defaults of a default-constructed T.
template <class T>
std::vector<OptionSpec> option_specs() {
  detail::SpecCollector c;
  const T defaults{};
  describe_options(c, defaults);
  return std::move(c.specs);
}

/// Empty when every described field of `o` is within its bounds, else "name: value: must be …".
template <class T>
std::string check_option_ranges(const T& o) {
  detail::RangeChecker c;
  describe_options(c, o);
  return c.error;
}

/// The described fields of `o` by name.
template <class T>
OptionValues option_values(const T& o) {
  detail::ValueCollector c;
  describe_options(c, o);
  return std::move(c.values);
}

/// Sets the fields of `o` named in `values`. Returns empty on success, else "name: problem"
/// (an unknown name lists the known ones); `o` may then be partly assigned.
template <class T>
std::string assign_options(T& o, const OptionValues& values) {
  detail::ValueAssigner a{values, {}, {}};
  describe_options(a, o);
  if (!a.error.empty()) return a.error;
  for (const auto& [name, value] : values) {
    bool found = false;
    for (const std::string& k : a.known) found = found || k == name;
    if (!found) {
      std::string list;
      for (const std::string& k : a.known) list += (list.empty() ? "" : ", ") + k;
      return name + ": unknown option (known: " + (list.empty() ? "none" : list) + ")";
    }
  }
  return {};
}

}  // namespace synergy
