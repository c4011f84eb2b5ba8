// The batched kernel (core/batch_scorer.hpp) on real reaches, HuG-MP at 100 Hz and HDM05 at 120 Hz,
// each on the arm its study builds for it: at a fitted best vector and at vectors within ±1% of it,
// every lane matches the scalar objective to 1e-9 m, for SC and SD with every built-in optimiser.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include <synergy/core/batch_scorer.hpp>
#include <synergy/search/objective.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/sweep.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/sources.hpp>

#include "test_support.hpp"

namespace synergy::study {
namespace {

TEST(BatchReal, FittedVectorsOnHugmpAndHdm05MatchTheScalarObjective) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR/amc");
  const std::string text = "[study]\nname = \"batch\"\nseed = 3\noutput = \"batch.h5\"\n[data]\nroot = \"" +
                           synergy::testing::mocap_dir().string() +
                           "\"\n[[sources]]\nformat = \"hugmp\"\npath = \"hug_mp\"\nsubjects = [\"S01\"]\n"
                           "kinds = [\"reach\"]\nlimit = 1\n[[sources]]\nformat = \"amc\"\n"
                           "path = \"hdm05_grabHighR/amc\"\nsegment = \"reach\"\nlimit = 1\n"
                           "[fit]\nbudget = 400\npopulation = 16\n";
  const StudyConfig study = parse_study(text, "batch.toml");
  const auto groups = resolve_training_groups(study);
  ASSERT_EQ(groups.size(), 2u);
  int checked = 0;
  std::vector<double> differences;
  for (const TrainingGroup& g : groups)
    for (const char* model : {"SC", "SD"})
      for (const char* ik : {"JT", "NJT", "SVD", "DLS"}) {
        search::FitProblem problem = study_fit_problem(study, g, model, ik);
        problem.evaluation = search::Evaluation::Scalar;  // the fit's best vector by the scalar path
        ASSERT_EQ(problem.references.size(), 1u);
        const TrainingMotion& m = g.motions.at(0);
        search::Engine engine(1);
        search::SearchSettings settings;
        settings.budget = 400;
        settings.population = 16;
        const search::FitSummary fit = search::fit(engine, problem, "anneal", settings);
        const search::Objective objective(problem);
        search::Objective::Workspace ws(objective);
        // The best vector and 15 within ±1% of it, clamped into the bounds as the objective does.
        Eigen::MatrixXd p(objective.dimension(), 16);
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> u(-0.01, 0.01);
        for (int c = 0; c < 16; ++c)
          for (int i = 0; i < objective.dimension(); ++i)
            p(i, c) = std::clamp(fit.best_params[i] * (c == 0 ? 1.0 : 1.0 + u(rng)), objective.lower()[i],
                                 objective.upper()[i]);
        BatchScorer scorer(*g.chain, m.captured, m.theta0, m.task, *ws.optimiser, objective.model(),
                           scoring_options(study.controller, m.captured));
        std::vector<double> batched(16);
        scorer.score(p, batched.data());
        for (int c = 0; c < 16; ++c) {
          const double scalar = objective.evaluate(ws, p.col(c), 0);
          EXPECT_NEAR(batched[static_cast<size_t>(c)], scalar, 1e-9)
              << m.id << " " << model << "/" << ik << " vector " << c;
        }
        EXPECT_NEAR(batched[0], fit.best_distance, 1e-9) << m.id << " " << model << "/" << ik;
        // Vectors drawn uniformly from the bounds: joint-limit bounces and the reach test amplify
        // rounding there, so their differences are reported, and only their median bounded.
        Eigen::MatrixXd q(objective.dimension(), 32);
        std::uniform_real_distribution<double> w(0.0, 1.0);
        for (int c = 0; c < 32; ++c)
          for (int i = 0; i < objective.dimension(); ++i)
            q(i, c) = objective.lower()[i] + (objective.upper()[i] - objective.lower()[i]) * w(rng);
        std::vector<double> uniform(32);
        scorer.score(q, uniform.data());
        for (int c = 0; c < 32; ++c) {
          const double scalar = objective.evaluate(ws, q.col(c), 0);
          if (std::isfinite(scalar) && std::isfinite(uniform[static_cast<size_t>(c)]))
            differences.push_back(std::abs(uniform[static_cast<size_t>(c)] - scalar));
          else
            EXPECT_EQ(std::isfinite(scalar), std::isfinite(uniform[static_cast<size_t>(c)]));
        }
        ++checked;
      }
  EXPECT_EQ(checked, 16);
  std::sort(differences.begin(), differences.end());
  const auto quantile = [&](double q) { return differences[static_cast<size_t>(q * static_cast<double>(differences.size() - 1))]; };
  const auto beyond = std::count_if(differences.begin(), differences.end(), [](double d) { return d > 1e-9; });
  std::printf("uniform vectors: %zu, |batched - scalar| median %.3g, 99%% %.3g, max %.3g m, %td beyond 1e-9 m\n",
              differences.size(), quantile(0.5), quantile(0.99), differences.back(), beyond);
  EXPECT_LT(quantile(0.5), 1e-12);
}

}  // namespace
}  // namespace synergy::study
