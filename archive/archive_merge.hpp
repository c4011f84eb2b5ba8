// Consolidation of committed runs into the single archive file (docs/archive.md): the current
// ARCHIVE, ARCHIVE.runs/ and any folders from other processes or machines, the first copy of each
// run and motion id winning, written through a temporary file and renamed over ARCHIVE.
#pragma once

#include <set>
#include <string>
#include <vector>

#include <synergy/archive/archive_commit.hpp>
#include <synergy/archive/hdf5.hpp>
#include <synergy/archive/run_record.hpp>

namespace synergy::archive {

struct MergeSummary {
  std::string path;
  int runs = 0;
  int motions = 0;
  int duplicate_runs = 0;  ///< ids met again in a later source (the first one is kept), not
                           ///< counting ARCHIVE.runs/ runs already in ARCHIVE
  std::vector<std::string> sources;
  std::set<std::string> run_ids, motion_ids;  ///< what the consolidated archive holds
  double seconds = 0.0;
};

/// The consolidated archive built ahead, in memory: the writer of a fresh archive adds each run
/// and motion here on its writer thread once the run's own file is committed, so the
/// consolidation after the last run only writes what it does not hold yet instead of reading
/// back and rewriting every run. It is a cache, never the record: the committed files are, and
/// merge_archive uses a stage only when every run and motion in it is still committed in
/// ARCHIVE.runs/ and there is no archive file to merge with (otherwise it merges from the files).
class MergeStage {
 public:
  explicit MergeStage(const std::string& archive_path);
  void add_run(const RunRecord& run, const h5::DatasetOptions& options);
  void add_motion(const ReferenceMotion& motion, const h5::DatasetOptions& options);
  const std::set<std::string>& run_ids() const { return runs_; }
  const std::set<std::string>& motion_ids() const { return motions_; }

 private:
  friend MergeSummary merge_archive(const std::string&, const std::vector<std::string>&, const CommitOptions&,
                                    MergeStage*);
  h5::File file_;
  std::set<std::string> runs_, motions_;
};

/// Consolidates into ARCHIVE: its current content (if any), ARCHIVE.runs/ (if any) and each of
/// `extra_folders`, in that order, the first copy of each run and motion id winning. Provenance
/// comes from ARCHIVE.runs/provenance.h5, else the existing archive, else the first extra folder.
/// Written to a temporary file, fsync'd and renamed over ARCHIVE. `stage`, when usable (above),
/// is consumed: its runs and motions are taken as they are and only the rest is read from files.
MergeSummary merge_archive(const std::string& archive_path, const std::vector<std::string>& extra_folders = {},
                           const CommitOptions& options = {}, MergeStage* stage = nullptr);

}  // namespace synergy::archive
