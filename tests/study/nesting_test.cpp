// Nested warm starts ([fit] warm_start = "nested", study/sweep.hpp): a model that contains another
// of the study's models starts from that fit's best, so on the same training motions it is never
// worse, for every built-in searcher and every nesting pair; the smaller fits run first, also on
// --resume; and the report's under-fitting diagnostics (study/report.hpp) on hand-made runs.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include <synergy/core/synergy_model.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/report.hpp>
#include <synergy/study/sweep.hpp>

#include "test_support.hpp"

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

class Nesting : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("nesting_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Two real reaches of HuG-MP subject S01.
  StudyConfig study(const std::string& sweep, const std::string& fit = "warm_start = \"nested\"\n") {
    const std::string text = "[study]\nname = \"nesting\"\nseed = 11\noutput = \"" + (dir_ / "out.h5").string() +
                             "\"\n[data]\nroot = \"" + synergy::testing::mocap_dir().string() +
                             "\"\n[[sources]]\nformat = \"hugmp\"\npath = \"hug_mp\"\nsubjects = [\"S01\"]\n"
                             "kinds = [\"reach\"]\nlimit = 2\n[fit]\nbudget = 400\npopulation = 8\n" + fit +
                             "[searcher.pagmo_sa]\nsa_temperature_steps = 2\n[sweep]\n" + sweep;
    return parse_study(text, (dir_ / "nesting.toml").string());
  }
  fs::path dir_;
};

TEST_F(Nesting, NoLargerModelEndsWorseThanAModelItContainsOnRealMotionsWithAnySearcher) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  // Pairs: SB ⊇ SA, SD ⊇ SC, SC ⊇ MA-phiB, SD ⊇ MA-phiB, MF-phiA ⊇ SB, MF-phiA ⊇ SA. Every
  // built-in searcher (not searcher_names(): other tests of this binary register their own, which
  // need not honour warm starts).
  const std::vector<std::string> builtin = {"anneal", "anneal_adaptive", "cmaes", "de", "xnes", "pagmo_sa", "pso_gen", "gaco"};
  std::string searchers;
  for (const std::string& s : builtin) searchers += (searchers.empty() ? "\"" : ", \"") + s + "\"";
  const StudyConfig s = study("models = [\"SA\", \"SB\", \"SC\", \"SD\", \"MA-phiB\", \"MF-phiA\"]\nsearchers = [" +
                              searchers + "]\n");
  const auto groups = resolve_training_groups(s);
  ASSERT_EQ(groups.size(), 2u);
  const StudyPlan plan = plan_study(s, groups);
  std::map<std::string, int> phase_of_model;
  for (size_t i = 0; i < plan.jobs.size(); ++i) phase_of_model[plan.cells[i].point.model] = plan.jobs[i].phase;
  EXPECT_EQ(phase_of_model["SA"], 0);
  EXPECT_EQ(phase_of_model["MA-phiB"], 0);
  EXPECT_EQ(phase_of_model["SB"], 1);
  EXPECT_EQ(phase_of_model["SC"], 1);
  EXPECT_EQ(phase_of_model["SD"], 2);
  EXPECT_EQ(phase_of_model["MF-phiA"], 2);
  SweepOptions opt;
  opt.threads = 2;
  const SweepResult r = run_study(s, plan, opt);
  EXPECT_EQ(r.progress.failed, 0);

  const archive::ArchiveReader archive(s.output);
  std::map<std::string, archive::RunSummary> runs;
  std::vector<archive::RunSummary> all;
  for (const std::string& id : archive.run_ids()) {
    runs[id] = archive.summary(id);
    all.push_back(runs[id]);
  }
  int checked = 0;
  std::set<std::string> pairs;
  for (const auto& [id, run] : runs) {
    if (run.warm_start.empty()) continue;
    std::string list = run.warm_start + ",";
    for (size_t at = 0, comma; (comma = list.find(',', at)) != std::string::npos; at = comma + 1) {
      const archive::RunSummary& smaller = runs.at(list.substr(at, comma - at));
      EXPECT_EQ(smaller.cell.training_set, run.cell.training_set);
      EXPECT_EQ(smaller.cell.searcher, run.cell.searcher);
      EXPECT_EQ(smaller.cell.ik, run.cell.ik);
      EXPECT_LE(run.best_distance, smaller.best_distance * (1 + 1e-9))
          << run.cell.model << " worse than " << smaller.cell.model << " with " << run.cell.searcher << " on "
          << run.cell.training_set;
      pairs.insert(run.cell.model + ">" + smaller.cell.model);
      ++checked;
    }
  }
  const int searcher_count = static_cast<int>(builtin.size());
  EXPECT_EQ(checked, 2 * 6 * searcher_count);  // six pairs on two motions, every searcher
  EXPECT_EQ(pairs.size(), 6u);
  const Report rep = build_report(all);
  ASSERT_EQ(rep.nesting.size(), 6u * static_cast<size_t>(searcher_count));
  for (const NestingCheck& c : rep.nesting) {
    EXPECT_EQ(c.paired, 2) << c.larger << " vs " << c.smaller << " " << c.searcher;
    EXPECT_EQ(c.warm, 2);
    EXPECT_EQ(c.warm_violations, 0) << c.larger << " vs " << c.smaller << " " << c.searcher;
  }
}

TEST_F(Nesting, AResumedStudyStartsTheLargerModelFromTheCommittedSmallerFit) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  const StudyConfig first = study("models = [\"SA\"]\n");
  run_sweep(first, resolve_training_groups(first), {});
  const StudyConfig second = study("models = [\"SA\", \"SB\"]\n");
  SweepOptions opt;
  opt.resume = true;
  const SweepResult r = run_sweep(second, resolve_training_groups(second), opt);
  EXPECT_EQ(r.progress.skipped, 2);
  EXPECT_EQ(r.progress.done, 2);
  const archive::ArchiveReader archive(second.output);
  int warm = 0;
  for (const std::string& id : archive.run_ids()) {
    const archive::RunSummary run = archive.summary(id);
    if (run.cell.model != "SB") continue;
    const archive::RunSummary sa = archive.summary(run.warm_start);
    EXPECT_EQ(sa.cell.model, "SA");
    EXPECT_LE(run.best_distance, sa.best_distance * (1 + 1e-9));
    ++warm;
  }
  EXPECT_EQ(warm, 2);
  // Warm starts are a run setting: resuming the archive with cold starts is refused.
  const StudyConfig cold = study("models = [\"SA\", \"SB\"]\n", "warm_start = \"none\"\n");
  try {
    run_sweep(cold, resolve_training_groups(cold), opt);
    ADD_FAILURE() << "a resume that changes warm_start was accepted";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("fit.warm_start: \"nested\" in the archive, \"none\" now"), std::string::npos)
        << e.what();
  }
}

/// Two user models that each claim to contain the other.
class Greedy final : public SynergyModel {
 public:
  explicit Greedy(std::string name) : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  int parameter_count(int) const override { return 1; }
  void bounds(int, Eigen::VectorXd& lo, Eigen::VectorXd& hi) const override {
    lo = Eigen::VectorXd::Constant(1, -5);
    hi = Eigen::VectorXd::Constant(1, 5);
  }
  std::vector<std::string> parameter_names(int) const override { return {"g"}; }
  Params neutral(int) const override { return Params::Ones(1); }
  void apply(double, const VectorQ&, const VectorQ& d, const Params& p, VectorQ& out) const override { out = p[0] * d; }
  std::optional<Params> embed(const SynergyModel&, const Params& p, int) const override { return p; }

 private:
  std::string name_;
};

TEST_F(Nesting, ModelsThatDeclareACycleAreRefusedWhenTheStudyIsPlanned) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  register_synergy_model("cycle_a", [] { return std::make_unique<Greedy>("cycle_a"); });
  register_synergy_model("cycle_b", [] { return std::make_unique<Greedy>("cycle_b"); });
  const StudyConfig s = study("models = [\"cycle_a\", \"cycle_b\"]\n");
  try {
    (void)plan_study(s, resolve_training_groups(s));
    ADD_FAILURE() << "a nesting cycle was planned";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("declare that each contains the other"), std::string::npos) << e.what();
  }
  // Cold starts do not look at the nesting.
  const StudyConfig cold = study("models = [\"cycle_a\", \"cycle_b\"]\n", "warm_start = \"none\"\n");
  EXPECT_NO_THROW((void)plan_study(cold, resolve_training_groups(cold)));
  unregister_synergy_model("cycle_a");
  unregister_synergy_model("cycle_b");
}

archive::RunSummary fit(const std::string& model, const std::string& set, std::uint64_t seed, double d,
                   const std::string& warm = "", const std::string& searcher = "anneal") {
  archive::RunSummary r;
  r.run_id = set + "." + model + ".JT." + searcher + ".s" + std::to_string(seed);
  r.cell.model = model;
  r.cell.ik = "JT";
  r.cell.searcher = searcher;
  r.cell.training_set = set;
  r.cell.seed = seed;
  r.warm_start = warm;
  r.best_distance = d;
  r.best_parameters = Eigen::VectorXd::Zero(model == "SA" ? 1 : 7);
  return r;
}

TEST(NestingReport, CountsViolationsBarelyImprovedStartsSpreadAndUnstableSigns) {
  // Cold: on m1 SB is 1 cm worse than SA (seed 1) and 0.5 cm better (seed 2); on m2 SB wins both.
  std::vector<archive::RunSummary> runs = {fit("SA", "m1", 1, 0.020), fit("SB", "m1", 1, 0.030),
                                      fit("SA", "m1", 2, 0.020), fit("SB", "m1", 2, 0.015),
                                      fit("SA", "m2", 1, 0.040), fit("SB", "m2", 1, 0.010),
                                      fit("SA", "m2", 2, 0.040), fit("SB", "m2", 2, 0.030)};
  Report rep = build_report(runs);
  ASSERT_EQ(rep.nesting.size(), 1u);
  const NestingCheck& c = rep.nesting[0];
  EXPECT_EQ(c.larger, "SB");
  EXPECT_EQ(c.smaller, "SA");
  EXPECT_EQ(c.paired, 4);
  EXPECT_EQ(c.cold, 4);
  EXPECT_EQ(c.cold_violations, 1);
  EXPECT_NEAR(c.worst_violation, 0.010, 1e-15);
  EXPECT_NEAR(c.worst_violation_percent, 50.0, 1e-9);
  EXPECT_NEAR(c.mean_violation, 0.010, 1e-15);
  // Spread over seeds: SA 0 on both sets; SB 0.015 on m1 and 0.020 on m2.
  ASSERT_EQ(rep.spread.size(), 2u);
  EXPECT_EQ(rep.spread[1].model, "SB");
  EXPECT_NEAR(rep.spread[1].mean_range, 0.0175, 1e-15);
  EXPECT_NEAR(rep.spread[1].max_range, 0.020, 1e-15);
  EXPECT_NEAR(rep.spread[1].mean_range_percent, 100.0 * (0.015 / 0.0225 + 0.020 / 0.020) / 2, 1e-9);
  // SA -> SB: seed 1 (0.02+0.04 -> 0.03+0.01) -33%, seed 2 (0.06 -> 0.045) -25%: stable sign.
  EXPECT_TRUE(rep.warnings.empty());
  runs[3].best_distance = 0.050;  // seed 2 now 0.06 -> 0.08: +33%
  rep = build_report(runs);
  ASSERT_EQ(rep.warnings.size(), 1u);
  EXPECT_NE(rep.warnings[0].find("SA -> SB is not stable across seeds (seed 1 -33.3%, seed 2 +33.3%)"),
            std::string::npos)
      << rep.warnings[0];

  // Warm: SB started from SA's fit; one barely improved (0.5%), one by half; and a second searcher
  // that ranks them the other way.
  std::vector<archive::RunSummary> warm = {fit("SA", "m1", 1, 0.020), fit("SB", "m1", 1, 0.0199, "m1.SA.JT.anneal.s1"),
                                      fit("SA", "m2", 1, 0.040), fit("SB", "m2", 1, 0.020, "m2.SA.JT.anneal.s1"),
                                      fit("SA", "m1", 1, 0.020, "", "cmaes"), fit("SB", "m1", 1, 0.021, "", "cmaes")};
  rep = build_report(warm);
  ASSERT_EQ(rep.nesting.size(), 2u);
  const NestingCheck& a = rep.nesting[0];
  EXPECT_EQ(a.searcher, "anneal");
  EXPECT_EQ(a.warm, 2);
  EXPECT_EQ(a.warm_violations, 0);
  EXPECT_EQ(a.barely_improved, 1);
  EXPECT_EQ(rep.nesting[1].cold_violations, 1);
  ASSERT_EQ(rep.warnings.size(), 1u);
  EXPECT_NE(rep.warnings[0].find("SA -> SB (JT) differs between searchers"), std::string::npos) << rep.warnings[0];
}

}  // namespace
}  // namespace synergy::study
