// synergy fit, end to end: synthesise a motion with known SC parameters, write it as CSV, fit it back;
// fits of different motions into one archive, named by their motions and reported apart.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "tests/test_support.hpp"

namespace synergy::testing {
namespace {

/// The number `key` of the JSON object `json`; throws (failing the test) when it is missing or not a number.
double json_number_field(const std::string& json, const std::string& key) {
  return nlohmann::json::parse(json).at(key).get<double>();
}

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // A fixed file name: the motion's id (its stem) names the run, whose id keys the random streams.
    dir_ = std::string(::testing::TempDir()) + "fit_cli_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir_);
    csv_ = dir_ + "/reach.csv";
    const CommandResult s = run_synergy(
        "synthesize --target 0.35,-0.2,-0.1 --start-deg 0,0,11.5,8.6,0,28.6,0 --model SC "
        "--params 1.5,3.5,2.5,2,4.5,3,1.25,1.5,5 --frames 101 --out " + csv_);
    ASSERT_EQ(s.exit_code, 0) << s.err;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_, csv_;
};

TEST_F(FitCli, RecoversTheMotionItSynthesised) {
  const CommandResult r = run_synergy("fit --motion " + csv_ +
                                      " --target 0.35,-0.2,-0.1 --model SC --searcher cmaes --seed 4 --threads 2 "
                                      "--budget 8000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* key : {"\"distance_m\":", "\"parameters\":", "\"evaluations\":", "\"seconds\":", "\"seed\":4",
                          "\"pagmo_seed\":", "\"searcher\":\"cmaes\""})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " missing in " << r.out;
  EXPECT_LT(json_number_field(r.out, "distance_m"), 0.002) << r.out;
  EXPECT_LE(json_number_field(r.out, "evaluations"), 8000);
  const CommandResult text = run_synergy("fit --motion " + csv_ + " --target 0.35,-0.2,-0.1 --model SA --budget 640");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("distance"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("g="), std::string::npos) << text.out;
}

TEST_F(FitCli, BadInputIsOneLineAndExitCode2) {
  const CommandResult budget = run_synergy("fit --motion " + csv_ + " --target 0.3,0,0 --budget 0");
  EXPECT_EQ(budget.exit_code, 2);
  EXPECT_NE(budget.err.find("--budget: 0"), std::string::npos) << budget.err;
  const CommandResult searcher = run_synergy("fit --motion " + csv_ + " --target 0.3,0,0 --searcher simplex");
  EXPECT_EQ(searcher.exit_code, 2);
  EXPECT_NE(searcher.err.find("'simplex'"), std::string::npos) << searcher.err;
  // A damaged CSV: the reader names the file and line.
  std::ifstream in(csv_);
  std::string header, row0, row1;
  std::getline(in, header);
  std::getline(in, row0);
  in.close();
  const std::string bad = csv_ + ".bad.csv";
  std::ofstream(bad) << header << "\n" << row0 << "\n1,0.01,oops\n";
  const CommandResult damaged = run_synergy("fit --motion " + bad + " --target 0.3,0,0");
  EXPECT_EQ(damaged.exit_code, 2);
  EXPECT_NE(damaged.err.find(bad + ":3:"), std::string::npos) << damaged.err;
  std::remove(bad.c_str());
}

TEST_F(FitCli, ArchiveStoresEachFitAsAReplayableRun) {
  const std::string archive = csv_ + ".fits.h5";
  std::filesystem::remove(archive);
  std::filesystem::remove_all(archive + ".runs");
  // The run id names the motion (the CSV's stem); the same cell again gets the next free id.
  const std::string id = "reach.SC.JT.anneal_adaptive.s1";
  for (int i = 0; i < 2; ++i) {
    const CommandResult r = run_synergy("fit --motion " + csv_ + " --target 0.35,-0.2,-0.1 --model SC --budget 640 --json"
                                        " --archive " + archive);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out).at("run_id"), i == 0 ? id : id + ".2") << r.out;
  }
  const CommandResult list = run_synergy("archive list " + archive);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("# 2 runs, 1 motions"), std::string::npos) << list.out;
  const CommandResult replay = run_synergy("replay " + archive + " " + id + ".2");
  EXPECT_EQ(replay.exit_code, 0) << replay.err << replay.out;
  EXPECT_NE(replay.out.find("bit-identical"), std::string::npos) << replay.out;
  std::filesystem::remove(archive);
  std::filesystem::remove_all(archive + ".runs");
}

// A motion id that makes a run id over 200 bytes (run-ID.h5 must stay a legal file name): the
// motion part is cut and a digest appended, with room for a repeated fit's ".2".
TEST_F(FitCli, ALongMotionNameGivesAShortenedRunId) {
  const std::string stem(185, 'm');
  const std::string motion = dir_ + "/" + stem + ".csv", archive = dir_ + "/long.h5";
  std::filesystem::copy_file(csv_, motion);
  std::string first;
  for (int i = 0; i < 2; ++i) {
    const CommandResult r = run_synergy("fit --motion " + motion +
                                        " --target 0.35,-0.2,-0.1 --model SC --budget 64 --threads 1 --json --archive " +
                                        archive);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string id = nlohmann::json::parse(r.out).at("run_id");
    if (i == 0) {
      first = id;
      EXPECT_EQ(id.size(), 192u) << id;
      EXPECT_EQ(id.substr(0, 100), stem.substr(0, 100)) << id;
      EXPECT_EQ(id.substr(id.size() - 25), ".SC.JT.anneal_adaptive.s1") << id;
    } else {
      EXPECT_EQ(id, first + ".2");
    }
  }
  const CommandResult replay = run_synergy("replay " + archive + " " + first + ".2");
  EXPECT_EQ(replay.exit_code, 0) << replay.err << replay.out;
}

/// "%.3f" of metres in centimetres, as the text report prints a distance.
std::string cm_text(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", metres * 100.0);
  return buf;
}

// SC on reach A, SC on reach B and SB on reach A into one archive: each run id and training set
// names its motion, and the report's SB -> SC step pairs reach A alone (n=1, SC's figure that of
// reach A, not the mean over both reaches).
TEST(FitCliReport, FitsOfDifferentMotionsPairOnlyOnTheSameMotion) {
  const std::string data = (testing::source_dir() / "datasets/synthetic_reaching/reaching.csv").string();
  const std::string archive = std::string(::testing::TempDir()) + "fit_cli_pairs_" + std::to_string(::getpid()) + ".h5";
  std::filesystem::remove(archive);
  std::filesystem::remove_all(archive + ".runs");
  const std::string a = "P01_trial1_target1", b = "P01_trial2_target2";
  const struct {
    std::string model, to, motion;
  } fits[] = {{"SC", "1", a}, {"SC", "2", b}, {"SB", "1", a}};
  for (const auto& f : fits) {
    const CommandResult r = run_synergy("fit --motion " + data + " --subject P01 --to " + f.to + " --model " + f.model +
                                        " --budget 150 --threads 2 --json --archive " + archive);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out).at("run_id"), f.motion + "." + f.model + ".JT.anneal_adaptive.s1") << r.out;
  }
  const CommandResult list = run_synergy("archive list --json " + archive);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  std::map<std::string, double> distance;
  const nlohmann::json listed = nlohmann::json::parse(list.out);
  for (const nlohmann::json& run : listed.at("runs")) {
    const std::string id = run.at("run_id");
    EXPECT_EQ(run.at("cell").at("training_set"), id.substr(0, id.find('.'))) << id;
    distance[id] = run.at("best_distance_m");
  }
  ASSERT_EQ(distance.size(), 3u) << list.out;
  const double sb_a = distance.at(a + ".SB.JT.anneal_adaptive.s1"), sc_a = distance.at(a + ".SC.JT.anneal_adaptive.s1");
  const double sc_b = distance.at(b + ".SC.JT.anneal_adaptive.s1");
  ASSERT_NE(cm_text(sc_a), cm_text((sc_a + sc_b) / 2)) << "the two reaches must tell the figures apart";
  const CommandResult report = run_synergy("report " + archive);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  const std::size_t at = report.out.find("JT (anneal_adaptive): SB -> SC");
  ASSERT_NE(at, std::string::npos) << report.out;
  const std::string line = report.out.substr(at, report.out.find('\n', at) - at);
  EXPECT_NE(line.find("n=1 "), std::string::npos) << line;
  EXPECT_NE(line.find(cm_text(sb_a) + " -> "), std::string::npos) << line;
  EXPECT_NE(line.find(" " + cm_text(sc_a) + " cm"), std::string::npos) << line;
  EXPECT_EQ(report.out.find("may be under-fitted"), std::string::npos) << "no SD-sized model was fitted";
  std::filesystem::remove(archive);
  std::filesystem::remove_all(archive + ".runs");
}

// An SD fit of the default searcher at a budget below the point where its SD recovery reaches 5%
// (study/recovery.hpp, kDefaultSearcherSdBudget): the report warns, in text and JSON.
TEST(FitCliReport, ASmallBudgetForSdIsWarnedOf) {
  const std::string data = (testing::source_dir() / "datasets/synthetic_reaching/reaching.csv").string();
  const std::string archive = std::string(::testing::TempDir()) + "fit_cli_budget_" + std::to_string(::getpid()) + ".h5";
  std::filesystem::remove(archive);
  std::filesystem::remove_all(archive + ".runs");
  const CommandResult r = run_synergy("fit --motion " + data + " --subject P01 --to 1 --model SD --budget 160 --threads 2 "
                                      "--json --archive " + archive);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CommandResult text = run_synergy("report " + archive);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("[fit] budget 160 evaluations per motion is below"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("its SD fits (21 parameters or more) may be under-fitted"), std::string::npos) << text.out;
  const CommandResult json = run_synergy("report --json " + archive);
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_NE(json.out.find("may be under-fitted"), std::string::npos) << json.out;
  std::filesystem::remove(archive);
  std::filesystem::remove_all(archive + ".runs");
}

}  // namespace
}  // namespace synergy::testing
