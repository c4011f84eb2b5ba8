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
};

void run(const ConvertArgs& a) {
  const std::string ext = io::file_extension(a.out);
  if (ext != ".bvh" && ext != ".csv") throw UsageError("convert: OUT must end in .bvh or .csv, got '" + a.out + "'");
  const std::vector<Motion> motions = io::load_any_motion(a.in, a.capture.options());
  for (const Motion& m : motions) {
    if (const auto w = m.tags.find("warnings"); w != m.tags.end()) std::cerr << w->second << "\n";
    std::string path = a.out;
    if (motions.size() > 1) {
      const std::filesystem::path p(a.out);
      path = (p.parent_path() / (p.stem().string() + "_" + m.name + ext)).string();
    }
    if (ext == ".bvh") io::write_motion_bvh(path, m, io::BvhWriteOptions{a.out_unit});
    else io::write_motion_csv(path, m);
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
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
