#include <synergy/study/schedule.hpp>

#include <algorithm>
#include <stdexcept>

namespace synergy::study {

JobQueue::JobQueue(const std::vector<SweepJob>& jobs, const std::set<std::string>& committed) : jobs_(&jobs) {
  int phases = 0;
  for (const SweepJob& j : jobs) phases = std::max(phases, j.phase + 1);
  unfinished_per_phase_.assign(static_cast<std::size_t>(phases), 0);
  for (const SweepJob& j : jobs) ids_.insert(j.run_id);
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (committed.count(jobs[i].run_id)) {
      finished_.insert(jobs[i].run_id);
      ++skipped_;
      continue;
    }
    ++unfinished_per_phase_[static_cast<std::size_t>(jobs[i].phase)];
    waiting_.push_back(i);
    work_ += jobs[i].cost;
  }
  // Largest first; equal costs by run id, so the order does not depend on how the plan lists them.
  std::sort(waiting_.begin(), waiting_.end(), [&jobs](std::size_t a, std::size_t b) {
    if (jobs[a].cost != jobs[b].cost) return jobs[a].cost > jobs[b].cost;
    return jobs[a].run_id < jobs[b].run_id;
  });
}

bool JobQueue::ready(std::size_t job) const {
  const SweepJob& j = (*jobs_)[job];
  if (!j.needs.empty()) {
    // A needed run that is neither a job here nor committed never comes: the job runs and
    // records what is missing.
    return std::all_of(j.needs.begin(), j.needs.end(), [&](const std::string& id) {
      return finished_.count(id) > 0 || ids_.count(id) == 0;
    });
  }
  for (int p = 0; p < j.phase; ++p)
    if (unfinished_per_phase_[static_cast<std::size_t>(p)] > 0) return false;
  return true;
}

std::optional<std::size_t> JobQueue::next() {
  for (auto it = waiting_.begin(); it != waiting_.end(); ++it)
    if (ready(*it)) {
      const std::size_t job = *it;
      waiting_.erase(it);
      ++running_;
      return job;
    }
  return std::nullopt;
}

void JobQueue::finish(std::size_t job) {
  if (running_ == 0 || job >= jobs_->size()) throw std::logic_error("JobQueue::finish: job " + std::to_string(job) + " is not running");
  --running_;
  finished_.insert((*jobs_)[job].run_id);
  --unfinished_per_phase_[static_cast<std::size_t>((*jobs_)[job].phase)];
}

}  // namespace synergy::study
