// synergy sweep / report / export as a user runs them, including SIGKILLs at injected commit
// points and at random moments, each followed by --resume: the finished archive must hold the same
// results as an uninterrupted sweep.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <fstream>
#include <random>
#include <thread>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include <synergy/archive/archive.hpp>
#include <synergy/prep/synthetic_reaching.hpp>

namespace synergy {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::run_synergy;

class SweepCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(::testing::TempDir()) / ("sweep_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    prep::SyntheticReachingOptions o;
    o.subjects = 1;
    {
      std::ofstream out(dir_ / "reaching.csv");
      write_synthetic_reaching_csv(out, prep::generate_synthetic_reaching(o), o);
    }
    std::ofstream(dir_ / "study.toml") << "[study]\nname = \"kill\"\nseed = 3\n[[sources]]\nformat = \"synthetic\"\n"
                                          "path = \"reaching.csv\"\ntargets = [1, 4, 9, 12]\n[fit]\nbudget = 160\n"
                                          "population = 8\n[sweep]\nmodels = [\"SA\", \"SB\", \"SC\"]\n";
    // The reference: one uninterrupted sweep.
    const auto r = run_synergy("sweep " + study() + " --out " + (dir_ / "full.h5").string() + " --threads 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string study() { return (dir_ / "study.toml").string(); }

  /// Every run of `path` equals the uninterrupted sweep's (timings and provenance aside).
  static void expect_same_as_full(const std::string& path) {
    const archive::ArchiveReader full((dir_ / "full.h5").string()), got(path);
    ASSERT_EQ(got.run_ids(), full.run_ids());
    ASSERT_EQ(got.motion_ids(), full.motion_ids());
    for (const std::string& id : full.run_ids()) {
      const archive::RunRecord a = full.run(id), b = got.run(id);
      EXPECT_EQ(a.best_distance, b.best_distance) << id;
      EXPECT_EQ(a.best_parameters, b.best_parameters) << id;
      EXPECT_EQ(a.evaluations, b.evaluations) << id;
      ASSERT_EQ(a.syntheses.size(), b.syntheses.size());
      for (size_t i = 0; i < a.syntheses.size(); ++i)
        EXPECT_EQ(a.syntheses[i].motion.positions, b.syntheses[i].motion.positions) << id;
    }
  }

  static inline fs::path dir_;
};

TEST_F(SweepCli, PrintsPlainProgressLinesWhenNotOnATerminal) {
  const auto r = run_synergy("sweep " + study() + " --out " + (dir_ / "progress.h5").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("sweep: runs 12/12"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);  // no terminal control codes in a log
  EXPECT_NE(r.out.find("archive: "), std::string::npos);
}

TEST_F(SweepCli, KilledAtEachCommitStepThenResumedGivesTheSameArchive) {
  for (const std::string step : {"run:begin", "run:written", "run:synced", "run:renamed", "run:committed",
                                 "motion:written", "merge:written", "merge:renamed"}) {
    const std::string out = (dir_ / ("killed_" + step.substr(0, step.find(':')) + "_" + step.substr(step.find(':') + 1) + ".h5")).string();
    const std::string n = step.rfind("merge", 0) == 0 || step.rfind("motion", 0) == 0 ? "1" : "5";
    const auto killed = run_synergy("sweep " + study() + " --out " + out + " --threads 2 --quiet", "SYNERGY_ARCHIVE_KILL_AT=" + step + ":" + n);
    EXPECT_EQ(killed.exit_code, -1) << step << ": expected a SIGKILL\n" << killed.err;
    // Whatever survived opens, and holds only complete runs.
    const archive::ArchiveReader partial(fs::exists(out) ? out : archive::runs_folder(out));
    for (const auto& id : partial.run_ids()) EXPECT_NO_THROW(partial.run(id)) << step << " " << id;
    const auto resumed = run_synergy("sweep " + study() + " --out " + out + " --threads 2 --quiet --resume");
    ASSERT_EQ(resumed.exit_code, 0) << step << "\n" << resumed.err;
    expect_same_as_full(out);
  }
}

TEST_F(SweepCli, ADiskThatFillsUpEndsTheSweepInOneLineAndResumeFinishesIt) {
  // The fifth run file and every write after it fail with ENOSPC (archive/archive_commit.hpp), as on a
  // disk that filled up; then a merge that runs out of space; both resume once space is freed.
  const std::string out = (dir_ / "full_disk.h5").string();
  const auto full = run_synergy("sweep " + study() + " --out " + out + " --threads 2 --quiet",
                                "SYNERGY_ARCHIVE_ENOSPC_AT=run:5");
  EXPECT_EQ(full.exit_code, 1) << full.err;
  std::vector<std::string> errors;
  std::istringstream lines(full.err);
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("synergy: ", 0) == 0) errors.push_back(line);
  ASSERT_EQ(errors.size(), 1u) << full.err;
  EXPECT_NE(errors[0].find("No space left on device"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find(".h5.runs/run-"), std::string::npos) << errors[0];  // names the run file
  EXPECT_EQ(archive::committed_run_ids(archive::runs_folder(out)).size(), 4u);
  const auto resumed = run_synergy("sweep " + study() + " --out " + out + " --threads 2 --quiet --resume",
                                   "SYNERGY_ARCHIVE_ENOSPC_AT=merge:1");
  EXPECT_EQ(resumed.exit_code, 1) << resumed.err;
  EXPECT_NE(resumed.err.find("No space left on device"), std::string::npos) << resumed.err;
  EXPECT_FALSE(fs::exists(out));  // no partial archive
  const auto merged = run_synergy("archive merge " + out);
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  expect_same_as_full(out);
}

TEST_F(SweepCli, KilledAtRandomMomentsThenResumedGivesTheSameArchive) {
  std::mt19937_64 rng(12345);
  for (int trial = 0; trial < 4; ++trial) {
    const std::string out = (dir_ / ("random_" + std::to_string(trial) + ".h5")).string();
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      ::execl(SYNERGY_EXE, SYNERGY_EXE, "sweep", study().c_str(), "--out", out.c_str(), "--threads", "2", "--quiet",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50 + static_cast<int>(rng() % 700)));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const auto resumed = run_synergy("sweep " + study() + " --out " + out + " --threads 2 --quiet --resume");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    expect_same_as_full(out);
  }
}

TEST_F(SweepCli, ReportPrintsThePapersTablesAsTextCsvAndJson) {
  const std::string full = (dir_ / "full.h5").string();
  auto r = run_synergy("report " + full);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("distance per model and optimiser (cm)"), std::string::npos);
  EXPECT_NE(r.out.find("JT (anneal_adaptive): SA -> SC"), std::string::npos) << r.out;
  r = run_synergy("report " + full + " --csv");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind("table,model,ik", 0), 0u);
  EXPECT_NE(r.out.find("raw_vs_model,,JT,"), std::string::npos);
  r = run_synergy("report " + full + " --json");
  ASSERT_EQ(r.exit_code, 0);
  const json j = json::parse(r.out);
  const archive::ArchiveReader archive(full);
  EXPECT_EQ(j.at("runs"), archive.run_ids().size());
  EXPECT_EQ(j.at("failed"), 0);
  ASSERT_EQ(j.at("distances").size(), 3u) << r.out;  // SA, SB, SC with JT and the default searcher
  for (const json& d : j.at("distances")) {
    EXPECT_EQ(d.at("ik"), "JT");
    EXPECT_GT(d.at("runs").get<int>(), 0);
    EXPECT_TRUE(d.at("mean_m").is_number()) << r.out;
    EXPECT_LE(d.at("min_m").get<double>(), d.at("mean_m").get<double>());
    EXPECT_LE(d.at("mean_m").get<double>(), d.at("max_m").get<double>());
  }
  ASSERT_FALSE(j.at("raw_vs_model").empty()) << r.out;
  for (const char* table : {"raw_vs_model", "model_sequence"})
    for (const json& c : j.at(table)) {
      EXPECT_TRUE(c.at("change_percent").is_number()) << r.out;
      EXPECT_TRUE(c.at("mean_from_m").is_number());
      EXPECT_TRUE(c.at("mean_to_m").is_number());
      EXPECT_TRUE(c.at("paired").is_number_integer());
    }
  const json& raw = j.at("raw_vs_model");
  const auto sa_sc = std::find_if(raw.begin(), raw.end(), [](const json& c) {
    return c.at("ik") == "JT" && c.at("from") == "SA" && c.at("to") == "SC";
  });
  ASSERT_NE(sa_sc, raw.end()) << r.out;  // the text report's "JT (anneal_adaptive): SA -> SC"
  EXPECT_EQ(sa_sc->at("label"), "JT (anneal_adaptive): SA -> SC");
  EXPECT_EQ(j.at("model_sequence").size(), 2u) << r.out;  // SA -> SB, SB -> SC
  // The sign of the text report: 100·(mean(to)/mean(from) − 1).
  EXPECT_NEAR(sa_sc->at("change_percent").get<double>(),
              100.0 * (sa_sc->at("mean_to_m").get<double>() / sa_sc->at("mean_from_m").get<double>() - 1.0), 1e-9);
  EXPECT_EQ(j.at("fold_fits"), 0);
  EXPECT_TRUE(j.at("transfers").is_array() && j.at("transfers").empty());
  r = run_synergy("report /nonexistent.h5");
  EXPECT_EQ(r.exit_code, 2);
  r = run_synergy("report " + full + " --csv --json");
  EXPECT_EQ(r.exit_code, 2);
}

TEST_F(SweepCli, FiguresRunWithoutAShellAndFollowVersus) {
  if (std::system("/usr/bin/python3 -c 'import h5py, matplotlib' 2>/dev/null") != 0) {
    if (const char* ci = std::getenv("CI"); ci && std::string(ci) == "true")
      FAIL() << "CI needs /usr/bin/python3 with h5py and matplotlib (scripts/setup-debian.sh)";
    GTEST_SKIP() << "/usr/bin/python3 with h5py and matplotlib not available";
  }
  // An archive and a figures folder whose names would run commands if they reached a shell.
  fs::remove("PWNED_A");
  fs::remove("PWNED_B");
  const fs::path hostile = dir_ / "q'$(touch PWNED_A)'";
  fs::create_directories(hostile);
  fs::copy_file(dir_ / "full.h5", hostile / "a.h5", fs::copy_options::overwrite_existing);
  const fs::path plots = dir_ / "p'$(touch PWNED_B)'";
  const auto quote = [](const std::string& arg) {  // for the test's own shell (run_synergy)
    std::string q = "'";
    for (const char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  const auto r = run_synergy("report " + quote((hostile / "a.h5").string()) + " --plots " + quote(plots.string()) +
                             " --versus SB");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists("PWNED_A") || fs::exists("PWNED_B") || fs::exists(dir_ / "PWNED_A"));
  EXPECT_TRUE(fs::exists(plots / "fig4_optimisers.png"));
  EXPECT_NE(r.out.find("speed profiles: SB closer"), std::string::npos) << r.out;  // the figures use --versus
}

TEST_F(SweepCli, SpeedFidelityWithPlotsWritesItsTableAndTheParetoFigure) {
  if (std::system("/usr/bin/python3 -c 'import h5py, matplotlib' 2>/dev/null") != 0) {
    if (const char* ci = std::getenv("CI"); ci && std::string(ci) == "true")
      FAIL() << "CI needs /usr/bin/python3 with h5py and matplotlib (scripts/setup-debian.sh)";
    GTEST_SKIP() << "/usr/bin/python3 with h5py and matplotlib not available";
  }
  const fs::path with = dir_ / "pareto_plots", without = dir_ / "plain_plots";
  fs::remove_all(with);
  fs::remove_all(without);
  const auto r = run_synergy("report " + (dir_ / "full.h5").string() + " --speed-fidelity --plots " + with.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(with / "fig9_speed_pareto.png")) << r.out;
  EXPECT_GT(fs::file_size(with / "fig9_speed_pareto.png"), 1000u);
  // The table the figure reads is the one --speed-fidelity --csv prints: one row per model.
  std::ifstream table(with / "speed_fidelity.csv");
  std::string header, line;
  std::getline(table, header);
  EXPECT_EQ(header.rfind("reaches,model,ik,searcher,", 0), 0u) << header;
  int rows = 0;
  while (std::getline(table, line)) rows += line.rfind("fitted,", 0) == 0 ? 1 : 0;
  EXPECT_EQ(rows, 3);  // SA, SB, SC with JT
  // Without --speed-fidelity neither the table (it reads every synthesis) nor the figure.
  const auto plain = run_synergy("report " + (dir_ / "full.h5").string() + " --plots " + without.string());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_FALSE(fs::exists(without / "speed_fidelity.csv"));
  EXPECT_FALSE(fs::exists(without / "fig9_speed_pareto.png"));
}

TEST_F(SweepCli, PlotsLookForTheFigureScriptOnlyInSynergyScriptsDirWhenItIsSet) {
  // An explicit folder never falls back to the installed or the source tree's copy.
  const auto r = run_synergy("report " + (dir_ / "full.h5").string() + " --plots " + (dir_ / "no_script").string(),
                             "SYNERGY_SCRIPTS_DIR=/nonexistent/scripts");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--plots: figure script not found: /nonexistent/scripts/plot_results.py ($SYNERGY_SCRIPTS_DIR)"),
            std::string::npos)
      << r.err;
}

TEST_F(SweepCli, AnUnknownInstructionSetEndsTheSweepInOneLineBeforeAnyRun) {
  const std::string out = (dir_ / "simd.h5").string();
  const auto r = run_synergy("sweep " + study() + " --out " + out, "SYNERGY_SIMD=neon9");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("SYNERGY_SIMD"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out) || fs::exists(out + ".runs"));
  // The scalar path needs no instruction set, and the same sweep in batches on the generic one
  // (every x86-64 has it) gives the uninterrupted sweep's runs: lanes are the same on every set.
  EXPECT_EQ(run_synergy("sweep " + study() + " --evaluation scalar --dry-run --out " + out, "SYNERGY_SIMD=neon9")
                .exit_code,
            0);
  const std::string generic = (dir_ / "generic.h5").string();
  ASSERT_EQ(run_synergy("sweep " + study() + " --out " + generic, "SYNERGY_SIMD=generic").exit_code, 0);
  expect_same_as_full(generic);
}

TEST_F(SweepCli, UnderAnMpiLauncherWithoutMpiTheSweepRefuses) {
  // What mpirun (OpenMPI) or srun (a Slurm step) sets in every rank's environment.
  for (const char* env : {"OMPI_COMM_WORLD_SIZE=4", "SLURM_STEP_NUM_TASKS=2", "PMIX_SIZE=3"}) {
    const std::string out = (dir_ / "refused.h5").string();
    const auto r = run_synergy("sweep " + study() + " --out " + out, env);
    EXPECT_EQ(r.exit_code, 2) << env << ": " << r.err;
    EXPECT_NE(r.err.find("MPI ranks without --mpi"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out) || fs::exists(out + ".runs")) << env;
  }
  // One rank is no distributed launch.
  EXPECT_EQ(run_synergy("sweep " + study() + " --dry-run --out " + (dir_ / "one.h5").string(), "OMPI_COMM_WORLD_SIZE=1")
                .exit_code,
            0);
}

TEST_F(SweepCli, DryRunListsTheRunsAndWritesNothing) {
  const std::string out = (dir_ / "dry.h5").string();
  auto r = run_synergy("sweep " + study() + " --out " + out + " --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(out) || fs::exists(out + ".runs") || fs::exists(out + ".lock"));
  // 4 motions x 3 models, 160 evaluations each, none committed.
  EXPECT_NE(r.out.find("# 12 runs, 1920 evaluations budgeted; 0 already in"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("P01_trial1_target1.SA.JT.anneal_adaptive.s1"), std::string::npos) << r.out;
  // Against the finished archive every run is committed: what --resume would skip.
  r = run_synergy("sweep " + study() + " --out " + (dir_ / "full.h5").string() + " --dry-run");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("12 already in"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(", 0 evaluations to do"), std::string::npos) << r.out;
}

TEST_F(SweepCli, ExportWritesTheSynthesisedMotionAsBvh) {
  const archive::ArchiveReader full((dir_ / "full.h5").string());
  const std::string run = full.run_ids().front();
  const std::string bvh = (dir_ / "run.bvh").string();
  auto r = run_synergy("export " + (dir_ / "full.h5").string() + " " + run + " --bvh " + bvh);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(bvh));
  r = run_synergy("inspect " + bvh);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_synergy("inspect --json " + bvh);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("file"), bvh);
  EXPECT_EQ(j.at("format"), "BVH");
  EXPECT_EQ(j.at("frames"), full.run(run).syntheses.front().motion.frames()) << r.out;
  EXPECT_TRUE(j.at("rate_hz").is_number());
  EXPECT_TRUE(j.at("duration_s").is_number());
  const json& skeleton = j.at("skeleton");
  EXPECT_TRUE(skeleton.at("joints").is_number_integer());
  ASSERT_TRUE(skeleton.at("joint_names").is_array());
  EXPECT_EQ(skeleton.at("joint_names").size(), skeleton.at("joints").get<std::size_t>());
  EXPECT_TRUE(skeleton.at("metres_per_unit").is_number());
  const json& arm = j.at("arm");
  EXPECT_TRUE(arm.at("side") == "right" || arm.at("side") == "left") << r.out;
  ASSERT_TRUE(arm.at("roles").is_object());
  EXPECT_FALSE(arm.at("roles").empty()) << r.out;
  for (const auto& [role, joint] : arm.at("roles").items()) EXPECT_TRUE(joint.is_string()) << role;
  EXPECT_TRUE(arm.at("lacking_roles").is_array());
  EXPECT_TRUE(arm.at("dof_joints").is_array());
  r = run_synergy("export " + (dir_ / "full.h5").string() + " no_such_run --bvh " + bvh);
  EXPECT_EQ(r.exit_code, 2);
}

TEST_F(SweepCli, BadStudyFilesAreOneLineErrorsWithExitCode2) {
  const std::string bad = (dir_ / "bad.toml").string();
  std::ofstream(bad) << "[study]\nname = \"x\"\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\n[fit]\nbudgte = 1\n";
  const auto r = run_synergy("sweep " + bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.toml:7: fit.budgte: unknown key"), std::string::npos) << r.err;
}

TEST_F(SweepCli, BudgetAndLimitOverrideTheStudyAndAreRecorded) {
  const std::string out = (dir_ / "small.h5").string();
  const auto r = run_synergy("sweep " + study() + " --out " + out + " --quiet --limit 2 --budget 40");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2 motions in 2 training groups (motion), 6 runs, budget 40 evaluations"), std::string::npos) << r.err;
  const archive::ArchiveReader a(out);
  ASSERT_EQ(a.run_ids().size(), 6u);
  for (const std::string& id : a.run_ids()) EXPECT_LE(a.summary(id).evaluations, 40 + 8) << id;  // one generation over at most
  EXPECT_NE(a.provenance().resolved_config.find("budget = 40"), std::string::npos);
  EXPECT_NE(a.provenance().resolved_config.find("limit = 2"), std::string::npos);
  EXPECT_EQ(run_synergy("sweep " + study() + " --budget 0").exit_code, 2);
  const std::string seeded = (dir_ / "seeded.h5").string();
  const auto s = run_synergy("sweep " + study() + " --out " + seeded + " --quiet --limit 1 --budget 40 --seeds 4,7");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const archive::ArchiveReader b(seeded);
  ASSERT_EQ(b.run_ids().size(), 6u);  // 1 motion × 3 models × 2 seeds
  EXPECT_TRUE(b.has_run(b.run_ids().front().substr(0, b.run_ids().front().rfind(".s")) + ".s7"));
  EXPECT_EQ(run_synergy("sweep " + study() + " --seeds 1,x").exit_code, 2);
}

TEST_F(SweepCli, AGeneralisationStudyKilledDuringItsTransfersResumesToTheSameArchive) {
  const std::string file = (dir_ / "generalise.toml").string();
  std::ofstream(file) << "[study]\nname = \"g\"\nseed = 3\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\n"
                         "targets = [1, 4, 9]\n[fit]\nbudget = 60\npopulation = 6\n[generalise]\n"
                         "schemes = [\"leave_one_target_out\", \"nearest_target\"]\n[sweep]\nmodels = [\"SA\", \"SC\"]\n";
  const std::string full = (dir_ / "g_full.h5").string(), killed = (dir_ / "g_killed.h5").string();
  auto r = run_synergy("sweep " + file + " --out " + full + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("6 per-motion fits (budget 60), 3 folds with 6 fold fits, then 12 transfers"), std::string::npos) << r.err;
  // 12 fits, then the kill at the 15th run commit: in the middle of the transfers.
  r = run_synergy("sweep " + file + " --out " + killed + " --quiet", "SYNERGY_ARCHIVE_KILL_AT=run:renamed:15");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(archive::committed_run_ids(archive::runs_folder(killed)).size(), 15u);
  r = run_synergy("sweep " + file + " --out " + killed + " --quiet --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const archive::ArchiveReader a(full), b(killed);
  ASSERT_EQ(a.run_ids().size(), 24u);
  ASSERT_EQ(b.run_ids(), a.run_ids());
  int transfers = 0;
  for (const std::string& id : a.run_ids()) {
    const archive::RunRecord x = a.run(id), y = b.run(id);
    EXPECT_EQ(x.best_distance, y.best_distance) << id;
    EXPECT_EQ(x.best_parameters, y.best_parameters) << id;
    transfers += x.cell.role == archive::RunRole::Transfer;
  }
  EXPECT_EQ(transfers, 12);
  r = run_synergy("report " + full);
  EXPECT_NE(r.out.find("generalisation: parameters applied to held-out motions"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("leave_one_target_out"), std::string::npos);
}

}  // namespace
}  // namespace synergy
