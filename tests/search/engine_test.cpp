#include <synergy/search/engine.hpp>

#include <cstring>
#include <stdexcept>

#include <gtest/gtest.h>

#include <synergy/search/annealer.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/core/errors.hpp>
#include "search_fixtures.hpp"

namespace synergy::search {
namespace {

using synergy::testing::synthetic_problem;

/// Bit-for-bit equality of two histories (== on doubles would also pass −0 == +0).
bool same_bits(const std::vector<GenerationRecord>& a, const std::vector<GenerationRecord>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const double x[] = {a[i].best, a[i].mean, a[i].worst, a[i].acceptance, a[i].step};
    const double y[] = {b[i].best, b[i].mean, b[i].worst, b[i].acceptance, b[i].step};
    if (std::memcmp(x, y, sizeof x) != 0 || a[i].evaluations != b[i].evaluations) return false;
  }
  return true;
}

TEST(Engine, ThreadLimitIsHonouredAndChecked) {
  EXPECT_EQ(Engine(1).threads(), 1);
  EXPECT_EQ(Engine(3).threads(), 3);
  EXPECT_GE(Engine(0).threads(), 1);
  EXPECT_THROW(Engine(5000), InputError);
}

TEST(Engine, ParallelScoreEqualsTheSerialSum) {
  const Objective objective(synthetic_problem(4, 41));
  Evaluator evaluator(objective);
  Engine engine(4);
  Objective::Workspace ws(objective);
  const Params p = synergy::testing::true_sc_parameters() * 0.8;
  std::vector<double> per(4);
  const double parallel = engine.execute([&] { return evaluator.score(p, per.data()); });
  EXPECT_EQ(parallel, objective.score(ws, p));
  for (int r = 0; r < 4; ++r) EXPECT_EQ(per[static_cast<size_t>(r)], objective.evaluate(ws, p, r));
}

TEST(Engine, AFitDependsOnlyOnItsInputsNotOnTheThreadCount) {
  const FitProblem problem = synthetic_problem(3, 41);
  for (const char* searcher : {"anneal", "cmaes"}) {
    SCOPED_TRACE(searcher);
    SearchSettings settings;
    settings.budget = 3 * 16 * 12;
    settings.seed = 42;
    settings.cell = 3;
    settings.population = 16;
    std::vector<FitSummary> runs;
    for (const int threads : {1, 2, 4}) {
      Engine engine(threads);
      runs.push_back(fit(engine, problem, searcher, settings));
    }
    ASSERT_GT(runs[0].history.size(), 5u);
    for (size_t i = 1; i < runs.size(); ++i) {
      EXPECT_TRUE(same_bits(runs[0].history, runs[i].history)) << "threads differ at run " << i;
      EXPECT_EQ(0, std::memcmp(runs[0].best_params.data(), runs[i].best_params.data(),
                               sizeof(double) * static_cast<size_t>(runs[0].best_params.size())));
      EXPECT_EQ(runs[0].evaluations, runs[i].evaluations);
    }
  }
}

TEST(Engine, CellsRunSideBySideAndMatchLoneRuns) {
  auto sc = std::make_shared<const FitProblem>(synthetic_problem(2, 31));
  auto sb = std::make_shared<const FitProblem>(synthetic_problem(2, 31, "SB"));
  auto broken = std::make_shared<FitProblem>(synthetic_problem(1, 31));
  broken->ik = "no_such_optimiser";
  std::vector<Cell> cells;
  for (std::uint64_t i = 0; i < 4; ++i) {
    Cell c;
    c.label = "cell" + std::to_string(i);
    c.problem = i % 2 ? sb : sc;
    c.searcher = i < 2 ? "anneal" : "de";
    c.settings.budget = 2 * 16 * 6;
    c.settings.population = 16;
    c.settings.seed = 7;
    c.settings.cell = i;
    cells.push_back(c);
  }
  Cell bad;
  bad.label = "broken";
  bad.problem = broken;
  cells.push_back(bad);
  Engine engine(2);
  const std::vector<CellResult> results = run_cells(engine, cells);
  ASSERT_EQ(results.size(), cells.size());
  for (size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(cells[i].label);
    ASSERT_TRUE(results[i].ok) << results[i].error;
    EXPECT_EQ(results[i].label, cells[i].label);
    Engine lone(1);
    const FitSummary alone = fit(lone, *cells[i].problem, cells[i].searcher, cells[i].settings);
    EXPECT_TRUE(same_bits(alone.history, results[i].summary.history));
  }
  EXPECT_FALSE(results[4].ok);
  EXPECT_NE(results[4].error.find("no_such_optimiser"), std::string::npos) << results[4].error;
}

TEST(Engine, CountsTheEvaluationsItsFitsBegin) {
  // What the runner's progress credits a running fit with (study/runner.cpp).
  const FitProblem problem = synthetic_problem(3, 41);
  for (const char* searcher : {"anneal", "anneal_adaptive", "cmaes"}) {
    SCOPED_TRACE(searcher);
    SearchSettings settings;
    settings.budget = 3 * 16 * 12;
    settings.seed = 42;
    settings.population = 16;
    Engine engine(2);
    EXPECT_EQ(engine.evaluations(), 0);
    const FitSummary s = fit(engine, problem, searcher, settings);
    EXPECT_GT(s.evaluations, 0);
    EXPECT_EQ(engine.evaluations(), s.evaluations);
  }
  // An evaluator built without the counter counts nothing.
  const Objective objective(problem);
  Engine engine(1);
  Evaluator evaluator(objective, engine.stop_flag());
  std::vector<double> per(3);
  engine.execute([&] { return evaluator.score(Params(objective.lower()), per.data()); });
  EXPECT_EQ(engine.evaluations(), 0);
}

}  // namespace
}  // namespace synergy::search
