// The HDF5 run archive of a study (layout in docs/archive.md): root provenance attributes,
// /motions/<id> captured motions stored once, /runs/<run-id> one group per RunRecord.
// Crash safety without a journal: every finished run is committed as its own small HDF5 file in
// ARCHIVE.runs/ (temporary name, fsync, rename, fsync of the folder), so a kill at any moment loses
// at most the runs in flight; merge_archive() consolidates folders into the single archive file,
// again through a temporary file and rename. ArchiveWriter is the one writer: worker threads hand
// it finished records through a bounded queue and never touch HDF5.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "io/hdf5.hpp"
#include "io/run_record.hpp"

namespace synergy::io {

/// Version of the layout written by this code; readers refuse newer major layouts.
inline constexpr int kArchiveFormatVersion = 1;

/// Root attributes of an archive: which code, where, when and from what study.
struct Provenance {
  int format_version = kArchiveFormatVersion;
  std::string program_version;  ///< synergy version ("0.1.0")
  std::string git_commit;       ///< commit of the source tree at build time
  bool git_dirty = false;       ///< the tree had uncommitted changes
  std::string hdf5_version;
  std::string host;
  std::string start_time;       ///< ISO 8601 UTC, "2026-12-13T04:22:39Z"
  std::string end_time;         ///< empty until the study finishes
  std::string study_file;       ///< the study file verbatim
  std::string resolved_config;  ///< the configuration after defaults and overrides
  std::uint64_t master_seed = 0;
};

/// Provenance of this build and host, start_time = now.
Provenance current_provenance();
/// Now as ISO 8601 UTC with seconds.
std::string utc_now();

// ---- the layout, on open groups (used for per-run files and the consolidated archive alike) ---

void write_provenance(const h5::Group& root, const Provenance& provenance);
Provenance read_provenance(const h5::Group& root);
/// Writes /runs/<id> below `runs` (the "runs" group). Throws IoError when validate(run) fails.
void write_run(const h5::Group& runs, const RunRecord& run, const h5::DatasetOptions& options = {});
RunRecord read_run(const h5::Group& runs, const std::string& id);
void write_motion(const h5::Group& motions, const ReferenceMotion& motion, const h5::DatasetOptions& options = {});
ReferenceMotion read_motion(const h5::Group& motions, const std::string& id);

/// A run's cell, status and results without its history and syntheses (for listings, reports and
/// the later phases of a resumed sweep).
struct RunSummary {
  std::string run_id;
  CellCoordinates cell;
  RunStatus status = RunStatus::Ok;
  std::string message;
  std::string stop_reason;
  double best_distance = 0.0;
  double wall_time_s = 0.0;
  std::int64_t evaluations = 0;
  Eigen::VectorXd best_parameters;
  std::string source;  ///< file it was read from
};
RunSummary read_run_summary(const h5::Group& runs, const std::string& id);

// ---- the folder of committed files ---------------------------------------------------------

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
void commit_provenance(const std::string& folder, const Provenance& provenance, const CommitOptions& options = {});

/// Ids of the runs committed in FOLDER (from the file names; a name exists only once complete).
std::vector<std::string> committed_run_ids(const std::string& folder);
std::vector<std::string> committed_motion_ids(const std::string& folder);
/// Removes temporary files left in FOLDER by processes of this host that no longer run.
int remove_stale_temporaries(const std::string& folder);

struct MergeSummary {
  std::string path;
  int runs = 0;
  int motions = 0;
  int duplicate_runs = 0;  ///< ids met again in a later source (the first one is kept), not
                           ///< counting ARCHIVE.runs/ runs already in ARCHIVE
  std::vector<std::string> sources;
  double seconds = 0.0;
};

/// Consolidates into ARCHIVE: its current content (if any), ARCHIVE.runs/ (if any) and each of
/// `extra_folders`, in that order, the first copy of each run and motion id winning. Provenance
/// comes from ARCHIVE.runs/provenance.h5, else the existing archive, else the first extra folder.
/// Written to a temporary file, fsync'd and renamed over ARCHIVE.
MergeSummary merge_archive(const std::string& archive_path, const std::vector<std::string>& extra_folders = {},
                           const CommitOptions& options = {});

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

 private:
  std::string file_path_;  // empty when there is no consolidated file
  std::string folder_;     // empty when there is no folder
  std::shared_ptr<h5::File> file_;
  std::set<std::string> file_runs_, folder_runs_, file_motions_, folder_motions_;
  Provenance provenance_;
  bool has_provenance_ = false;
};

struct ArchiveWriterOptions {
  bool resume = false;              ///< continue an interrupted study: keep what ARCHIVE.runs/ holds
  std::size_t queue_capacity = 16;  ///< submit() blocks while this many records wait
  bool merge_on_finish = true;      ///< finish() consolidates into the archive file
  CommitOptions commit;

  std::string validate() const;
};

/// The one writer of an archive. submit() and add_motion() may be called from any thread; they
/// validate and enqueue, and a single writer thread commits. A failure on the writer thread is
/// rethrown by the next submit(), flush() or finish(); records already committed stay committed.
class ArchiveWriter {
 public:
  /// Opens ARCHIVE.runs/ (creating it). Without `resume`, throws IoError when ARCHIVE or a
  /// non-empty ARCHIVE.runs/ exists. With it, the folder's provenance (if any) is kept.
  ArchiveWriter(std::string archive_path, Provenance provenance, ArchiveWriterOptions options = {});
  ~ArchiveWriter();  ///< commits what is queued and stops; does not merge
  ArchiveWriter(const ArchiveWriter&) = delete;
  ArchiveWriter& operator=(const ArchiveWriter&) = delete;

  const std::string& archive_path() const { return archive_; }
  const std::string& folder() const { return folder_; }
  const Provenance& provenance() const { return provenance_; }

  /// Run ids committed (before this writer opened, when resuming, and since), sorted.
  std::vector<std::string> committed_runs() const;
  bool is_committed(const std::string& run_id) const;

  /// Queues a captured motion; ids already committed or queued are ignored.
  void add_motion(ReferenceMotion motion);
  /// Queues a finished run. Throws IoError for an invalid record or an earlier writer failure.
  void submit(RunRecord run);
  /// Waits until everything queued is committed.
  void flush();
  /// flush(), records the end time, and merges into the archive (when merge_on_finish).
  MergeSummary finish();

  struct Stats {
    std::int64_t runs = 0;
    std::int64_t motions = 0;
    double commit_seconds = 0.0;      ///< total time spent committing runs
    double max_commit_seconds = 0.0;  ///< slowest single run commit
  };
  Stats stats() const;

 private:
  struct Item {
    bool is_run = true;
    RunRecord run;
    ReferenceMotion motion;
  };
  void loop();
  void rethrow_locked() const;

  std::string archive_, folder_;
  Provenance provenance_;
  ArchiveWriterOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> queue_;
  bool busy_ = false, stopping_ = false, finished_ = false;
  std::exception_ptr error_;
  std::set<std::string> committed_, motions_;
  Stats stats_;
  std::thread thread_;
};

/// Test hook: called with the name of each commit step ("run:begin", "run:open", "run:written",
/// "run:synced", "run:renamed", "run:committed", likewise "motion:*", "merge:written",
/// "merge:renamed") on the committing thread. The environment variable SYNERGY_ARCHIVE_KILL_AT
/// ="STEP:N" makes the process SIGKILL itself at the N-th time it reaches STEP. Null removes it.
void set_archive_fault_hook(std::function<void(std::string_view step)> hook);

}  // namespace synergy::io
