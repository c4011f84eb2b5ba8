#include <synergy/io/archive_merge.hpp>

#include <chrono>
#include <filesystem>
#include <set>

namespace synergy::io {
namespace fs = std::filesystem;

MergeSummary merge_archive(const std::string& archive_path, const std::vector<std::string>& extra_folders,
                           const CommitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  MergeSummary summary;
  summary.path = archive_path;
  std::error_code ec;
  const bool have_archive = fs::is_regular_file(archive_path, ec);
  const std::string own = runs_folder(archive_path);
  std::vector<std::string> folders;
  if (fs::is_directory(own, ec)) folders.push_back(own);
  for (const std::string& f : extra_folders) {
    if (!fs::is_directory(f, ec)) throw IoError(f + ": not a folder of committed runs");
    if (fs::equivalent(f, own, ec)) continue;
    folders.push_back(f);
  }
  if (!have_archive && folders.empty()) throw IoError(archive_path + ": no archive and no " + own + " to merge");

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
    throw IoError(archive_path + ": no provenance.h5 in any folder to merge and no existing archive");
  provenance = read_provenance(h5::File::open_read(provenance_source));

  const std::string dir = fs::absolute(archive_path).parent_path().string();
  remove_stale_temporaries(dir);  // an earlier merge that was killed
  const std::string tmp = temporary_name(dir, fs::path(archive_path).filename().string());
  std::set<std::string> runs, motions, archived;
  try {
    {
      h5::File out = h5::File::create(tmp, true);
      provenance.format_version = kArchiveFormatVersion;  // its runs may be of format 1 or 2
      write_provenance(out, provenance);
      out.set_attr("format", "synergy-archive");
      out.set_attr("merged_time", utc_now());
      const h5::Group out_runs = out.create_group("runs");
      const h5::Group out_motions = out.create_group("motions");
      std::vector<std::string> sources;
      if (have_archive) {
        sources.push_back(archive_path);
        const h5::File in = h5::File::open_read(archive_path);
        check_format(in);
        if (in.has_group("motions")) {
          const h5::Group g = in.open_group("motions");
          for (const std::string& id : g.children())
            if (motions.insert(id).second) g.copy_to(id, out_motions, id);
        }
        if (in.has_group("runs")) {
          const h5::Group g = in.open_group("runs");
          for (const std::string& id : g.children())
            if (runs.insert(id).second) g.copy_to(id, out_runs, id);
        }
        archived = runs;
      }
      for (const std::string& folder : folders) {
        sources.push_back(folder);
        for (const std::string& id : committed_motion_ids(folder)) {
          if (!motions.insert(id).second) continue;
          const h5::File in = h5::File::open_read(motion_file(folder, id));
          in.open_group("motions").copy_to(id, out_motions, id);
        }
        for (const std::string& id : committed_run_ids(folder)) {
          if (!runs.insert(id).second) {
            // The study's own folder is kept after merging, so its runs are expected in the archive.
            if (!(folder == own && archived.count(id))) ++summary.duplicate_runs;
            continue;
          }
          const h5::File in = h5::File::open_read(run_file(folder, id));
          check_format(in);
          in.open_group("runs").copy_to(id, out_runs, id);
        }
      }
      out.write_strings("merged_sources", sources);
      summary.sources = sources;
      out.close();
    }
    fault("merge:written");
    if (options.sync) sync_path(tmp, false);
    rename_into_place(tmp, archive_path);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fault("merge:renamed");
  if (options.sync) sync_path(dir, true);
  summary.runs = static_cast<int>(runs.size());
  summary.motions = static_cast<int>(motions.size());
  summary.run_ids = std::move(runs);
  summary.motion_ids = std::move(motions);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace synergy::io
