#include "apps/capture_args.hpp"

#include <cstdint>
#include <cstdlib>

#include "apps/cli_common.hpp"
#include <synergy/io/capture_format.hpp>

namespace synergy::cli {

void CaptureArgs::add(CLI::App& app) {
  app.add_option("--skeleton", skeleton, "ASF skeleton of an AMC file (default: found beside it or in ../asf/)")
      ->check(CLI::ExistingFile);
  app.add_flag("--left", left, "Extract the left arm instead of the right");
  app.add_option("--joint", joints,
                 "Explicit joint for a role, ROLE=NAME (roles: clavicle, shoulder, elbow, wrist, end_effector); repeatable");
  app.add_option("--trunk-joint", trunk, "Joint that carries the trunk frame (default: the arm's parent joint)");
  app.add_option("--bvh-unit", bvh_metres_per_unit, "BVH length unit in metres per file unit (default: detected)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--format-option", format_options,
                 "An option of the file's capture format, KEY=VALUE (synergy options lists each format's); repeatable");
}

OptionValues parse_format_options(const std::vector<std::string>& pairs) {
  OptionValues out;
  for (const std::string& p : pairs) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
      throw UsageError("--format-option: expected KEY=VALUE, got '" + p + "'");
    out[p.substr(0, eq)] = option_value_from_text(p.substr(eq + 1));
  }
  return out;
}

std::string capture_formats_help() {
  std::string list;
  for (const std::string& name : io::capture_format_names()) list += (list.empty() ? "" : ", ") + name;
  return "a motion file in any registered capture format (" + list + "; synergy options lists them)";
}

io::LoadOptions CaptureArgs::options() const {
  io::LoadOptions o;
  o.skeleton = skeleton;
  o.arm.side = left ? io::Side::Left : io::Side::Right;
  o.arm.trunk = trunk;
  o.bvh.metres_per_unit = bvh_metres_per_unit;
  o.format_options = parse_format_options(format_options);
  for (const std::string& j : joints) {
    const auto eq = j.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == j.size())
      throw UsageError("--joint: expected ROLE=NAME, got '" + j + "'");
    const auto role = parse_role(j.substr(0, eq));
    if (!role) throw UsageError("--joint: unknown role '" + j.substr(0, eq) + "'");
    std::string* slot[] = {&o.arm.clavicle, &o.arm.shoulder, &o.arm.elbow, &o.arm.wrist, &o.arm.end_effector};
    *slot[static_cast<int>(*role)] = j.substr(eq + 1);
  }
  return o;
}

}  // namespace synergy::cli
