// libFuzzer harness for the AMC reader, against the fixed skeleton in tests/io/fuzz_skeleton.hpp
// (the regression test replays kept inputs against the same one). Any exception other than
// IoError, any crash or sanitizer report is a bug. Run: scripts/fuzz.sh amc
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <synergy/io/asf_amc.hpp>
#include <synergy/io/text_file.hpp>
#include "tests/io/fuzz_skeleton.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const synergy::io::AsfSkeleton asf = synergy::io::parse_asf(synergy::testing::kFuzzAsf, "fuzz.asf");
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)synergy::io::parse_amc(text, "fuzz.amc", asf);
  } catch (const synergy::io::IoError&) {
  }
  return 0;
}
