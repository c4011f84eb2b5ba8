// The one writer of an archive: worker threads hand it finished records through a bounded queue
// and never touch HDF5; a single writer thread commits each to ARCHIVE.runs/ (archive/archive_commit.hpp)
// and finish() consolidates the archive (archive/archive_merge.hpp). Writing a fresh archive, the
// writer thread also stages every committed record into the consolidated archive in memory
// (archive::MergeStage), so finish() has only the rest to read and write.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <synergy/archive/archive_commit.hpp>
#include <synergy/archive/archive_lock.hpp>
#include <synergy/archive/archive_merge.hpp>
#include <synergy/archive/archive_provenance.hpp>
#include <synergy/archive/run_record.hpp>

namespace synergy::archive {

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
  /// Takes ARCHIVE.lock (archive/archive_lock.hpp: synergy::Failure when another process writes the
  /// archive) and opens ARCHIVE.runs/ (creating it). Without `resume`, throws io::IoError when ARCHIVE
  /// or a non-empty ARCHIVE.runs/ exists. With it, the folder's provenance (if any) is kept.
  ArchiveWriter(std::string archive_path, Provenance provenance, ArchiveWriterOptions options = {});
  ~ArchiveWriter();  ///< commits what is queued and stops; does not merge
  ArchiveWriter(const ArchiveWriter&) = delete;
  ArchiveWriter& operator=(const ArchiveWriter&) = delete;

  const std::string& archive_path() const { return archive_; }
  const std::string& folder() const { return folder_; }
  const Provenance& provenance() const { return provenance_; }
  /// Replaces the provenance's resolved configuration (a resumed study records its extensions)
  /// and commits the provenance at once.
  void set_resolved_config(std::string resolved_config);
  /// The capture files the study read (Provenance::captures), committed with the next provenance.
  void set_captures(std::vector<io::FileDigest> captures);

  /// Run ids committed (before this writer opened, when resuming, and since), sorted.
  std::vector<std::string> committed_runs() const;
  bool is_committed(const std::string& run_id) const;
  /// A run committed before this writer opened (resume): the fingerprint its file's integrity
  /// record holds (ARCHIVE.runs/) or its attributes (ARCHIVE); empty when it has none.
  Fingerprint recorded_fingerprint(const std::string& run_id) const;
  /// Where a run committed before this writer opened is stored: its run file, or "ARCHIVE, run ID".
  std::string recorded_place(const std::string& run_id) const;
  /// Resuming a folder of committed runs whose provenance.h5 is gone (and no archive): the writer
  /// has not written one; the caller checks every run by its fingerprint and then records the
  /// study with set_resolved_config, or refuses.
  bool provenance_missing() const { return provenance_missing_; }

  /// Queues a captured motion; ids already committed or queued are ignored.
  void add_motion(ReferenceMotion motion);
  /// Queues a finished run. Throws io::IoError for an invalid record or an earlier writer failure.
  void submit(RunRecord run);
  /// Records a run that another process committed into folder() itself (a distributed sweep's
  /// rank); throws io::IoError when its file is not there.
  void adopt(const std::string& run_id);
  /// Commits the bytes of a run file another process committed on its own disk (a distributed
  /// sweep's rank with --runs-dir; checked as commit_run_bytes checks them) and records the run.
  void adopt(const std::string& run_id, const std::vector<char>& file_bytes);
  /// A distributed sweep: records its rank count and hosts in the provenance (kept and extended
  /// across resumes) and commits the provenance.
  void set_cluster(int ranks, const std::vector<std::string>& hosts);
  /// Waits until everything queued is committed.
  void flush();
  /// flush(), records the end time, and merges into the archive (when merge_on_finish). Throws
  /// synergy::Failure when a run or motion this writer knows as committed is not in the result
  /// (its file vanished from ARCHIVE.runs/ meanwhile), naming how many and the first.
  MergeSummary finish();

  struct Stats {
    std::int64_t runs = 0;
    std::int64_t motions = 0;
    double commit_seconds = 0.0;      ///< total time spent committing runs
    double max_commit_seconds = 0.0;  ///< slowest single run commit
    double stage_seconds = 0.0;       ///< total time spent staging records for the consolidation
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
  ArchiveLock lock_;
  bool created_folder_ = false, provenance_missing_ = false;
  std::map<std::string, Fingerprint> recorded_;  ///< runs committed before, by id
  std::set<std::string> in_archive_;             ///< of those, the ones in ARCHIVE (not in the folder)
  Provenance provenance_;
  ArchiveWriterOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> queue_;
  bool busy_ = false, stopping_ = false, finished_ = false;
  std::exception_ptr error_;
  std::set<std::string> committed_, motions_;
  Stats stats_;
  std::unique_ptr<MergeStage> stage_;  ///< only the writer thread touches it, then finish()
  std::thread thread_;
};

/// The writer's counterpart on a distributed sweep's other ranks: commits each of the rank's runs
/// where the writer then adopts it (ArchiveWriter::adopt). Into the archive's ARCHIVE.runs/ on a
/// filesystem the ranks share, or into a folder of the rank's own (--runs-dir), whose committed
/// files travel to the writer as bytes and are removed here once the writer holds them.
class RankCommitter {
 public:
  /// Throws io::IoError when `own_folder` is the archive's runs folder, by any name: removing the
  /// rank's copies there would delete committed runs.
  explicit RankCommitter(std::string archive_path, std::string own_folder = {}, CommitOptions options = {});
  /// Commits `run`; returns the committed file's bytes to send to the writer (own folder), or
  /// nothing (shared folder: the writer adopts the file where it is).
  std::vector<char> commit(const RunRecord& run) const;
  /// The writer holds `run_id` now: removes this rank's copy (own folder only).
  void release(const std::string& run_id) const;

 private:
  std::string shared_, own_;
  CommitOptions options_;
};

}  // namespace synergy::archive
