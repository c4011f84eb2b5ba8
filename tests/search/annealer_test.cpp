#include <synergy/search/annealer.hpp>

#include <synergy/core/errors.hpp>

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "search_fixtures.hpp"

namespace synergy::search {
namespace {

using synergy::testing::synthetic_problem;

TEST(Annealer, DefaultOptionsAreValid) { EXPECT_EQ(AnnealerOptions{}.validate(), ""); }

struct BadOption {
  const char* field;
  void (*set)(AnnealerOptions&);
  const char* value;
};

TEST(Annealer, InvalidOptionsAreRejectedWithNameAndValue) {
  const BadOption cases[] = {
      {"population", [](AnnealerOptions& o) { o.population = 0; }, "0"},
      {"max_evaluations", [](AnnealerOptions& o) { o.max_evaluations = -5; }, "-5"},
      {"max_generations", [](AnnealerOptions& o) { o.max_generations = -1; }, "-1"},
      {"initial_step", [](AnnealerOptions& o) { o.initial_step = 1.5; }, "1.5"},
      {"final_step", [](AnnealerOptions& o) { o.final_step = 0.5; }, "0.5"},
      {"step_decay", [](AnnealerOptions& o) { o.step_decay = 0.0; }, "0"},
      {"perturb_probability", [](AnnealerOptions& o) { o.perturb_probability = 2.0; }, "2"},
      {"min_step", [](AnnealerOptions& o) { o.min_step = -1e-3; }, "-0.001"},
      {"stable_window", [](AnnealerOptions& o) { o.stable_window = 0; }, "0"},
      {"stable_tolerance", [](AnnealerOptions& o) { o.stable_tolerance = std::nan(""); }, "nan"},
      {"initial_temperature",
       [](AnnealerOptions& o) {
         o.acceptance = Acceptance::Metropolis;
         o.initial_temperature = 0.0;
       },
       "0"},
      {"cooling",
       [](AnnealerOptions& o) {
         o.acceptance = Acceptance::Metropolis;
         o.cooling = 1.25;
       },
       "1.25"},
  };
  const Objective objective(synthetic_problem(1, 21));
  Evaluator evaluator(objective);
  Engine engine(1);
  for (const BadOption& c : cases) {
    AnnealerOptions o;
    c.set(o);
    const std::string e = o.validate();
    EXPECT_EQ(e.rfind(c.field, 0), 0u) << c.field << " -> " << e;
    EXPECT_NE(e.find(std::string(": ") + c.value + ":"), std::string::npos) << e;
    try {
      anneal(engine, evaluator, o, 1, 0);
      ADD_FAILURE() << "anneal accepted " << c.field;
    } catch (const InputError& ex) {
      EXPECT_NE(std::string(ex.what()).find(c.field), std::string::npos) << ex.what();
    }
  }
}

TEST(Annealer, BudgetBelowGenerationZeroIsRejected) {
  const Objective objective(synthetic_problem(2, 21));
  Evaluator evaluator(objective);
  Engine engine(1);
  AnnealerOptions o;
  o.population = 8;
  o.max_evaluations = 15;  // generation 0 needs 8 × 2
  try {
    anneal(engine, evaluator, o, 1, 0);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_evaluations: 15"), std::string::npos) << e.what();
  }
}

TEST(Annealer, GreedyHistoryIsConsistent) {
  const Objective objective(synthetic_problem(2, 41));
  Evaluator evaluator(objective);
  Engine engine(2);
  AnnealerOptions o;
  o.population = 8;
  o.max_evaluations = 8 * 2 * 31;  // generation 0 and 30 more
  o.stable_window = 1000;
  const FitSummary s = anneal(engine, evaluator, o, 5, 0);
  EXPECT_EQ(s.stop, FitStop::Budget);
  EXPECT_EQ(s.generations, 30);
  EXPECT_EQ(s.evaluations, o.max_evaluations);
  ASSERT_EQ(s.history.size(), 31u);
  EXPECT_EQ(s.history.front().evaluations, 16);
  EXPECT_EQ(s.history.back().evaluations, s.evaluations);
  for (size_t g = 1; g < s.history.size(); ++g) {
    const GenerationRecord& r = s.history[g];
    EXPECT_LE(r.best, s.history[g - 1].best);
    EXPECT_LE(r.mean, s.history[g - 1].mean) << "greedy: the mean never rises";
    EXPECT_LE(r.best, r.mean);
    EXPECT_LE(r.mean, r.worst);
    EXPECT_GE(r.acceptance, 0.0);
    EXPECT_LE(r.acceptance, 1.0);
    EXPECT_LT(r.step, s.history[std::max<size_t>(1, g - 1)].step + 1e-15);
  }
  EXPECT_NEAR(s.history[1].step, o.initial_step, 1e-15);
  EXPECT_NEAR(s.history.back().step, o.final_step, 1e-12);
  EXPECT_LT(s.history.back().best, s.history.front().best);
  EXPECT_EQ(s.best_score, s.history.back().best);
  EXPECT_DOUBLE_EQ(s.best_distance, s.best_score / 2);
  // The best parameters are within the bounds and score what the summary says.
  Objective::Workspace ws(objective);
  EXPECT_TRUE((s.best_params.array() >= objective.lower().array()).all());
  EXPECT_TRUE((s.best_params.array() <= objective.upper().array()).all());
  EXPECT_EQ(objective.score(ws, s.best_params), s.best_score);
}

TEST(Annealer, StopsWhenTheMeanIsStable) {
  const Objective objective(synthetic_problem(1, 21));
  Evaluator evaluator(objective);
  Engine engine(1);
  AnnealerOptions o;
  o.population = 4;
  o.max_evaluations = 1'000'000;
  o.schedule = StepSchedule::Geometric;
  o.step_decay = 0.5;  // the step vanishes quickly, so the mean stops moving
  o.min_step = 0.0;
  o.stable_window = 5;
  o.stable_tolerance = 1e-9;
  const FitSummary s = anneal(engine, evaluator, o, 2, 0);
  EXPECT_EQ(s.stop, FitStop::Stable);
  ASSERT_GE(s.history.size(), 6u);
  const double before = s.history[s.history.size() - 6].mean, now = s.history.back().mean;
  EXPECT_LE(std::abs(before - now), 1e-9 * before);
  EXPECT_LT(s.evaluations, o.max_evaluations);
  o.max_generations = 3;
  o.stable_window = 50;
  EXPECT_EQ(anneal(engine, evaluator, o, 2, 0).stop, FitStop::MaxGenerations);
}

TEST(Annealer, SeedsAndAcceptanceRulesChangeTheRun) {
  const Objective objective(synthetic_problem(1, 31));
  Evaluator evaluator(objective);
  Engine engine(2);
  AnnealerOptions o;
  o.population = 6;
  o.max_evaluations = 6 * 20;
  const FitSummary a = anneal(engine, evaluator, o, 1, 0);
  const FitSummary again = anneal(engine, evaluator, o, 1, 0);
  const FitSummary other_seed = anneal(engine, evaluator, o, 2, 0);
  const FitSummary other_cell = anneal(engine, evaluator, o, 1, 1);
  EXPECT_EQ(a.history, again.history);
  EXPECT_EQ(a.best_params, again.best_params);
  EXPECT_NE(a.history.front().mean, other_seed.history.front().mean);
  EXPECT_NE(a.history.front().mean, other_cell.history.front().mean);
  o.acceptance = Acceptance::Metropolis;
  o.initial_temperature = 1.0;  // hot: worse moves are often kept
  o.cooling = 1.0;
  const FitSummary hot = anneal(engine, evaluator, o, 1, 0);
  EXPECT_EQ(hot.history.front(), a.history.front());
  bool rose = false;
  for (size_t g = 1; g < hot.history.size(); ++g) rose = rose || hot.history[g].mean > hot.history[g - 1].mean;
  EXPECT_TRUE(rose) << "Metropolis at a high temperature should accept some worse members";
  EXPECT_LE(hot.best_score, hot.history.front().best);
}

}  // namespace
}  // namespace synergy::search
