// The messages of the option structs' validate() functions: "field: value: why", with the value
// printed so that it reads back to the same double (the project's one exact number formatter).
#pragma once

#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

namespace synergy {

/// `x` as the shortest text that reads back to the same double (std::to_chars): "0.1", "1e-05",
/// "18"; "nan", "inf" and "-inf" for non-finite values.
inline std::string exact_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

/// "field: value: why", the message of a rejected option.
inline std::string invalid_value(const char* field, double value, const char* why) {
  return std::string(field) + ": " + exact_number(value) + ": " + why;
}

}  // namespace synergy
