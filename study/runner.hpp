// The one study runner, for threads and MPI ranks alike: it owns the archive writer, resume (the
// settings check, the committed runs and the results later jobs read from them), the job queue
// (study/schedule.hpp: a job starts once the runs it needs are done, the largest estimated work
// first, ties by run id), the captured motions, progress and the stop. Where a job runs is an
// executor's business (JobExecutor): LocalExecutor runs jobs as tasks on the engine's threads, and
// cluster/ ships them to MPI ranks and their results back. Executors only move work; every rule
// the archive promises is kept here, once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/archive/archive.hpp>
#include <synergy/archive/run_record.hpp>
#include <synergy/search/engine.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/sources.hpp>

namespace synergy::study {

/// What a later job needs from a finished run.
struct FinishedRun {
  bool ok = false;
  Eigen::VectorXd parameters;  ///< best parameters (empty when the run failed)
};
using FinishedRuns = std::map<std::string, FinishedRun>;

/// A unit of work of a study: its run id and how to compute its record (never throwing). A job
/// starts once the runs it needs are done (SweepJob::needs) or, when it names none, every job of
/// the earlier phases; it sees those runs' results (done here or, on --resume, committed before).
struct SweepJob {
  std::string run_id;
  int phase = 0;
  /// Estimated work in frame-evaluations (job_cost): what progress, ETA and the queue's
  /// largest-first order go by.
  double cost = 1.0;
  double evaluations = 1.0;  ///< evaluations budgeted (what --dry-run lists)
  /// Runs whose results this job reads (a transfer: its source fits; a nested fit: the fits it
  /// starts from). Empty in a later phase: every run of the earlier phases.
  std::vector<std::string> needs;
  std::function<archive::RunRecord(search::Engine&, const FinishedRuns&)> run;
  /// What its record is made from (study/fingerprint.hpp): run_job stamps it on the record, and a
  /// resume takes a committed run of this id only when the run's recorded fingerprint equals it.
  archive::Fingerprint fingerprint;
};

struct SweepProgress {
  int total = 0;        ///< jobs in the study
  int skipped = 0;      ///< already committed (resume)
  int done = 0;         ///< finished in this run of the study
  int failed = 0;
  double seconds = 0;   ///< since the sweep began
  double best_distance = 0;  ///< best distance among finished fits (m), +inf when none
  double work_todo = 0;  ///< estimated cost of the jobs this run does (SweepJob::cost)
  double work_done = 0;  ///< of which finished; (work_todo − work_done)·seconds/work_done is the ETA
  std::vector<int> runs_per_rank;  ///< jobs finished on each rank (MPI; empty in one process)
};

/// The progress line of every sweep, local or MPI: "runs 12/40 (3 resumed), 0.52 runs/s, work
/// 35%, ETA 1m02s, best 2.816 cm[, runs per rank [5 7]][, 2 failed]". The ETA goes by work, not
/// runs, since jobs differ in cost (a fold fit costs n per-motion fits, a transfer one evaluation).
std::string progress_line(const SweepProgress& progress);

struct SweepOptions {
  int threads = 0;            ///< 0 = all cores
  bool resume = false;        ///< keep committed runs, redo only the missing ones
  bool write_archive = true;  ///< false: run without an archive (for overhead measurements)
  /// Add the runs to an existing archive of independent runs without comparing settings
  /// (synergy fit --archive); the archive is created when missing.
  bool append = false;
  /// Called with every record that finished in this process (one call at a time).
  std::function<void(const archive::RunRecord&)> on_record;
  /// Called from a monitor thread about every `progress_interval` seconds and once at the end.
  std::function<void(const SweepProgress&)> progress;
  double progress_interval = 0.5;
  /// When given and set (from another thread), the sweep stops within one evaluation per worker
  /// and run_jobs throws search::Stopped; runs committed so far stay, --resume does the rest.
  const search::StopFlag* stop = nullptr;
  /// Called with a one-line warning (a resumed archive written before fingerprints); empty:
  /// printed on stderr.
  std::function<void(const std::string&)> warning;
  /// A distributed sweep's ranks and their hosts, recorded in the archive (0: one process).
  int ranks = 0;
  std::vector<std::string> hosts;
};

struct SweepResult {
  SweepProgress progress;
  archive::MergeSummary merge;
  double archive_seconds = 0.0;  ///< time the writer thread spent committing runs (beside the fits)
  double merge_seconds = 0.0;    ///< time the consolidation took after the last run (on the wall)
  std::vector<double> busy_per_rank;  ///< seconds each rank spent on its jobs (MPI)
  double balance = 1.0;               ///< slowest rank's busy time / mean busy time
  double jobs_per_second = 0.0;       ///< jobs handed out per second of the study's wall time
};

/// A job handed to an executor: its index in the job list and the finished runs it reads.
struct Assignment {
  std::size_t index = 0;
  FinishedRuns needs;
};

/// What the runner needs of a finished run, wherever it ran.
struct RunOutcome {
  std::string run_id;
  bool ok = false;   ///< status ok and a finite distance
  bool fit = true;   ///< role fit (counts toward the best distance)
  double distance = 0.0;
  Eigen::VectorXd parameters;
  static RunOutcome of(const archive::RunRecord& record);
};

/// A job an executor ran. Where the run went decides what the runner does with it: `record` (ran
/// in this process: the runner commits it), or `outcome` alone (another process committed it into
/// the archive's runs folder, or sent `file`, the committed run file's bytes, to be committed here).
struct JobResult {
  std::size_t index = 0;
  bool stopped = false;  ///< the stop flag ended it: nothing to commit, --resume redoes it
  int rank = -1;  ///< the MPI rank that ran it, −1 outside MPI
  double busy_seconds = 0.0;
  std::optional<archive::RunRecord> record;
  RunOutcome outcome;
  std::vector<char> file;
  std::string error;  ///< the job's run could not be committed where it ran: the study stops
};

/// Runs `assignment` of `jobs` on `engine` as rank `rank`: the record and its outcome, or stopped.
/// Used by every executor; throws only what a job's run throws besides search::Stopped (a bug).
JobResult run_job(const std::vector<SweepJob>& jobs, const Assignment& assignment, search::Engine& engine, int rank);

/// The runner's side of an executor: thread-safe, so an executor may call it from its workers.
class JobBoard {
 public:
  virtual ~JobBoard() = default;
  virtual const std::vector<SweepJob>& jobs() const = 0;
  /// The next ready job, now handed out; nullopt when none is ready, or the study is stopping.
  virtual std::optional<Assignment> next() = 0;
  /// Takes a finished job: commits its run (record, adopted file or file bytes), updates the
  /// queue, progress and the results later jobs read. Returns whether the run is committed (an
  /// executor then releases a copy it kept). Never throws: a failed commit stops the study.
  virtual bool complete(JobResult result) = 0;
  /// An executor's own fatal error (a rank lost its commit, a malformed message): the study
  /// stops, and run_jobs throws it once the executor returns.
  virtual void fail(std::exception_ptr error) = 0;
  /// The stop flag is set or something failed: hand out nothing more.
  virtual bool stopping() const = 0;
  /// Every job is done, or the study is stopping and nothing runs.
  virtual bool finished() const = 0;
  /// Jobs handed out and not yet completed.
  virtual std::size_t running() const = 0;
};

/// Where jobs run. execute() returns once board.finished().
class JobExecutor {
 public:
  virtual ~JobExecutor() = default;
  /// Runs the board's jobs: next() while it has room, complete() for each, until finished().
  virtual void execute(JobBoard& board) = 0;
  /// Called exactly once at the end of run_jobs, also when it fails before execute() (an archive
  /// that cannot be opened): let remote workers go.
  virtual void release() noexcept {}
};

/// Jobs as tasks in the engine's arena, at most as many at once as it has threads (their
/// evaluations nest inside it, so a last long job takes the threads the others left).
class LocalExecutor : public JobExecutor {
 public:
  /// `rank`: what its runs record (−1: no MPI rank, a local sweep).
  explicit LocalExecutor(search::Engine& engine, int rank = -1) : engine_(&engine), rank_(rank) {}
  void execute(JobBoard& board) override;

 private:
  search::Engine* engine_;
  int rank_;
};

/// Runs jobs, committing every record to the study's archive (the captured motions of `groups`
/// are stored first). With no executor, a LocalExecutor on an engine of options.threads. Throws
/// IoError for archive problems, search::Stopped when the stop flag ended it ("K of N runs
/// committed; finish with --resume"), and a failed commit's error.
SweepResult run_jobs(const StudyConfig& study, const std::vector<const TrainingGroup*>& groups,
                     const std::vector<SweepJob>& jobs, const SweepOptions& options, JobExecutor* executor = nullptr);

/// On --resume: throws IoError naming the first setting that differs from what the archive
/// recorded (run_settings_change), so runs made under different settings never mix. When only
/// cells were added, returns the resolved configuration that records the extension (the earlier
/// records kept), for ArchiveWriter::set_resolved_config once every other check has passed;
/// empty when the configuration is unchanged.
std::string check_resume(const StudyConfig& study, const archive::ArchiveWriter& writer);

/// Provenance of a sweep of this study (program, commit, host, start time, study text, config).
archive::Provenance study_provenance(const StudyConfig& study);

/// A duration for progress lines: "42s", "3m07s", "2h05m"; "?" when unknown (NaN, negative).
std::string duration_text(double seconds);

}  // namespace synergy::study
