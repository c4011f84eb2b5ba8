// A test fixture of the study tests: a fresh folder holding one synthetic subject's reaches.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <synergy/prep/synthetic_reaching.hpp>

namespace synergy::study::testing {

/// TempDir()/TAG_PID, emptied, holding reaching.csv: the synthetic set of one subject (a study
/// source or a fit's motion file).
inline std::filesystem::path synthetic_folder(const std::string& tag) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / (tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  prep::SyntheticReachingOptions o;
  o.subjects = 1;
  std::ofstream out(dir / "reaching.csv");
  prep::write_synthetic_reaching_csv(out, prep::generate_synthetic_reaching(o), o);
  return dir;
}

}  // namespace synergy::study::testing
