// study/fit.hpp (one fit as a one-cell study, from files or loaded motions; its group named by its
// motions; old-scheme archives not extended), the cooperative stop of a sweep (SweepOptions::stop),
// and runs of a callback model archived with their tables.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include <synergy/core/tabulated_model.hpp>
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/study/fit.hpp>
#include <synergy/study/replay.hpp>
#include <synergy/study/report.hpp>
#include <synergy/study/sweep.hpp>
#include "tests/study/synthetic_folder.hpp"
#include "tests/test_support.hpp"

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) { return testing::synthetic_folder(name); }

TEST(Fit, LoadedMotionsFitLikeTheirFile) {
  const fs::path dir = fresh_dir("fit_loaded");
  FitRequest file;
  file.motions = {(dir / "reaching.csv").string()};
  file.select.targets = {"4"};
  file.budget = 200;
  const FitOutcome a = run_fit(file);
  StudyConfig c;
  MotionSource s;
  s.format = "synthetic";
  s.path = (dir / "reaching.csv").string();
  s.select.targets = {"4"};
  std::vector<Motion> motions;
  for (SegmentedMotion& m : load_source(c, s)) motions.push_back(std::move(m.motion));
  ASSERT_EQ(motions.size(), 1u);
  FitRequest memory;
  memory.loaded = std::make_shared<const std::vector<Motion>>(motions);
  memory.budget = 200;
  const FitOutcome b = run_fit(memory);
  EXPECT_EQ(a.record.run_id, b.record.run_id);
  EXPECT_EQ(a.record.best_distance, b.record.best_distance);
  EXPECT_TRUE(a.record.best_parameters == b.record.best_parameters);
  FitRequest none;
  EXPECT_THROW(run_fit(none), InputError);
  fs::remove_all(dir);
}

TEST(Fit, TheGroupIdNamesTheMotions) {
  const std::string point = "SC.JT.anneal_adaptive.s1";
  EXPECT_EQ(fit_group_id({"P01_trial4_target4"}, point), "P01_trial4_target4");
  // Several: the count and a digest of the sorted ids (pinned: FNV-1a 64 of "a\nb"), in any order.
  EXPECT_EQ(fit_group_id({"b", "a"}, point), "fit-2motions-e03cf0510cba");
  EXPECT_EQ(fit_group_id({"a", "b"}, point), fit_group_id({"b", "a"}, point));
  EXPECT_NE(fit_group_id({"a", "c"}, point), fit_group_id({"a", "b"}, point));
  // Never the old scheme's "fit", which marks an old archive.
  EXPECT_EQ(fit_group_id({"fit"}, point), "fit-1motion-fb4d79511c5d");
}

TEST(Fit, ARunIdOver200BytesIsShortenedAndStaysDistinct) {
  const std::string point = "SC.JT.anneal_adaptive.s1";
  const std::string a = std::string(190, 'm') + "_a", b = std::string(190, 'm') + "_b";
  ASSERT_TRUE(archive::validate_id(a).empty());  // a legal motion id, but a.POINT would be 217 bytes
  const std::string ga = fit_group_id({a}, point), gb = fit_group_id({b}, point);
  EXPECT_EQ(ga.size() + 1 + point.size(), kMaxFitRunId);
  EXPECT_EQ(ga.substr(0, 40), a.substr(0, 40));
  EXPECT_EQ(ga[ga.size() - 13], '-');
  EXPECT_NE(ga, gb);
  // Room is left for a repeated fit's suffix.
  EXPECT_EQ(archive::validate_id(ga + "." + point + ".99999"), "");
  EXPECT_EQ(fit_group_id({std::string(150, 'm')}, point), std::string(150, 'm'));  // short enough: kept
}

TEST(Fit, AnOldSchemeArchiveReadsButIsNotExtended) {
  const fs::path dir = fresh_dir("fit_old_scheme");
  FitRequest req;
  req.motions = {(dir / "reaching.csv").string()};
  req.select.targets = {"4"};
  req.budget = 100;
  req.archive = (dir / "new.h5").string();
  SweepOptions so;
  so.threads = 1;
  const FitOutcome fit = run_fit(req, so);
  EXPECT_EQ(fit.record.cell.training_set, fit.group.motions.at(0).id);
  EXPECT_EQ(fit.record.run_id, fit.group.motions.at(0).id + ".SC.JT.anneal_adaptive.s1");
  // The same fit as an archive of the old scheme wrote it: training set "fit", run id fit.MODEL.….
  const std::string old = (dir / "old.h5").string();
  {
    const archive::ArchiveReader source(fit.archive);
    archive::RunRecord r = source.run(fit.record.run_id);
    archive::ArchiveWriter writer(old, archive::current_provenance());
    writer.add_motion(source.motion(r.syntheses.at(0).motion_id));
    r.run_id = "fit.SC.JT.anneal.s1";
    r.cell.training_set = "fit";
    r.cell.searcher = "anneal";
    writer.submit(r);
    writer.finish();
  }
  std::vector<archive::RunSummary> runs;
  const archive::ArchiveReader before(old);
  for (const std::string& id : before.run_ids()) runs.push_back(before.summary(id));
  const Report rep = build_report(runs);
  ASSERT_EQ(rep.cells.size(), 1u);
  EXPECT_EQ(rep.cells[0].runs, 1);
  req.archive = old;
  try {
    run_fit(req, so);
    ADD_FAILURE() << "an old-scheme archive was extended";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(old + ": run 'fit.SC.JT.anneal.s1' is a fit of the old naming scheme"), std::string::npos) << m;
    EXPECT_NE(m.find("write this fit to a new archive"), std::string::npos) << m;
  }
  EXPECT_EQ(archive::ArchiveReader(old).run_ids(), std::vector<std::string>{"fit.SC.JT.anneal.s1"});
  // A motion called "fit" is not mistaken for the old scheme: its archive takes a second fit.
  StudyConfig c;
  MotionSource s;
  s.format = "synthetic";
  s.path = (dir / "reaching.csv").string();
  s.select.targets = {"4"};
  std::vector<Motion> motions;
  for (SegmentedMotion& m : load_source(c, s)) motions.push_back(std::move(m.motion));
  ASSERT_EQ(motions.size(), 1u);
  motions[0].name = "fit";
  FitRequest named;
  named.loaded = std::make_shared<const std::vector<Motion>>(motions);
  named.budget = 100;
  named.archive = (dir / "named.h5").string();
  const FitOutcome first = run_fit(named, so), second = run_fit(named, so);
  EXPECT_EQ(first.record.cell.training_set, "fit-1motion-fb4d79511c5d");
  EXPECT_EQ(second.record.run_id, first.record.run_id + ".2");
  fs::remove_all(dir);
}

TEST(Sweep, AStopEndsTheSweepAndResumeFinishesItIdentically) {
  const fs::path dir = fresh_dir("sweep_stop");
  std::ofstream(dir / "s.toml") << "[study]\nname = \"s\"\noutput = \"s.h5\"\n[[sources]]\n"
                                   "format = \"synthetic\"\npath = \"reaching.csv\"\n"
                                   "[fit]\nbudget = 300\npopulation = 8\n[sweep]\nmodels = [\"SA\", \"SC\"]\n";
  StudyConfig study = read_study((dir / "s.toml").string());
  const auto groups = resolve_training_groups(study);
  // Reference: the same study uninterrupted, into another archive.
  StudyConfig whole = study;
  whole.output = (dir / "whole.h5").string();
  SweepOptions plain;
  plain.threads = 2;
  const SweepResult ref = run_sweep(whole, groups, plain);
  ASSERT_GT(ref.progress.done, 4);

  search::StopFlag stop{false};
  SweepOptions o;
  o.threads = 2;
  o.stop = &stop;
  o.on_record = [&stop](const archive::RunRecord&) { stop.store(true); };  // stop after the first run
  EXPECT_THROW(run_sweep(study, groups, o), search::Stopped);
  const std::size_t committed = archive::ArchiveReader(study.output).run_ids().size();
  EXPECT_GE(committed, 1u);
  EXPECT_LT(committed, static_cast<std::size_t>(ref.progress.done)) << "the stop did not stop the sweep";
  for (const std::string& id : archive::ArchiveReader(study.output).run_ids())
    EXPECT_EQ(archive::ArchiveReader(study.output).summary(id).status, archive::RunStatus::Ok) << "a stop is not a failure";

  SweepOptions resume;
  resume.threads = 1;
  resume.resume = true;
  const SweepResult rest = run_sweep(study, groups, resume);
  EXPECT_EQ(rest.progress.skipped, static_cast<int>(committed));
  const archive::ArchiveReader a(study.output), b(whole.output);
  ASSERT_EQ(a.run_ids(), b.run_ids());
  for (const std::string& id : a.run_ids()) {
    EXPECT_EQ(a.summary(id).best_distance, b.summary(id).best_distance) << id;
    EXPECT_TRUE(a.summary(id).best_parameters == b.summary(id).best_parameters) << id;
  }
  fs::remove_all(dir);
}

TEST(Sweep, ACallbackModelsRunsStoreTheirTablesAndReplayWithoutTheModel) {
  const fs::path dir = fresh_dir("sweep_tables");
  ModelCallbacks cb;
  cb.parameters = [](int n) {
    ParameterSpec s;
    s.names = {"g", "T"};
    s.lower = Eigen::Vector2d(-5, 0.05);
    s.upper = Eigen::Vector2d(5, 2.0);
    s.neutral = Eigen::Vector2d(1, 0.05);
    (void)n;
    return s;
  };
  cb.gains = [](const Params& p, int) -> Eigen::MatrixXd { return Eigen::MatrixXd::Constant(1, 1, p[0]); };
  cb.phi = [](const Params& p, const Eigen::VectorXd& t, int) -> Eigen::MatrixXd {
    return (1.0 - (-t.array() / p[1]).exp()).matrix().transpose();  // a first-order onset
  };
  register_synergy_model("CallbackOnset", [cb] { return std::make_unique<CallbackModel>("CallbackOnset", cb); });
  std::ofstream(dir / "t.toml") << "[study]\nname = \"t\"\noutput = \"t.h5\"\n[[sources]]\n"
                                   "format = \"synthetic\"\npath = \"reaching.csv\"\ntargets = [1, 12]\n"
                                   "[fit]\nbudget = 200\npopulation = 8\n[sweep]\nmodels = [\"CallbackOnset\"]\n";
  const StudyConfig study = read_study((dir / "t.toml").string());
  run_sweep(study, resolve_training_groups(study), {});
  ASSERT_TRUE(unregister_synergy_model("CallbackOnset"));
  const archive::ArchiveReader reader(study.output);
  ASSERT_EQ(reader.run_ids().size(), 2u);
  for (const std::string& id : reader.run_ids()) {
    const archive::RunRecord run = reader.run(id);
    ASSERT_EQ(run.status, archive::RunStatus::Ok) << run.message;
    ASSERT_TRUE(run.syntheses.at(0).model_tables.has_value());
    EXPECT_EQ(run.syntheses[0].model_tables->phi.cols(), run.syntheses[0].frames);
    const ReplayResult r = replay_run(run);  // the model is gone: the stored tables replay it
    EXPECT_TRUE(r.bit_identical) << id << ": " << r.max_position_diff;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace synergy::study
