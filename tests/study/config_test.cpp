#include <synergy/study/sources.hpp>

#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/io/capture_format.hpp>
#include <synergy/io/text_file.hpp>
#include "tests/test_support.hpp"

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

/// A temporary folder holding a small synthetic dataset and study files.
class StudyDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("study_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "data");
    prep::SyntheticReachingOptions o;
    o.subjects = 2;
    const auto trials = prep::generate_synthetic_reaching(o);
    std::ofstream out(dir_ / "data" / "reaching.csv");
    prep::write_synthetic_reaching_csv(out, trials, o);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

const char* kMinimal = R"([study]
name = "t"
[data]
root = "data"
[[sources]]
format = "synthetic"
path = "reaching.csv"
)";

TEST_F(StudyDir, MinimalStudyTakesDocumentedDefaults) {
  const StudyConfig c = read_study(write("s.toml", kMinimal));
  EXPECT_EQ(c.name, "t");
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(c.output, (dir_ / "t.h5").lexically_normal().string());
  ASSERT_EQ(c.sources.size(), 1u);
  EXPECT_EQ(c.sources[0].path, (dir_ / "data" / "reaching.csv").lexically_normal().string());
  EXPECT_EQ(c.sources[0].line, 5);
  EXPECT_EQ(c.grouping, Grouping::Motion);
  EXPECT_EQ(c.models, (std::vector<std::string>{"SA", "SC"}));
  EXPECT_EQ(c.iks, (std::vector<std::string>{"JT"}));
  EXPECT_EQ(c.searchers, (std::vector<std::string>{"anneal_adaptive"}));  // the paper's rule, adaptive steps
  EXPECT_EQ(c.warm_start, WarmStart::None);
  EXPECT_EQ(c.speed_weights, (std::vector<double>{0.0}));
  EXPECT_EQ(c.budget, 3000);
  EXPECT_EQ(c.text, kMinimal);
  // The resolved configuration is itself a valid study.
  const StudyConfig again = parse_study(c.resolved_toml(), (dir_ / "resolved.toml").string());
  EXPECT_EQ(again.sources[0].path, c.sources[0].path);
  EXPECT_EQ(again.models, c.models);
  EXPECT_EQ(again.budget, c.budget);
  EXPECT_EQ(again.evaluation, search::Evaluation::Batched);
}

TEST_F(StudyDir, ARecordedConfigurationWithoutTheEvaluationKeyWasEvaluatedByTheScalarPath) {
  const StudyConfig c = read_study(write("s.toml", kMinimal));
  const std::string recorded = c.resolved_toml();
  EXPECT_EQ(parse_recorded_study(recorded, "now.toml").evaluation, search::Evaluation::Batched);
  // What an archive written before [fit] evaluation existed recorded: the same text without it.
  const std::string line = "evaluation = \"batched\"\n";
  const size_t at = recorded.find(line);
  ASSERT_NE(at, std::string::npos) << recorded;
  const std::string before = recorded.substr(0, at) + recorded.substr(at + line.size());
  EXPECT_EQ(parse_study(before, "old.toml").evaluation, search::Evaluation::Batched);  // today's default
  EXPECT_EQ(parse_recorded_study(before, "old.toml").evaluation, search::Evaluation::Scalar);
  // So resuming such an archive under today's default is refused (study/sweep.cpp check_resume).
  EXPECT_EQ(run_settings_change(parse_recorded_study(before, "old.toml"), c),
            "fit.evaluation: \"scalar\" in the archive, \"batched\" now");
}

TEST_F(StudyDir, DataRootOverrideReplacesTheFilesRoot) {
  const StudyConfig c = read_study(write("s.toml", kMinimal), "/somewhere/else");
  EXPECT_EQ(c.sources[0].path, "/somewhere/else/reaching.csv");
}

void expect_error(const std::string& text, const std::string& fragment) {
  try {
    parse_study(text, "bad.toml");
    FAIL() << "no error for:\n" << text;
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(StudyFile, ASourceSetsItsFormatsOptionsAndTheSelectionKeysItTakes) {
  const std::string hugmp = "[study]\n[[sources]]\nformat = \"hugmp\"\npath = \"x\"\n";
  const StudyConfig c = parse_study(hugmp + "options = { upper_arm = 0.32, max_motions = 50 }\n", "ok.toml");
  EXPECT_EQ(c.sources.at(0).format_options.at("upper_arm"), OptionValue(0.32));
  EXPECT_EQ(c.sources.at(0).format_options.at("max_motions"), OptionValue(std::int64_t{50}));
  const std::string resolved = c.resolved_toml();
  EXPECT_NE(resolved.find("options = { max_motions = 50, upper_arm = 0.32 }"), std::string::npos) << resolved;
  EXPECT_EQ(parse_study(resolved, "ok.toml").sources.at(0).format_options, c.sources.at(0).format_options);
  // Every option of the format, at its default where the source sets none: an explicit default is
  // not a change.
  const auto settings = c.run_settings();
  EXPECT_EQ(settings.at("sources[1].options.max_motions"), "50");
  EXPECT_EQ(settings.at("sources[1].options.upper_arm"), "0.32");
  const StudyConfig plain = parse_study(hugmp, "ok.toml");
  for (const OptionSpec& spec : io::capture_format("hugmp").options)
    EXPECT_EQ(plain.run_settings().at("sources[1].options." + spec.name), spec.default_text) << spec.name;
  // A recorded study writes every selection key at its default: accepted for any format.
  EXPECT_NO_THROW(parse_study(parse_study("[study]\n[[sources]]\nformat = \"bvh\"\npath = \"x\"\n", "ok.toml")
                                  .resolved_toml(),
                              "ok.toml"));
  expect_error(hugmp + "options = { bogus = 1 }\n", "bad.toml:5: sources.options.bogus: unknown key");
  expect_error(hugmp + "options = { upper_arm = 2 }\n", "bad.toml:5: sources.options.upper_arm: 2: must be in (0.05, 1]");
  expect_error("[study]\n[[sources]]\nformat = \"bvh\"\npath = \"x\"\noptions = { upper_arm = 0.3 }\n",
               "bad.toml:5: sources.options.upper_arm: unknown key");
  expect_error("[study]\n[[sources]]\nformat = \"amc\"\npath = \"x\"\nkinds = [\"reach\"]\n",
               "bad.toml:5: sources.kinds: only hugmp sources select by kind (format amc selects by subjects, segment, limit)");
  expect_error("[study]\n[[sources]]\nformat = \"hugmp\"\npath = \"x\"\nsegment = \"reach\"\n",
               "bad.toml:5: sources.segment: only amc, bvh, csv sources segment by hand speed");
}

TEST(StudyFile, ErrorsNameTheFileLineAndKey) {
  const std::string base = kMinimal;
  expect_error(base + "[fit]\nbudgte = 3\n", "bad.toml:9: fit.budgte: unknown key");
  expect_error(base + "[fit]\nbudget = -3\n", "bad.toml:9: fit.budget: -3: must be in [1, 1e+09]");
  expect_error(base + "[fit]\nbudget = \"many\"\n", "bad.toml:9: fit.budget: expected an integer");
  expect_error(base + "[fit]\ngrouping = \"day\"\n", "bad.toml:9: fit.grouping: 'day' is not one of motion, subject, target, all");
  expect_error(base + "[sweep]\nmodels = [\"SA\", \"SZ\"]\n", "bad.toml:9: sweep.models: unknown synergy model 'SZ'");
  expect_error(base + "[sweep]\nik = [\"JT\", \"XX\"]\n", "bad.toml:9: sweep.ik: unknown IK optimiser 'XX'");
  expect_error(base + "[sweep]\nmodels = []\n", "bad.toml:9: sweep.models: empty");
  expect_error(base + "[sweep]\nmodels = [\"SA\", \"SA\"]\n", "bad.toml:9: sweep.models: SA is listed twice");
  expect_error(base + "[sweep]\nseeds = [1, -2]\n", "bad.toml:9: sweep.seeds: -2 is outside [0, 9223372036854775807]");
  expect_error(base + "[sweep]\nseeds = [\"a\"]\n", "bad.toml:9: sweep.seeds: expected an integer or an array of integers");
  expect_error(base + "[sweep]\nmodels = \"SA\"\nmodel = \"SB\"\n", "bad.toml:10: sweep.model: unknown key");
  expect_error(base + "[ik]\njt_gain = -1\n", "bad.toml:9: ik.jt_gain: -1: must be > 0");
  expect_error(base + "[controller]\nrate_hz = 120\n", "bad.toml:9: controller.rate_hz: cannot be set in a study file");
  expect_error(base + "[searcher.anneal]\ninitial_stepp = 0.2\n",
               "bad.toml:9: searcher.anneal.initial_stepp: unknown option of searcher 'anneal' (known: population, initial_step,");
  expect_error(base + "[searcher.anneal]\nschedule = \"fast\"\n",
               "bad.toml:9: searcher.anneal.schedule: 'fast' is not one of budget, geometric, one_fifth");
  expect_error(base + "[searcher.anneal]\nfinal_step = 0.5\ninitial_step = 0.2\n",
               "bad.toml:8: searcher.anneal.final_step: 0.5: must be in (0, initial_step]");
  expect_error(base + "[searcher.cmaes]\nde_f = 0.5\n", "bad.toml:9: searcher.cmaes.de_f: unknown option of searcher 'cmaes'");
  expect_error(base + "[searcher.nope]\nx = 1\n", "bad.toml:8: searcher.nope: searcher: 'nope': unknown (known:");
  expect_error(base + "[sweep]\nsearchers = [\"anneal\", \"nope\"]\n", "bad.toml:9: sweep.searchers: unknown searcher 'nope'");
  expect_error(base + "[ik]\njt_gains = 1\n", "bad.toml:9: ik.jt_gains: unknown key");
  expect_error(base + "[searcher]\nanneal = 3\n", "bad.toml:9: searcher.anneal: expected a table");
  expect_error(base + "[searcher.anneal]\ninitial_step = \"big\"\n", "bad.toml:9: searcher.anneal.initial_step: expected a number");
  expect_error(base + "[bogus]\nx = 1\n", "bad.toml:8: bogus: unknown key");
  expect_error(base + "[fit\n", "bad.toml:8:");  // TOML syntax error with its line
  expect_error("[study]\nname = \"x\"\n", "missing [[sources]]");
  expect_error("[[sources]]\nformat = \"hugmp\"\npath = \"x\"\n", "missing [study] table");
  expect_error("[study]\n[[sources]]\nformat = \"c3d\"\npath = \"x\"\n", "bad.toml:3: sources.format: unknown format 'c3d'");
  expect_error("[study]\n[[sources]]\nformat = \"hugmp\"\n", "sources.path: missing");
  expect_error("[study]\n[[sources]]\nformat = \"synthetic\"\npath = \"x\"\npair_with_return = true\n",
               "only hugmp sources pair");
  expect_error("[study]\n[[sources]]\nformat = \"hugmp\"\npath = \"x\"\ntasks = [0]\n", "sources.tasks: 0 is outside");
  expect_error("[study]\n[[sources]]\nformat = \"hugmp\"\npath = \"x\"\nsubject = [\"S01\"]\n",
               "bad.toml:5: sources.subject: unknown key");
  // The name makes the default archive's file name: it may not lead out of the study's folder.
  for (const char* name : {"../../x", "a/b", "..", ""})
    expect_error(std::string("[study]\nname = \"") + name + "\"\n[[sources]]\nformat = \"hugmp\"\npath = \"x\"\n",
                 std::string("bad.toml:2: study.name: '") + name + "' must be a file name without '/'");
}

TEST(StudyFile, SpeedWeightsAndWarmStartsAreCheckedAndNameTheirRuns) {
  const std::string base = kMinimal;
  expect_error(base + "[sweep]\nspeed_weights = [0, -0.1]\n", "bad.toml:9: sweep.speed_weights: -0.1 is outside [0, 1000]");
  expect_error(base + "[sweep]\nspeed_weights = [0.1, 0.1]\n", "sweep.speed_weights: 0.1 is listed twice");
  expect_error(base + "[sweep]\nspeed_weights = []\n", "sweep.speed_weights: empty");
  expect_error(base + "[sweep]\nspeed_weights = [\"fast\"]\n", "sweep.speed_weights: expected a number");
  expect_error(base + "[fit]\nspeed_weight = 0.1\n[sweep]\nspeed_weights = [0.2]\n",
               "sweep.speed_weights: [fit] speed_weight is set too");
  expect_error(base + "[fit]\nspeed_weight = -1\n", "bad.toml:9: fit.speed_weight: -1: must be in [0, 1000]");
  expect_error(base + "[fit]\nwarm_start = \"always\"\n", "fit.warm_start: 'always' is not one of none, nested");
  // A generalisation study takes speed weights: each weight's fits have transfers of their own.
  const StudyConfig weighted =
      parse_study(base + "[generalise]\nschemes = [\"nearest_target\"]\n[sweep]\nspeed_weights = [0, 0.1]\n", "g.toml");
  EXPECT_EQ(weighted.speed_weights, (std::vector<double>{0.0, 0.1}));
  EXPECT_EQ(weighted.generalise.size(), 1u);
  // [fit] speed_weight is the one-weight axis; the weight joins the run id unless it is 0.
  const StudyConfig one = parse_study(base + "[fit]\nspeed_weight = 0.05\n", "s.toml");
  EXPECT_EQ(one.speed_weights, std::vector<double>{0.05});
  const StudyConfig many = parse_study(base + "[sweep]\nmodels = [\"SC\"]\nspeed_weights = [0, 0.1, 1]\n", "s.toml");
  const auto points = sweep_points(many);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0].id(), "SC.JT.anneal_adaptive.s1");  // at its default the weight leaves the id as it was
  EXPECT_EQ(points[1].id(), "SC.JT.anneal_adaptive.w0.1.s1");
  EXPECT_EQ(points[2].id(), "SC.JT.anneal_adaptive.w1.s1");
  // The resolved configuration keeps the axis and reads back to the same study; the weights are
  // cells, not run settings, and warm_start is a run setting.
  const StudyConfig again = parse_study(many.resolved_toml(), "again.toml");
  EXPECT_EQ(again.speed_weights, many.speed_weights);
  EXPECT_EQ(run_settings_change(many, again), "");
  StudyConfig warm = many;
  warm.warm_start = WarmStart::Nested;
  EXPECT_EQ(run_settings_change(many, warm), "fit.warm_start: \"none\" in the archive, \"nested\" now");
}

TEST_F(StudyDir, ResolvesGroupsOnOneChainEachWithTheirTasks) {
  const StudyConfig c = read_study(write("s.toml", std::string(kMinimal) + "subjects = [\"P01\"]\n[fit]\ngrouping = \"subject\"\n"));
  const auto groups = resolve_training_groups(c);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].label, "subject P01");
  EXPECT_EQ(groups[0].motions.size(), 12u);  // one trial per board target
  for (const TrainingMotion& m : groups[0].motions) {
    EXPECT_EQ(m.subject, "P01");
    EXPECT_EQ(m.theta0.size(), 7);
    ASSERT_EQ(m.task.targets.size(), 2u);  // reach, then return to rest
    EXPECT_GT(m.task.targets[1].begin_frame, 0);
    // The captured motion is in the chain's frame: Θ0 reproduces its first frame closely.
    EXPECT_LT(m.fit.rms_residual, 0.02) << m.id;
    EXPECT_EQ(m.captured.validate(), "");
  }
  const StudyConfig per_target = read_study(write("t.toml", std::string(kMinimal) + "targets = [1, 5]\n[fit]\ngrouping = \"target\"\n"));
  const auto by_target = resolve_training_groups(per_target);
  ASSERT_EQ(by_target.size(), 2u);
  EXPECT_EQ(by_target[0].motions.size(), 2u);  // both subjects
}

TEST_F(StudyDir, ASelectionThatMatchesNothingIsAnErrorNamingTheSource) {
  const StudyConfig c = read_study(write("s.toml", std::string(kMinimal) + "subjects = [\"P99\"]\n"));
  try {
    resolve_training_groups(c);
    FAIL();
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:5: source '"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("matches no motion"), std::string::npos) << e.what();
  }
}

TEST(StudyFile, ThePapersModelSelectionOnHugMp) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  const std::string text = "[study]\nname = \"ms\"\n[data]\nroot = \"" + testing::mocap_dir().string() +
                           "\"\n[[sources]]\nformat = \"hugmp\"\npath = \"hug_mp\"\nsubjects = [\"S01\"]\ntasks = [4]\n"
                           "repetitions = [1, 2, 3, 4]\nkinds = [\"reach\"]\npair_with_return = true\nlimit = 14\n";
  const StudyConfig c = parse_study(text, (fs::path(::testing::TempDir()) / "ms.toml").string());
  const auto groups = resolve_training_groups(c);
  ASSERT_EQ(groups.size(), 14u);
  // Repetition 1's four pairs come first, in motion-id order.
  EXPECT_EQ(groups[0].motions[0].id, "S01_t4_r01_m19+20");
  EXPECT_EQ(groups[3].motions[0].id, "S01_t4_r01_m25+26");
  EXPECT_EQ(groups[13].motions[0].id, "S01_t4_r04_m21+22");  // 4 pairs × 3 repetitions, then 2
  for (const auto& g : groups) {
    ASSERT_EQ(g.motions.size(), 1u);
    EXPECT_EQ(g.motions[0].task.targets.size(), 2u);
    EXPECT_LT(g.motions[0].fit.rms_residual, 0.03) << g.id;
  }
}

TEST(StudyFile, EveryBundledStudyFileParses) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(SYNERGY_SOURCE_DIR) / "datasets" / "studies")) {
    if (e.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(read_study(e.path().string(), testing::mocap_dir().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 14);  // the 14 bundled studies (datasets/studies/)
}

TEST(StudyFile, TheTwoSubjectStudySelectsTheFirst96ReachesOfS01AndS02) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S02_trajs.csv");
  const StudyConfig c = read_study(
      (fs::path(SYNERGY_SOURCE_DIR) / "datasets" / "studies" / "hugmp_two_subjects.toml").string(),
      testing::mocap_dir().string());
  const auto groups = resolve_training_groups(c);
  ASSERT_EQ(groups.size(), 192u);
  std::map<std::string, int> per_subject;
  for (const auto& g : groups) {
    ASSERT_EQ(g.motions.size(), 1u);
    ++per_subject[g.motions[0].subject];
    EXPECT_EQ(g.motions[0].task.targets.size(), 1u) << g.id;  // task = [target]
    EXPECT_NE(g.motions[0].target, "R") << g.id;            // rest -> target reaches only
  }
  EXPECT_EQ(per_subject["S01"], 96);
  EXPECT_EQ(per_subject["S02"], 96);
  EXPECT_EQ(groups.front().motions[0].subject, "S01");
  EXPECT_EQ(groups.back().motions[0].subject, "S02");
}

}  // namespace
}  // namespace synergy::study
