#include <synergy/core/options.hpp>

#include <cstdlib>

#include <synergy/core/validation.hpp>

namespace synergy {

bool Range::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

std::string Range::text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + (lo_open ? "(" : "[") + exact_number(lo) + ", " + exact_number(hi) + (hi_open ? ")" : "]");
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + exact_number(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + exact_number(hi);
  return "finite";
}

std::string_view option_type_name(OptionType type) {
  switch (type) {
    case OptionType::Real: return "number";
    case OptionType::Integer: return "integer";
    case OptionType::Boolean: return "boolean";
    case OptionType::Choice: return "choice";
  }
  return "?";
}

std::string option_value_text(const OptionValue& value) {
  if (const double* d = std::get_if<double>(&value)) return exact_number(*d);
  if (const std::int64_t* n = std::get_if<std::int64_t>(&value)) return std::to_string(*n);
  if (const bool* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  return "\"" + std::get<std::string>(value) + "\"";
}

OptionValue option_value_from_text(const std::string& text) {
  if (text == "true" || text == "false") return text == "true";
  char* end = nullptr;
  const long long n = std::strtoll(text.c_str(), &end, 10);
  if (!text.empty() && end && *end == '\0') return static_cast<std::int64_t>(n);
  const double d = std::strtod(text.c_str(), &end);
  if (!text.empty() && end && *end == '\0') return d;
  return text;
}

namespace detail {

void SpecCollector::add(const OptionInfo& i, OptionType type, ChoiceNames names, std::string default_text) {
  OptionSpec s;
  s.name = i.name;
  s.unit = i.unit;
  s.help = i.help;
  s.type = type;
  s.range = i.range;
  for (const char* n : names) s.choices.emplace_back(n);
  s.in_study = i.in_study;
  s.default_text = std::move(default_text);
  specs.push_back(std::move(s));
}

void RangeChecker::check(double x, const OptionInfo& i) {
  if (error.empty() && !i.range.contains(x)) error = invalid_value(i.name, x, ("must be " + i.range.text()).c_str());
}

const OptionValue* ValueAssigner::find(const OptionInfo& i) const {
  const auto it = values.find(std::string_view(i.name));
  return it == values.end() ? nullptr : &it->second;
}

void ValueAssigner::fail(const OptionInfo& i, const std::string& what) {
  if (error.empty()) error = std::string(i.name) + ": " + what;
}

std::string ValueAssigner::choice_list(ChoiceNames names) {
  std::string out;
  for (const char* n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

}  // namespace detail
}  // namespace synergy
