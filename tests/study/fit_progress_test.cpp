// Progress within a run: the engine counts the evaluations its Evaluators begin, and the runner's
// progress credits a running job with them, so a fit (one run) shows its work and ETA move.
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/study/fit.hpp>
#include "tests/study/synthetic_folder.hpp"

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

TEST(FitProgress, WorkMovesWithinTheOneRunOfAFit) {
  const fs::path dir = testing::synthetic_folder("fit_progress");
  FitRequest r;
  r.motions = {(dir / "reaching.csv").string()};
  r.select.targets = {"1", "4", "9", "12"};
  r.model = "SC";
  r.searcher = "cmaes";  // no early stop: the budget is spent
  r.budget = 6000;
  SweepOptions options;
  options.threads = 2;
  options.progress_interval = 0.002;
  std::mutex mutex;
  std::vector<SweepProgress> seen;
  options.progress = [&](const SweepProgress& p) {
    std::lock_guard lock(mutex);
    seen.push_back(p);
  };
  const FitOutcome out = run_fit(r, options);
  ASSERT_GE(seen.size(), 2u);
  bool within = false;
  double last = 0;
  for (const SweepProgress& p : seen) {
    EXPECT_LE(p.work_done, p.work_todo);
    EXPECT_GE(p.work_done, last) << "work went back";
    last = p.work_done;
    if (p.done == 0 && p.work_done > 0 && p.work_done < p.work_todo) within = true;
  }
  EXPECT_TRUE(within) << seen.size() << " snapshots, none inside the run (it took " << out.record.wall_time_s << " s)";
  EXPECT_EQ(seen.back().done, 1);
  EXPECT_DOUBLE_EQ(seen.back().work_done, seen.back().work_todo);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace synergy::study
