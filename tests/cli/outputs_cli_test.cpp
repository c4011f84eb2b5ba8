// Issue 26, "an archive that nothing overwrites", as a user meets it: no command writes over a
// file it reads (the archive, anything in ARCHIVE.runs/, ARCHIVE.lock, a study, a capture, a
// chain), an existing output is replaced only with --force, a planted symbolic link is never
// written through, an input that is a FIFO is refused at once, names in CSV outputs are quoted,
// and `report --plots FILE` is bad input. Every test checks the protected bytes afterwards.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli_support.hpp"
#include "tests/test_support.hpp"
#include <synergy/archive/archive.hpp>
#include "tests/archive/archive_fixtures.hpp"

namespace synergy {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::run_synergy;
using testing::TempDir;

const std::string kRun = "SC.DLS.annealer.captured-1.s1";

std::string bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// An archive with one fitted run (kRun) and one failed run whose model name holds a comma and
/// quotes, consolidated; ARCHIVE.runs/ keeps its committed files.
std::string make_archive(const TempDir& dir, const std::string& name) {
  const std::string archive = dir.file(name);
  const std::string folder = archive::runs_folder(archive);
  archive::commit_provenance(folder, archive::current_provenance(), testing::no_sync());
  archive::commit_motion(folder, {"captured-1", testing::captured_motion(1, 120)}, testing::no_sync());
  archive::commit_run(folder, testing::real_run(kRun, 1, 120, 6), testing::no_sync());
  archive::RunRecord odd;
  odd.run_id = "odd.JT.annealer.captured-1.s1";
  odd.cell = {"M,\"x\"", "JT", "annealer", "captured-1", 1, archive::RunRole::Fit, {}, {}};
  odd.status = archive::RunStatus::Failed;
  odd.message = "numerical failure at frame 3";
  odd.model = "M,\"x\"";
  odd.ik = "JT";
  archive::commit_run(folder, odd, testing::no_sync());
  archive::merge_archive(archive, {}, testing::no_sync());
  return archive;
}

/// Exit code 2, one line on standard error that contains `what`.
void expect_refused(const CommandResult& r, const std::string& what, const std::string& command) {
  EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << command << "\n" << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << command << "\n" << r.err;
}

class OutputsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    archive_ = make_archive(dir_, "A.h5");
    archive_bytes_ = bytes(archive_);
    run_file_ = archive::run_file(archive::runs_folder(archive_), kRun);
    run_bytes_ = bytes(run_file_);
  }
  void expect_archive_intact() const {
    EXPECT_EQ(bytes(archive_), archive_bytes_) << "the archive was changed";
    EXPECT_EQ(bytes(run_file_), run_bytes_) << "a committed run file was changed";
  }
  TempDir dir_{"cli-outputs"};
  std::string archive_, archive_bytes_, run_file_, run_bytes_;
};

TEST_F(OutputsCli, NoCommandWritesOverTheArchiveItReads) {
  for (const std::string& force : {std::string(), std::string(" --force")}) {
    for (const std::string& c : {"export " + archive_ + " " + kRun + " --csv " + archive_,
                                 "export " + archive_ + " " + kRun + " --bvh " + archive_,
                                 "export " + archive::runs_folder(archive_) + " " + kRun + " --csv " + archive_,
                                 "replay " + archive_ + " " + kRun + " --out " + archive_,
                                 "report " + archive_ + " --speed-csv " + archive_}) {
      const CommandResult r = run_synergy(c + force);
      expect_refused(r, ": is the archive this command reads (", c + force);
      expect_archive_intact();
    }
  }
  const std::string c = "export " + archive_ + " " + kRun + " --csv " + archive_;
  EXPECT_EQ(run_synergy(c).err, "synergy: export: --csv " + archive_ + ": is the archive this command reads (" +
                                    archive_ + "); choose another output\n");
}

TEST_F(OutputsCli, NoOutputLandsInTheRunsFolderOrOnTheLock) {
  const std::string folder = archive::runs_folder(archive_);
  const std::string lock = archive::lock_file(archive_);
  const std::string fresh = folder + "/new.csv";
  for (const std::string& c : {"export " + archive_ + " " + kRun + " --csv " + run_file_ + " --force",
                               "export " + archive_ + " " + kRun + " --bvh " + fresh,
                               "replay " + archive_ + " " + kRun + " --out " + folder + "/../" +
                                   fs::path(folder).filename().string() + "/x.csv",
                               "report " + archive_ + " --plots " + folder + " --force"}) {
    expect_refused(run_synergy(c), "the archive's runs folder (" + folder + "); choose another output", c);
    expect_archive_intact();
  }
  EXPECT_FALSE(fs::exists(fresh));
  // The lock, absent (by its path) or present (by its inode, here through a symlink).
  std::string c = "export " + archive_ + " " + kRun + " --csv " + lock;
  expect_refused(run_synergy(c), "is the archive's lock file (", c);
  EXPECT_FALSE(fs::exists(lock));
  std::ofstream(lock).flush();
  fs::create_symlink(lock, dir_.file("lock-link.csv"));
  c = "export " + archive_ + " " + kRun + " --csv " + dir_.file("lock-link.csv") + " --force";
  expect_refused(run_synergy(c), "is the archive's lock file (", c);
  EXPECT_EQ(bytes(lock), "");
  EXPECT_TRUE(fs::is_symlink(dir_.file("lock-link.csv")));
}

TEST_F(OutputsCli, AnArchiveReadThroughALinkProtectsTheRunsBesideItsTarget) {
  const std::string alias = dir_.file("alias.h5");
  fs::create_symlink(archive_, alias);
  const std::string folder = archive::runs_folder(archive_);
  const std::string fresh = folder + "/new.csv";
  const std::string c = "export " + alias + " " + kRun + " --csv " + fresh;
  expect_refused(run_synergy(c), "the archive's runs folder (" + folder + "); choose another output", c);
  EXPECT_FALSE(fs::exists(fresh));
  expect_archive_intact();
}

TEST_F(OutputsCli, NoOutputIsAnotherFileTheCommandReads) {
  // A capture, a chain and a study, each given back as the output.
  const std::string capture = dir_.file("m.csv");
  ASSERT_EQ(run_synergy("synthesize --target 0.45,-0.15,0.05 --start-deg 0,0,10,10,0,80,0 --frames 60 --out " + capture)
                .exit_code,
            0);
  const std::string capture_bytes = bytes(capture);
  const std::string chain = (testing::source_dir() / "datasets/example/arm.chain").string();
  fs::copy_file(chain, dir_.file("arm.chain"));
  const std::string chain_bytes = bytes(dir_.file("arm.chain"));
  std::ofstream(dir_.file("study.toml")) << "[study]\nname = \"o\"\nseed = 3\n[[sources]]\nformat = \"csv\"\n"
                                            "path = \"m.csv\"\n[fit]\nbudget = 20\n[sweep]\nmodels = [\"SA\"]\n";
  const std::string study_bytes = bytes(dir_.file("study.toml"));
  for (const std::string& c : {"convert " + capture + " " + capture + " --force",
                               "fit --motion " + capture + " --budget 20 --archive " + capture,
                               "synthesize --chain " + dir_.file("arm.chain") +
                                   " --target 0.45,-0.15,0.05 --force --out " + dir_.file("arm.chain"),
                               "sweep " + dir_.file("study.toml") + " --out " + dir_.file("study.toml"),
                               "sweep " + dir_.file("study.toml") + " --out " + capture}) {
    expect_refused(run_synergy(c), "reads (", c);
  }
  EXPECT_EQ(bytes(capture), capture_bytes);
  EXPECT_EQ(bytes(dir_.file("arm.chain")), chain_bytes);
  EXPECT_EQ(bytes(dir_.file("study.toml")), study_bytes);
  EXPECT_FALSE(fs::exists(capture + ".runs"));
  // One file given as two outputs.
  const std::string c =
      "export " + archive_ + " " + kRun + " --bvh " + dir_.file("x.out") + " --csv " + dir_.file("x.out");
  expect_refused(run_synergy(c), "is also the --bvh output", c);
  EXPECT_FALSE(fs::exists(dir_.file("x.out")));
}

TEST_F(OutputsCli, AnExistingOutputIsReplacedOnlyWithForce) {
  const std::string out = dir_.file("x.csv");
  const std::string bvh = dir_.file("x.bvh");
  const std::string page = dir_.file("x.html");
  std::ofstream(dir_.file("synergy-viewer.js")) << "window.viewerLoaded = 1;";
  const std::string viewer = "SYNERGY_VIEWER_DIR=" + dir_.path().string();
  struct Case {
    std::string command, output, env;
  };
  const Case cases[] = {{"export " + archive_ + " " + kRun + " --csv " + out, out, ""},
                        {"export " + archive_ + " " + kRun + " --bvh " + bvh, bvh, ""},
                        {"replay " + archive_ + " " + kRun + " --out " + out, out, ""},
                        {"report " + archive_ + " --speed-csv " + out, out, ""},
                        {"view " + archive_ + " --out " + page, page, viewer},
                        {"convert " + bvh + " " + out, out, ""},
                        {"synthesize --target 0.45,-0.15,0.05 --frames 30 --out " + out, out, ""},
                        {"dataset generate --subjects 1 --repetitions 1 --out " + out, out, ""}};
  ASSERT_EQ(run_synergy("export " + archive_ + " " + kRun + " --bvh " + bvh + " --bvh-format points").exit_code, 0);
  const std::string bvh_bytes = bytes(bvh);
  for (const Case& c : cases) {
    const bool input_bvh = c.command.rfind("convert ", 0) == 0;
    if (c.output != bvh || !input_bvh) std::ofstream(c.output) << "keep me";
    const std::string before = bytes(c.output);
    const CommandResult r = run_synergy(c.command, c.env);
    expect_refused(r, c.output + ": exists already; pass --force to replace it", c.command);
    EXPECT_EQ(bytes(c.output), before) << c.command;
    const CommandResult f = run_synergy(c.command + " --force", c.env);
    EXPECT_EQ(f.exit_code, 0) << c.command << " --force\n" << f.err;
    EXPECT_NE(bytes(c.output), before) << c.command << " --force";
    if (c.output == bvh) {
      // Put the points BVH back for the convert case.
      fs::remove(bvh);
      ASSERT_EQ(run_synergy("export " + archive_ + " " + kRun + " --bvh " + bvh + " --bvh-format points").exit_code, 0);
      EXPECT_EQ(bytes(bvh), bvh_bytes);
    }
  }
  expect_archive_intact();
  // Nothing but the outputs is left in the folder: no temporary file.
  for (const auto& e : fs::directory_iterator(dir_.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(OutputsCli, APlantedSymlinkIsNeverWrittenThrough) {
  const std::string victim = dir_.file("victim.txt");
  std::ofstream(victim) << "precious";
  const std::string out = dir_.file("out.csv");
  fs::create_symlink(victim, out);
  // Links at the names the temporary had (OUT.tmp.<pid>) for the next few hundred pids.
  for (pid_t p = ::getpid(); p < ::getpid() + 400; ++p) fs::create_symlink(victim, out + ".tmp." + std::to_string(p));
  const std::string c = "export " + archive_ + " " + kRun + " --csv " + out;
  expect_refused(run_synergy(c), "exists already; pass --force to replace it", c);
  EXPECT_EQ(bytes(victim), "precious");
  CommandResult r = run_synergy(c + " --force");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(bytes(victim), "precious");
  EXPECT_FALSE(fs::is_symlink(out));
  EXPECT_EQ(bytes(out).rfind("frame,time_s,", 0), 0u);
  // A dangling link at the output: refused without --force, its target never created.
  const std::string absent = dir_.file("absent.txt");
  fs::create_symlink(absent, dir_.file("dangling.csv"));
  r = run_synergy("export " + archive_ + " " + kRun + " --csv " + dir_.file("dangling.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(fs::exists(absent));
  // The same in a figures folder: the figures replace planted links, never write through them.
  fs::create_directories(dir_.file("plots"));
  fs::create_symlink(victim, dir_.file("plots/speed_series.csv"));
  fs::create_symlink(victim, dir_.file("plots/fig3_models.png"));
  r = run_synergy("report " + archive_ + " --plots " + dir_.file("plots"));
  expect_refused(r, "is a folder that is not empty; pass --force", "report --plots");
  EXPECT_EQ(bytes(victim), "precious");
}

/// Runs `synergy ARGS` under `timeout 1`: exit code 124 means it blocked.
CommandResult run_with_timeout(const std::string& args) {
  const std::string err =
      std::string(::testing::TempDir()) + "synergy_outputs_stderr_" + std::to_string(::getpid()) + ".txt";
  CommandResult r;
  const std::string cmd = "timeout 1 " + std::string(SYNERGY_EXE) + " " + args + " 2>" + err;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  for (size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;) r.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = bytes(err);
  return r;
}

TEST_F(OutputsCli, AFifoGivenAsAnInputIsRefusedWithinASecond) {
  for (const char* name : {"study.toml", "m.csv", "m.bvh", "arm.chain", "src.csv"})
    ASSERT_EQ(::mkfifo(dir_.file(name).c_str(), 0600), 0) << name;
  std::ofstream(dir_.file("source.toml")) << "[study]\nname = \"o\"\n[[sources]]\nformat = \"csv\"\n"
                                             "path = \"src.csv\"\n[fit]\nbudget = 20\n";
  for (const auto& [c, fifo] : std::initializer_list<std::pair<std::string, std::string>>{
           {"sweep " + dir_.file("study.toml") + " --dry-run", dir_.file("study.toml")},
           {"sweep " + dir_.file("source.toml") + " --dry-run", dir_.file("src.csv")},
           {"inspect " + dir_.file("m.bvh"), dir_.file("m.bvh")},
           {"fit --motion " + dir_.file("m.csv") + " --budget 20", dir_.file("m.csv")},
           {"synthesize --chain " + dir_.file("arm.chain") + " --target 0.4,0,0", dir_.file("arm.chain")}}) {
    const auto start = std::chrono::steady_clock::now();
    const CommandResult r = run_with_timeout(c);
    EXPECT_NE(r.exit_code, 124) << c << ": blocked on the FIFO";
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1)) << c;
    // The reader's line (sweep prints its study's name first; fit's format check names no FIFO).
    EXPECT_EQ(r.exit_code, 2) << c << "\n" << r.err;
    EXPECT_NE(r.err.find("synergy: " + fifo + ": "), std::string::npos) << c << "\n" << r.err;
    if (c.rfind("fit ", 0) != 0) {
      EXPECT_NE(r.err.find(fifo + ": is a FIFO, expected a regular file\n"), std::string::npos) << c << "\n" << r.err;
    }
  }
}

TEST_F(OutputsCli, ReportCsvQuotesNamesWithCommasAndQuotes) {
  const CommandResult r = run_synergy("report " + archive_ + " --csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\ndistance,\"M,\"\"x\"\"\",JT,annealer,0,1,"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\ndistance,SC,DLS,annealer,1,0,"), std::string::npos) << r.out;
}

TEST_F(OutputsCli, PlotsOnAFileIsBadInput) {
  const std::string file = dir_.file("figures");
  std::ofstream(file) << "not a folder";
  const std::string c = "report " + archive_ + " --plots " + file;
  for (const std::string& force : {std::string(), std::string(" --force")}) {
    const CommandResult r = run_synergy(c + force);
    expect_refused(r, "--plots " + file + ": is a file, expected a folder", c + force);
    EXPECT_EQ(bytes(file), "not a folder");
  }
}

TEST_F(OutputsCli, ASignalRemovesTheTemporariesAndEndsTheCommandByThatSignal) {
  // A figure script that takes its time: the command is stopped while it runs, with its private
  // folder inside the figures folder; the script would write a figure afterwards.
  fs::create_directories(dir_.file("scripts"));
  std::ofstream(dir_.file("scripts/plot_results.py"))
      << "import os, sys, time\nos.makedirs(sys.argv[2], exist_ok=True)\ntime.sleep(3)\n"
         "open(os.path.join(sys.argv[2], 'late.png'), 'w').write('x')\n";
  const std::string plots = dir_.file("plots");
  const std::string scripts_dir = "SYNERGY_SCRIPTS_DIR=" + dir_.file("scripts");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::freopen("/dev/null", "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    ::putenv(const_cast<char*>(scripts_dir.c_str()));
    ::execl(SYNERGY_EXE, SYNERGY_EXE, "report", archive_.c_str(), "--plots", plots.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto staged = [&] {
    std::error_code ec;
    if (!fs::is_directory(plots, ec)) return false;
    for (const auto& e : fs::directory_iterator(plots, ec))
      if (e.path().filename().string().rfind(".synergy-tmp-", 0) == 0) return true;
    return false;
  };
  for (int i = 0; i < 500 && !staged(); ++i) ::usleep(10000);
  ASSERT_TRUE(staged()) << "the figure script never started";
  ::usleep(200000);  // the script runs
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  ::sleep(4);  // past the script's sleep: it was stopped too, and wrote nothing
  EXPECT_TRUE(fs::is_empty(plots)) << "a temporary folder or a late figure was left in " << plots;
  expect_archive_intact();
}

}  // namespace
}  // namespace synergy
