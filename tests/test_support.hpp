// Helpers shared by the test suites: where the shared captures are, and skipping without them.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include <synergy/io/data_root.hpp>

namespace synergy::testing {

/// The shared captures: the data root of io/data_root.hpp's order (SYNERGY_DATA, then
/// SYNERGY_MOCAP_DIR), else ../shared/mocap (the build's SYNERGY_MOCAP_DIR).
inline std::filesystem::path mocap_dir() {
  const io::DataRoot root = io::data_root_override();
  return root.path.empty() ? std::filesystem::path(SYNERGY_MOCAP_DIR) : std::filesystem::path(root.path);
}

inline std::filesystem::path source_dir() { return SYNERGY_SOURCE_DIR; }

}  // namespace synergy::testing

/// Skips the current test when a shared capture file or folder is missing; under CI (CI=true) a
/// missing capture fails the test instead, so CI never passes by skipping.
#define SYNERGY_REQUIRE_MOCAP(relative)                                                        \
  do {                                                                                         \
    if (!std::filesystem::exists(::synergy::testing::mocap_dir() / (relative))) {              \
      const char* ci_ = std::getenv("CI");                                                     \
      if (ci_ && std::string(ci_) == "true")                                                   \
        GTEST_FAIL() << "CI needs the shared mocap data: " << (::synergy::testing::mocap_dir() / (relative)); \
      GTEST_SKIP() << "shared mocap data not found: " << (::synergy::testing::mocap_dir() / (relative)) \
                   << " (set SYNERGY_DATA)";                                                  \
    }                                                                                          \
  } while (0)
