#include <synergy/study/generalise.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include <synergy/study/report.hpp>
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/search/objective.hpp>
#include <synergy/core/errors.hpp>
#include "tests/test_support.hpp"

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

// Two synthetic subjects reaching three targets once each: 6 motions.
class GeneraliseFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("generalise_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    prep::SyntheticReachingOptions o;
    o.subjects = 2;
    std::ofstream out(dir_ / "reaching.csv");
    write_synthetic_reaching_csv(out, prep::generate_synthetic_reaching(o), o);
  }
  void TearDown() override { fs::remove_all(dir_); }

  study::StudyConfig study(const std::string& schemes, const std::string& output = "out.h5",
                        const std::string& models = "[\"SA\", \"SC\"]") {
    const std::string text = "[study]\nname = \"g\"\nseed = 3\noutput = \"" + output +
                             "\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\ntargets = [1, 4, 10]\n"
                             "[fit]\nbudget = 80\npopulation = 8\n[generalise]\nschemes = " + schemes +
                             "\nfold_budget_per_motion = 40\n[sweep]\nmodels = " + models + "\n";
    const fs::path p = dir_ / "study.toml";
    std::ofstream(p) << text;
    return study::read_study(p.string());
  }
  fs::path dir_;
};

const std::string kAll = "[\"leave_one_target_out\", \"leave_one_subject_out\", \"nearest_target\"]";

TEST_F(GeneraliseFixture, FoldsHoldOutExactlyTheirTargetOrSubject) {
  const study::StudyConfig s = study(kAll);
  const auto groups = study::resolve_training_groups(s);
  ASSERT_EQ(groups.size(), 6u);
  const GeneralisationPlan plan = plan_generalisation(s, groups);
  EXPECT_EQ(plan.motion_fits.size(), 12u);  // 6 motions × 2 models
  // LOTO: 2 subjects × 3 targets, each trained on the subject's 2 other targets; LOSO: 3 targets
  // × 2 subjects, each trained on the other subject's reach to the target.
  ASSERT_EQ(plan.folds.size(), 12u);
  int loto = 0, loso = 0;
  for (const TransferFold& f : plan.folds) {
    const study::TrainingGroup& train = plan.fold_groups[f.train];
    ASSERT_EQ(f.test.size(), 1u);
    const study::TrainingMotion& held = f.test.front()->motions.front();
    for (const study::TrainingMotion& m : train.motions) {
      EXPECT_NE(m.id, held.id);
      if (f.scheme == study::TransferScheme::LeaveOneTargetOut) {
        EXPECT_EQ(m.subject, held.subject) << f.id;
        EXPECT_NE(m.target, held.target) << f.id;
      } else {
        EXPECT_NE(m.subject, held.subject) << f.id;
        EXPECT_EQ(m.target, held.target) << f.id;
      }
    }
    if (f.scheme == study::TransferScheme::LeaveOneTargetOut) {
      ++loto;
      EXPECT_EQ(train.motions.size(), 2u);
    } else {
      ++loso;
      EXPECT_EQ(train.motions.size(), 1u);
    }
  }
  EXPECT_EQ(loto, 6);
  EXPECT_EQ(loso, 6);
  // Fold fits: one per fold and model, with the per-motion budget times the training motions.
  ASSERT_EQ(plan.fold_fits.size(), 24u);
  for (const SweepCell& c : plan.fold_fits) {
    EXPECT_EQ(c.settings.budget, 40 * static_cast<std::int64_t>(c.group->motions.size()));
    EXPECT_EQ(c.coordinates.role, archive::RunRole::Fold);
  }
  // Transfers: every motion once per scheme and model.
  ASSERT_EQ(plan.transfers.size(), 6u * 3 * 2);
  std::set<std::string> ids;
  for (const TransferJob& t : plan.transfers) {
    EXPECT_TRUE(ids.insert(t.run_id).second) << t.run_id;
    EXPECT_EQ(t.coordinates.training_set, t.test->id);
  }
}

TEST_F(GeneraliseFixture, NearestTargetUsesTheSameSubjectsClosestOtherTarget) {
  const study::StudyConfig s = study("[\"nearest_target\"]", "out.h5", "[\"SC\"]");
  const auto groups = study::resolve_training_groups(s);
  const GeneralisationPlan plan = plan_generalisation(s, groups);
  EXPECT_TRUE(plan.folds.empty());
  EXPECT_TRUE(plan.fold_fits.empty());
  ASSERT_EQ(plan.transfers.size(), 6u);
  std::map<std::string, std::string> run_group;
  for (const SweepCell& c : plan.motion_fits) run_group[c.run_id] = c.group->id;
  for (const TransferJob& t : plan.transfers) {
    const study::TrainingMotion& m = t.test->motions.front();
    // Brute force over the other motions.
    std::string expected;
    double best = 1e9;
    for (const study::TrainingGroup& g : groups) {
      const study::TrainingMotion& c = g.motions.front();
      if (c.subject != m.subject || c.target == m.target) continue;
      const double d = (c.task.targets.front().target - m.task.targets.front().target).norm();
      if (d < best) best = d, expected = g.id;
    }
    EXPECT_EQ(run_group.at(t.source_run), expected) << t.run_id;
  }
}

TEST_F(GeneraliseFixture, InterpolatedTargetIsTheInverseSquareDistanceWeightedMeanOfTheOtherTargets) {
  const study::StudyConfig s = study("[\"interpolated_target\"]", "out.h5", "[\"SC\"]");
  const auto groups = study::resolve_training_groups(s);
  const GeneralisationPlan plan = plan_generalisation(s, groups);
  ASSERT_EQ(plan.transfers.size(), 6u);
  std::map<std::string, const study::TrainingGroup*> group_of_run;
  for (const SweepCell& c : plan.motion_fits) group_of_run[c.run_id] = c.group;
  for (const TransferJob& t : plan.transfers) {
    ASSERT_EQ(t.sources.size(), 2u) << t.run_id;  // the subject's two other targets
    const Eigen::Vector3d x = t.test->motions[0].task.targets.front().target;
    double total = 0;
    std::vector<double> expected;
    for (const std::string& src : t.sources) {
      const study::TrainingMotion& m = group_of_run.at(src)->motions[0];
      EXPECT_EQ(m.subject, t.test->motions[0].subject);
      EXPECT_NE(m.target, t.test->motions[0].target);
      expected.push_back(1.0 / (m.task.targets.front().target - x).squaredNorm());
      total += expected.back();
    }
    for (size_t i = 0; i < expected.size(); ++i) EXPECT_NEAR(t.weights[i], expected[i] / total, 1e-12);
    EXPECT_GE(t.weights[0], t.weights[1]);  // nearest first
  }
  // Run: each transfer's parameters are the weighted mean of its sources' stored parameters.
  run_sweep(s, groups, {});
  const archive::ArchiveReader reader(s.output);
  for (const TransferJob& t : plan.transfers) {
    const archive::RunRecord r = reader.run(t.run_id);
    ASSERT_EQ(r.status, archive::RunStatus::Ok) << r.message;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(r.best_parameters.size());
    for (size_t i = 0; i < t.sources.size(); ++i) mean += t.weights[i] * reader.run(t.sources[i]).best_parameters;
    EXPECT_LT((r.best_parameters - mean).cwiseAbs().maxCoeff(), 1e-12) << t.run_id;
    EXPECT_GT(r.cell.transfer.sources.size(), 1u);
    EXPECT_EQ(r.cell.transfer.sources.size(), r.cell.transfer.weights.size());
  }
  // A missing source makes the transfer's parameters an error, not a guess.
  std::string error;
  EXPECT_EQ(transfer_parameters(plan.transfers.front(), FinishedRuns{}, error).size(), 0);
  EXPECT_NE(error.find("is missing"), std::string::npos) << error;
}

TEST_F(GeneraliseFixture, BadSchemesAndGroupingsAreRejectedWithTheirPlace) {
  const fs::path p = dir_ / "bad.toml";
  const auto parse = [&](const std::string& text) {
    std::ofstream(p) << "[study]\nname = \"b\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\n" << text;
    try {
      study::read_study(p.string());
    } catch (const io::IoError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(parse("[generalise]\nschemes = [\"leave_one_out\"]\n").find("unknown scheme 'leave_one_out'"), std::string::npos);
  EXPECT_NE(parse("[generalise]\nfold_budget_per_motion = 10\n").find("generalise.schemes: missing"), std::string::npos);
  EXPECT_NE(parse("[generalise]\nschemes = [\"nearest_target\"]\nfolds = 3\n").find("folds"), std::string::npos);
  EXPECT_NE(parse("[fit]\ngrouping = \"subject\"\n[generalise]\nschemes = [\"nearest_target\"]\n").find("grouping = \"motion\""),
            std::string::npos);
  EXPECT_EQ(parse("[generalise]\nschemes = [\"nearest_target\"]\n"), "");
  // One subject: leave_one_subject_out has no fold.
  const fs::path one = dir_ / "one.toml";
  std::ofstream(one) << "[study]\nname = \"o\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\n"
                        "subjects = [\"P01\"]\ntargets = [1, 4]\n[generalise]\nschemes = [\"leave_one_subject_out\"]\n";
  const study::StudyConfig s = study::read_study(one.string());
  const auto groups = study::resolve_training_groups(s);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_THROW(plan_generalisation(s, groups), InputError);
}

TEST_F(GeneraliseFixture, TransfersScoreTheSourceParametersOnTheHeldOutMotion) {
  const study::StudyConfig s = study(kAll);
  const auto groups = study::resolve_training_groups(s);
  SweepOptions opt;
  opt.threads = 2;
  const SweepResult r = run_sweep(s, groups, opt);
  EXPECT_EQ(r.progress.total, 12 + 24 + 36);
  EXPECT_EQ(r.progress.failed, 0);
  // Work (frame-evaluations): 12 fits of 80 evaluations, 24 fold fits of 40 per training motion,
  // 36 transfers of one synthesis, each times its motions' mean frame count (JT: factor 1).
  const GeneralisationPlan planned = plan_generalisation(s, groups);
  double work = 0;
  for (const SweepCell& c : planned.motion_fits) work += static_cast<double>(c.settings.budget) * mean_frames(*c.group);
  for (const SweepCell& c : planned.fold_fits) work += static_cast<double>(c.settings.budget) * mean_frames(*c.group);
  for (const TransferJob& t : planned.transfers) work += mean_frames(*t.test);
  EXPECT_EQ(r.progress.work_todo, work);
  EXPECT_EQ(r.progress.work_done, r.progress.work_todo);
  const archive::ArchiveReader reader(s.output);
  ASSERT_EQ(reader.run_ids().size(), 72u);
  std::map<std::string, const study::TrainingGroup*> group_of;
  for (const study::TrainingGroup& g : groups) group_of[g.id] = &g;
  int checked = 0;
  for (const std::string& id : reader.run_ids()) {
    const archive::RunRecord t = reader.run(id);
    if (t.cell.role != archive::RunRole::Transfer) continue;
    const archive::RunRecord source = reader.run(t.cell.transfer.source_run);
    EXPECT_EQ(t.best_parameters, source.best_parameters) << id;
    EXPECT_EQ(t.cell.model, source.cell.model);
    // Independently: the objective of the held-out motion alone, at the source's parameters.
    const study::TrainingGroup& g = *group_of.at(t.cell.training_set);
    search::FitProblem problem;
    problem.chain = g.chain;
    problem.model = t.cell.model;
    problem.ik = t.cell.ik;
    problem.ik_options = s.ik;
    problem.controller = s.controller;
    problem.references.push_back({g.motions[0].captured, g.motions[0].theta0, g.motions[0].task});
    const search::Objective objective(problem);
    search::Objective::Workspace ws(objective);
    EXPECT_NEAR(t.best_distance, objective.evaluate(ws, source.best_parameters, 0), 1e-12) << id;
    ASSERT_EQ(t.syntheses.size(), 1u);
    EXPECT_EQ(t.syntheses[0].motion_id, g.motions[0].id);
    ++checked;
  }
  EXPECT_EQ(checked, 36);

  // A motion's own per-motion parameters, transferred to itself, give back the fit's distance.
  const GeneralisationPlan plan = plan_generalisation(s, groups);
  const SweepCell& own = plan.motion_fits.front();
  const archive::RunRecord fit = reader.run(own.run_id);
  TransferJob self;
  self.run_id = "self";
  self.test = own.group;
  self.point = own.point;
  self.source_run = own.run_id;
  const archive::RunRecord back = run_transfer(s, self, fit.best_parameters);
  ASSERT_EQ(back.status, archive::RunStatus::Ok) << back.message;
  EXPECT_NEAR(back.best_distance, fit.best_distance, 1e-12);
  // Parameters of the wrong length make a failed record, not an exception.
  const archive::RunRecord bad = run_transfer(s, self, Eigen::VectorXd::Zero(2));
  EXPECT_EQ(bad.status, archive::RunStatus::Failed);
  EXPECT_NE(bad.message.find("parameters"), std::string::npos) << bad.message;

  // The report pairs each transfer with the motion's own fits (ceiling: the model; floor: SA).
  std::vector<archive::RunSummary> summaries;
  for (const auto& id : reader.run_ids()) summaries.push_back(reader.summary(id));
  const Report rep = build_report(summaries, "SC");
  EXPECT_EQ(rep.fold_fits, 24);
  ASSERT_EQ(rep.cells.size(), 2u);  // the per-motion fits only
  EXPECT_EQ(rep.cells[0].runs, 6);
  ASSERT_EQ(rep.transfers.size(), 6u);  // 3 schemes × 2 models
  std::map<std::string, double> per_motion_mean;
  for (const DistanceStats& c : rep.cells) per_motion_mean[c.model] = c.mean;
  for (const TransferStats& t : rep.transfers) {
    EXPECT_EQ(t.paired, 6) << t.scheme << " " << t.model;
    EXPECT_NEAR(t.ceiling, per_motion_mean.at(t.model), 1e-12);
    EXPECT_NEAR(t.floor, per_motion_mean.at("SA"), 1e-12);
    EXPECT_NEAR(t.vs_floor_percent, 100.0 * (1 - t.transfer / t.floor), 1e-9);
    if (t.model == "SA") {
      EXPECT_TRUE(std::isnan(t.gain_kept_percent));
    }
    EXPECT_EQ(t.vs_floor_test.pairs, 6);  // paired statistics over the held-out motions
    EXPECT_FALSE(t.vs_floor_test.too_few);
    EXPECT_NEAR(t.vs_floor_change.estimate, -t.vs_floor_percent / 100.0, 1e-12);
  }
  // Each model's transfers against the previous model's, per scheme: 3 schemes, SA -> SC.
  ASSERT_EQ(rep.transfer_sequence.size(), 3u);
  for (const Reduction& step : rep.transfer_sequence) {
    EXPECT_EQ(step.paired, 6) << step.label;
    EXPECT_EQ(step.from, "SA");
    EXPECT_EQ(step.to, "SC");
  }
  // Speed fidelity: the fitted reaches, then each scheme's held-out reaches, each with its Pareto front.
  const std::vector<SpeedFidelity> speed = speed_fidelity(reader);
  std::map<std::string, int> rows;
  for (const SpeedFidelity& f : speed) {
    ++rows[f.reaches];
    EXPECT_EQ(f.motions, 6) << f.reaches << " " << f.model;
    EXPECT_EQ(f.sets, 6) << f.reaches << " " << f.model;
    EXPECT_TRUE(std::isfinite(f.median_peak_time_abs_error.estimate));
  }
  EXPECT_EQ(speed.front().reaches, "fitted");
  EXPECT_EQ(rows.size(), 4u);  // fitted + 3 schemes
  for (const auto& [reaches, n] : rows) EXPECT_EQ(n, 2) << reaches;
  for (const auto& [reaches, n] : rows) {
    int front = 0;
    for (const SpeedFidelity& f : speed) front += f.reaches == reaches && f.pareto;
    EXPECT_GE(front, 1) << reaches;
  }
}

TEST_F(GeneraliseFixture, SpeedWeightedFitsHaveTransfersOfTheirOwn) {
  // [sweep] speed_weights in a generalisation study: each weight's fold fits give their own
  // transfers, scored by the distance (J = d + w·e kept beside it), and reported as their own rows.
  const study::StudyConfig s = study("[\"leave_one_target_out\"]", "out.h5", "[\"SA\", \"SC\"]\nspeed_weights = [0, 0.1]");
  const auto groups = study::resolve_training_groups(s);
  SweepOptions opt;
  opt.threads = 2;
  const SweepResult r = run_sweep(s, groups, opt);
  EXPECT_EQ(r.progress.failed, 0);
  const archive::ArchiveReader reader(s.output);
  int transfers = 0, weighted = 0, moved = 0;
  for (const std::string& id : reader.run_ids()) {
    const archive::RunRecord t = reader.run(id);
    if (t.cell.role != archive::RunRole::Transfer) continue;
    ++transfers;
    const archive::RunRecord source = reader.run(t.cell.transfer.source_run);
    EXPECT_EQ(source.cell.role, archive::RunRole::Fold) << id;
    EXPECT_EQ(t.speed_weight, source.speed_weight) << id;  // the weight's own fold fit
    EXPECT_EQ(t.best_parameters, source.best_parameters) << id;
    EXPECT_NEAR(t.best_distance, t.syntheses.at(0).distance, 1e-15) << id;  // d, not J
    if (t.speed_weight == 0) continue;
    ++weighted;
    EXPECT_EQ(t.speed_weight, 0.1);
    EXPECT_NE(id.find(".w0.1"), std::string::npos) << id;
    ASSERT_TRUE(std::isfinite(t.speed_error)) << id;
    EXPECT_NEAR(t.objective, t.best_distance + 0.1 * t.speed_error, 1e-15) << id;
    // The distance-only fit of the same cell transferred other parameters.
    std::string plain = id;
    plain.erase(plain.find(".w0.1"), 5);
    moved += reader.run(plain).best_parameters != t.best_parameters;
  }
  EXPECT_EQ(transfers, 2 * 2 * 6);  // SA, SC × w = 0, 0.1 × 6 held-out motions
  EXPECT_EQ(weighted, 12);
  EXPECT_GT(moved, 0);
  std::vector<archive::RunSummary> summaries;
  for (const auto& id : reader.run_ids()) summaries.push_back(reader.summary(id));
  const Report rep = build_report(summaries, "SC");
  std::set<std::string> rows;
  for (const TransferStats& t : rep.transfers) {
    rows.insert(t.model);
    EXPECT_EQ(t.paired, 6) << t.model;
  }
  EXPECT_EQ(rows, (std::set<std::string>{"SA", "SA+w0.1", "SC", "SC+w0.1"}));
  ASSERT_EQ(rep.transfer_sequence.size(), 1u);  // SA -> SC; weighted rows are compared in the speed table
  EXPECT_EQ(rep.transfer_sequence[0].to, "SC");
  std::set<std::string> held_out;
  for (const SpeedFidelity& f : speed_fidelity(reader))
    if (f.reaches != "fitted") held_out.insert(f.model);
  EXPECT_EQ(held_out, rows);
}

TEST_F(GeneraliseFixture, AResumedStudyReadsCommittedFitsBackForItsTransfers) {
  const study::StudyConfig a = study(kAll, "a.h5");
  const auto groups = study::resolve_training_groups(a);
  run_sweep(a, groups, {});
  // A crash after the fits and before any transfer: b.h5.runs holds only a's phase-0 runs.
  const study::StudyConfig b = study(kAll, "b.h5");
  const archive::ArchiveReader ra(a.output);
  archive::CommitOptions quick;
  quick.sync = false;
  int fits = 0;
  for (const std::string& id : ra.run_ids()) {
    const archive::RunRecord r = ra.run(id);
    if (r.cell.role == archive::RunRole::Transfer) continue;
    archive::commit_run(archive::runs_folder(b.output), r, quick);
    ++fits;
  }
  ASSERT_EQ(fits, 36);
  SweepOptions resume;
  resume.resume = true;
  const SweepResult r = run_sweep(b, groups, resume);
  EXPECT_EQ(r.progress.skipped, 36);
  EXPECT_EQ(r.progress.done, 36);
  EXPECT_EQ(r.progress.failed, 0);
  const archive::ArchiveReader rb(b.output);
  ASSERT_EQ(rb.run_ids(), ra.run_ids());
  for (const std::string& id : ra.run_ids()) {
    const archive::RunSummary x = ra.summary(id), y = rb.summary(id);
    EXPECT_EQ(x.best_distance, y.best_distance) << id;
  }
}

TEST(GeneraliseHugMp, EverySchemeRunsOnRealReachesOfTwoSubjects) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S02_trajs.csv");
  const fs::path dir = fs::path(::testing::TempDir()) / ("generalise_hugmp_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "g.toml") << "[study]\nname = \"g\"\noutput = \"g.h5\"\n[data]\nroot = \""
                                << synergy::testing::mocap_dir().string()
                                << "\"\n[[sources]]\nformat = \"hugmp\"\npath = \"hug_mp\"\nsubjects = [\"S01\", \"S02\"]\n"
                                   "tasks = [4]\nrepetitions = [1]\nkinds = [\"reach\"]\n[fit]\nbudget = 48\npopulation = 6\n"
                                   "[generalise]\nschemes = [\"leave_one_target_out\", \"leave_one_subject_out\", "
                                   "\"nearest_target\", \"interpolated_target\"]\n[sweep]\nmodels = [\"SA\", \"SC\"]\n";
  const study::StudyConfig s = study::read_study((dir / "g.toml").string());
  const auto groups = study::resolve_training_groups(s);
  ASSERT_EQ(groups.size(), 8u);  // 2 subjects × targets 1, 3, 9, 11
  const GeneralisationPlan plan = plan_generalisation(s, groups);
  EXPECT_EQ(plan.folds.size(), 16u);  // LOTO 2 × 4, LOSO 4 × 2
  // HuG-MP motions keep their frame in a fold's chain, so fold fits refer to the same motions.
  std::set<std::string> ids;
  for (const auto& g : groups) ids.insert(g.motions[0].id);
  for (const auto& f : plan.fold_groups)
    for (const auto& m : f.motions) EXPECT_TRUE(ids.count(m.id)) << m.id;
  const SweepResult r = run_generalisation(s, groups, plan, {});
  EXPECT_EQ(r.progress.failed, 0);
  EXPECT_EQ(r.merge.motions, 8);
  const archive::ArchiveReader reader(s.output);
  std::vector<archive::RunSummary> summaries;
  for (const auto& id : reader.run_ids()) summaries.push_back(reader.summary(id));
  const Report rep = build_report(summaries, "SC");
  ASSERT_EQ(rep.transfers.size(), 8u);  // 4 schemes × 2 models
  for (const TransferStats& t : rep.transfers) {
    EXPECT_EQ(t.paired, 8) << t.scheme;
    EXPECT_GT(t.transfer, 0.0);
    EXPECT_LT(t.transfer, 0.5) << t.scheme;  // metres: a sane distance, not a blow-up
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace synergy::study
