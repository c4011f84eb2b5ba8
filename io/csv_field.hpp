// One field of a CSV row as RFC 4180 writes it: a field holding ',', '"', CR or LF is enclosed in
// double quotes with every inner '"' doubled; any other field (numbers, ordinary names) is written
// as it is, so files of ordinary names stay byte-identical to unquoted output.
#pragma once

#include <string>
#include <string_view>

namespace synergy::io {

std::string csv_field(std::string_view text);

}  // namespace synergy::io
