// The order every sweep hands out its jobs in (study/runner.hpp, threads and MPI ranks alike):
// largest estimated work first (SweepJob::cost), ties by run id, among the jobs whose dependencies
// are done, so the workers finish together; a job's dependencies are the runs it needs
// (SweepJob::needs) or, when it names none, every job of the earlier phases. Jobs committed before
// (--resume) are done from the start.
#pragma once

#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <synergy/study/runner.hpp>

namespace synergy::study {

class JobQueue {
 public:
  /// `committed`: run ids already in the archive (never handed out; their results count as done).
  JobQueue(const std::vector<SweepJob>& jobs, const std::set<std::string>& committed);

  /// The ready job with the largest cost (ties: the smaller run id), now handed out; nullopt when
  /// none is ready (all handed out, or the rest wait for running jobs).
  std::optional<std::size_t> next();
  /// Marks a handed-out job finished (its run is then available to the jobs that need it).
  void finish(std::size_t job);

  std::size_t total() const { return jobs_->size(); }
  std::size_t skipped() const { return skipped_; }    ///< committed before
  std::size_t waiting() const { return waiting_.size(); }  ///< not yet handed out
  std::size_t running() const { return running_; }
  bool done() const { return waiting_.empty() && running_ == 0; }
  /// Work (cost) of the jobs this process does: those not committed before.
  double work() const { return work_; }

 private:
  bool ready(std::size_t job) const;
  const std::vector<SweepJob>* jobs_;
  std::set<std::string> ids_;             // every job's run id
  std::set<std::string> finished_;        // run ids done (committed before or finished here)
  std::vector<int> unfinished_per_phase_;  // jobs of each phase not finished yet
  std::vector<std::size_t> waiting_;       // sorted by cost, largest first
  std::size_t running_ = 0, skipped_ = 0;
  double work_ = 0;
};

}  // namespace synergy::study
