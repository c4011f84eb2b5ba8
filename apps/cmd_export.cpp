// synergy export: a run's synthesised (or captured) motion as BVH or CSV for other tools.
#include <iostream>

#include "apps/cli_common.hpp"
#include <synergy/io/archive.hpp>
#include <synergy/io/bvh_writer.hpp>
#include <synergy/io/motion_csv.hpp>

namespace synergy::cli {
namespace {

struct ExportArgs {
  std::string archive, run;
  std::string bvh, csv;
  std::string motion;
  bool captured = false;
};

void run(const ExportArgs& a) {
  if (a.bvh.empty() && a.csv.empty()) throw UsageError("give --bvh FILE and/or --csv FILE");
  const io::ArchiveReader reader(a.archive);
  if (!reader.has_run(a.run)) throw UsageError(a.archive + ": no run '" + a.run + "' (see: synergy archive list)");
  const io::RunRecord r = reader.run(a.run);
  if (r.syntheses.empty()) throw UsageError("run '" + a.run + "' has no synthesised motion (status " +
                                            std::string(io::run_status_name(r.status)) + ")");
  const io::SynthesisRecord* s = &r.syntheses.front();
  if (!a.motion.empty()) {
    s = nullptr;
    for (const auto& x : r.syntheses)
      if (x.motion_id == a.motion) s = &x;
    if (!s) throw UsageError("run '" + a.run + "' has no synthesis of motion '" + a.motion + "'");
  }
  const Motion motion = a.captured ? reader.motion(s->motion_id).motion : s->motion;
  if (!a.bvh.empty()) io::write_motion_bvh(a.bvh, motion);
  if (!a.csv.empty()) io::write_motion_csv(a.csv, motion);
  std::cout << "exported " << (a.captured ? "captured motion " : "synthesised motion of ") << s->motion_id << " ("
            << motion.frames() << " frames at " << motion.rate_hz << " Hz)\n";
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export", "Write a run's synthesised motion as BVH or CSV");
  cmd->add_option("archive", args->archive, "Archive (.h5) or its .runs folder")->required();
  cmd->add_option("run", args->run, "Run id (see: synergy archive list)")->required();
  cmd->add_option("--bvh", args->bvh, "BVH file to write");
  cmd->add_option("--csv", args->csv, "CSV file of joint positions to write");
  cmd->add_option("--motion", args->motion, "Training motion of a group fit (default: the first)");
  cmd->add_flag("--captured", args->captured, "Export the captured motion instead of the synthesised one");
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
