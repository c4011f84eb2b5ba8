#include <synergy/archive/archive_merge.hpp>

#include <synergy/archive/archive_layout.hpp>

#include <chrono>
#include <filesystem>
#include <set>

namespace synergy::archive {
namespace fs = std::filesystem;

MergeStage::MergeStage(const std::string& archive_path) : file_(h5::File::create_image(archive_path)) {
  (void)file_.create_group("runs");
  (void)file_.create_group("motions");
}

void MergeStage::add_run(const RunRecord& run, const h5::DatasetOptions& options) {
  if (runs_.count(run.run_id)) return;
  write_run(file_.open_group("runs"), run, options);
  runs_.insert(run.run_id);
}

void MergeStage::add_motion(const ReferenceMotion& motion, const h5::DatasetOptions& options) {
  if (motions_.count(motion.id)) return;
  write_motion(file_.open_group("motions"), motion, options);
  motions_.insert(motion.id);
}

MergeSummary merge_archive(const std::string& archive_path, const std::vector<std::string>& extra_folders,
                           const CommitOptions& options, MergeStage* stage) {
  const auto t0 = std::chrono::steady_clock::now();
  MergeSummary summary;
  summary.path = archive_path;
  std::error_code ec;
  const bool have_archive = fs::is_regular_file(archive_path, ec);
  const std::string own = runs_folder(archive_path);
  std::vector<std::string> folders;
  if (fs::is_directory(own, ec)) folders.push_back(own);
  for (const std::string& f : extra_folders) {
    if (!fs::is_directory(f, ec)) throw io::IoError(f + ": not a folder of committed runs");
    if (fs::equivalent(f, own, ec)) continue;
    folders.push_back(f);
  }
  if (!have_archive && folders.empty()) throw io::IoError(archive_path + ": no archive and no " + own + " to merge");

  // Provenance: the study's own folder, else the archive, else the first contributor that has one.
  Provenance provenance;
  std::string provenance_source;
  if (fs::is_regular_file(provenance_file(own), ec))
    provenance_source = provenance_file(own);
  else if (have_archive)
    provenance_source = archive_path;
  else
    for (const std::string& f : folders)
      if (fs::is_regular_file(provenance_file(f), ec)) {
        provenance_source = provenance_file(f);
        break;
      }
  if (provenance_source.empty())
    throw io::IoError(archive_path + ": no provenance.h5 in any folder to merge and no existing archive");
  provenance = read_provenance(h5::File::open_read(provenance_source));

  const std::string dir = fs::absolute(archive_path).parent_path().string();
  remove_stale_temporaries(dir);  // an earlier merge that was killed
  std::set<std::string> runs, motions, archived;
  // Every run and motion is read through the validating reader and written anew, never copied
  // object by object (H5Ocopy): on a corrupt file whose integrity record was recomputed, libhdf5's
  // copy crashes where the reader refuses, and a source of format 1 or 2 (or an archive edited
  // elsewhere) may hold variable-length strings, which the merged archive, all format 3, must not.
  auto copy_run = [&](const h5::File& in, const h5::Group& out_runs, const std::string& id) {
    write_run(out_runs, read_run(in.open_group("runs"), id), options.datasets);
  };
  auto copy_motion = [&](const h5::File& in, const h5::Group& out_motions, const std::string& id) {
    write_motion(out_motions, read_motion(in.open_group("motions"), id), options.datasets);
  };
  // A stage holds runs and motions of the study's own folder, written from the records that were
  // committed: usable while all of them are still committed there and nothing comes before that
  // folder (an existing archive would win over it).
  std::set<std::string> staged;
  bool use_stage = stage != nullptr && !have_archive;
  if (use_stage) {
    const std::vector<std::string> run_ids = committed_run_ids(own), motion_ids = committed_motion_ids(own);
    const std::set<std::string> on_disk_runs(run_ids.begin(), run_ids.end());
    const std::set<std::string> on_disk_motions(motion_ids.begin(), motion_ids.end());
    for (const std::string& id : stage->run_ids()) use_stage = use_stage && on_disk_runs.count(id);
    for (const std::string& id : stage->motion_ids()) use_stage = use_stage && on_disk_motions.count(id);
  }
  std::vector<char> image;
  {
    h5::File out = use_stage ? std::move(stage->file_) : h5::File::create_image(archive_path);
    if (use_stage) {
      runs = stage->run_ids();
      motions = stage->motion_ids();
      staged = runs;
    }
    provenance.format_version = kArchiveFormatVersion;  // its runs may be of earlier formats
    write_provenance(out, provenance);
    out.set_attr("format", "synergy-archive");
    out.set_attr("merged_time", utc_now());
    const h5::Group out_runs = use_stage ? out.open_group("runs") : out.create_group("runs");
    const h5::Group out_motions = use_stage ? out.open_group("motions") : out.create_group("motions");
    std::vector<std::string> sources;
    if (have_archive) {
      sources.push_back(archive_path);
      const h5::File in = h5::File::open_read(archive_path, h5::StaleFiles::kProbe);
      check_format(in);
      if (in.has_group("motions"))
        for (const std::string& id : in.open_group("motions").children())
          if (motions.insert(id).second) copy_motion(in, out_motions, id);
      if (in.has_group("runs"))
        for (const std::string& id : in.open_group("runs").children())
          if (runs.insert(id).second) copy_run(in, out_runs, id);
      archived = runs;
    }
    for (const std::string& folder : folders) {
      sources.push_back(folder);
      for (const std::string& id : committed_motion_ids(folder)) {
        if (!motions.insert(id).second) continue;
        const h5::File in = h5::File::open_read(motion_file(folder, id));
        check_format(in);
        copy_motion(in, out_motions, id);
      }
      for (const std::string& id : committed_run_ids(folder)) {
        if (!runs.insert(id).second) {
          // The study's own folder is kept after merging, so its runs are expected in the archive
          // (or in the stage, which holds them already).
          if (!(folder == own && (archived.count(id) || staged.count(id)))) ++summary.duplicate_runs;
          continue;
        }
        const h5::File in = h5::File::open_read(run_file(folder, id));
        check_format(in);
        copy_run(in, out_runs, id);
      }
    }
    out.write_strings("merged_sources", sources);
    summary.sources = sources;
    image = out.close_to_image();
  }
  write_image(dir, fs::path(archive_path).filename().string(), image, "merge", options);
  summary.runs = static_cast<int>(runs.size());
  summary.motions = static_cast<int>(motions.size());
  summary.run_ids = std::move(runs);
  summary.motion_ids = std::move(motions);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace synergy::archive
