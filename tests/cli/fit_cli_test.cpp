// synergy fit, end to end: synthesise a motion with known SC parameters, write it as CSV, fit it back.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace synergy::testing {
namespace {

/// The number `key` of the JSON object `json`; throws (failing the test) when it is missing or not a number.
double json_number_field(const std::string& json, const std::string& key) {
  return nlohmann::json::parse(json).at(key).get<double>();
}

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    csv_ = std::string(::testing::TempDir()) + "fit_cli_motion_" + std::to_string(::getpid()) + ".csv";
    const CommandResult s = run_synergy(
        "synthesize --target 0.35,-0.2,-0.1 --start-deg 0,0,11.5,8.6,0,28.6,0 --model SC "
        "--params 1.5,3.5,2.5,2,4.5,3,1.25,1.5,5 --frames 101 --out " + csv_);
    ASSERT_EQ(s.exit_code, 0) << s.err;
  }
  void TearDown() override { std::remove(csv_.c_str()); }
  std::string csv_;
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
  for (int i = 0; i < 2; ++i) {
    const CommandResult r = run_synergy("fit --motion " + csv_ + " --target 0.35,-0.2,-0.1 --model SC --budget 640 --json"
                                        " --archive " + archive);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(i == 0 ? "\"run_id\":\"fit.SC.JT.anneal_adaptive.s1\"" : "\"run_id\":\"fit.SC.JT.anneal_adaptive.s1.2\""),
              std::string::npos)
        << r.out;
  }
  const CommandResult list = run_synergy("archive list " + archive);
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("# 2 runs, 1 motions"), std::string::npos) << list.out;
  const CommandResult replay = run_synergy("replay " + archive + " fit.SC.JT.anneal_adaptive.s1.2");
  EXPECT_EQ(replay.exit_code, 0) << replay.err << replay.out;
  EXPECT_NE(replay.out.find("bit-identical"), std::string::npos) << replay.out;
  std::filesystem::remove(archive);
  std::filesystem::remove_all(archive + ".runs");
}

}  // namespace
}  // namespace synergy::testing
