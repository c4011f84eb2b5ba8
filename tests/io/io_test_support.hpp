// Small helpers for the io tests: shared-capture paths and the "file:line: problem" check.
#pragma once

#include <filesystem>
#include <functional>
#include <regex>
#include <string>

#include <gtest/gtest.h>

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

}  // namespace synergy::testing
