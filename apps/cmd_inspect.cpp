// synergy inspect: what a motion file holds: skeleton, frame rate and count, the arm found and its
// roles (or, for a file of many motions, each motion).
#include <iostream>

#include "apps/capture_args.hpp"
#include "apps/cli_common.hpp"
#include "apps/json_output.hpp"

namespace synergy::cli {
namespace {

struct InspectArgs {
  std::string file;
  CaptureArgs capture;
  bool json = false;
};

std::vector<std::string> role_list(const std::vector<Role>& roles) {
  std::vector<std::string> out;
  for (const Role r : roles) out.emplace_back(role_name(r));
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none" : out;
}

void print_tree(const io::Skeleton& s, int j, int depth) {
  const io::SkeletonJoint& joint = s.joint(j);
  std::cout << "  " << std::string(static_cast<std::size_t>(2 * depth), ' ') << joint.name;
  if (!joint.channels.empty()) std::cout << " (" << joint.channels.size() << " ch)";
  std::cout << "\n";
  for (const int c : s.children(j)) print_tree(s, c, depth + 1);
}

void inspect_capture(const InspectArgs& a, const io::LoadedCapture& c) {
  const io::Skeleton& s = c.capture.skeleton;
  const io::SkeletonMotion& m = c.capture.motion;
  const io::ArmMapping& arm = c.arm;
  for (const std::string& w : arm.warnings) std::cerr << w << "\n";
  std::vector<std::string> joint_names;
  for (const auto& j : s.joints()) joint_names.push_back(j.name);
  const double duration = m.frames() > 1 ? (m.frames() - 1) / m.rate_hz : 0.0;
  if (a.json) {
    Json roles = Json::object();
    for (const Role r : arm.present()) roles[std::string(role_name(r))] = s.joint(arm.joint_of(r)).name;
    std::vector<std::string> arm_joints;
    for (const int j : arm.arm_joints) arm_joints.push_back(s.joint(j).name);
    print_json(std::cout, {{"file", a.file},
                           {"format", c.format},
                           {"skeleton",
                            {{"path", c.skeleton_path},
                             {"joints", s.num_joints()},
                             {"moving_joints", s.num_moving_joints()},
                             {"channels", s.channel_count()},
                             {"unit", c.capture.unit},
                             {"metres_per_unit", c.capture.metres_per_unit},
                             {"joint_names", joint_names}}},
                           {"rate_hz", m.rate_hz},
                           {"frames", m.frames()},
                           {"duration_s", duration},
                           {"arm",
                            {{"side", arm.side == io::Side::Right ? "right" : "left"},
                             {"convention", arm.convention},
                             {"trunk_joint", s.joint(arm.trunk).name},
                             {"roles", roles},
                             {"lacking_roles", role_list(arm.lacking())},
                             {"dof_joints", arm_joints}}}});
    return;
  }
  std::cout << "file: " << a.file << "\nformat: " << c.format << "\n";
  std::cout << "skeleton: " << c.skeleton_path << ": " << s.num_joints() << " joints (" << s.num_moving_joints()
            << " moving), " << s.channel_count() << " channels, unit " << c.capture.unit << "\n";
  for (int j = 0; j < s.num_joints(); ++j)
    if (s.joint(j).parent < 0) print_tree(s, j, 0);
  std::cout << "frames: " << m.frames() << " at " << m.rate_hz << " Hz (" << duration << " s)\n";
  std::cout << "arm: " << (arm.side == io::Side::Right ? "right" : "left") << ", convention " << arm.convention
            << ", trunk joint " << s.joint(arm.trunk).name << "\n";
  std::cout << "roles:";
  for (const Role r : arm.present()) std::cout << " " << role_name(r) << "=" << s.joint(arm.joint_of(r)).name;
  std::cout << "\nlacking roles: " << join(role_list(arm.lacking())) << "\n";
}

void inspect_motions(const InspectArgs& a, const std::vector<Motion>& motions) {
  if (a.json) {
    Json list = Json::array();
    for (const Motion& m : motions) {
      std::vector<Role> lacking;
      for (int r = 0; r < kRoleCount; ++r)
        if (!m.has_role(static_cast<Role>(r))) lacking.push_back(static_cast<Role>(r));
      list.push_back({{"name", m.name},
                      {"frames", m.frames()},
                      {"rate_hz", m.rate_hz},
                      {"roles", role_list(m.roles)},
                      {"lacking_roles", role_list(lacking)}});
    }
    print_json(std::cout, {{"file", a.file}, {"motions", motions.size()}, {"motion_list", std::move(list)}});
    return;
  }
  std::cout << "file: " << a.file << "\nmotions: " << motions.size() << "\n";
  for (const Motion& m : motions)
    std::cout << "  " << m.name << ": " << m.frames() << " frames at " << m.rate_hz << " Hz, roles "
              << join(role_list(m.roles)) << "\n";
}

void run(const InspectArgs& a) {
  const io::LoadOptions options = a.capture.options();
  if (const auto c = io::load_capture(a.file, options)) return inspect_capture(a, *c);
  inspect_motions(a, io::load_any_motion(a.file, options));
}

}  // namespace

void add_inspect_command(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand("inspect", "Describe a motion file: skeleton, frames, rate, the arm and its roles");
  cmd->add_option("file", args->file, "The file: " + capture_formats_help())->required()->check(CLI::ExistingFile);
  args->capture.add(*cmd);
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
