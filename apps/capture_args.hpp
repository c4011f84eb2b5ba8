// Options shared by the commands that read captured motion files (inspect, convert): the ASF of an
// AMC, which arm, explicit joint names, and the BVH length unit, mapped onto io::LoadOptions; and
// the registered capture formats as their help text names them.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <synergy/io/load_motion.hpp>

namespace synergy::cli {

struct CaptureArgs {
  std::string skeleton;
  bool left = false;
  std::vector<std::string> joints;  // "role=JointName"
  std::string trunk;
  double bvh_metres_per_unit = 0.0;
  std::vector<std::string> format_options;  // "key=value"

  void add(CLI::App& app);
  io::LoadOptions options() const;
};

/// KEY=VALUE pairs as option values: true/false, integers, numbers, otherwise strings (choices).
/// Throws UsageError for a pair without '='.
OptionValues parse_format_options(const std::vector<std::string>& pairs);

/// "a motion file in any registered format (amc: …; bvh: …; …)", for an argument's help.
std::string capture_formats_help();

}  // namespace synergy::cli
