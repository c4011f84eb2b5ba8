// synergy replay ARCHIVE RUN: recompute a run's synthesised motions from what the archive stores
// and compare them with the stored ones (bit-identical on the same build).
#include <cstdio>
#include <iostream>

#include "apps/cli_common.hpp"
#include "apps/json_output.hpp"
#include <synergy/core/errors.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/io/motion_csv.hpp>
#include <synergy/study/replay.hpp>

namespace synergy::cli {
namespace {

struct ReplayArgs {
  std::string archive;
  std::string run;
  double tolerance = 1e-9;
  std::string out;
  bool json = false;
  bool force = false;
};

void replay(const ReplayArgs& a) {
  remove_temporaries_on_signal();
  io::OutputGuard guard("replay", a.force);
  read_archive(guard, a.archive);
  if (!a.out.empty()) guard.output("--out", a.out);
  const archive::ArchiveReader reader(a.archive);
  if (!reader.integrity_warning().empty()) std::cerr << reader.integrity_warning() << "\n";
  const archive::RunRecord run = reader.run(a.run);
  if (run.syntheses.empty())
    throw UsageError("run '" + a.run + "' stores no synthesised motion (status " +
                     std::string(archive::run_status_name(run.status)) + (run.message.empty() ? "" : ": " + run.message) +
                     ")");
  std::map<std::string, archive::ReferenceMotion> captured;
  for (const archive::SynthesisRecord& s : run.syntheses)
    if (!captured.count(s.motion_id) && reader.has_motion(s.motion_id))
      captured.emplace(s.motion_id, reader.motion(s.motion_id));
  const study::ReplayResult r = study::replay_run(run, [&](const std::string& id) -> const Motion* {
    const auto it = captured.find(id);
    return it == captured.end() ? nullptr : &it->second.motion;
  });
  if (!a.out.empty()) io::write_motion_csv(a.out, study::resynthesize(run, 0), guard.existing());
  if (a.json) {
    Json items = Json::array();
    for (const study::SynthesisReplay& s : r.syntheses)
      items.push_back({{"motion_id", s.motion_id},
                       {"frames", s.frames},
                       {"stored_frames", s.stored_frames},
                       {"max_position_diff_m", s.max_position_diff},
                       {"max_angle_diff_rad", s.max_angle_diff},
                       {"bit_identical", s.bit_identical},
                       {"stop_reason", s.stop_reason},
                       {"stored_distance_m", s.stored_distance},
                       // null without the captured motion
                       {"distance_m", s.distance < 0 ? Json(nullptr) : Json(s.distance)}});
    print_json(std::cout, {{"run_id", r.run_id},
                           {"max_position_diff_m", r.max_position_diff},
                           {"max_angle_diff_rad", r.max_angle_diff},
                           {"bit_identical", r.bit_identical},
                           {"tolerance_m", a.tolerance},
                           {"ok", r.within(a.tolerance)},
                           {"syntheses", std::move(items)}});
  } else {
    for (const study::SynthesisReplay& s : r.syntheses) {
      char recomputed[32] = "n/a (no captured motion)";
      if (s.distance >= 0) std::snprintf(recomputed, sizeof recomputed, "%.9g cm", s.distance * 100.0);
      std::printf("%s  motion %s: %d frames, max |Δx| %.3g m, max |ΔΘ| %.3g rad, %s, distance %s (stored %.9g cm)\n",
                  run.run_id.c_str(), s.motion_id.c_str(), s.frames, s.max_position_diff, s.max_angle_diff,
                  s.bit_identical ? "bit-identical" : "differs", recomputed, s.stored_distance * 100.0);
    }
  }
  if (!r.within(a.tolerance)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "replay of run '%s' differs from the stored motion by %.3g m (tolerance %.3g m)",
                  run.run_id.c_str(), r.max_position_diff, a.tolerance);
    throw Failure(buf);
  }
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Recompute a run's synthesised motion from the archive alone and compare it with the stored one");
  cmd->add_option("ARCHIVE", args->archive, "Archive file (or its runs folder)")->required();
  cmd->add_option("RUN", args->run, "Run id (see 'synergy archive list')")->required();
  cmd->add_option("--tolerance", args->tolerance, "Largest accepted position difference in metres")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", args->out, "Also write the replayed motion (first synthesis) as CSV");
  cmd->add_flag("--json", args->json, "Print a JSON summary");
  add_force_flag(*cmd, args->force);
  cmd->callback([args] { replay(*args); });
}

}  // namespace synergy::cli
