// A study over MPI ranks (docs/cluster.md): `mpirun -np N synergy sweep STUDY --mpi`. This layer
// is transport only. Every rank reads the sources itself and plans the same jobs (a plan is
// deterministic); rank 0 runs the study through the one runner (study/runner.hpp: the writer,
// resume, the queue, progress), whose executor here ships jobs to the ranks and their results
// back, and runs jobs in slots of its own too. A job's result depends only on its run id and
// inputs, so the archive is the one a single process writes, for any N and --threads.
//
// Storage: each rank commits its runs with the archive layer's RankCommitter, into the shared
// ARCHIVE.runs/ (rank 0's writer adopts them), or, with --runs-dir, on its local disk, sending the
// file to rank 0, whose writer commits it and acknowledges (then the rank deletes its copy).
// Rank 0 alone holds the archive's lock and consolidates at the end.
//
// Hybrid parallelism: each rank runs its jobs on a oneTBB engine of `threads` threads; only the
// main thread calls MPI (MPI_THREAD_FUNNELED).
#pragma once

#include <string>
#include <vector>

#include <synergy/search/engine.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/runner.hpp>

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
  /// threads (oneTBB threads per rank, 0 = all cores of the node), resume, progress (called on
  /// rank 0 only), stop (set by SIGTERM/SIGINT: finish the current commit, stop): what a sweep in
  /// one process takes. Its ranks and hosts are set here.
  study::SweepOptions sweep;
  std::string runs_dir;  ///< local-disk mode: each rank commits here first and streams to rank 0
};

struct MpiSweepResult {
  study::SweepResult sweep;  ///< rank 0 only: progress with runs per rank, busy time per rank, balance
  /// Coordinator time (receiving results, choosing and sending jobs) per job handed out: its
  /// inverse is the most jobs per second rank 0 could hand out.
  double coordinator_seconds_per_job = 0;
};

/// Thrown on ranks other than 0 when the study fails: rank 0 has printed the one line, the
/// others exit with `code` quietly.
struct QuietExit {
  int code;
};

/// Runs the study over every rank of the session through the one runner (study/runner.hpp), with
/// rank 0's runner handing jobs to this layer's executor. Collective: every rank calls it. Throws
/// on rank 0 what the runner throws (search::Stopped, a failed commit "rank R on HOST: …") and,
/// for a source a rank cannot read, its error as "rank R on HOST: …"; QuietExit on other ranks.
MpiSweepResult run_study_mpi(MpiSession& session, study::StudyConfig study, const MpiSweepOptions& options);

/// True when this process was started by an MPI launcher with more than one rank
/// (OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX_SIZE or a Slurm step of several tasks). Does not need MPI.
bool launched_with_several_ranks(int* ranks = nullptr);

}  // namespace synergy::cluster
