// synergy archive list|merge: inspect a run archive and consolidate committed run folders into it.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "apps/cli_common.hpp"
#include "apps/json_output.hpp"
#include <synergy/archive/archive.hpp>

namespace synergy::cli {
namespace {

struct ListArgs {
  std::string archive;
  bool json = false;
};

struct MergeArgs {
  std::string archive;
  std::vector<std::string> from;
  bool no_sync = false;
  bool json = false;
};

Json cell_json(const archive::CellCoordinates& c) {
  Json o;
  o["model"] = c.model;
  o["ik"] = c.ik;
  o["searcher"] = c.searcher;
  o["training_set"] = c.training_set;
  o["seed"] = c.seed;
  for (const auto& [k, v] : c.extra) o[k] = v;
  return o;
}

void list(const ListArgs& a) {
  const archive::ArchiveReader reader(a.archive);
  if (!reader.integrity_warning().empty()) std::cerr << reader.integrity_warning() << "\n";
  const std::vector<std::string> ids = reader.run_ids();
  if (a.json) {
    Json runs = Json::array();
    for (const std::string& id : ids) {
      const archive::RunSummary s = reader.summary(id);
      runs.push_back({{"run_id", s.run_id},
                      {"cell", cell_json(s.cell)},
                      {"status", archive::run_status_name(s.status)},
                      {"message", s.message},
                      {"stop_reason", s.stop_reason},
                      {"best_distance_m", s.best_distance},
                      {"wall_time_s", s.wall_time_s},
                      {"evaluations", s.evaluations},
                      {"evaluation", s.evaluation},
                      {"source", s.source}});
    }
    Json out;
    out["archive"] = a.archive;
    if (reader.has_provenance()) {
      const archive::Provenance& p = reader.provenance();
      out["provenance"] = {{"format_version", p.format_version},
                           {"program_version", p.program_version},
                           {"git_commit", p.git_commit},
                           {"git_dirty", p.git_dirty},
                           {"host", p.host},
                           {"start_time", p.start_time},
                           {"end_time", p.end_time},
                           {"master_seed", p.master_seed},
                           {"ranks", p.ranks},
                           {"hosts", p.hosts},
                           {"data_root", p.data_root},
                           {"data_root_origin", p.data_root_origin}};
    }
    out["motions"] = reader.motion_ids().size();
    out["runs"] = std::move(runs);
    print_json(std::cout, out);
    return;
  }
  if (reader.has_provenance()) {
    const archive::Provenance& p = reader.provenance();
    std::cout << "# " << a.archive << ": synergy " << p.program_version << " (" << p.git_commit
              << (p.git_dirty ? ", modified" : "") << "), host " << p.host << ", " << p.start_time << " to "
              << (p.end_time.empty() ? "unfinished" : p.end_time) << ", seed " << p.master_seed << "\n";
  }
  std::cout << "# " << ids.size() << " runs, " << reader.motion_ids().size() << " motions\n";
  // Columns as wide as their longest entry, so long run ids stay aligned; distances in cm.
  std::vector<archive::RunSummary> summaries;
  for (const std::string& id : ids) summaries.push_back(reader.summary(id));
  std::size_t w_run = 3, w_model = 5, w_ik = 2, w_searcher = 8, w_set = 12;
  for (const archive::RunSummary& s : summaries) {
    w_run = std::max(w_run, s.run_id.size());
    w_model = std::max(w_model, s.cell.model.size());
    w_ik = std::max(w_ik, s.cell.ik.size());
    w_searcher = std::max(w_searcher, s.cell.searcher.size());
    w_set = std::max(w_set, s.cell.training_set.size());
  }
  const auto w = [](std::size_t n) { return static_cast<int>(n); };
  std::printf("%-*s  %-*s  %-*s  %-*s  %-*s  %20s  %-7s  %12s  %9s\n", w(w_run), "run", w(w_model), "model", w(w_ik), "ik",
              w(w_searcher), "searcher", w(w_set), "training_set", "seed", "status", "distance_cm", "wall_s");
  for (const archive::RunSummary& s : summaries)
    std::printf("%-*s  %-*s  %-*s  %-*s  %-*s  %20llu  %-7s  %12.6f  %9.3f\n", w(w_run), s.run_id.c_str(), w(w_model),
                s.cell.model.c_str(), w(w_ik), s.cell.ik.c_str(), w(w_searcher), s.cell.searcher.c_str(), w(w_set),
                s.cell.training_set.c_str(), static_cast<unsigned long long>(s.cell.seed),
                std::string(archive::run_status_name(s.status)).c_str(), s.best_distance * 100.0, s.wall_time_s);
}

void merge(const MergeArgs& a) {
  archive::CommitOptions options;
  options.sync = !a.no_sync;
  io::OutputGuard guard("archive merge", false);
  for (const std::string& f : a.from) guard.input_tree(f, "a folder this command merges from");
  write_archive(guard, "ARCHIVE", a.archive);
  // Through a link: the target is merged and replaced, the link stays a link.
  const std::string path = archive::resolve_archive_path(a.archive);
  const archive::ArchiveLock lock(path);  // not while a sweep writes it
  const archive::MergeSummary s = archive::merge_archive(path, a.from, options);
  if (a.json) {
    print_json(std::cout, {{"archive", s.path},
                           {"runs", s.runs},
                           {"motions", s.motions},
                           {"duplicate_runs", s.duplicate_runs},
                           {"sources", s.sources},
                           {"seconds", s.seconds}});
    return;
  }
  std::cout << s.path << ": " << s.runs << " runs, " << s.motions << " motions from " << s.sources.size() << " sources";
  if (s.duplicate_runs > 0) std::cout << " (" << s.duplicate_runs << " duplicate runs skipped)";
  std::cout << "\n";
}

}  // namespace

void add_archive_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("archive", "Inspect and consolidate run archives (HDF5)");
  cmd->require_subcommand(1);

  auto l = std::make_shared<ListArgs>();
  CLI::App* list_cmd = cmd->add_subcommand("list", "List the runs of an archive: cell, status, best distance");
  list_cmd->add_option("ARCHIVE", l->archive, "Archive file (its ARCHIVE.runs folder is read too) or a runs folder")
      ->required();
  list_cmd->add_flag("--json", l->json, "Print JSON instead of a table");
  list_cmd->callback([l] { list(*l); });

  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge_cmd =
      cmd->add_subcommand("merge", "Consolidate ARCHIVE.runs/ and other run folders into the archive file");
  merge_cmd->add_option("ARCHIVE", m->archive, "Archive file to write (its current content is kept)")->required();
  merge_cmd->add_option("--from", m->from, "Further folders of committed runs (other processes or machines)")
      ->check(CLI::ExistingDirectory);
  merge_cmd->add_flag("--no-sync", m->no_sync, "Skip fsync (faster; not crash-safe)");
  merge_cmd->add_flag("--json", m->json, "Print a JSON summary");
  merge_cmd->callback([m] { merge(*m); });
}

}  // namespace synergy::cli
