// Where a study's source paths are resolved: the one order every reader of a study uses (the CLI's
// sweep, the Python package, the tests). The first that is given wins:
//   1. --data-root DIR (Python: data_root=DIR);
//   2. the SYNERGY_DATA environment variable;
//   3. the SYNERGY_MOCAP_DIR environment variable (the older name; SYNERGY_DATA wins when both are
//      set, with a warning when they name different folders);
//   4. the study file's [data] root, relative to the study file's folder;
//   5. the study file's folder.
// A variable (2, 3) stands in only for a [data] root whose folder does not exist: it is set for
// a whole shell, and must not move a study whose data are there (the bundled synthetic set's).
// Steps 1–3 are data_root_override(); steps 4–5 and that rule are the study reader's
// (study/config.hpp).
// Header-only so the test suites of every layer share it without linking io.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace synergy::io {

/// A data root chosen before the study file is read.
struct DataRoot {
  std::string path;     ///< absolute, normalised; empty: none given (the study's own applies)
  std::string origin;   ///< "--data-root" (or the caller's name for it), "SYNERGY_DATA", "SYNERGY_MOCAP_DIR"
  std::string warning;  ///< one line when SYNERGY_DATA and SYNERGY_MOCAP_DIR disagree; else empty
  bool from_environment = false;  ///< a variable's: only for a [data] root that does not exist
};

/// Steps 1–3 of the order above: `flag` (named `flag_name` in the result) when not empty, else
/// the environment. Relative paths are taken from the current folder.
inline DataRoot data_root_override(const std::string& flag = "", const std::string& flag_name = "--data-root") {
  namespace fs = std::filesystem;
  const auto absolute = [](const std::string& p) {
    fs::path n = fs::absolute(fs::path(p)).lexically_normal();
    if (n.has_relative_path() && n.filename().empty()) n = n.parent_path();  // "data/." is "data"
    return n.string();
  };
  const auto env = [](const char* name) {
    const char* v = std::getenv(name);
    return v ? std::string(v) : std::string();
  };
  const std::string data = env("SYNERGY_DATA"), mocap = env("SYNERGY_MOCAP_DIR");
  DataRoot r;
  if (!data.empty() && !mocap.empty() && absolute(data) != absolute(mocap))
    r.warning = "SYNERGY_DATA (" + absolute(data) + ") and SYNERGY_MOCAP_DIR (" + absolute(mocap) +
                ") differ; SYNERGY_DATA wins";
  if (!flag.empty()) r = {absolute(flag), flag_name, r.warning, false};
  else if (!data.empty()) r = {absolute(data), "SYNERGY_DATA", r.warning, true};
  else if (!mocap.empty()) r = {absolute(mocap), "SYNERGY_MOCAP_DIR", r.warning, true};
  return r;
}

/// What a source that is not found adds to its message: how to point at the data, and where the
/// download steps are.
inline std::string data_root_hint() {
  return "point at the data with --data-root DIR or SYNERGY_DATA=DIR; datasets/README.md says how to download it";
}

}  // namespace synergy::io
