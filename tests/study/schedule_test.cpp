// The distributed runner's order (study/schedule.hpp): largest work first among the ready jobs,
// dependencies by run id or by phase, committed jobs done from the start.
#include <gtest/gtest.h>

#include <synergy/study/schedule.hpp>

namespace synergy::study {
namespace {

SweepJob job(std::string id, int phase, double cost, std::vector<std::string> needs = {}) {
  SweepJob j;
  j.run_id = std::move(id);
  j.phase = phase;
  j.cost = cost;
  j.needs = std::move(needs);
  return j;
}

TEST(JobQueue, HandsOutTheLargestReadyJobFirst) {
  const std::vector<SweepJob> jobs{job("a", 0, 10), job("d", 0, 30), job("c", 0, 20), job("b", 0, 30)};
  JobQueue q(jobs, {});
  EXPECT_EQ(q.work(), 90);
  EXPECT_EQ(q.next(), 3u);  // 30: "b" before "d", by run id whatever the plan's order
  EXPECT_EQ(q.next(), 1u);
  EXPECT_EQ(q.next(), 2u);
  EXPECT_EQ(q.next(), 0u);
  EXPECT_EQ(q.next(), std::nullopt);
  EXPECT_FALSE(q.done());
  for (std::size_t i = 0; i < 4; ++i) q.finish(i);
  EXPECT_TRUE(q.done());
  EXPECT_THROW(q.finish(0), std::logic_error);
}

TEST(JobQueue, ALaterPhaseWaitsForTheEarlierOneUnlessItNamesWhatItNeeds) {
  const std::vector<SweepJob> jobs{job("fit1", 0, 5), job("fit2", 0, 5), job("any", 1, 100),
                                   job("t1", 1, 50, {"fit1"}), job("t2", 1, 60, {"fit2", "gone"})};
  JobQueue q(jobs, {});
  EXPECT_EQ(q.next(), 0u);
  EXPECT_EQ(q.next(), 1u);
  EXPECT_EQ(q.next(), std::nullopt) << "phase 1 must wait";
  q.finish(0);
  EXPECT_EQ(q.next(), 3u) << "t1 needs only fit1; 'any' waits for the whole phase";
  EXPECT_EQ(q.next(), std::nullopt);
  q.finish(1);
  EXPECT_EQ(q.next(), 2u);  // 100 before t2's 60; 'gone' is no job and never comes: not waited for
  EXPECT_EQ(q.next(), 4u);
}

TEST(JobQueue, CommittedJobsAreDoneFromTheStart) {
  const std::vector<SweepJob> jobs{job("fit1", 0, 5), job("fit2", 0, 7), job("t", 1, 1, {"fit1", "fit2"})};
  JobQueue q(jobs, {"fit1", "fit2"});
  EXPECT_EQ(q.skipped(), 2u);
  EXPECT_EQ(q.work(), 1);
  EXPECT_EQ(q.next(), 2u);
  q.finish(2);
  EXPECT_TRUE(q.done());
}

}  // namespace
}  // namespace synergy::study
