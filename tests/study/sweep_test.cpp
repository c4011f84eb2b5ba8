#include <synergy/study/sweep.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <synergy/core/controller.hpp>
#include <synergy/core/speed_profile.hpp>
#include <synergy/study/replay.hpp>
#include <synergy/study/report.hpp>
#include <synergy/prep/synthetic_reaching.hpp>

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

class SweepFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("sweep_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    prep::SyntheticReachingOptions o;
    o.subjects = 1;
    std::ofstream out(dir_ / "reaching.csv");
    write_synthetic_reaching_csv(out, prep::generate_synthetic_reaching(o), o);
  }
  void TearDown() override { fs::remove_all(dir_); }

  study::StudyConfig study(const std::string& extra, const std::string& output = "out.h5") {
    const std::string text = "[study]\nname = \"t\"\nseed = 5\noutput = \"" + output +
                             "\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\ntargets = [1, 6]\n"
                             "[fit]\nbudget = 96\npopulation = 8\n" + extra;
    const fs::path p = dir_ / "study.toml";
    std::ofstream(p) << text;
    return study::read_study(p.string());
  }
  fs::path dir_;
};

TEST_F(SweepFixture, PlansOneCellPerGroupModelOptimiserSearcherAndSeed) {
  const study::StudyConfig s = study("[sweep]\nmodels = [\"SA\", \"SB\", \"SC\"]\nik = [\"JT\", \"SVD\"]\nseeds = [1, 2]\n");
  const auto groups = study::resolve_training_groups(s);
  ASSERT_EQ(groups.size(), 2u);
  const auto cells = plan_sweep(s, groups);
  ASSERT_EQ(cells.size(), 2u * 3 * 2 * 2);
  std::set<std::string> ids;
  std::set<std::uint64_t> keys;
  for (const SweepCell& c : cells) {
    ids.insert(c.run_id);
    keys.insert(c.settings.cell);
    EXPECT_EQ(archive::validate_id(c.run_id), "") << c.run_id;
    EXPECT_EQ(c.settings.budget, 96);
  }
  EXPECT_EQ(ids.size(), cells.size());
  EXPECT_EQ(keys.size(), cells.size());  // every run has its own random streams
}

TEST_F(SweepFixture, SearcherOptionsReachTheSearcher) {
  // Options are checked when the study is read (tests/study/config_test.cpp); the sweep hands them
  // to the searcher's factory. A stability window of one generation with a tolerance of 100% stops
  // every fit after generation 1: 2 generations of 8 members instead of the budget's 96.
  const study::StudyConfig s =
      study("[sweep]\nmodels = [\"SA\"]\nsearchers = [\"anneal\"]\n[searcher.anneal]\nstable_window = 1\nstable_tolerance = 1.0\n");
  ASSERT_EQ(s.searcher_options.at("anneal").at("stable_window"), OptionValue(std::int64_t{1}));
  SweepOptions opt;
  opt.threads = 1;
  run_sweep(s, study::resolve_training_groups(s), opt);
  const archive::ArchiveReader reader(s.output);
  ASSERT_FALSE(reader.run_ids().empty());
  for (const std::string& id : reader.run_ids()) {
    const archive::RunSummary r = reader.summary(id);
    EXPECT_EQ(r.stop_reason, "stable") << id;
    EXPECT_EQ(r.evaluations, 16) << id;
  }
}

TEST_F(SweepFixture, ASweepStoresEveryRunAndIsDeterministic) {
  const study::StudyConfig a = study("[sweep]\nmodels = [\"SA\", \"SC\"]\n", "a.h5");
  const auto groups = study::resolve_training_groups(a);
  SweepOptions opt;
  opt.threads = 2;
  const SweepResult r = run_sweep(a, groups, opt);
  EXPECT_EQ(r.progress.total, 4);
  EXPECT_EQ(r.progress.done, 4);
  EXPECT_EQ(r.progress.failed, 0);
  // Progress goes by the cost model: evaluations budgeted × the motion's frames (JT: factor 1).
  double work = 0;
  for (const SweepCell& c : plan_sweep(a, groups)) {
    EXPECT_EQ(c.settings.budget, 96);
    double frames = 0;
    for (const TrainingMotion& m : c.group->motions) frames += m.captured.frames();
    work += 96.0 * frames / static_cast<double>(c.group->motions.size());
  }
  EXPECT_EQ(r.progress.work_todo, work);
  EXPECT_EQ(r.progress.work_done, r.progress.work_todo);
  EXPECT_EQ(r.merge.runs, 4);
  EXPECT_EQ(r.merge.motions, 2);
  const archive::ArchiveReader ra(a.output);
  ASSERT_EQ(ra.run_ids().size(), 4u);
  // The same study with one thread into another archive: bit-identical results.
  const study::StudyConfig b = study("[sweep]\nmodels = [\"SA\", \"SC\"]\n", "b.h5");
  opt.threads = 1;
  run_sweep(b, study::resolve_training_groups(b), opt);
  const archive::ArchiveReader rb(b.output);
  for (const std::string& id : ra.run_ids()) {
    const archive::RunRecord x = ra.run(id), y = rb.run(id);
    EXPECT_EQ(x.best_distance, y.best_distance) << id;
    EXPECT_EQ(x.best_parameters, y.best_parameters) << id;
    ASSERT_EQ(x.syntheses.size(), 1u);
    EXPECT_EQ(x.syntheses[0].motion.positions, y.syntheses[0].motion.positions) << id;
    EXPECT_EQ(x.history.size(), y.history.size());
  }
  // The synthesised motion is stored beside the captured one and its distance is consistent.
  const archive::RunRecord run = ra.run(ra.run_ids().front());
  const archive::ReferenceMotion captured = ra.motion(run.syntheses[0].motion_id);
  EXPECT_EQ(captured.motion.frames(), run.syntheses[0].motion.frames());
  EXPECT_NEAR(run.syntheses[0].distance, run.best_distance, 1e-12);
  // The report sees both models, and SC (which contains SA's gains) does not lose to SA here.
  std::vector<archive::RunSummary> summaries;
  for (const auto& id : ra.run_ids()) summaries.push_back(ra.summary(id));
  const Report rep = build_report(summaries, "SC");
  ASSERT_EQ(rep.cells.size(), 2u);
  EXPECT_EQ(rep.cells[0].model, "SA");
  ASSERT_EQ(rep.raw_vs_model.size(), 1u);
  EXPECT_EQ(rep.raw_vs_model[0].paired, 2);
}

TEST_F(SweepFixture, RunsOfMotionsCapturedAt120HzReplayExactly) {
  // HDM05 captures at 120 Hz. Each synthesis is scored at its captured rate, and the archive
  // records that rate with the synthesis, so replay reproduces it bit for bit (format 1 recorded
  // the study's 100 Hz and every such run replayed 0.26 m off).
  prep::SyntheticReachingOptions o;
  o.subjects = 1;
  o.rate_hz = 120.0;
  std::ofstream(dir_ / "reaching120.csv") << [&] {
    std::ostringstream out;
    write_synthetic_reaching_csv(out, prep::generate_synthetic_reaching(o), o);
    return out.str();
  }();
  const std::string text = "[study]\nname = \"t120\"\nseed = 5\noutput = \"r120.h5\"\n[[sources]]\nformat = \"synthetic\"\n"
                           "path = \"reaching120.csv\"\ntargets = [1]\n[fit]\nbudget = 48\npopulation = 8\n"
                           "[sweep]\nmodels = [\"SA\", \"SD\"]\nik = [\"JT\", \"SVD\"]\n";
  std::ofstream(dir_ / "study120.toml") << text;
  const StudyConfig s = read_study((dir_ / "study120.toml").string());
  const auto groups = resolve_training_groups(s);
  ASSERT_EQ(groups.at(0).motions.at(0).captured.rate_hz, 120.0);
  run_sweep(s, groups, SweepOptions{});
  const archive::ArchiveReader reader(s.output);
  ASSERT_EQ(reader.run_ids().size(), 4u);
  for (const std::string& id : reader.run_ids()) {
    const archive::RunRecord run = reader.run(id);
    ASSERT_EQ(run.syntheses.size(), 1u);
    EXPECT_EQ(run.syntheses[0].rate_hz, 120.0) << id;
    const archive::ReferenceMotion captured = reader.motion(run.syntheses[0].motion_id);
    const ReplayResult r = replay_run(run, [&](const std::string&) { return &captured.motion; });
    EXPECT_TRUE(r.bit_identical) << id << ": " << r.max_position_diff << " m";
    EXPECT_EQ(r.syntheses[0].distance, run.syntheses[0].distance) << id;
    EXPECT_NEAR(run.syntheses[0].distance, run.best_distance, 1e-12) << id;  // scored as it was fitted
  }
}

TEST_F(SweepFixture, AFailingRunIsStoredAsFailedAndTheSweepGoesOn) {
  class Broken final : public search::Searcher {
   public:
    std::string name() const override { return "broken"; }
    search::FitSummary fit(search::Engine&, search::Evaluator&, const search::SearchSettings&) override {
      throw std::runtime_error("numerical failure injected by the test");
    }
  };
  search::register_searcher("broken", [] { return std::make_unique<Broken>(); });
  const study::StudyConfig s = study("[sweep]\nmodels = [\"SA\"]\nsearchers = [\"anneal\", \"broken\"]\n");
  const SweepResult r = run_sweep(s, study::resolve_training_groups(s), {});
  EXPECT_EQ(r.progress.done, 4);
  EXPECT_EQ(r.progress.failed, 2);
  const archive::ArchiveReader reader(s.output);
  int failed = 0;
  for (const auto& id : reader.run_ids()) {
    const archive::RunSummary sum = reader.summary(id);
    if (sum.status == archive::RunStatus::Failed) {
      ++failed;
      EXPECT_NE(sum.message.find("numerical failure injected"), std::string::npos);
      EXPECT_EQ(sum.cell.searcher, "broken");
    }
  }
  EXPECT_EQ(failed, 2);
}

TEST_F(SweepFixture, ARunSaysHowItsSearchWasEvaluated) {
  // The default batches (SC with JT and SVD); [fit] evaluation = "scalar" does not.
  const study::StudyConfig batched = study("[sweep]\nmodels = [\"SC\"]\nik = [\"JT\", \"SVD\"]\n", "batched.h5");
  ASSERT_EQ(batched.evaluation, search::Evaluation::Batched);  // the default
  SweepOptions opt;
  opt.threads = 2;
  run_sweep(batched, study::resolve_training_groups(batched), opt);
  const study::StudyConfig scalar =
      study("evaluation = \"scalar\"\n[sweep]\nmodels = [\"SC\"]\nik = [\"JT\", \"SVD\"]\n", "scalar.h5");
  run_sweep(scalar, study::resolve_training_groups(scalar), opt);
  const archive::ArchiveReader rb(batched.output), rs(scalar.output);
  ASSERT_EQ(rb.run_ids().size(), 4u);
  for (const std::string& id : rb.run_ids()) {
    const archive::RunRecord b = rb.run(id), s = rs.run(id);
    EXPECT_EQ(b.evaluation, "batched") << id;
    EXPECT_EQ(rb.summary(id).evaluation, "batched") << id;
    EXPECT_EQ(b.simd_isa, simd_isa_name(default_simd_isa())) << id;
    EXPECT_EQ(b.batch_lanes, simd_lanes(default_simd_isa())) << id;
    // The run's distance is its scalar re-synthesis (what replay recomputes); the search's own
    // value differs from it by rounding only.
    ASSERT_EQ(b.syntheses.size(), 1u);
    EXPECT_EQ(b.best_distance, b.syntheses[0].distance) << id;
    EXPECT_NEAR(b.search_distance, b.best_distance, 1e-9) << id;
    EXPECT_EQ(s.evaluation, "scalar") << id;
    EXPECT_TRUE(s.simd_isa.empty()) << id;
    EXPECT_EQ(s.batch_lanes, 0) << id;
    EXPECT_TRUE(std::isnan(s.search_distance)) << id;
    EXPECT_NEAR(s.best_distance, s.syntheses[0].distance, 1e-12) << id;
  }
}

TEST_F(SweepFixture, ResumeRedoesOnlyMissingRunsAndRefusesToOverwrite) {
  const study::StudyConfig s = study("[sweep]\nmodels = [\"SA\", \"SB\"]\n");
  const auto groups = study::resolve_training_groups(s);
  run_sweep(s, groups, {});
  // A second sweep into the same archive without --resume is refused.
  EXPECT_THROW(run_sweep(s, groups, {}), io::IoError);
  SweepOptions resume;
  resume.resume = true;
  const SweepResult r = run_sweep(s, groups, resume);
  EXPECT_EQ(r.progress.skipped, 4);
  EXPECT_EQ(r.progress.done, 0);
}

TEST_F(SweepFixture, ResumeRefusesChangedSettingsAndRecordsAddedCells) {
  const study::StudyConfig s = study("[sweep]\nmodels = [\"SA\"]\n");
  const auto groups = study::resolve_training_groups(s);
  run_sweep(s, groups, {});
  SweepOptions resume;
  resume.resume = true;
  const auto refused = [&](study::StudyConfig changed, const std::string& why) {
    try {
      run_sweep(changed, study::resolve_training_groups(changed), resume);
      ADD_FAILURE() << "resumed with a change: " << why;
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find("--resume would mix runs made under different settings: " + why),
                std::string::npos)
          << e.what();
    }
  };
  study::StudyConfig budget = s;
  budget.budget = 48;  // sweep --budget 48
  refused(budget, "fit.budget: 96 in the archive, 48 now");
  study::StudyConfig population = s;
  population.population = 4;
  refused(population, "fit.population: 8 in the archive, 4 now");
  study::StudyConfig seed = s;
  seed.seed = 6;
  refused(seed, "study.seed: 5 in the archive, 6 now");
  study::StudyConfig limit = s;
  limit.sources[0].select.limit = 1;  // sweep --limit 1
  refused(limit, "sources[1].limit: 0 in the archive, 1 now");
  study::StudyConfig option = s;
  option.searcher_options["anneal_adaptive"]["initial_step"] = 0.2;
  refused(option, "searcher.anneal_adaptive.initial_step: 0.05 in the archive, 0.2 now");
  study::StudyConfig ik = s;
  ik.ik.jt_gain = 10;
  refused(ik, "ik.jt_gain: 18 in the archive, 10 now");
  study::StudyConfig evaluation = s;
  evaluation.evaluation = search::Evaluation::Scalar;  // sweep --evaluation scalar
  refused(evaluation, "fit.evaluation: \"batched\" in the archive, \"scalar\" now");
  // Nothing was run or recorded by the refused attempts.
  EXPECT_EQ(archive::ArchiveReader(s.output).run_ids().size(), 2u);
  // Not changes: a default written out, and the options of a searcher no run uses.
  study::StudyConfig same = s;
  same.searcher_options["anneal_adaptive"]["initial_step"] = 0.05;
  same.searcher_options["anneal"]["initial_step"] = 0.2;
  EXPECT_EQ(run_sweep(same, groups, resume).progress.skipped, 2);
  // More cells (a model, a seed; a thread count) are allowed and recorded.
  study::StudyConfig more = s;
  more.models = {"SA", "SC"};
  more.seeds = {1, 2};
  more.overrides.push_back("command-line overrides: --seeds 1,2 --threads 1");
  resume.threads = 1;
  const SweepResult r = run_sweep(more, groups, resume);
  EXPECT_EQ(r.progress.skipped, 2);
  EXPECT_EQ(r.progress.done, 6);
  const archive::ArchiveReader reader(s.output);
  EXPECT_EQ(reader.run_ids().size(), 8u);
  const std::string config = reader.provenance().resolved_config;
  EXPECT_NE(config.find("# resumed "), std::string::npos) << config;
  EXPECT_NE(config.find("command-line overrides: --seeds 1,2 --threads 1; cells added: model SC, seed 2"),
            std::string::npos)
      << config;
  EXPECT_NE(config.find("models = ['SA', 'SC']"), std::string::npos) << config;
}

TEST(Report, RunsFromSeveralCpuModelsAreWarnedAbout) {
  std::vector<archive::RunSummary> runs(4);
  runs[0].host = "a", runs[0].cpu = "CPU X";
  runs[1].host = "b", runs[1].cpu = "CPU X";
  runs[2].host = "c";  // format 1: no CPU recorded, not counted
  runs[3].host = "d", runs[3].cpu = "CPU X";
  EXPECT_EQ(mixed_nodes_warning(runs), "");
  runs[3].cpu = "CPU Y";
  EXPECT_EQ(mixed_nodes_warning(runs),
            "report: the runs were computed on 2 CPU models: CPU X (a, b); CPU Y (d); a rerun is bit-identical only "
            "on the same CPU model, binary and C library");
}

TEST(Report, ReductionsArePairedOverTrainingSets) {
  std::vector<archive::RunSummary> runs;
  const auto add = [&](const std::string& model, const std::string& set, double d) {
    archive::RunSummary r;
    r.run_id = set + "." + model;
    r.cell.model = model;
    r.cell.ik = "JT";
    r.cell.searcher = "anneal";
    r.cell.training_set = set;
    r.best_distance = d;
    runs.push_back(r);
  };
  add("SA", "m1", 0.10);
  add("SA", "m2", 0.30);
  add("SA", "m3", 9.00);  // SC has no m3: left out of the reduction
  add("SC", "m1", 0.05);
  add("SC", "m2", 0.15);
  add("SB", "m1", 0.08);
  add("SB", "m2", 0.20);
  const Report rep = build_report(runs, "SC");
  ASSERT_EQ(rep.raw_vs_model.size(), 1u);
  EXPECT_EQ(rep.raw_vs_model[0].paired, 2);
  EXPECT_NEAR(rep.raw_vs_model[0].percent, 50.0, 1e-12);  // 1 − 0.10/0.20
  ASSERT_EQ(rep.model_sequence.size(), 2u);               // SA → SB, SB → SC
  EXPECT_EQ(rep.model_sequence[0].to, "SB");
  EXPECT_NEAR(rep.model_sequence[0].percent, 100.0 * (1 - 0.14 / 0.20), 1e-12);
  EXPECT_NEAR(rep.model_sequence[1].percent, 100.0 * (1 - 0.10 / 0.14), 1e-12);
  EXPECT_EQ(rep.cells[0].model, "SA");
  EXPECT_NEAR(rep.cells[0].mean, (0.1 + 0.3 + 9.0) / 3, 1e-15);
  EXPECT_EQ(rep.cells[0].max, 9.0);
}

// Fits of two models on different motions (synergy fit into one archive): nothing to pair, and the
// text report says so rather than printing a figure or nothing; CSV and JSON keep paired rows only.
TEST(Report, AStepWithNoCommonTrainingSetSaysSo) {
  std::vector<archive::RunSummary> runs;
  const auto add = [&](const std::string& model, const std::string& set, double d) {
    archive::RunSummary r;
    r.run_id = set + "." + model + ".JT.anneal_adaptive.s1";
    r.cell.model = model;
    r.cell.ik = "JT";
    r.cell.searcher = "anneal_adaptive";
    r.cell.training_set = set;
    r.best_distance = d;
    runs.push_back(r);
  };
  add("SA", "reach_a", 0.09);
  add("SB", "reach_a", 0.05);
  add("SC", "reach_b", 0.03);
  const Report rep = build_report(runs, "SC");
  EXPECT_TRUE(rep.raw_vs_model.empty());
  EXPECT_EQ(rep.raw_vs_model_unpaired, std::vector<std::string>{"JT (anneal_adaptive): SA -> SC"});
  ASSERT_EQ(rep.model_sequence.size(), 1u);
  EXPECT_EQ(rep.model_sequence[0].to, "SB");
  EXPECT_EQ(rep.model_sequence[0].paired, 1);
  EXPECT_EQ(rep.model_sequence_unpaired, std::vector<std::string>{"JT (anneal_adaptive): SB -> SC"});
  std::ostringstream text, csv, json;
  write_report_text(text, rep);
  write_report_csv(csv, rep);
  write_report_json(json, rep);
  const auto line = [](const std::string& label, const std::string& rest) {
    return "  " + label + std::string(40 - label.size(), ' ') + " " + rest;
  };
  for (const char* step : {"SA -> SC", "SB -> SC"})
    EXPECT_NE(text.str().find(line("JT (anneal_adaptive): " + std::string(step), "no paired training sets\n")),
              std::string::npos)
        << text.str();
  EXPECT_NE(text.str().find(line("JT (anneal_adaptive): SA -> SB", "n=1")), std::string::npos) << text.str();
  EXPECT_EQ(csv.str().find("raw_vs_model"), std::string::npos) << csv.str();
  EXPECT_NE(csv.str().find("model_sequence,,JT,anneal_adaptive,,,,,,SA,SB,1,"), std::string::npos) << csv.str();
  EXPECT_EQ(csv.str().find(",SB,SC,"), std::string::npos) << csv.str();
  const nlohmann::json j = nlohmann::json::parse(json.str());
  EXPECT_TRUE(j.at("raw_vs_model").empty());
  EXPECT_EQ(j.at("model_sequence").size(), 1u);
}

TEST_F(SweepFixture, ASpeedWeightedRunKeepsItsObjectiveDistanceAndSpeedErrorApart) {
  const study::StudyConfig s = study("[sweep]\nmodels = [\"SC\", \"MJ\"]\nspeed_weights = [0, 0.2]\n");
  const SweepResult r = run_sweep(s, study::resolve_training_groups(s), {});
  EXPECT_EQ(r.progress.done, 2 * 2 * 2);
  EXPECT_EQ(r.progress.failed, 0);
  const archive::ArchiveReader archive(s.output);
  int weighted = 0;
  for (const std::string& id : archive.run_ids()) {
    const archive::RunRecord run = archive.run(id);
    const bool w = id.find(".w0.2.") != std::string::npos;
    EXPECT_EQ(run.speed_weight, w ? 0.2 : 0.0) << id;
    // Every run replays from the archive alone, MJ's shaped targets included.
    std::map<std::string, archive::ReferenceMotion> captured;
    for (const archive::SynthesisRecord& syn : run.syntheses) captured.emplace(syn.motion_id, archive.motion(syn.motion_id));
    const ReplayResult replay =
        replay_run(run, [&](const std::string& m) { return &captured.at(m).motion; });
    EXPECT_TRUE(replay.bit_identical) << id << ": " << replay.max_position_diff << " m";
    EXPECT_EQ(archive.summary(id).speed_weight, run.speed_weight);
    EXPECT_EQ(run.evaluation, w || run.model == "MJ" ? "scalar" : "batched") << id;  // MJ has no kernel
    if (!w) {
      EXPECT_TRUE(std::isnan(run.objective));
      continue;
    }
    ++weighted;
    // J = d + w·e, each from the stored syntheses: d their mean distance, e their mean speed error.
    double d = 0, e = 0;
    for (const archive::SynthesisRecord& syn : run.syntheses) {
      d += syn.distance;
      e += speed_error(hand_speed_profile(syn.motion), hand_speed_profile(archive.motion(syn.motion_id).motion));
    }
    d /= static_cast<double>(run.syntheses.size());
    e /= static_cast<double>(run.syntheses.size());
    EXPECT_EQ(run.best_distance, d) << id;
    EXPECT_NEAR(run.speed_error, e, 1e-15) << id;
    EXPECT_NEAR(run.objective, d + 0.2 * e, 1e-12) << id;
    EXPECT_GT(run.speed_error, 0.0);
  }
  EXPECT_EQ(weighted, 4);
  // The report gives the weighted fits rows of their own, and the speed table measures every model.
  std::vector<archive::RunSummary> runs;
  for (const std::string& id : archive.run_ids()) runs.push_back(archive.summary(id));
  const Report rep = build_report(runs);
  std::set<std::string> models;
  for (const DistanceStats& c : rep.cells) models.insert(c.model);
  EXPECT_EQ(models, (std::set<std::string>{"SC", "SC+w0.2", "MJ", "MJ+w0.2"}));
  for (const Reduction& step : rep.model_sequence)  // weighted fits are not model steps
    EXPECT_TRUE(step.from.find("+w") == std::string::npos && step.to.find("+w") == std::string::npos) << step.label;
  const auto fidelity = speed_fidelity(archive);
  ASSERT_EQ(fidelity.size(), 4u);
  EXPECT_EQ(fidelity[0].model, "SC");  // the paper's models first, each weighted fit after its model
  EXPECT_EQ(fidelity[1].model, "SC+w0.2");
  EXPECT_EQ(fidelity[2].model, "MJ");
  EXPECT_EQ(fidelity[3].model, "MJ+w0.2");
  for (const SpeedFidelity& f : fidelity) {
    EXPECT_EQ(f.motions, 2) << f.model;
    EXPECT_TRUE(std::isfinite(f.peak_time_abs_error) && std::isfinite(f.correlation)) << f.model;
  }
}

}  // namespace
}  // namespace synergy::study
