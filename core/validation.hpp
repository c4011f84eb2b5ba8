// The messages of the option structs' validate() functions: "field: value: why", with the value
// printed so that it reads back to the same double.
#pragma once

#include <cstdio>
#include <string>

namespace synergy {

/// `x` in the shortest "%.17g" form that reads back to the same double.
inline std::string exact_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// "field: value: why", the message of a rejected option.
inline std::string invalid_value(const char* field, double value, const char* why) {
  return std::string(field) + ": " + exact_number(value) + ": " + why;
}

}  // namespace synergy
