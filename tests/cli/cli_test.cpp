// The synergy command line as a user meets it: help, version, errors as one line with exit 2.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <map>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include <synergy/core/chain.hpp>
#include <synergy/io/synthetic_csv.hpp>
#include <synergy/io/text_file.hpp>
#include "tests/test_support.hpp"

namespace synergy {
namespace {

using nlohmann::json;
using testing::run_synergy;

int lines(const std::string& s) {
  int n = 0;
  for (const char c : s) n += c == '\n';
  return n;
}

TEST(Cli, HelpAndVersion) {
  auto r = run_synergy("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("synthesize"), std::string::npos);
  r = run_synergy("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("synergy 0."), std::string::npos);
  r = run_synergy("synthesize --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--target"), std::string::npos);
}

TEST(Cli, TheOptionsPageIsGeneratedFromTheDescriptions) {
  // docs/options.md is `synergy options --markdown`: regenerate it when an option changes.
  const auto r = run_synergy("options --markdown");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = io::read_text_file((testing::source_dir() / "docs/options.md").string(), 1u << 20);
  EXPECT_EQ(r.out, page) << "docs/options.md is stale: run build/apps/synergy options --markdown > docs/options.md";
  EXPECT_NE(r.out.find("| `jt_gain` | number | 1/(s·m²) | `18` |"), std::string::npos);
  EXPECT_NE(r.out.find("## [searcher.anneal]"), std::string::npos);
  // The flags come from the same description.
  const auto help = run_synergy("synthesize --help");
  EXPECT_NE(help.out.find("--dls-damping"), std::string::npos);
  const auto bad = run_synergy("synthesize --target 0.4,0,0 --jt-gain -1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("must be > 0"), std::string::npos) << bad.err;
}

TEST(Cli, StandardOutputErrorsAreFailuresButAClosedPipeIsNot) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  // A full disk (or any write error) on standard output: one line, exit code 1.
  const auto full = run_synergy("options > /dev/full");
  EXPECT_EQ(full.exit_code, 1);
  EXPECT_NE(full.err.find("cannot write standard output"), std::string::npos) << full.err;
  // A reader that goes away early (| head) is a normal end, not a signal.
  const std::string piped = std::string("/bin/bash -c '") + SYNERGY_EXE +
                           " dataset generate --subjects 1 --out - | head -c 10 > /dev/null; exit ${PIPESTATUS[0]}'";
  const int status = std::system(piped.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
}

TEST(Cli, UsageErrorsAreOneLineWithExitCode2) {
  for (const std::string args : {"", "nonsense", "synthesize", "synthesize --target 1,2",
                                 "synthesize --target 0.3,-0.2,0 --model SX",
                                 "synthesize --target 0.3,-0.2,0 --ik FOO",
                                 "synthesize --target 0.3,-0.2,0 --start-deg 1,2,3",
                                 "synthesize --target 0.3,-0.2,0 --params 1,2",
                                 "synthesize --target 0.3,-0.2,0 --rate -5",
                                 "synthesize --target 0.3,-0.2,x",
                                 "synthesize --target 0.3,-0.2,0 --chain /nonexistent.chain",
                                 "synthesize --target 0.3,-0.2,0 --frames 2000000000"}) {
    const auto r = run_synergy(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("synergy: ", 0), 0u) << r.err;
  }
}

TEST(Cli, BadChainFileNamesFileAndLine) {
  const std::string path = std::string(::testing::TempDir()) + "bad.chain";
  std::ofstream(path) << "chain x\njoint s role shoulder offset 0 0 0\n  dof f axis 0 1 zz limits 0 1\n";
  const auto r = run_synergy("synthesize --target 0.3,-0.2,0 --chain " + path);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(path + ":3: bad axis 'zz'"), std::string::npos) << r.err;
}

TEST(Cli, SynthesizeWritesACsvOfJointPositionsAndAJsonSummary) {
  const std::string out = std::string(::testing::TempDir()) + "reach.csv";
  std::filesystem::remove(out);
  const auto r = run_synergy("synthesize --chain " + (testing::source_dir() / "datasets/example/arm.chain").string() +
                             " --start-deg 0,0,10,10,0,80,0 --target 0.45,-0.15,0.05 --ik SVD --model SC"
                             " --params 1.2,0.8,1.5,1,0.6,2,0.4,3,8 --out " + out + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("stop"), "reached") << r.out;
  EXPECT_EQ(j.at("model"), "SC");
  EXPECT_EQ(j.at("ik"), "SVD");
  EXPECT_EQ(j.at("out"), out);
  EXPECT_EQ(j.at("parameters"), json::parse("[1.2,0.8,1.5,1,0.6,2,0.4,3,8]")) << r.out;
  EXPECT_TRUE(j.at("frames").is_number_integer());
  EXPECT_GT(j.at("frames").get<int>(), 50);
  EXPECT_TRUE(j.at("rate_hz").is_number());
  EXPECT_TRUE(j.at("final_error_m").is_number());
  EXPECT_LT(j.at("final_error_m").get<double>(), 0.01);  // reached
  ASSERT_EQ(j.at("final_end_effector_m").size(), 3u);
  for (const json& x : j.at("final_end_effector_m")) EXPECT_TRUE(x.is_number());
  const std::string csv = io::read_text_file(out);
  EXPECT_EQ(csv.rfind("frame,time_s,clavicle_x", 0), 0u);
  EXPECT_GT(lines(csv), 50);
  // Scoring mode: exactly the requested frame count (header + 120 rows), over the first (--force).
  const auto f =
      run_synergy("synthesize --target 0.45,-0.15,0.05 --start-deg 0,0,10,10,0,80,0 --frames 120 --force --out " + out);
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(lines(io::read_text_file(out)), 121);
}

TEST(Cli, DatasetInfoSummarisesTheBundledSetAsJson) {
  const std::string path = (testing::source_dir() / "datasets/synthetic_reaching/reaching.csv").string();
  const auto r = run_synergy("dataset info " + path + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const auto trials = io::read_synthetic_reaching_csv(path);
  std::map<std::string, int> subjects;
  long frames = 0;
  for (const auto& t : trials) {
    ++subjects[t.motion.tags.at("subject")];
    frames += t.motion.frames();
  }
  EXPECT_EQ(j.at("file"), path);
  EXPECT_EQ(j.at("dataset"), "synthetic");
  EXPECT_EQ(j.at("trials"), trials.size());
  EXPECT_EQ(j.at("subjects"), subjects.size());
  EXPECT_EQ(j.at("frames"), frames);
  EXPECT_TRUE(j.at("rate_hz").is_number());
  EXPECT_EQ(j.at("rate_hz").get<double>(), trials.front().motion.rate_hz);
}

TEST(Cli, TheCommittedExampleChainIsThePapersArm) {
  const std::string path = (testing::source_dir() / "datasets/example/arm.chain").string();
  const Chain example = parse_chain(io::read_text_file(path), path);
  const Chain paper = default_arm_chain();
  ASSERT_EQ(example.num_dofs(), paper.num_dofs());
  for (int k = 0; k < paper.num_dofs(); ++k) {
    EXPECT_EQ(example.axis(k), paper.axis(k));
    EXPECT_NEAR(example.lower()[k], paper.lower()[k], 1e-15);
    EXPECT_NEAR(example.upper()[k], paper.upper()[k], 1e-15);
  }
  for (int j = 0; j < paper.num_joints(); ++j) EXPECT_EQ(example.joint(j).offset, paper.joint(j).offset);
  EXPECT_EQ(example.end_offset(), paper.end_offset());
}

}  // namespace
}  // namespace synergy
