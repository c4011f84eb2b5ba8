// Batched evaluation in the searchers: Evaluator::score_batch on a scalar and a batched objective,
// the fall-back to the scalar path, and the annealer's determinism when it evaluates in batches
// (any thread count, any instruction set: the same search).
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include <synergy/search/annealer.hpp>
#include <synergy/search/engine.hpp>
#include <synergy/search/pagmo_searchers.hpp>
#include <synergy/search/random.hpp>
#include <synergy/search/searcher.hpp>

#include "search_fixtures.hpp"

namespace synergy::search {
namespace {

using synergy::testing::synthetic_problem;

/// `count` vectors drawn uniformly within the objective's bounds, one per column.
Eigen::MatrixXd uniform_vectors(const Objective& objective, int count, std::uint64_t seed) {
  Eigen::MatrixXd p(objective.dimension(), count);
  Rng rng(seed);
  for (int c = 0; c < count; ++c)
    for (int j = 0; j < objective.dimension(); ++j) p(j, c) = rng.uniform(objective.lower()[j], objective.upper()[j]);
  return p;
}

/// Vectors within ±1% of the bound widths around `centre`.
Eigen::MatrixXd near_vectors(const Objective& objective, const Params& centre, int count, std::uint64_t seed) {
  Eigen::MatrixXd p(objective.dimension(), count);
  Rng rng(seed);
  const Eigen::VectorXd width = objective.upper() - objective.lower();
  for (int c = 0; c < count; ++c)
    for (int j = 0; j < objective.dimension(); ++j) p(j, c) = centre[j] + 0.01 * width[j] * (2 * rng.uniform() - 1);
  return p;
}

TEST(BatchedSearch, ScalarScoreBatchIsScoreBitForBit) {
  const Objective objective(synthetic_problem(3, 60));
  ASSERT_EQ(objective.evaluation(), Evaluation::Scalar);
  EXPECT_EQ(objective.batch_lanes(), 1);
  Evaluator evaluator(objective);
  Engine engine(2);
  Eigen::MatrixXd p = uniform_vectors(objective, 11, 5);
  p(0, 4) = std::numeric_limits<double>::quiet_NaN();  // a failed vector among them
  std::vector<double> scores(11), per_ref(33), one(3);
  engine.execute([&] { evaluator.score_batch(p, scores.data(), per_ref.data()); });
  for (int c = 0; c < 11; ++c) {
    const Params column = p.col(c);
    const double s = engine.execute([&] { return evaluator.score(column, one.data()); });
    EXPECT_EQ(std::memcmp(&s, &scores[static_cast<size_t>(c)], sizeof s), 0) << c;
    for (int r = 0; r < 3; ++r) EXPECT_EQ(one[static_cast<size_t>(r)], per_ref[static_cast<size_t>(c * 3 + r)]);
  }
  EXPECT_TRUE(std::isinf(scores[4]));
}

TEST(BatchedSearch, BatchedScoresMatchTheScalarPathNearAGoodVector) {
  for (const char* model : {"SA", "SB", "SC", "SD"}) {
    search::FitProblem problem = synthetic_problem(2, 80, model);
    const Objective scalar(problem);
    problem.evaluation = Evaluation::Batched;
    const Objective batched(problem);
    ASSERT_EQ(batched.evaluation(), Evaluation::Batched) << batched.batch_refusal();
    EXPECT_EQ(batched.batch_lanes(), simd_lanes(default_simd_isa()));
    EXPECT_EQ(batched.batch_refusal(), "");
    // Centre: the middle of the bounds (SC: near the parameters the references were made with).
    const Params centre = model == std::string("SC") ? synergy::testing::true_sc_parameters()
                                                     : Params(0.5 * (scalar.lower() + scalar.upper()));
    const Eigen::MatrixXd p = near_vectors(scalar, centre, 13, 9);
    Evaluator es(scalar), eb(batched);
    Engine engine(2);
    std::vector<double> s(13), b(13), per_ref(26);
    engine.execute([&] { es.score_batch(p, s.data(), per_ref.data()); });
    engine.execute([&] { eb.score_batch(p, b.data(), per_ref.data()); });
    for (int c = 0; c < 13; ++c) EXPECT_NEAR(s[static_cast<size_t>(c)], b[static_cast<size_t>(c)], 2e-9) << model << " " << c;
  }
}

TEST(BatchedSearch, AModelOrOptimiserWithoutAKernelFallsBackToTheScalarPath) {
  class Custom final : public IkOptimiser {
   public:
    std::string name() const override { return "custom_jt"; }
    bool velocities(const Jacobian& j, const Eigen::Vector3d& dx, VectorQ& v) override {
      v = j.transpose() * dx;
      return true;
    }
  };
  register_ik_optimiser("custom_jt", [](const IkOptions&) { return std::make_unique<Custom>(); });
  search::FitProblem problem = synthetic_problem(1, 40);
  problem.ik = "custom_jt";
  problem.evaluation = Evaluation::Batched;
  const Objective objective(problem);
  EXPECT_EQ(objective.evaluation(), Evaluation::Scalar);
  EXPECT_NE(objective.batch_refusal().find("custom_jt"), std::string::npos) << objective.batch_refusal();
  Evaluator evaluator(objective);
  Engine engine(1);
  const Eigen::MatrixXd p = uniform_vectors(objective, 3, 2);
  std::vector<double> s(3), per_ref(3), one(1);
  engine.execute([&] { evaluator.score_batch(p, s.data(), per_ref.data()); });
  const Params first = p.col(0);
  EXPECT_EQ(s[0], engine.execute([&] { return evaluator.score(first, one.data()); }));
}

TEST(BatchedSearch, ABadInstructionSetIsRefusedWhenTheObjectiveIsBuilt) {
  search::FitProblem problem = synthetic_problem(1, 40);
  problem.evaluation = Evaluation::Batched;
  ::setenv("SYNERGY_SIMD", "neon9", 1);
  EXPECT_THROW(Objective{problem}, InputError);
  ::unsetenv("SYNERGY_SIMD");
}

FitSummary batched_anneal(int threads, const char* isa) {
  if (isa) ::setenv("SYNERGY_SIMD", isa, 1);
  search::FitProblem problem = synthetic_problem(2, 60);
  problem.evaluation = Evaluation::Batched;
  const Objective objective(problem);
  ::unsetenv("SYNERGY_SIMD");
  EXPECT_EQ(objective.evaluation(), Evaluation::Batched);
  Engine engine(threads);
  Evaluator evaluator(objective, engine.stop_flag());
  AnnealerOptions o;
  o.population = 13;  // not a multiple of any lane count: the last batch is short
  o.max_evaluations = 13 * 2 * 25;
  return anneal(engine, evaluator, o, 7, 3);
}

void expect_same_search(const FitSummary& a, const FitSummary& b, const char* what) {
  EXPECT_EQ(a.best_params, b.best_params) << what;
  EXPECT_EQ(a.best_score, b.best_score) << what;
  EXPECT_EQ(a.evaluations, b.evaluations) << what;
  ASSERT_EQ(a.history.size(), b.history.size()) << what;
  for (size_t g = 0; g < a.history.size(); ++g) EXPECT_EQ(a.history[g], b.history[g]) << what << " generation " << g;
}

TEST(BatchedSearch, ABatchedAnnealIsTheSameSearchForAnyThreadCountAndInstructionSet) {
  const FitSummary reference = batched_anneal(1, nullptr);
  expect_same_search(reference, batched_anneal(2, nullptr), "2 threads");
  expect_same_search(reference, batched_anneal(3, nullptr), "3 threads");
  for (const SimdIsa isa : {SimdIsa::Generic, SimdIsa::Avx2, SimdIsa::Avx512})
    if (simd_isa_available(isa)) {
      const std::string name(simd_isa_name(isa));
      expect_same_search(reference, batched_anneal(2, name.c_str()), name.c_str());
    }
  // What the search reports is what the scalar objective gives its best vector, up to rounding.
  const Objective scalar(synthetic_problem(2, 60));
  Objective::Workspace ws(scalar);
  EXPECT_NEAR(scalar.score(ws, reference.best_params), reference.best_score, 2e-9);
}

TEST(BatchedSearch, PsoGenAndGacoScoreTheirGenerationsInBatchesWithinTheBudget) {
  search::FitProblem problem = synthetic_problem(2, 50);
  problem.evaluation = Evaluation::Batched;
  for (const char* name : {"pso_gen", "gaco"}) {
    SCOPED_TRACE(name);
    SearchSettings settings;
    settings.budget = 2 * 16 * 12 + 7;  // 11 generations after the first, and a remainder left unspent
    settings.seed = 5;
    Engine one(1), two(2);
    const FitSummary a = fit(one, problem, name, settings);
    const FitSummary b = fit(two, problem, name, settings);
    expect_same_search(a, b, "1 and 2 threads");
    EXPECT_EQ(a.evaluations, 2 * 16 * 12);
    EXPECT_EQ(a.history.size(), 12u);  // one record per batch call (a generation)
    EXPECT_LT(a.best_score, a.history.front().best) << "no progress over the first generation";
    const Objective scalar(synthetic_problem(2, 50));
    Objective::Workspace ws(scalar);
    EXPECT_NEAR(scalar.score(ws, a.best_params), a.best_score, 2e-9);
  }
}

}  // namespace
}  // namespace synergy::search
