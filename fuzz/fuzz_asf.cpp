// libFuzzer harness for the ASF reader (and a rest-pose evaluation of what it accepts). Any
// exception other than IoError, any crash or sanitizer report is a bug. Run: scripts/fuzz.sh asf
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <synergy/io/asf_amc.hpp>
#include <synergy/io/text_file.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const synergy::io::AsfSkeleton asf = synergy::io::parse_asf(text, "fuzz.asf");
    synergy::io::SkeletonPose pose;
    synergy::io::evaluate_rest_pose(asf.skeleton, pose);
  } catch (const synergy::io::IoError&) {
  }
  return 0;
}
