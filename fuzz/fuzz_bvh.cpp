// libFuzzer harness for the BVH reader (and arm extraction on what it accepts). Any exception other
// than IoError, any crash or sanitizer report is a bug. Run: scripts/fuzz.sh bvh
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <synergy/io/arm_extraction.hpp>
#include <synergy/io/bvh.hpp>
#include <synergy/io/text_file.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const synergy::io::Capture c = synergy::io::parse_bvh(text, "fuzz.bvh");
    if (c.motion.frames() > 0) (void)synergy::io::extract_arm(c);
  } catch (const synergy::io::IoError&) {
  }
  return 0;
}
