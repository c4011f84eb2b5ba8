// The recovery benchmark (study/recovery.hpp): its draws follow their rules and are seeded, SA's
// best distance is what a fine scan finds, and the default searcher holds its SC median on a small
// seeded subset of synthetic-pool cases (a draw of its own, neither the documented fresh draw nor
// one the defaults were tuned on), where the paper's annealer does not.
#include <synergy/study/recovery.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <synergy/core/errors.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/search/searcher.hpp>

namespace synergy::study {
namespace {

const RecoveryPool& synthetic_pool() {
  static const RecoveryPool pool =
      recovery_pool("synthetic", std::string(SYNERGY_SOURCE_DIR) + "/benchmarks/recovery/synthetic_pool.toml");
  return pool;
}

RecoveryOptions options(const std::string& model, int cases, std::uint64_t seed) {
  RecoveryOptions o;
  o.models = {model};
  o.cases_per_model = cases;
  o.draw_seed = seed;
  return o;
}

double hand_path(const Motion& m) {
  double path = 0;
  for (int f = 1; f < m.frames(); ++f) path += (m.end_effector(f) - m.end_effector(f - 1)).norm();
  return path;
}

TEST(Recovery, ThePoolHoldsTheSyntheticReaches) {
  const RecoveryPool& pool = synthetic_pool();
  EXPECT_EQ(pool.entries.size(), 48u);
  for (const auto& e : pool.entries) {
    EXPECT_GT(e.frames, 50) << e.id;
    EXPECT_EQ(e.rate_hz, 100.0) << e.id;
    EXPECT_EQ(e.theta0.size(), 7) << e.id;
    EXPECT_LT(e.target.norm(), 1.0) << e.id << ": a target within the arm's reach";
  }
}

TEST(Recovery, InvalidOptionsAreRejectedByName) {
  for (const auto& [set, field] : std::initializer_list<std::pair<void (*)(RecoveryOptions&), const char*>>{
           {[](RecoveryOptions& o) { o.cases_per_model = 0; }, "cases_per_model"},
           {[](RecoveryOptions& o) { o.models.clear(); }, "models"},
           {[](RecoveryOptions& o) { o.target_jitter = std::nan(""); }, "target_jitter"},
           {[](RecoveryOptions& o) { o.max_final_fraction = 0; }, "max_final_fraction"},
           {[](RecoveryOptions& o) { o.motions_per_case = 0; }, "motions_per_case"}}) {
    RecoveryOptions o;
    set(o);
    EXPECT_EQ(o.validate().rfind(field, 0), 0u) << o.validate();
    EXPECT_THROW(draw_recovery_cases({synthetic_pool()}, o), InputError) << field;
  }
  EXPECT_THROW(draw_recovery_cases({}, RecoveryOptions{}), InputError);
}

TEST(Recovery, DrawsAreSeededAndFollowTheirRules) {
  const RecoveryOptions o = options("SC", 6, 77);
  const auto a = draw_recovery_cases({synthetic_pool()}, o);
  const auto b = draw_recovery_cases({synthetic_pool()}, o);
  const auto other = draw_recovery_cases({synthetic_pool()}, options("SC", 6, 78));
  ASSERT_EQ(a.size(), 6u);
  const auto model = make_synergy_model("SC");
  Eigen::VectorXd lo, hi;
  model->bounds(7, lo, hi);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].truth, b[i].truth);
    EXPECT_EQ(a[i].normaliser, b[i].normaliser);
    EXPECT_NE(a[i].truth, other[i].truth);
    EXPECT_EQ(a[i].ik, o.ik[i % o.ik.size()]);
    EXPECT_TRUE((a[i].truth.array() >= lo.array()).all() && (a[i].truth.array() <= hi.array()).all());
    EXPECT_GE(a[i].normaliser, o.min_normaliser);
    const Motion& m = a[i].problem.references.front().captured;
    EXPECT_GE(hand_path(m), o.min_hand_path);
    const Eigen::Vector3d target = a[i].problem.references.front().task.targets.front().target;
    EXPECT_LE((m.end_effector(m.frames() - 1) - target).norm(),
              o.max_final_fraction * (m.end_effector(0) - target).norm());
  }
  // Active sigmoids: the midpoint o/s falls within the first 80% of the motion.
  RecoveryOptions active = options("SD", 4, 77);
  active.active_sigmoids = true;
  for (const RecoveryCase& c : draw_recovery_cases({synthetic_pool()}, active)) {
    const double duration = c.problem.references.front().captured.frames() / 100.0;
    for (int k = 0; k < 7; ++k) EXPECT_LE(c.truth[7 + k] / c.truth[14 + k], 0.8 * duration + 1e-12) << k;
  }
}

TEST(Recovery, SaBestDistanceIsWhatAFineScanFinds) {
  const auto cases = draw_recovery_cases({synthetic_pool()}, options("SC", 3, 5));
  for (const RecoveryCase& c : cases) {
    const auto [best, gain] = sa_best_distance(c.problem);
    EXPECT_EQ(best, c.normaliser);
    search::FitProblem p = c.problem;
    p.model = "SA";
    p.evaluation = search::Evaluation::Scalar;
    const search::Objective objective(p);
    search::Objective::Workspace ws(objective);
    double scan = INFINITY;
    Params g(1);
    for (int i = 0; i <= 4000; ++i) {
      g << -5.0 + 10.0 * i / 4000;
      scan = std::min(scan, objective.evaluate(ws, g, 0));
    }
    EXPECT_LE(best, scan + 1e-12) << "gain " << gain;
    EXPECT_GT(best, 0.9 * scan) << "gain " << gain;
  }
}

TEST(Recovery, SearcherSpecsCarryOptions) {
  const auto [name, values] = parse_searcher_spec("anneal_adaptive:population=8;polish_fraction=0.5;x=true;y=abc");
  EXPECT_EQ(name, "anneal_adaptive");
  EXPECT_EQ(std::get<std::int64_t>(values.at("population")), 8);
  EXPECT_EQ(std::get<double>(values.at("polish_fraction")), 0.5);
  EXPECT_EQ(std::get<bool>(values.at("x")), true);
  EXPECT_EQ(std::get<std::string>(values.at("y")), "abc");
  EXPECT_TRUE(parse_searcher_spec("cmaes").second.empty());
  EXPECT_THROW(parse_searcher_spec("anneal:population"), InputError);
  EXPECT_THROW(parse_searcher_spec("anneal:=3"), InputError);
}

// 16 SC cases at 6,000 evaluations: about 2 s on one core.
TEST(Recovery, TheDefaultSearcherHoldsTheScMedian) {
  const auto cases = draw_recovery_cases({synthetic_pool()}, options("SC", 16, 31337));
  std::vector<double> by_default, by_paper;
  for (const RecoveryCase& c : cases) {
    by_default.push_back(run_recovery(c, search::kDefaultSearcher, 6000).recovery);
    by_paper.push_back(run_recovery(c, "anneal", 6000).recovery);
  }
  const RecoverySummary d = summarise_recovery(by_default), p = summarise_recovery(by_paper);
  std::printf("[recovery] SC median: %s %.3f%% (p90 %.3f%%), anneal %.3f%%\n", search::kDefaultSearcher,
              100 * d.median.estimate, 100 * d.p90, 100 * p.median.estimate);
  EXPECT_LE(d.median.estimate, 0.01) << "the default searcher's SC median recovery (goal: <= 1% of SA's distance)";
  EXPECT_GT(p.median.estimate, 3 * d.median.estimate) << "the paper's annealer should be far behind";
  // Deterministic: the same case and searcher give the same fit.
  EXPECT_EQ(run_recovery(cases.front(), search::kDefaultSearcher, 6000).distance,
            run_recovery(cases.front(), search::kDefaultSearcher, 6000).distance);
}

TEST(Recovery, SummariesUseNumpysPercentile) {
  const RecoverySummary s = summarise_recovery({5, 1, 4, 2, 3, 6, 7, 8, 9, 10});
  EXPECT_EQ(s.n, 10);
  EXPECT_DOUBLE_EQ(s.median.estimate, 5.5);
  EXPECT_DOUBLE_EQ(s.p90, 9.1);  // numpy.percentile([1..10], 90)
  EXPECT_EQ(s.worst, 10);
  EXPECT_LE(s.median.lo, 5.5);
  EXPECT_GE(s.median.hi, 5.5);
}

archive::RunSummary fit_run(const std::string& model, const std::string& searcher, int parameters) {
  archive::RunSummary r;
  r.run_id = model + "." + searcher;
  r.cell.model = model;
  r.cell.searcher = searcher;
  r.parameter_names.assign(static_cast<size_t>(parameters), "p");
  return r;
}

TEST(Recovery, TheReportWarnsOfABudgetBelowTheDefaultSearchersSdPoint) {
  const std::vector<archive::RunSummary> runs{fit_run("SC", search::kDefaultSearcher, 9),
                                              fit_run("SD", search::kDefaultSearcher, 21),
                                              fit_run("MB-phiC", "cmaes", 21)};
  const auto w = budget_warnings(runs, kDefaultSearcherSdBudget - 1);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w.front().find("budget " + std::to_string(kDefaultSearcherSdBudget - 1)), std::string::npos) << w.front();
  EXPECT_NE(w.front().find("its SD fits"), std::string::npos) << w.front();
  EXPECT_EQ(w.front().find("MB-phiC"), std::string::npos) << "another searcher's fits are not the default's";
  EXPECT_TRUE(budget_warnings(runs, kDefaultSearcherSdBudget).empty());
  EXPECT_TRUE(budget_warnings({runs[0], runs[2]}, 100).empty()) << "no default-searcher fit of 21 parameters";
  // Fold fits are judged by the folds' own budget per motion.
  archive::RunSummary fold = fit_run("SD", search::kDefaultSearcher, 21);
  fold.cell.role = archive::RunRole::Fold;
  const auto f = budget_warnings({runs[0], fold}, kDefaultSearcherSdBudget, 1500);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NE(f.front().find("[generalise] fold budget 1500"), std::string::npos) << f.front();
  EXPECT_NE(f.front().find("its SD fold fits"), std::string::npos) << f.front();
  EXPECT_TRUE(budget_warnings({fold}, 100, kDefaultSearcherSdBudget).empty());
  EXPECT_EQ(budget_warnings({fold}, 100).size(), 1u) << "no fold budget: the [fit] budget";
  std::vector<archive::RunSummary> failed{runs[1]};
  failed[0].status = archive::RunStatus::Failed;
  EXPECT_TRUE(budget_warnings(failed, 100).empty());
}

}  // namespace
}  // namespace synergy::study
