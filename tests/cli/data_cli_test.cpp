// Real data one flag away, as a user meets it: a study run from a folder outside the project with
// its data root from SYNERGY_DATA; `inspect`'s motion list and its message for an empty selection;
// `fit`'s motion names, bound warnings and progress line (only on a terminal).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <synergy/archive/archive_reader.hpp>

#include "cli_support.hpp"
#include "tests/test_support.hpp"

namespace synergy::testing {
namespace {

namespace fs = std::filesystem;

/// `synergy ARGS` run from the folder `cwd` with `env` ("NAME=value …"; SYNERGY_DATA and
/// SYNERGY_MOCAP_DIR are cleared first), stdout and stderr apart.
CommandResult run_in(const fs::path& cwd, const std::string& args, const std::string& env = "") {
  // run_synergy runs "env ENV EXE ARGS": a shell that changes folder first runs EXE ARGS.
  return run_synergy(args, "-u SYNERGY_DATA -u SYNERGY_MOCAP_DIR " + env + " sh -c 'cd \"$0\" && exec \"$@\"' " +
                               cwd.string());
}

class DataCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("data_cli_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    for (const char* d : {"studies", "mocap", "work"}) fs::create_directories(dir_ / d);
    fs::copy_file(source_dir() / "datasets" / "synthetic_reaching" / "reaching.csv", dir_ / "mocap" / "reaching.csv");
    // The shipped studies' shape: [data] root names a folder that is not there for this user.
    std::ofstream(dir_ / "studies" / "small.toml")
        << "[study]\nname = \"small\"\noutput = \"../work/small.h5\"\n[data]\nroot = \"../../../shared/nowhere\"\n"
           "[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\nsubjects = [\"P01\"]\ntargets = [1]\n"
           "[fit]\nbudget = 40\n[sweep]\nmodels = [\"SB\"]\nsearchers = [\"anneal\"]\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(DataCli, SynergyDataPointsAStudyRunFromAnotherFolderAtItsData) {
  const std::string study = fs::absolute(dir_ / "studies" / "small.toml").string();
  const std::string mocap = fs::absolute(dir_ / "mocap").lexically_normal().string();
  // Without it: the missing source names the root, the variable and the download steps, exit 2.
  const CommandResult missing = run_in(dir_ / "work", "sweep " + study);
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  for (const char* part : {"not found (set [data] root or --data-root)", "SYNERGY_DATA", "datasets/README.md"})
    EXPECT_NE(missing.err.find(part), std::string::npos) << part << " missing in: " << missing.err;
  // With it, from a folder outside the project: the run works, the root is printed and recorded.
  const CommandResult r = run_in(dir_ / "work", "sweep " + study, "SYNERGY_DATA=" + mocap);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("sweep: data root " + mocap + " (SYNERGY_DATA)"), std::string::npos) << r.err;
  const archive::ArchiveReader archive((dir_ / "work" / "small.h5").string());
  EXPECT_EQ(archive.provenance().data_root, mocap);
  EXPECT_EQ(archive.provenance().data_root_origin, "SYNERGY_DATA");
  // --quiet prints no root; --data-root beats both variables, which disagree (a warning).
  const CommandResult flag = run_in(dir_ / "work", "sweep " + study + " --out flag.h5 --quiet --data-root ../mocap",
                                    "SYNERGY_DATA=/nonexistent SYNERGY_MOCAP_DIR=" + mocap);
  ASSERT_EQ(flag.exit_code, 0) << flag.err;
  EXPECT_EQ(flag.err.find("data root"), std::string::npos) << flag.err;
  EXPECT_EQ(archive::ArchiveReader((dir_ / "work" / "flag.h5").string()).provenance().data_root_origin, "--data-root");
  const CommandResult both = run_in(dir_ / "work", "sweep " + study + " --out both.h5",
                                    "SYNERGY_DATA=" + mocap + " SYNERGY_MOCAP_DIR=/nonexistent");
  ASSERT_EQ(both.exit_code, 0) << both.err;
  EXPECT_NE(both.err.find("SYNERGY_DATA (" + mocap + ") and SYNERGY_MOCAP_DIR (/nonexistent) differ; SYNERGY_DATA wins"),
            std::string::npos)
      << both.err;
  // An empty selection in a study names its key and the values present.
  std::ofstream(dir_ / "studies" / "empty.toml")
      << "[study]\nname = \"e\"\n[data]\nroot = \"missing\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\n"
         "targets = [13]\n";
  const CommandResult empty = run_in(dir_ / "work", "sweep " + (dir_ / "studies" / "empty.toml").string() + " --no-archive",
                                     "SYNERGY_DATA=" + mocap);
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("targets = [\"13\"]: no motion has this target; targets present: 1, 2, 3"), std::string::npos)
      << empty.err;
}

TEST_F(DataCli, InspectListsKindTargetAndFramesAndExplainsAnEmptySelection) {
  const std::string file = (dir_ / "mocap" / "reaching.csv").string();
  const CommandResult r = run_synergy("inspect " + file);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("P01_trial1_target1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("target 1, 229 frames at 100 Hz"), std::string::npos) << r.out;
  const CommandResult sel = run_synergy("inspect " + file + " --to 12 --subject P02 --json");
  ASSERT_EQ(sel.exit_code, 0) << sel.err;
  const nlohmann::json j = nlohmann::json::parse(sel.out);
  ASSERT_GE(j.at("motion_list").size(), 1u) << sel.out;
  for (const auto& m : j.at("motion_list")) {
    EXPECT_EQ(m.at("target"), "12");
    EXPECT_EQ(m.at("subject"), "P02");
    EXPECT_GT(m.at("frames").get<int>(), 1);
  }
  const CommandResult empty = run_synergy("inspect " + file + " --to 13");
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("synergy: --to 13: no motion has this target; targets present: 1, 2, 3, 4, 5, 6, 7, 8, 9, "
                           "10, 11, 12\n"),
            std::string::npos)
      << empty.err;
  const CommandResult subject = run_synergy("inspect " + file + " --subject P9");
  EXPECT_EQ(subject.exit_code, 2);
  EXPECT_NE(subject.err.find("--subject P9: no motion has this subject; subjects present: P01, P02"), std::string::npos)
      << subject.err;
  // A key the format does not select by is refused, naming the flag.
  const CommandResult kind = run_synergy("inspect " + file + " --kind reach");
  EXPECT_EQ(kind.exit_code, 2);
  EXPECT_NE(kind.err.find("--kind: a synthetic file"), std::string::npos) << kind.err;
}

TEST(InspectHugMp, AMisspelledKindListsTheKindsPresent) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  const std::string file = (mocap_dir() / "hug_mp" / "csv" / "S01_trajs.csv").string();
  const CommandResult r = run_synergy("inspect " + file + " --task 4 --kind reach");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("S01_t4_r01_m19  kind reach, target 1, "), std::string::npos) << r.out;
  const CommandResult rech = run_synergy("inspect " + file + " --kind rech");
  EXPECT_EQ(rech.exit_code, 2);
  EXPECT_NE(rech.err.find("synergy: --kind rech: no motion has this kind; kinds present: "), std::string::npos) << rech.err;
  EXPECT_NE(rech.err.find("reach, return"), std::string::npos) << rech.err;
}

class FitOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("fit_output_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // A motion whose gains g5, g6, g7 are 9, beyond SC's bounds [-5, 5]: the fit's optimum presses
    // against the upper bound.
    csv_ = (dir_ / "beyond.csv").string();
    const CommandResult s = run_synergy(
        "synthesize --target 0.35,-0.2,-0.1 --start-deg 0,0,11.5,8.6,0,28.6,0 --model SC "
        "--params 1.5,3.5,2.5,2,9,9,9,1.5,5 --frames 101 --out " + csv_);
    ASSERT_EQ(s.exit_code, 0) << s.err;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string csv_;
};

TEST_F(FitOutput, NamesTheMotionsAndWarnsOfParametersOnABound) {
  const std::string fit = "fit --motion " + csv_ + " --target 0.35,-0.2,-0.1 --model SC --searcher cmaes --seed 4 "
                          "--threads 2 --budget 4000";
  const CommandResult text = run_synergy(fit);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("motions: beyond\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("warning: g5 = g6 = 5: on the upper bound of [-5, 5]\n"), std::string::npos) << text.out;
  // Not a terminal: no progress line.
  EXPECT_EQ(text.err.find("fit: runs"), std::string::npos) << text.err;
  const CommandResult json = run_synergy(fit + " --json");
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j.at("motion_ids"), nlohmann::json::array({"beyond"}));
  ASSERT_EQ(j.at("warnings").size(), 1u) << json.out;
  EXPECT_EQ(j.at("warnings")[0], "g5 = g6 = 5: on the upper bound of [-5, 5]");
  // A fit well inside the bounds warns of none.
  const std::string inside = (dir_ / "inside.csv").string();
  ASSERT_EQ(run_synergy("synthesize --target 0.35,-0.2,-0.1 --start-deg 0,0,11.5,8.6,0,28.6,0 --model SC "
                        "--params 1.5,3.5,2.5,2,2,1,1,1.5,5 --frames 101 --out " + inside).exit_code, 0);
  const CommandResult calm = run_synergy("fit --motion " + inside + " --target 0.35,-0.2,-0.1 --model SC --searcher cmaes "
                                         "--seed 4 --threads 2 --budget 4000 --json");
  ASSERT_EQ(calm.exit_code, 0) << calm.err;
  EXPECT_TRUE(nlohmann::json::parse(calm.out).at("warnings").empty()) << calm.out;
  // The archive's report lists the same warning for the run.
  const std::string archive = (dir_ / "fits.h5").string();
  ASSERT_EQ(run_synergy(fit + " --archive " + archive).exit_code, 0);
  const CommandResult report = run_synergy("report " + archive);
  ASSERT_EQ(report.exit_code, 0) << report.err;
  EXPECT_NE((report.out + report.err).find(": g5 = g6 = 5: on the upper bound of [-5, 5]"), std::string::npos)
      << report.out << report.err;
}

TEST_F(FitOutput, OnATerminalTheProgressLineIsSweeps) {
  if (std::system("command -v script >/dev/null 2>&1") != 0) {
    const char* ci = std::getenv("CI");
    if (ci && std::string(ci) == "true") GTEST_FAIL() << "CI needs util-linux's script (a pseudo-terminal)";
    GTEST_SKIP() << "no `script` (util-linux) to run the fit on a pseudo-terminal";
  }
  const std::string out = (dir_ / "tty.txt").string();
  const std::string cmd = "script -qec \"" + std::string(SYNERGY_EXE) + " fit --motion " + csv_ +
                          " --target 0.35,-0.2,-0.1 --model SC --budget 400 --threads 1\" /dev/null > " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(out);
  const std::string tty((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // sweep's line (study::progress_line), rewritten in place.
  EXPECT_NE(tty.find("\r\033[Kfit: runs 1/1, "), std::string::npos) << tty;
  EXPECT_NE(tty.find("work 100%, ETA 0s, best "), std::string::npos) << tty;
}

TEST_F(FitOutput, AnEmptySelectionNamesItsKey) {
  const std::string synthetic = (source_dir() / "datasets" / "synthetic_reaching" / "reaching.csv").string();
  const CommandResult r = run_synergy("fit --motion " + synthetic + " --to 13 --model SA --budget 10");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("targets = [\"13\"]: no motion has this target; targets present: 1, 2, 3"), std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace synergy::testing
