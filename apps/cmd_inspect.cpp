// synergy inspect: what a motion file holds: skeleton, frame rate and count, the arm found and its
// roles (or, for a file of many motions, each motion with its kind, target and frames, selected as
// `fit` selects them; an empty selection names the key that emptied it and the values present).
#include <algorithm>
#include <iostream>

#include "apps/capture_args.hpp"
#include "apps/cli_common.hpp"
#include "apps/json_output.hpp"
#include <synergy/io/empty_selection.hpp>

namespace synergy::cli {
namespace {

struct InspectArgs {
  std::string file;
  CaptureArgs capture;
  // The selection (the keys of `synergy fit`; a format takes those its study sources take).
  std::string subject, kind, to;
  int task = -1, repetition = -1, motion_id = -1;
  bool json = false;
};

/// The selection flags given, as a study source's selection, each with its flag's spelling.
io::MotionSelection selection(const InspectArgs& a, std::vector<std::pair<std::string, std::string>>& given) {
  io::MotionSelection s;
  if (!a.subject.empty()) s.subjects = {a.subject}, given.emplace_back("subjects", "--subject " + a.subject);
  if (a.task >= 0) s.tasks = {a.task}, given.emplace_back("tasks", "--task " + std::to_string(a.task));
  if (a.repetition >= 0)
    s.repetitions = {a.repetition}, given.emplace_back("repetitions", "--repetition " + std::to_string(a.repetition));
  if (a.motion_id >= 0)
    s.motion_ids = {a.motion_id}, given.emplace_back("motion_ids", "--motion-id " + std::to_string(a.motion_id));
  if (!a.kind.empty()) s.kinds = {a.kind}, given.emplace_back("kinds", "--kind " + a.kind);
  if (!a.to.empty()) s.targets = {a.to}, given.emplace_back("targets", "--to " + a.to);
  return s;
}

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

std::string tag_or(const Motion& m, const char* key, const std::string& otherwise) {
  const auto it = m.tags.find(key);
  return it == m.tags.end() || it->second.empty() ? otherwise : it->second;
}

void inspect_motions(const InspectArgs& a, const std::vector<io::SourceMotion>& motions) {
  if (a.json) {
    Json list = Json::array();
    for (const io::SourceMotion& sm : motions) {
      const Motion& m = sm.motion;
      std::vector<Role> lacking;
      for (int r = 0; r < kRoleCount; ++r)
        if (!m.has_role(static_cast<Role>(r))) lacking.push_back(static_cast<Role>(r));
      list.push_back({{"name", m.name},
                      {"subject", sm.subject},
                      {"kind", tag_or(m, "kind", "")},
                      {"target", sm.target},
                      {"frames", m.frames()},
                      {"rate_hz", m.rate_hz},
                      {"roles", role_list(m.roles)},
                      {"lacking_roles", role_list(lacking)}});
    }
    print_json(std::cout, {{"file", a.file}, {"motions", motions.size()}, {"motion_list", std::move(list)}});
    return;
  }
  std::cout << "file: " << a.file << "\nmotions: " << motions.size() << "\n";
  std::size_t width = 0;
  for (const io::SourceMotion& sm : motions) width = std::max(width, sm.motion.name.size());
  for (const io::SourceMotion& sm : motions) {
    const Motion& m = sm.motion;
    std::cout << "  " << m.name << std::string(width - m.name.size(), ' ') << "  kind " << tag_or(m, "kind", "-")
              << ", target " << (sm.target.empty() ? "-" : sm.target) << ", " << m.frames() << " frames at "
              << m.rate_hz << " Hz, roles " << join(role_list(m.roles)) << "\n";
  }
}

void run(const InspectArgs& a) {
  const io::LoadOptions options = a.capture.options();
  std::vector<std::pair<std::string, std::string>> given;  // (study key, flag as typed)
  io::SourceRequest request;
  request.path = a.file;
  request.options = options;
  request.select = selection(a, given);
  if (given.empty())
    if (const auto c = io::load_capture(a.file, options)) return inspect_capture(a, *c);
  const std::string format = io::motion_file_format(a.file);
  const io::CaptureFormat registration = io::capture_format(format);
  for (const auto& [key, flag] : given)
    if (key != "subjects" && std::find(registration.selection_keys.begin(), registration.selection_keys.end(), key) ==
                                 registration.selection_keys.end())
      throw UsageError(flag.substr(0, flag.find(' ')) + ": a " + format + " file has no such selection key (" + key + ")");
  io::check_format_options(format, registration, options.format_options);
  std::vector<io::SourceMotion> motions = io::load_source_motions(format, request);
  if (!a.subject.empty())  // a format may leave `subjects` to the study (io/capture_format.hpp)
    std::erase_if(motions, [&](const io::SourceMotion& m) { return m.subject != a.subject; });
  if (motions.empty() && !given.empty()) {
    if (const auto why = io::explain_empty_selection(format, request)) {
      std::string flag;
      for (const auto& [key, typed] : given)
        if (key == why->key) flag = typed;
      throw UsageError(io::empty_selection_message(*why, flag));
    }
    throw UsageError(a.file + ": the selection matches no motion (each key alone keeps some: their combination none)");
  }
  inspect_motions(a, motions);
}
}  // namespace

void add_inspect_command(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand("inspect", "Describe a motion file: skeleton, frames, rate, the arm and its roles");
  cmd->add_option("file", args->file, "The file: " + capture_formats_help())->required()->check(CLI::ExistingFile);
  args->capture.add(*cmd);
  cmd->add_option("--subject", args->subject, "Selection: subject (S01…)");
  cmd->add_option("--task", args->task, "Selection (HuG-MP): task number")->check(CLI::NonNegativeNumber);
  cmd->add_option("--repetition", args->repetition, "Selection (HuG-MP): repetition")->check(CLI::NonNegativeNumber);
  cmd->add_option("--motion-id", args->motion_id, "Selection (HuG-MP): motion id")->check(CLI::NonNegativeNumber);
  cmd->add_option("--kind", args->kind, "Selection (HuG-MP): kind (reach, return, …)");
  cmd->add_option("--to", args->to, "Selection: target (HuG-MP: end posture code 1–12, R, …)");
  cmd->add_flag("--json", args->json, "Print JSON instead of text");
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
