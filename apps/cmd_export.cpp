// synergy export: a run's synthesised (or captured) motion as BVH or CSV for other tools. The BVH
// is a rotation rig built from the run's chain (io/bvh_writer.hpp): the synthesised motion from its
// stored angles, the captured one tracked on the same rig frame by frame (prep::track_motion), so
// both exports of a run animate one skeleton.
#include <cstdio>
#include <iostream>

#include "apps/cli_common.hpp"
#include <synergy/core/errors.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/io/bvh_writer.hpp>
#include <synergy/io/motion_csv.hpp>
#include <synergy/prep/retarget.hpp>

namespace synergy::cli {
namespace {

struct ExportArgs {
  std::string archive, run;
  std::string bvh, csv;
  std::string motion;
  bool captured = false;
  std::string bvh_format = "rig";
  double out_unit = 1.0;
  std::string up = "y";
  bool force = false;
};

void run(const ExportArgs& a) {
  if (a.bvh.empty() && a.csv.empty()) throw UsageError("give --bvh FILE and/or --csv FILE");
  remove_temporaries_on_signal();
  io::OutputGuard guard("export", a.force);
  read_archive(guard, a.archive);
  if (!a.bvh.empty()) guard.output("--bvh", a.bvh);
  if (!a.csv.empty()) guard.output("--csv", a.csv);
  const archive::ArchiveReader reader(a.archive);
  if (!reader.integrity_warning().empty()) std::cerr << reader.integrity_warning() << "\n";
  if (!reader.has_run(a.run)) throw UsageError(a.archive + ": no run '" + a.run + "' (see: synergy archive list)");
  const archive::RunRecord r = reader.run(a.run);
  if (r.syntheses.empty()) throw UsageError("run '" + a.run + "' has no synthesised motion (status " +
                                            std::string(archive::run_status_name(r.status)) + ")");
  const archive::SynthesisRecord* s = &r.syntheses.front();
  if (!a.motion.empty()) {
    s = nullptr;
    for (const auto& x : r.syntheses)
      if (x.motion_id == a.motion) s = &x;
    if (!s) throw UsageError("run '" + a.run + "' has no synthesis of motion '" + a.motion + "'");
  }
  const std::optional<io::BvhUp> up = io::parse_bvh_up(a.up);
  if (!up) throw UsageError("--up: '" + a.up + "': expected y or z");
  const Motion motion = a.captured ? reader.motion(s->motion_id).motion : s->motion;
  std::string note;
  if (!a.bvh.empty() && a.bvh_format == "points") {
    if (up != io::BvhUp::Y) throw UsageError("--up z needs --bvh-format rig (the points format is Y up)");
    io::write_motion_bvh(a.bvh, motion, io::BvhWriteOptions{a.out_unit}, guard.existing());
  } else if (!a.bvh.empty()) {
    const Chain chain = archive::rebuild_chain(s->chain);
    io::RigFrames frames;
    frames.name = motion.name;
    frames.rate_hz = motion.rate_hz;
    if (a.captured) {
      const prep::TrackResult track = prep::track_motion(chain, motion, s->theta0);
      frames.root = track.root;
      frames.angles = track.angles;
      char buf[160];
      std::snprintf(buf, sizeof buf, "; on the run's rig: mean RMS residual %.2f mm, largest %.2f mm%s",
                    track.mean_rms * 1e3, track.max_residual * 1e3,
                    track.clavicle_fixed ? " (no captured clavicle: the root follows the shoulder)" : "");
      note = buf;
    } else {
      if (motion.angles.cols() != motion.frames() || motion.angles.rows() != chain.num_dofs())
        throw Failure(a.archive + ": run '" + a.run + "': the synthesis of '" + s->motion_id +
                      "' stores no joint angles for its " + std::to_string(chain.num_dofs()) +
                      " DoFs; use --bvh-format points");
      frames.root = Eigen::Matrix3Xd::Zero(3, motion.frames());
      frames.angles = motion.angles;
    }
    io::write_rig_bvh(a.bvh, chain, frames, io::BvhRigOptions{a.out_unit, *up}, guard.existing());
  }
  if (!a.csv.empty()) io::write_motion_csv(a.csv, motion, guard.existing());
  std::cout << "exported " << (a.captured ? "captured motion " : "synthesised motion of ") << s->motion_id << " ("
            << motion.frames() << " frames at " << motion.rate_hz << " Hz)" << note << "\n";
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export", "Write a run's synthesised motion as BVH or CSV");
  cmd->add_option("archive", args->archive, "Archive (.h5) or its .runs folder")->required();
  cmd->add_option("run", args->run, "Run id (see: synergy archive list)")->required();
  cmd->add_option("--bvh", args->bvh, "BVH file to write (an animated rig of the run's chain)");
  cmd->add_option("--bvh-format", args->bvh_format,
                  "rig: root position and joint rotation channels; points: a translation channel per point")
      ->check(CLI::IsMember({"rig", "points"}))
      ->capture_default_str();
  cmd->add_option("--out-unit", args->out_unit, "BVH: metres per written unit (0.01 writes centimetres)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--up", args->up, "BVH rig: the file's up axis, y (BVH's convention) or z (the trunk frame)")
      ->check(CLI::IsMember({"y", "z"}))
      ->capture_default_str();
  cmd->add_option("--csv", args->csv, "CSV file of joint positions to write");
  cmd->add_option("--motion", args->motion, "Training motion of a group fit (default: the first)");
  cmd->add_flag("--captured", args->captured, "Export the captured motion instead of the synthesised one (BVH: tracked on the run's rig)");
  add_force_flag(*cmd, args->force);
  cmd->callback([args] { run(*args); });
}

}  // namespace synergy::cli
