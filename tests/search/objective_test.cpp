#include <synergy/search/objective.hpp>

#include <synergy/core/errors.hpp>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <gtest/gtest.h>

#include "search_fixtures.hpp"

// Counts every heap allocation of this process (malloc is what operator new and Eigen call), to
// prove that an evaluation allocates nothing. Sanitizers interpose malloc themselves, so the count
// is only compiled without them.
#if !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
#define SYNERGY_COUNT_MALLOC 1
#include <atomic>
extern "C" void* __libc_malloc(size_t size);
namespace {
std::atomic<long> g_mallocs{0};
}
extern "C" void* malloc(size_t size) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace synergy::search {
namespace {

using synergy::testing::synthetic_problem;
using synergy::testing::true_sc_parameters;

TEST(Objective, TrueParametersScoreZeroAndOthersMore) {
  const Objective objective(synthetic_problem(2, 61));
  Objective::Workspace ws(objective);
  EXPECT_EQ(objective.dimension(), 9);
  EXPECT_EQ(objective.num_references(), 2);
  EXPECT_NEAR(objective.score(ws, true_sc_parameters()), 0.0, 1e-12);
  Params p = true_sc_parameters();
  p[1] += 0.5;
  const double worse = objective.score(ws, p);
  EXPECT_GT(worse, 1e-4);
  EXPECT_DOUBLE_EQ(worse, objective.evaluate(ws, p, 0) + objective.evaluate(ws, p, 1));
}

TEST(Objective, OutOfBoundsParametersAreClamped) {
  const Objective objective(synthetic_problem(1, 61));
  Objective::Workspace ws(objective);
  Params p = true_sc_parameters();
  p[0] = 40.0;   // gain above 5
  p[8] = -3.0;   // slope below 1
  const Params c = objective.clamp(p);
  EXPECT_EQ(c[0], 5.0);
  EXPECT_EQ(c[8], 1.0);
  EXPECT_EQ(objective.evaluate(ws, p, 0), objective.evaluate(ws, c, 0));
  Params nan = p;
  nan[2] = std::nan("");
  EXPECT_TRUE(std::isinf(objective.evaluate(ws, nan, 0)));
  EXPECT_THROW(objective.evaluate(ws, Params::Zero(3), 0), InputError);
}

TEST(Objective, InvalidProblemsNameTheField) {
  FitProblem p = synthetic_problem(2, 31);
  auto message = [](const FitProblem& q) {
    try {
      Objective o(q);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  FitProblem none = p;
  none.references.clear();
  EXPECT_NE(message(none).find("references"), std::string::npos) << message(none);
  FitProblem short_theta = p;
  short_theta.references[1].theta0 = VectorQ::Zero(3);
  EXPECT_NE(message(short_theta).find("references[1]"), std::string::npos) << message(short_theta);
  FitProblem bad_model = p;
  bad_model.model = "SZ";
  EXPECT_NE(message(bad_model).find("SZ"), std::string::npos) << message(bad_model);
  FitProblem bad_rate = p;
  bad_rate.controller.rate_hz = -1;
  EXPECT_NE(message(bad_rate).find("rate_hz"), std::string::npos) << message(bad_rate);
  FitProblem no_task = p;
  no_task.references[0].task.targets.clear();
  EXPECT_NE(message(no_task).find("task"), std::string::npos) << message(no_task);
}

TEST(Objective, ReferenceFromMotionTakesTheFirstPosture) {
  const Chain chain = default_arm_chain();
  FitProblem p = synthetic_problem(1, 31);
  Motion m = p.references[0].captured;
  const Reference r = reference_from_motion(chain, m, Eigen::Vector3d(0.3, -0.2, 0.0));
  EXPECT_EQ(r.theta0, VectorQ(m.angles.col(0)));
  ASSERT_EQ(r.task.targets.size(), 1u);
  m.angles.resize(0, 0);
  EXPECT_THROW(reference_from_motion(chain, m, Eigen::Vector3d::Zero()), InputError);
}

#ifdef SYNERGY_COUNT_MALLOC
TEST(Objective, EvaluationAllocatesNothingAfterTheFirst) {
  const Objective objective(synthetic_problem(2, 151));
  Objective::Workspace ws(objective);
  Params p = true_sc_parameters();
  p[3] = 9.0;  // out of bounds: the clamp must not allocate either
  double warm = objective.evaluate(ws, p, 0);
  const long before = g_mallocs.load();
  double sum = 0.0;
  for (int i = 0; i < 20; ++i) sum += objective.evaluate(ws, p, i % 2);
  EXPECT_EQ(g_mallocs.load() - before, 0) << "evaluations allocated";
  EXPECT_GT(sum + warm, 0.0);
  // The counter works: a Params of a different size allocates.
  const long probe = g_mallocs.load();
  Params big = Params::Zero(100);
  EXPECT_GT(g_mallocs.load(), probe);
  EXPECT_EQ(big.size(), 100);
}
#endif

}  // namespace
}  // namespace synergy::search
