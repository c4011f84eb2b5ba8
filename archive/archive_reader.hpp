// Read access to an archive: the consolidated file and its ARCHIVE.runs/ folder together, so runs
// of an unfinished study are visible too (docs/archive.md).
#pragma once

#include <memory>
#include <set>
#include <string>
#include <vector>

#include <synergy/archive/archive_layout.hpp>
#include <synergy/archive/archive_provenance.hpp>
#include <synergy/archive/hdf5.hpp>

namespace synergy::archive {

/// Read access to an archive: the consolidated file and/or its ARCHIVE.runs folder (runs not yet
/// merged are visible too). `path` may also name a runs folder directly. Not thread-safe.
class ArchiveReader {
 public:
  explicit ArchiveReader(const std::string& path);

  const Provenance& provenance() const { return provenance_; }
  bool has_provenance() const { return has_provenance_; }
  /// Every run id, sorted.
  std::vector<std::string> run_ids() const;
  std::vector<std::string> motion_ids() const;
  bool has_run(const std::string& id) const;
  bool has_motion(const std::string& id) const;
  RunRecord run(const std::string& id) const;
  RunSummary summary(const std::string& id) const;
  ReferenceMotion motion(const std::string& id) const;
  /// Non-empty when the consolidated file's integrity record does not match its bytes (edited by
  /// another program, or corrupt): it was read unverified, after a full parse in a child process.
  const std::string& integrity_warning() const { return integrity_warning_; }

 private:
  std::string file_path_;  // empty when there is no consolidated file
  std::string folder_;     // empty when there is no folder
  std::shared_ptr<h5::File> file_;
  std::set<std::string> file_runs_, folder_runs_, file_motions_, folder_motions_;
  Provenance provenance_;
  bool has_provenance_ = false;
  std::string integrity_warning_;
};

}  // namespace synergy::archive
