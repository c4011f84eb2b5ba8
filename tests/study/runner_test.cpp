// The one runner (study/runner.hpp): every executor takes its jobs from the same queue, in the same
// order (largest estimated work first, ties by run id, dependencies kept); results reach the jobs
// that need them; a stop ends the study with what was committed; a commit that fails stops it.
#include <synergy/study/runner.hpp>

#include <algorithm>
#include <atomic>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <synergy/core/errors.hpp>

namespace synergy::study {
namespace {

/// Jobs that record the order they ran in and return a minimal record (no archive is written).
struct Recorder {
  std::mutex mutex;
  std::vector<std::string> order;
  std::map<std::string, FinishedRuns> seen;  // what each job was given

  SweepJob job(std::string id, double cost, int phase = 0, std::vector<std::string> needs = {}) {
    SweepJob j;
    j.run_id = id;
    j.cost = cost;
    j.phase = phase;
    j.needs = std::move(needs);
    j.run = [this, id](search::Engine& engine, const FinishedRuns& finished) {
      if (engine.stop_requested()) throw search::Stopped();
      {
        std::lock_guard lock(mutex);
        order.push_back(id);
        seen[id] = finished;
      }
      archive::RunRecord r;
      r.run_id = id;
      r.status = archive::RunStatus::Ok;
      r.best_distance = 0.01 * static_cast<double>(id.size());
      r.best_parameters = Eigen::VectorXd::Constant(2, static_cast<double>(id.size()));
      return r;
    };
    return j;
  }
};

SweepOptions no_archive(int threads = 1) {
  SweepOptions o;
  o.threads = threads;
  o.write_archive = false;
  return o;
}

/// A test executor: one job at a time on the calling thread, in the order the board hands them out.
class Sequential final : public JobExecutor {
 public:
  explicit Sequential(search::Engine& engine) : engine_(&engine) {}
  void execute(JobBoard& board) override {
    while (!board.finished())
      if (std::optional<Assignment> a = board.next()) board.complete(run_job(board.jobs(), *a, *engine_, 0));
      else break;
  }
  void release() noexcept override { released = true; }
  bool released = false;

 private:
  search::Engine* engine_;
};

const StudyConfig kStudy{};

TEST(Runner, OneThreadRunsTheQueuesOrderAndATestExecutorSeesTheSame) {
  // Costs decide first (b and d tie: b first, by run id), then the later phase, which waits.
  Recorder local, custom;
  const auto jobs_of = [](Recorder& r) {
    return std::vector<SweepJob>{r.job("a", 10), r.job("d", 30), r.job("c", 20), r.job("b", 30),
                                 r.job("late", 100, 1)};
  };
  const std::vector<SweepJob> local_jobs = jobs_of(local), custom_jobs = jobs_of(custom);
  const SweepResult result = run_jobs(kStudy, {}, local_jobs, no_archive(1));
  const std::vector<std::string> expected{"b", "d", "c", "a", "late"};
  EXPECT_EQ(local.order, expected);
  EXPECT_EQ(result.progress.done, 5);
  EXPECT_EQ(result.progress.total, 5);
  EXPECT_DOUBLE_EQ(result.progress.work_done, 190);

  search::Engine engine(1);
  Sequential executor(engine);
  run_jobs(kStudy, {}, custom_jobs, no_archive(1), &executor);
  EXPECT_EQ(custom.order, expected);
  EXPECT_TRUE(executor.released) << "run_jobs releases its executor at the end";
}

TEST(Runner, AJobSeesTheResultsOfTheRunsItNeeds) {
  Recorder rec;
  const std::vector<SweepJob> jobs{rec.job("small", 1), rec.job("other", 5), rec.job("large", 3, 1, {"small"}),
                                   rec.job("phase", 2, 1)};
  run_jobs(kStudy, {}, jobs, no_archive(2));
  ASSERT_EQ(rec.seen.size(), 4u);
  ASSERT_EQ(rec.seen["large"].size(), 1u) << "only the runs it names";
  EXPECT_TRUE(rec.seen["large"].at("small").ok);
  EXPECT_EQ(rec.seen["large"].at("small").parameters, Eigen::VectorXd::Constant(2, 5.0));
  EXPECT_EQ(rec.seen["phase"].size(), 2u) << "a later phase that names nothing sees every earlier run";
  EXPECT_TRUE(rec.seen["small"].empty());
  const auto at = [&](const std::string& id) { return std::find(rec.order.begin(), rec.order.end(), id) - rec.order.begin(); };
  EXPECT_LT(at("small"), at("large"));
  EXPECT_LT(at("other"), at("phase"));
}

TEST(Runner, AStopEndsTheStudyWithWhatWasDone) {
  search::StopFlag stop{false};
  Recorder rec;
  std::vector<SweepJob> jobs{rec.job("first", 3), rec.job("second", 2), rec.job("third", 1)};
  const auto run_first = jobs[0].run;
  jobs[0].run = [&stop, run_first](search::Engine& e, const FinishedRuns& f) {
    archive::RunRecord r = run_first(e, f);
    stop = true;  // a signal while the first job runs
    return r;
  };
  SweepOptions o = no_archive(1);
  o.stop = &stop;
  try {
    run_jobs(kStudy, {}, jobs, o);
    FAIL() << "no Stopped";
  } catch (const search::Stopped& e) {
    EXPECT_EQ(std::string(e.what()), "stopped: 1 of 3 runs committed; finish with --resume");
  }
  EXPECT_EQ(rec.order, std::vector<std::string>{"first"});
}

TEST(Runner, AResultCommittedElsewhereCountsAndAFailedCommitStopsTheStudy) {
  // An executor that reports runs as another process would: outcome only, and one with an error.
  class Remote final : public JobExecutor {
   public:
    void execute(JobBoard& board) override {
      while (std::optional<Assignment> a = board.next()) {
        JobResult r;
        r.index = a->index;
        r.rank = 1;
        r.outcome.run_id = board.jobs()[a->index].run_id;
        r.outcome.ok = true;
        r.outcome.distance = 0.02;
        if (r.outcome.run_id == "bad") r.error = "rank 1 on h: disk full";
        board.complete(std::move(r));
      }
    }
  };
  Recorder rec;
  const std::vector<SweepJob> good{rec.job("one", 2), rec.job("two", 1)};
  SweepOptions o = no_archive();
  o.ranks = 2;
  Remote remote;
  const SweepResult r = run_jobs(kStudy, {}, good, o, &remote);
  EXPECT_EQ(r.progress.done, 2);
  EXPECT_EQ(r.progress.runs_per_rank, (std::vector<int>{0, 2}));
  EXPECT_DOUBLE_EQ(r.progress.best_distance, 0.02);
  EXPECT_TRUE(rec.order.empty()) << "nothing ran here";

  const std::vector<SweepJob> bad{rec.job("bad", 2), rec.job("after", 1)};
  try {
    run_jobs(kStudy, {}, bad, o, &remote);
    FAIL() << "no error";
  } catch (const Failure& e) {
    EXPECT_EQ(std::string(e.what()), "rank 1 on h: disk full; the runs committed so far stay, finish with --resume");
  }
}

TEST(Runner, JobsThatShareARunIdAreRefusedBeforeAnythingRuns) {
  Recorder rec;
  const std::vector<SweepJob> jobs{rec.job("same", 1), rec.job("same", 2)};
  EXPECT_THROW(run_jobs(kStudy, {}, jobs, no_archive()), InputError);
  EXPECT_TRUE(rec.order.empty());
}

TEST(Runner, ProgressLinesSayRunsWorkEtaBestRanksAndFailures) {
  SweepProgress p;
  p.total = 40;
  p.skipped = 3;
  p.done = 9;
  p.failed = 2;
  p.seconds = 18;
  p.best_distance = 0.028161;
  p.work_todo = 100;
  p.work_done = 25;
  EXPECT_EQ(progress_line(p), "runs 12/40 (3 resumed), 0.50 runs/s, work 25%, ETA 54s, best 2.8161 cm, 2 failed");
  p.runs_per_rank = {4, 5};
  p.failed = 0;
  p.best_distance = std::numeric_limits<double>::infinity();
  EXPECT_EQ(progress_line(p), "runs 12/40 (3 resumed), 0.50 runs/s, work 25%, ETA 54s, best - cm, runs per rank [4 5]");
}

}  // namespace
}  // namespace synergy::study
