// A study over MPI ranks (docs/cluster.md): `mpirun -np N synergy sweep STUDY --mpi`. Every rank
// reads the sources itself and plans the same jobs (a plan is deterministic); rank 0's main
// thread coordinates, handing out jobs one at a time, largest estimated work first among those
// whose dependencies are done (study/schedule.hpp), while a thread of its own works like any
// other rank. A job's result depends only on its run id and inputs, so the archive is the one a
// single process writes, for any N and --threads.
//
// Storage: each rank commits its runs into the shared ARCHIVE.runs/ and tells rank 0 (shared
// filesystem), or, with --runs-dir, commits them on its local disk and sends the file to rank 0,
// which commits it and acknowledges (then the rank deletes its copy). Rank 0 alone holds the
// archive's lock and consolidates at the end.
//
// Hybrid parallelism: each rank runs its jobs on a oneTBB engine of `threads` threads; only the
// main thread calls MPI (MPI_THREAD_FUNNELED).
#pragma once

#include <string>
#include <vector>

#include <synergy/search/engine.hpp>
#include <synergy/study/config.hpp>

namespace synergy::cluster {

/// MPI_Init_thread (FUNNELED) for the life of the object; MPI_Finalize at the end.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  const std::string& host() const { return host_; }
  /// Every rank's host, by rank (gathered once).
  const std::vector<std::string>& hosts() const { return hosts_; }

 private:
  int rank_ = 0, size_ = 1;
  std::string host_;
  std::vector<std::string> hosts_;
};

struct MpiSweepOptions {
  int threads = 0;             ///< oneTBB threads per rank (0 = all cores of the node)
  bool resume = false;
  std::string runs_dir;        ///< local-disk mode: commit here first, stream to rank 0
  bool quiet = false;          ///< no progress lines (rank 0 prints them on standard error)
  double progress_interval = 1.0;
  const search::StopFlag* stop = nullptr;  ///< set by SIGTERM/SIGINT: finish the current commit, stop
};

struct MpiSweepResult {
  int total = 0, skipped = 0, done = 0, failed = 0;
  double seconds = 0;
  double balance = 1.0;            ///< slowest rank's busy time / mean busy time
  double jobs_per_second = 0;      ///< jobs handed out per second of the study's wall time
  /// Coordinator time (receiving results, choosing and sending jobs) per job handed out: its
  /// inverse is the most jobs per second rank 0 could hand out.
  double coordinator_seconds_per_job = 0;
  std::vector<int> runs_per_rank;  ///< rank 0 only
  std::vector<double> busy_per_rank;
};

/// Thrown on ranks other than 0 when the study fails: rank 0 has printed the one line, the
/// others exit with `code` quietly.
struct QuietExit {
  int code;
};

/// Runs the study over every rank of the session. Collective: every rank calls it. Throws
/// (rank 0) InputError/IoError for bad input — a source a rank cannot read is reported once, as
/// "rank R on HOST: …", of the kind that rank's error was (core/errors.hpp) — and Failure for a
/// failed or stopped study; QuietExit with that kind's exit code on other ranks.
MpiSweepResult run_study_mpi(MpiSession& session, study::StudyConfig study, const MpiSweepOptions& options);

/// True when this process was started by an MPI launcher with more than one rank
/// (OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX_SIZE or a Slurm step of several tasks). Does not need MPI.
bool launched_with_several_ranks(int* ranks = nullptr);

}  // namespace synergy::cluster
