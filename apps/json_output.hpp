// The synergy tool's --json outputs: nlohmann::ordered_json (keys keep their insertion order),
// printed compact on one line.
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

namespace synergy::cli {

using Json = nlohmann::ordered_json;

/// `j` on one line and a newline. Non-finite numbers come out as null; bytes that are not UTF-8
/// (a file name, a joint name) as U+FFFD rather than an exception.
inline void print_json(std::ostream& out, const Json& j) {
  out << j.dump(-1, ' ', false, Json::error_handler_t::replace) << "\n";
}

}  // namespace synergy::cli
