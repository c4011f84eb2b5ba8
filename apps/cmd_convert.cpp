// synergy convert: a captured motion file (any capture format) to the arm's joint positions in the trunk
// frame, written as BVH (io/bvh_writer.hpp) or CSV (io/motion_csv.hpp).
#include <filesystem>
#include <iostream>

#include "apps/capture_args.hpp"
#include "apps/cli_common.hpp"
#include <synergy/io/bvh_writer.hpp>
#include <synergy/io/load_motion.hpp>
#include <synergy/io/motion_csv.hpp>

namespace synergy::cli {
namespace {

struct ConvertArgs {
  std::string in, out;
  CaptureArgs capture;
  double out_unit = 1.0;
  bool force = false;
};

void run(const ConvertArgs& a) {
  const std::string ext = io::file_extension(a.out);
  if (ext != ".bvh" && ext != ".csv") throw UsageError("convert: OUT must end in .bvh or .csv, got '" + a.out + "'");
  remove_temporaries_on_signal();
  io::OutputGuard guard("convert", a.force);
  guard.input(a.in, "the capture this command reads");
  guard.input(a.capture.skeleton, "the skeleton this command reads");
  // OUT is checked against the inputs before anything is read; a file of several motions writes
  // OUT_<motion>.EXT for each, every name checked before the first is written.
  io::OutputGuard(guard).output_allowing_existing("", a.out);
  const std::vector<Motion> motions = io::load_any_motion(a.in, a.capture.options());
  std::vector<std::string> paths;
  for (const Motion& m : motions) {
    std::string path = a.out;
    if (motions.size() > 1) {
      const std::filesystem::path p(a.out);
      path = (p.parent_path() / (p.stem().string() + "_" + m.name + ext)).string();
    }
    guard.output("", path);
    paths.push_back(path);
  }
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const Motion& m = motions[i];
    const std::string& path = paths[i];
    if (const auto w = m.tags.find("warnings"); w != m.tags.end()) std::cerr << w->second << "\n";
    if (ext == ".bvh") io::write_motion_bvh(path, m, io::BvhWriteOptions{a.out_unit}, guard.existing());
    else io::write_motion_csv(path, m, guard.existing());
    std::cout << path << ": " << m.frames() << " frames, " << m.points() << " points\n";
  }
}

}  // namespace

void add_convert_command(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand("convert", "Convert a captured motion (BVH, AMC, …) to the arm's joint positions (.bvh or .csv)");
  cmd->add_option("in", args->in, "Input: " + capture_formats_help())->required()->check(CLI::ExistingFile);
  cmd->add_option("out", args->out, "Output: .bvh or .csv (trunk frame, metres)")->required();
  args->capture.add(*cmd);
  cmd->add_option("--out-unit", args->out_unit, "BVH output: metres per written unit (0.01 writes centimetres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  add_force_flag(*cmd, args->force);
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
