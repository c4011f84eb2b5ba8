// Committing to ARCHIVE.runs/ (docs/archive.md, "Files on disk and crash safety"): every
// finished run, captured motion and the study's provenance is written as its own small HDF5 file
// through a temporary name (write, close, fsync, rename, fsync of the folder), so a file named
// run-<id>.h5 is always complete and a kill at any moment loses at most the files in flight.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <synergy/archive/archive_provenance.hpp>
#include <synergy/archive/hdf5.hpp>
#include <synergy/archive/run_record.hpp>

namespace synergy::archive {

/// ARCHIVE.runs: the folder of committed files beside an archive.
std::string runs_folder(const std::string& archive_path);

struct CommitOptions {
  bool sync = true;  ///< fsync the file and the folder (off only where durability does not matter)
  h5::DatasetOptions datasets;
};

/// Commits one run as FOLDER/run-<id>.h5 (temporary file, fsync, rename, fsync of FOLDER); an
/// existing commit of the same id is replaced atomically. Creates FOLDER if needed.
void commit_run(const std::string& folder, const RunRecord& run, const CommitOptions& options = {});
void commit_motion(const std::string& folder, const ReferenceMotion& motion, const CommitOptions& options = {});
/// Commits the bytes of a run file committed elsewhere (a distributed sweep's rank on local disk)
/// as FOLDER/run-<id>.h5, with the same temporary name, fsync and rename as commit_run. The bytes
/// are checked first: their integrity record must match, and they must hold exactly run `id`.
void commit_run_bytes(const std::string& folder, const std::string& id, const std::vector<char>& bytes,
                      const CommitOptions& options = {});
/// The bytes of a file (a committed run file to send elsewhere); throws io::IoError.
std::vector<char> read_file_bytes(const std::string& path);
void commit_provenance(const std::string& folder, const Provenance& provenance, const CommitOptions& options = {});

/// Ids of the runs committed in FOLDER (from the file names; a name exists only once complete).
std::vector<std::string> committed_run_ids(const std::string& folder);
std::vector<std::string> committed_motion_ids(const std::string& folder);
/// Removes temporary files left in FOLDER by processes of this host that no longer run.
int remove_stale_temporaries(const std::string& folder);

/// FOLDER/run-<id>.h5, FOLDER/motion-<id>.h5 and FOLDER/provenance.h5.
std::string run_file(const std::string& folder, const std::string& id);
std::string motion_file(const std::string& folder, const std::string& id);
std::string provenance_file(const std::string& folder);

// Building blocks of a commit, shared with merge_archive (archive/archive_merge.hpp).
/// Free space kept on a disk beyond the file being committed.
inline constexpr std::size_t kFreeSpaceMarginBytes = std::size_t{1} << 20;
/// Throws io::IoError ("disk full: ...") when FOLDER's filesystem has less than `bytes` plus
/// kFreeSpaceMarginBytes available to this user.
void check_free_space(const std::string& folder, std::size_t bytes);
/// Commits a sealed file image as FOLDER/final_name (free space checked, temporary file written
/// with checked writes, fsync, rename, fsync of FOLDER); `step` names the fault-hook steps
/// ("merge" gives merge:written, merge:renamed, ...).
void write_image(const std::string& folder, const std::string& final_name, const std::vector<char>& image,
                 const std::string& step, const CommitOptions& options);
/// A unique temporary name in FOLDER for FINAL_NAME: ".tmp~HOST~PID~N~FINAL_NAME".
std::string temporary_name(const std::string& folder, const std::string& final_name);
/// fsync of a file or a folder; throws io::IoError.
void sync_path(const std::string& path, bool directory);
/// rename(2) FROM over TO; throws io::IoError.
void rename_into_place(const std::string& from, const std::string& to);
/// Reports a commit step to the fault hook (below) and to SYNERGY_ARCHIVE_KILL_AT.
void fault(std::string_view step);

/// Test hook: called with the name of each commit step ("run:begin", "run:open", "run:written",
/// "run:synced", "run:renamed", "run:committed", likewise "motion:*", "merge:written",
/// "merge:renamed") on the committing thread. The environment variable SYNERGY_ARCHIVE_KILL_AT
/// ="STEP:N" makes the process SIGKILL itself at the N-th time it reaches STEP. Null removes it.
void set_archive_fault_hook(std::function<void(std::string_view step)> hook);
/// Test hook: from the `from`-th file written by commit step `step` ("run", "motion",
/// "provenance", "merge") on, the write fails with `error` (ENOSPC: a disk that filled up and
/// stays full); from = 0 removes it. The environment variable SYNERGY_ARCHIVE_ENOSPC_AT="STEP:N"
/// sets it to ENOSPC for any synergy process.
void set_archive_write_failure(const std::string& step, long from, int error);

}  // namespace synergy::archive
