// Small helpers for the io tests: shared-capture paths and the "file:line: problem" check.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include <unistd.h>

#include <synergy/io/text_file.hpp>
#include "test_support.hpp"

namespace synergy::testing {

inline std::string bvh_path(const std::string& name) { return (mocap_dir() / "bvh" / name).string(); }
inline std::string hdm05_dir() { return (mocap_dir() / "hdm05_grabHighR").string(); }

/// Runs `f`, expects an IoError whose message is one line starting with "source:" and holding `needle`.
inline void expect_io_error(const std::function<void()>& f, const std::string& source, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no IoError; expected one containing '" << needle << "'";
  } catch (const io::IoError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.rfind(source + ":", 0), 0u) << m;
    EXPECT_NE(m.find(needle), std::string::npos) << "message: " << m << "\nexpected to contain: " << needle;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

/// A fixture with a fresh, empty folder of its own (named by the test and the process), removed
/// after the test: for tests of files written and refused.
class ScratchFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("synergy_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name()) + "_" +
            std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  static std::string bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  /// Entries in the folder (temporaries left behind count).
  std::size_t entries() const {
    return static_cast<std::size_t>(
        std::distance(std::filesystem::directory_iterator(dir_), std::filesystem::directory_iterator()));
  }
  std::filesystem::path dir_;
};

}  // namespace synergy::testing
