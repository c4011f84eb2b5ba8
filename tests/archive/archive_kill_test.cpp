// Crash safety of the archive: a child process writes a study through ArchiveWriter and is
// SIGKILLed at injected points around each commit and at random moments; after every kill the
// archive must open, hold only complete runs, and a resumed writer must finish the study so that
// the merged archive holds exactly the uninterrupted result.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>
#include <thread>

#include "archive_fixtures.hpp"
#include <synergy/archive/archive.hpp>

namespace synergy::archive {
namespace {

using synergy::testing::TempDir;
namespace fs = std::filesystem;

constexpr int kRuns = 6;

const std::vector<RunRecord>& expected_runs() {
  static const std::vector<RunRecord> runs = [] {
    std::vector<RunRecord> r;
    for (int i = 0; i < kRuns; ++i) r.push_back(synergy::testing::real_run("k" + std::to_string(10 + i), i % 3, 50, 5));
    return r;
  }();
  return runs;
}

const std::vector<ReferenceMotion>& expected_motions() {
  static const std::vector<ReferenceMotion> motions = [] {
    std::vector<ReferenceMotion> m;
    for (int v = 0; v < 3; ++v)
      m.push_back({"captured-" + std::to_string(v), synergy::testing::captured_motion(v, 50)});
    return m;
  }();
  return motions;
}

/// The study as a sweep would run it: resume, skip what is committed, submit the rest, finish.
[[noreturn]] void child_study(const std::string& archive, const std::string& kill_step, int kill_at, bool sync) {
  try {
    if (!kill_step.empty())
      set_archive_fault_hook([kill_step, kill_at, seen = 0](std::string_view step) mutable {
        if (step == kill_step && ++seen == kill_at) raise(SIGKILL);
      });
    ArchiveWriterOptions options;
    options.resume = true;
    options.queue_capacity = 2;
    options.commit.sync = sync;
    Provenance p = current_provenance();
    p.master_seed = 99;
    ArchiveWriter writer(archive, p, options);
    for (int i = 0; i < kRuns; ++i) {
      writer.add_motion(expected_motions()[static_cast<size_t>(i % 3)]);
      const RunRecord& r = expected_runs()[static_cast<size_t>(i)];
      if (!writer.is_committed(r.run_id)) writer.submit(r);
    }
    writer.finish();
    _exit(0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "child study failed: %s\n", e.what());
    _exit(3);
  } catch (...) {
    _exit(4);
  }
}

/// Runs the child; kills it after `kill_after` unless negative. Returns the wait status. Without
/// `sync` nothing is fsync'd, which a SIGKILL cannot tell apart (the kernel keeps written pages);
/// fsync only matters when the machine itself goes down.
int run_child(const std::string& archive, const std::string& kill_step, int kill_at, bool sync = true,
              std::chrono::microseconds kill_after = std::chrono::microseconds(-1)) {
  // Build the expected records before forking so the child spends its time writing.
  (void)expected_runs();
  (void)expected_motions();
  const pid_t pid = fork();
  if (pid == 0) child_study(archive, kill_step, kill_at, sync);
  if (kill_after.count() >= 0) {
    std::this_thread::sleep_for(kill_after);
    kill(pid, SIGKILL);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

bool killed(int status) { return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL; }
bool succeeded(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

/// The archive (file and/or folder) opens and every run and motion it lists is complete and equal
/// to what the study produces. Returns the number of runs visible.
int check_consistent(const std::string& archive) {
  if (!fs::exists(archive) && !fs::exists(runs_folder(archive))) return 0;
  const ArchiveReader reader(archive);
  std::set<std::string> ids;
  for (const RunRecord& r : expected_runs()) ids.insert(r.run_id);
  const std::vector<std::string> listed = reader.run_ids();
  for (const std::string& id : listed) {
    EXPECT_TRUE(ids.count(id)) << "unexpected run " << id;
    const auto it = std::find_if(expected_runs().begin(), expected_runs().end(),
                                 [&](const RunRecord& r) { return r.run_id == id; });
    if (it != expected_runs().end()) synergy::testing::expect_same_run(reader.run(id), *it);
  }
  for (const std::string& id : reader.motion_ids()) {
    const ReferenceMotion m = reader.motion(id);
    EXPECT_EQ(m.motion.frames(), 50) << id;
  }
  return static_cast<int>(listed.size());
}

/// After a complete study: the merged archive file alone holds every run, and no temporary remains.
void check_complete(const TempDir& dir, const std::string& archive) {
  ASSERT_TRUE(fs::is_regular_file(archive));
  {
    const h5::File f = h5::File::open_read(archive);
    EXPECT_EQ(f.open_group("runs").children().size(), static_cast<size_t>(kRuns));
    EXPECT_EQ(f.open_group("motions").children().size(), 3u);
    EXPECT_EQ(f.attr_uint("master_seed"), 99u);
    EXPECT_FALSE(f.attr_string("end_time").empty());
  }
  EXPECT_EQ(check_consistent(archive), kRuns);
  for (const fs::path& d : {dir.path(), fs::path(runs_folder(archive))})
    for (const auto& e : fs::directory_iterator(d))
      EXPECT_NE(e.path().filename().string().rfind(".tmp~", 0), 0u) << "left behind: " << e.path();
}

TEST(ArchiveKill, KillAtEveryCommitStepLosesOnlyTheRunInFlight) {
  struct Case {
    const char* step;
    int at;
    int runs_after;  // runs committed when the kill hits
  };
  const Case cases[] = {
      {"run:begin", 2, 1},       {"run:open", 2, 1},          {"run:written", 2, 1},       {"run:synced", 2, 1},
      {"run:renamed", 2, 2},     {"run:committed", 2, 2},     {"motion:open", 2, 1},       {"motion:synced", 3, 2},
      {"provenance:open", 1, 0}, {"merge:written", 1, kRuns}, {"merge:renamed", 1, kRuns},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.step) + " #" + std::to_string(c.at));
    TempDir dir("kill-step");
    const std::string archive = dir.file("study.h5");
    ASSERT_TRUE(killed(run_child(archive, c.step, c.at, false)));
    EXPECT_EQ(check_consistent(archive), c.runs_after);
    if (std::string(c.step) == "merge:written") {
      EXPECT_FALSE(fs::exists(archive));
    }
    if (std::string(c.step) == "merge:renamed") {
      EXPECT_TRUE(h5::is_hdf5_file(archive));
    }
    ASSERT_TRUE(succeeded(run_child(archive, "", 0, false)));  // resume
    check_complete(dir, archive);
  }
}

TEST(ArchiveKill, RandomKillsUntilTheStudyCompletes) {
  // How long an uninterrupted study takes here sets the range of kill times: the fastest of three,
  // since one fsync stall on a busy disk can make a single reference many times too long.
  TempDir reference("kill-ref");
  auto span = std::chrono::microseconds::max();
  for (int i = 0; i < 3; ++i) {
    fs::remove_all(reference.path());
    fs::create_directories(reference.path());
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(succeeded(run_child(reference.file("study.h5"), "", 0)));
    span = std::min(span,
                    std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0));
  }
  check_complete(reference, reference.file("study.h5"));

  std::uint64_t state = 0x5eed;
  const auto next = [&] {  // splitmix64
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  int kills = 0;
  // Two studies, and more while no kill has landed (each with a quarter of the range), so that a
  // machine much faster than its reference still has the kills this test is about.
  for (int study = 0; study < 2 || (kills == 0 && study < 8); ++study) {
    if (study >= 2) span = std::max(span / 4, std::chrono::microseconds(1));
    TempDir dir("kill-random");
    const std::string archive = dir.file("study.h5");
    int previous = 0;
    for (int attempt = 0;; ++attempt) {
      SCOPED_TRACE("study " + std::to_string(study) + ", attempt " + std::to_string(attempt));
      const auto after =
          std::chrono::microseconds(static_cast<long>(next() % static_cast<std::uint64_t>(span.count() + 1)));
      const int status = attempt < 6 ? run_child(archive, "", 0, true, after) : run_child(archive, "", 0);
      const int runs = check_consistent(archive);
      EXPECT_GE(runs, previous) << "a kill lost committed runs";
      previous = runs;
      if (succeeded(status)) break;
      ASSERT_TRUE(killed(status));
      ++kills;
    }
    check_complete(dir, archive);
    const ArchiveReader a(archive), b(reference.file("study.h5"));
    EXPECT_EQ(a.run_ids(), b.run_ids());
    for (const std::string& id : a.run_ids()) synergy::testing::expect_same_run(a.run(id), b.run(id));
  }
  EXPECT_GT(kills, 0);
}

}  // namespace
}  // namespace synergy::archive
