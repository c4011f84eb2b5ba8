// Recovery of known SC parameters from motions the controller synthesised with them.
// Problem: 2 reaches of 1.5 s at 100 Hz (151 frames) from a relaxed posture, JT, true SC
// parameters synergy::testing::true_sc_parameters() (unequal gains, sigmoid midpoint 0.3 s).
// Budget: 40,000 evaluations (20,000 parameter vectors) per searcher, seed 1.
#include <cstdio>

#include <gtest/gtest.h>

#include <synergy/search/searcher.hpp>
#include "search_fixtures.hpp"

namespace synergy::search {
namespace {

constexpr std::int64_t kBudget = 40000;

FitSummary run(const FitProblem& problem, const std::string& searcher) {
  Engine engine(0);
  SearchSettings settings;
  settings.budget = kBudget;
  settings.seed = 1;
  const FitSummary s = fit(engine, problem, searcher, settings);
  std::printf("[recovery] %-8s model %s: distance %.4f mm after %lld evaluations (%d generations, %.2f s, %s)\n",
              searcher.c_str(), problem.model.c_str(), s.best_distance * 1000, static_cast<long long>(s.evaluations),
              s.generations, s.seconds, std::string(fit_stop_name(s.stop)).c_str());
  ::testing::Test::RecordProperty(searcher + "_" + problem.model + "_distance_mm", std::to_string(s.best_distance * 1000));
  return s;
}

class Recovery : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { problem_ = new FitProblem(synergy::testing::synthetic_problem(2, 151)); }
  static void TearDownTestSuite() { delete problem_; }
  static FitProblem* problem_;
};
FitProblem* Recovery::problem_ = nullptr;

TEST_F(Recovery, PaperMetaHeuristicRecoversSC) {
  const FitSummary s = run(*problem_, "anneal");
  EXPECT_LT(s.best_distance, 0.002);
  EXPECT_LE(s.evaluations, kBudget);
}

TEST_F(Recovery, CmaesRecoversSC) {
  const FitSummary s = run(*problem_, "cmaes");
  EXPECT_LT(s.best_distance, 0.002);
  EXPECT_LE(s.evaluations, kBudget);
}

TEST_F(Recovery, ModelSAStaysFarAbove) {
  FitProblem sa = *problem_;
  sa.model = "SA";
  const FitSummary s = run(sa, "anneal");
  EXPECT_GT(s.best_distance, 0.010) << "SA (one shared gain, no sigmoid) cannot express these motions";
}

TEST_F(Recovery, OtherSearchersReport) {
  // Reported, not required: DE, xNES and pagmo's SA at the same budget.
  for (const char* name : {"de", "xnes", "pagmo_sa"}) {
    const FitSummary s = run(*problem_, name);
    EXPECT_LE(s.evaluations, kBudget);
    EXPECT_LT(s.best_distance, 0.05) << name << " made almost no progress";
  }
}

}  // namespace
}  // namespace synergy::search
