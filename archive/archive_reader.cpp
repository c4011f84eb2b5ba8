#include <synergy/archive/archive_reader.hpp>

#include <filesystem>

#include <synergy/archive/archive_commit.hpp>

namespace synergy::archive {
namespace fs = std::filesystem;

ArchiveReader::ArchiveReader(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    folder_ = path;
  } else {
    if (fs::is_regular_file(path, ec)) file_path_ = path;
    if (fs::is_directory(runs_folder(path), ec)) folder_ = runs_folder(path);
  }
  if (file_path_.empty() && folder_.empty())
    throw io::IoError(path + ": no archive there (neither the file nor " + runs_folder(path) + ")");
  if (!file_path_.empty()) {
    file_ = std::make_shared<h5::File>(h5::File::open_read(file_path_, h5::StaleFiles::kProbe));
    if (!file_->verified() && file_->unverified_reason() != "no integrity record")
      integrity_warning_ = file_path_ + ": warning: read unverified: " + file_->unverified_reason() +
                           " (edited by another program, or corrupt)";
    provenance_ = read_provenance(*file_);
    has_provenance_ = true;
    if (file_->has_group("runs"))
      for (const std::string& id : file_->open_group("runs").children()) file_runs_.insert(id);
    if (file_->has_group("motions"))
      for (const std::string& id : file_->open_group("motions").children()) file_motions_.insert(id);
  }
  if (!folder_.empty()) {
    for (const std::string& id : committed_run_ids(folder_))
      if (!file_runs_.count(id)) folder_runs_.insert(id);
    for (const std::string& id : committed_motion_ids(folder_))
      if (!file_motions_.count(id)) folder_motions_.insert(id);
    if (!has_provenance_ && fs::is_regular_file(provenance_file(folder_), ec)) {
      provenance_ = read_provenance(h5::File::open_read(provenance_file(folder_)));
      has_provenance_ = true;
    }
    // A folder named directly must look like one a writer made, so that any directory is not
    // silently read as an empty archive. ARCHIVE.runs/ of a study killed before its first commit
    // is empty and reads as such (found from ARCHIVE, or named with its .runs suffix).
    const bool named_folder = fs::is_directory(path, ec);
    const bool runs_suffix = fs::path(path).lexically_normal().filename().string().ends_with(".runs") ||
                             fs::path(path).lexically_normal().parent_path().filename().string().ends_with(".runs");
    if (named_folder && !runs_suffix && !has_provenance_ && folder_runs_.empty() && folder_motions_.empty())
      throw io::IoError(path + ": not an archive's runs folder (no provenance.h5, run-*.h5 or motion-*.h5 in it)");
  }
}

std::vector<std::string> ArchiveReader::run_ids() const {
  std::set<std::string> all = file_runs_;
  all.insert(folder_runs_.begin(), folder_runs_.end());
  return {all.begin(), all.end()};
}

std::vector<std::string> ArchiveReader::motion_ids() const {
  std::set<std::string> all = file_motions_;
  all.insert(folder_motions_.begin(), folder_motions_.end());
  return {all.begin(), all.end()};
}

bool ArchiveReader::has_run(const std::string& id) const { return file_runs_.count(id) || folder_runs_.count(id); }
bool ArchiveReader::has_motion(const std::string& id) const {
  return file_motions_.count(id) || folder_motions_.count(id);
}

namespace {

/// `read(group, id)` on `kind` ("runs" or "motions") of the consolidated file when it holds `id`,
/// else of the id's committed file in the folder (format checked either way, as on open).
template <typename Read>
auto read_entry(const std::shared_ptr<h5::File>& file, bool in_file, bool in_folder, const std::string& folder_file,
                const char* kind, const std::string& id, const std::string& where, Read read) {
  if (in_file) return read(file->open_group(kind), id);
  if (in_folder) {
    const h5::File f = h5::File::open_read(folder_file);
    check_format(f);
    return read(f.open_group(kind), id);
  }
  throw io::IoError(where + ": no " + (std::string(kind) == "runs" ? "run" : "motion") + " '" + id + "'");
}

}  // namespace

RunRecord ArchiveReader::run(const std::string& id) const {
  return read_entry(file_, file_runs_.count(id) > 0, folder_runs_.count(id) > 0, run_file(folder_, id), "runs", id,
                    file_path_.empty() ? folder_ : file_path_, read_run);
}

RunSummary ArchiveReader::summary(const std::string& id) const {
  return read_entry(file_, file_runs_.count(id) > 0, folder_runs_.count(id) > 0, run_file(folder_, id), "runs", id,
                    file_path_.empty() ? folder_ : file_path_, read_run_summary);
}

ReferenceMotion ArchiveReader::motion(const std::string& id) const {
  return read_entry(file_, file_motions_.count(id) > 0, folder_motions_.count(id) > 0, motion_file(folder_, id),
                    "motions", id, file_path_.empty() ? folder_ : file_path_, read_motion);
}

}  // namespace synergy::archive
