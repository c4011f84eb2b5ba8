#include <synergy/search/searcher.hpp>

#include <algorithm>
#include <stdexcept>

#include <gtest/gtest.h>

#include <synergy/search/pagmo_searchers.hpp>
#include <synergy/search/random.hpp>
#include <synergy/core/errors.hpp>
#include "search_fixtures.hpp"

namespace synergy::search {
namespace {

using synergy::testing::synthetic_problem;

/// A user-defined searcher: pure random sampling within the bounds.
class RandomSampling final : public Searcher {
 public:
  std::string name() const override { return "random_sampling"; }
  FitSummary fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) override {
    const Objective& o = evaluator.objective();
    FitSummary s;
    s.searcher = name();
    s.seed = settings.seed;
    s.best_score = std::numeric_limits<double>::infinity();
    std::vector<double> buffer(static_cast<size_t>(o.num_references()));
    Params p(o.dimension());
    engine.execute([&] {
      for (std::int64_t i = 0; (i + 1) * o.num_references() <= settings.budget; ++i) {
        Rng rng(stream_key(settings.seed, settings.cell, static_cast<std::uint64_t>(i), 0));
        for (int j = 0; j < o.dimension(); ++j) p[j] = rng.uniform(o.lower()[j], o.upper()[j]);
        const double score = evaluator.score(p, buffer.data());
        s.evaluations += o.num_references();
        if (score < s.best_score) {
          s.best_score = score;
          s.best_params = p;
        }
      }
    });
    s.best_distance = s.best_score / o.num_references();
    return s;
  }
};

TEST(Searcher, BuiltInsAreRegistered) {
  const auto names = searcher_names();
  for (const char* n : {"anneal", "cmaes", "de", "xnes", "pagmo_sa"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  try {
    make_searcher("simplex");
    FAIL() << "unknown name accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'simplex'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cmaes"), std::string::npos) << e.what();
  }
  EXPECT_THROW(register_searcher("", [] { return std::make_unique<RandomSampling>(); }), InputError);
}

TEST(Searcher, UsersRegisterTheirOwn) {
  register_searcher("random_sampling", [] { return std::make_unique<RandomSampling>(); });
  Engine engine(2);
  SearchSettings settings;
  settings.budget = 200;
  const FitSummary s = fit(engine, synthetic_problem(2, 31), "random_sampling", settings);
  EXPECT_EQ(s.searcher, "random_sampling");
  EXPECT_EQ(s.evaluations, 200);
  EXPECT_TRUE(std::isfinite(s.best_score));
}

TEST(Searcher, SettingsAndPagmoOptionsAreValidated) {
  EXPECT_EQ(SearchSettings{}.validate(), "");
  SearchSettings bad;
  bad.budget = 0;
  EXPECT_EQ(bad.validate().rfind("budget: 0:", 0), 0u) << bad.validate();
  bad = {};
  bad.population = -2;
  EXPECT_EQ(bad.validate().rfind("population: -2:", 0), 0u) << bad.validate();
  EXPECT_EQ(PagmoOptions{}.validate(), "");
  PagmoOptions o;
  o.sigma0 = 2.0;
  EXPECT_EQ(o.validate().rfind("sigma0: 2:", 0), 0u) << o.validate();
  o = {};
  o.de_cr = -0.5;
  EXPECT_EQ(o.validate().rfind("de_cr: -0.5:", 0), 0u) << o.validate();
  o = {};
  o.sa_t_final = 1.0;
  EXPECT_EQ(o.validate().rfind("sa_t_final: 1:", 0), 0u) << o.validate();
  o = {};
  o.population = 3;
  try {
    PagmoSearcher s(PagmoKind::Cmaes, o);
    FAIL() << "population 3 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("population: 3"), std::string::npos) << e.what();
  }
  Engine engine(1);
  SearchSettings tiny;
  tiny.budget = 10;
  try {
    fit(engine, synthetic_problem(1, 21), "cmaes", tiny);
    FAIL() << "budget below two generations accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("budget: 10"), std::string::npos) << e.what();
  }
}

TEST(Searcher, EveryRegisteredSearcherRunsWithinItsBudget) {
  register_searcher("random_sampling", [] { return std::make_unique<RandomSampling>(); });
  const FitProblem problem = synthetic_problem(2, 41);
  const Objective objective(problem);
  Objective::Workspace ws(objective);
  Engine engine(2);
  for (const std::string& name : searcher_names()) {
    SCOPED_TRACE(name);
    SearchSettings settings;
    settings.budget = 1200;
    settings.seed = 3;
    const FitSummary s = fit(engine, problem, name, settings);
    EXPECT_EQ(s.searcher, name);
    EXPECT_GT(s.evaluations, 0);
    EXPECT_LE(s.evaluations, settings.budget);
    EXPECT_TRUE(std::isfinite(s.best_score));
    ASSERT_EQ(s.best_params.size(), 9);
    EXPECT_EQ(objective.score(ws, s.best_params), s.best_score);
    if (name != "random_sampling") {
      EXPECT_FALSE(s.history.empty());
      EXPECT_EQ(s.history.back().best, s.best_score);
      EXPECT_LT(s.best_score, s.history.front().mean) << "no progress over the initial candidates";
    }
    const bool pagmo = name == "cmaes" || name == "de" || name == "xnes" || name == "pagmo_sa" ||
                       name == "pso_gen" || name == "gaco";
    EXPECT_EQ(s.pagmo_seed >= 0, pagmo);
  }
}

TEST(Searcher, PagmoSeedsFollowTheStudySeedAndCell) {
  const FitProblem problem = synthetic_problem(1, 31);
  Engine engine(1);
  SearchSettings a;
  a.budget = 16 * 4;
  a.seed = 9;
  SearchSettings b = a;
  b.cell = 1;
  const FitSummary fa = fit(engine, problem, "de", a), fa2 = fit(engine, problem, "de", a), fb = fit(engine, problem, "de", b);
  EXPECT_EQ(fa.pagmo_seed, fa2.pagmo_seed);
  EXPECT_EQ(fa.history, fa2.history);
  EXPECT_NE(fa.pagmo_seed, fb.pagmo_seed);
  EXPECT_NE(fa.history.front().mean, fb.history.front().mean);
}

}  // namespace
}  // namespace synergy::search
