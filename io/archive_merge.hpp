// Consolidation of committed runs into the single archive file (docs/archive.md): the current
// ARCHIVE, ARCHIVE.runs/ and any folders from other processes or machines, the first copy of each
// run and motion id winning, written through a temporary file and renamed over ARCHIVE.
#pragma once

#include <set>
#include <string>
#include <vector>

#include <synergy/io/archive_commit.hpp>

namespace synergy::io {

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

/// Consolidates into ARCHIVE: its current content (if any), ARCHIVE.runs/ (if any) and each of
/// `extra_folders`, in that order, the first copy of each run and motion id winning. Provenance
/// comes from ARCHIVE.runs/provenance.h5, else the existing archive, else the first extra folder.
/// Written to a temporary file, fsync'd and renamed over ARCHIVE.
MergeSummary merge_archive(const std::string& archive_path, const std::vector<std::string>& extra_folders = {},
                           const CommitOptions& options = {});

}  // namespace synergy::io
