#include <synergy/core/arguments.hpp>

#include <charconv>
#include <cmath>

#include <synergy/core/errors.hpp>
#include <synergy/core/validation.hpp>

namespace synergy {

const OptionSpec* find_option_spec(const std::vector<OptionSpec>& specs, std::string_view name) {
  for (const OptionSpec& s : specs)
    if (s.name == name) return &s;
  return nullptr;
}

const OptionSpec& argument_spec(std::string_view name) {
  static const std::vector<OptionSpec> specs = option_specs<RunArguments>();
  const OptionSpec* s = find_option_spec(specs, name);
  if (!s) throw InternalError("argument_spec: no description of '" + std::string(name) + "'");
  return *s;
}

namespace {

std::string must_be(const OptionSpec& spec) { return "must be " + spec.range.text(); }

}  // namespace

std::string check_argument_text(const OptionSpec& spec, std::string_view text, std::string_view what) {
  const std::string where = std::string(what) + ": " + std::string(text) + ": ";
  if (text.empty()) return std::string(what) + ": empty (expected " + std::string(option_type_name(spec.type)) + ")";
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (spec.type == OptionType::Integer) {
    std::int64_t n = 0;
    const auto [end, ec] = std::from_chars(first, last, n);
    if (ec == std::errc::result_out_of_range) return where + must_be(spec);
    if (ec != std::errc() || end != last) return where + "not an integer";
    if (!spec.range.contains(static_cast<double>(n))) return where + must_be(spec);
    return {};
  }
  if (spec.type == OptionType::Real) {
    double x = 0;
    const auto [end, ec] = std::from_chars(first, last, x);
    if (ec != std::errc() || end != last) return where + "not a number";
    if (!std::isfinite(x)) return where + "not a finite number";
    if (!spec.range.contains(x)) return where + must_be(spec);
    return {};
  }
  return {};
}

std::string check_argument_value(const OptionSpec& spec, double value, std::string_view what) {
  const bool whole = std::isfinite(value) && value == std::floor(value) && std::fabs(value) < 9e18;
  const std::string where = std::string(what) + ": " +
                            (whole ? std::to_string(static_cast<long long>(value)) : exact_number(value)) + ": ";
  if (!std::isfinite(value)) return where + "not a finite number";
  if (spec.type == OptionType::Integer && value != std::floor(value)) return where + "not an integer";
  if (!spec.range.contains(value)) return where + must_be(spec);
  return {};
}

void check_dof_count(int n) {
  static const OptionSpec& spec = argument_spec("dofs");
  if (const std::string e = check_argument_value(spec, n, "dofs"); !e.empty()) throw InputError(e);
}

}  // namespace synergy
