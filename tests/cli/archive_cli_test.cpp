// synergy archive list|merge and synergy replay on archives written through the io API.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include <synergy/archive/archive.hpp>
#include <synergy/archive/hdf5.hpp>
#include "tests/archive/archive_fixtures.hpp"

namespace synergy {
namespace {

using nlohmann::json;
using testing::run_synergy;
using testing::TempDir;

/// An archive with one fitted run, one failed run and the captured motion, consolidated.
std::string make_archive(const TempDir& dir, const std::string& name, bool tamper) {
  const std::string archive = dir.file(name);
  const std::string folder = archive::runs_folder(archive);
  archive::Provenance p = archive::current_provenance();
  p.master_seed = 5;
  archive::commit_provenance(folder, p, testing::no_sync());
  archive::commit_motion(folder, {"captured-1", testing::captured_motion(1, 120)}, testing::no_sync());
  archive::RunRecord ok = testing::real_run("SC.DLS.annealer.captured-1.s1", 1, 120, 6);
  if (tamper) ok.syntheses[0].motion.positions(0, 40) += 1e-7;
  archive::commit_run(folder, ok, testing::no_sync());
  archive::RunRecord failed;
  failed.run_id = "SD.JT.annealer.captured-1.s1";
  failed.cell = {"SD", "JT", "annealer", "captured-1", 1, archive::RunRole::Fit, {}, {}};
  failed.status = archive::RunStatus::Failed;
  failed.message = "numerical failure at frame 3";
  failed.model = "SD";
  failed.ik = "JT";
  archive::commit_run(folder, failed, testing::no_sync());
  archive::merge_archive(archive, {}, testing::no_sync());
  return archive;
}

TEST(CliArchive, ListShowsEveryRunWithCellStatusAndDistance) {
  TempDir dir("cli-list");
  const std::string archive = make_archive(dir, "a.h5", false);
  auto r = run_synergy("archive list " + archive);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("SC.DLS.annealer.captured-1.s1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed"), std::string::npos);
  EXPECT_NE(r.out.find("# 2 runs, 1 motions"), std::string::npos) << r.out;
  r = run_synergy("archive list --json " + archive);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json list = json::parse(r.out);
  EXPECT_EQ(list.at("archive"), archive);
  EXPECT_EQ(list.at("motions"), 1);
  EXPECT_EQ(list.at("provenance").at("master_seed"), 5);
  EXPECT_TRUE(list.at("provenance").at("master_seed").is_number_integer());
  EXPECT_EQ(list.at("provenance").at("ranks"), 0) << "not a distributed sweep";
  EXPECT_EQ(list.at("provenance").at("hosts"), json::array());
  EXPECT_TRUE(list.at("provenance").at("data_root").is_string());
  EXPECT_TRUE(list.at("provenance").at("data_root_origin").is_string());
  const json& runs = list.at("runs");
  ASSERT_TRUE(runs.is_array());
  ASSERT_EQ(runs.size(), 2u) << r.out;
  const auto run = [&](const std::string& id) {
    for (const json& x : runs)
      if (x.at("run_id") == id) return x;
    ADD_FAILURE() << id << " missing in " << r.out;
    return json::object();
  };
  const json failed = run("SD.JT.annealer.captured-1.s1");
  EXPECT_EQ(failed.value("status", ""), "failed");
  EXPECT_EQ(failed.value("message", ""), "numerical failure at frame 3");
  EXPECT_EQ(failed.value("cell", json::object()).value("model", ""), "SD");
  const json ok = run("SC.DLS.annealer.captured-1.s1");
  EXPECT_EQ(ok.value("status", ""), "ok");
  ASSERT_TRUE(ok.contains("best_distance_m") && ok.contains("cell"));
  EXPECT_TRUE(ok.at("best_distance_m").is_number());
  EXPECT_GT(ok.at("best_distance_m").get<double>(), 0.0);
  EXPECT_EQ(ok.value("wall_time_s", 0.0), 2.25);
  EXPECT_EQ(ok.at("evaluations"), 600);
  EXPECT_EQ(ok.at("cell").at("ik"), "DLS");
  EXPECT_EQ(ok.at("cell").at("seed"), 1001);
  EXPECT_EQ(ok.at("cell").at("group"), "per_motion");
  r = run_synergy("archive list " + dir.file("absent.h5"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no archive"), std::string::npos) << r.err;
}

TEST(CliArchive, AFolderThatIsNoArchiveIsRefusedNotListedEmpty) {
  TempDir dir("cli_not_archive");
  const auto r = run_synergy("archive list " + dir.path().string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("not an archive's runs folder"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

// synergy view: the page of an archive with the viewer bundle found through SYNERGY_VIEWER_DIR (a
// stand-in script: the real bundle and the browser are scripts/check_viewer.sh's), written
// atomically, refused with one line when the selection or the file name is wrong.
TEST(CliArchive, ViewWritesOnePageAndRefusesBadSelections) {
  TempDir dir("cli_view");
  const std::string archive = make_archive(dir, "view.h5", false);
  std::ofstream(dir.file("synergy-viewer.js")) << "window.viewerLoaded = 1;";
  const std::string env = "SYNERGY_VIEWER_DIR=" + dir.path().string();
  auto r = run_synergy("view " + archive + " --out " + dir.file("page.html"), env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 runs, 1 syntheses, 1 captured motions"), std::string::npos) << r.out;
  std::ifstream in(dir.file("page.html"));
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("window.viewerLoaded = 1;"), std::string::npos);
  EXPECT_NE(html.find("SC.DLS.annealer.captured-1.s1"), std::string::npos);
  for (const std::string& bad : {"view " + archive + " --out " + dir.file("p.txt"),
                                 "view " + archive + " no_such_run --out " + dir.file("p.html"),
                                 "view " + archive + " --model SB --out " + dir.file("p.html"),
                                 "view " + archive + " --max-runs 1 --out " + dir.file("p.html"),
                                 "view " + archive + " --max-mb 0.001 --out " + dir.file("p.html")}) {
    r = run_synergy(bad, env);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("p.html"))) << bad;
  }
  r = run_synergy("view " + archive + " --out " + dir.file("p.html"), "SYNERGY_VIEWER_DIR=" + dir.file("none"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the viewer bundle synergy-viewer.js was not found"), std::string::npos) << r.err;
}

TEST(CliArchive, ReplayIsBitIdenticalAndFailsOnADifference) {
  TempDir dir("cli-replay");
  auto r = run_synergy("replay " + make_archive(dir, "a.h5", false) + " SC.DLS.annealer.captured-1.s1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("bit-identical"), std::string::npos) << r.out;
  r = run_synergy("replay --json " + dir.file("a.h5") + " SC.DLS.annealer.captured-1.s1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json replay = json::parse(r.out);
  EXPECT_EQ(replay.at("run_id"), "SC.DLS.annealer.captured-1.s1");
  EXPECT_TRUE(replay.at("max_position_diff_m").is_number()) << r.out;
  EXPECT_EQ(replay.at("max_position_diff_m").get<double>(), 0.0) << r.out;
  EXPECT_EQ(replay.at("bit_identical"), true);
  EXPECT_EQ(replay.at("ok"), true);
  ASSERT_TRUE(replay.at("syntheses").is_array());
  ASSERT_FALSE(replay.at("syntheses").empty());
  for (const json& s : replay.at("syntheses")) {
    EXPECT_EQ(s.at("max_position_diff_m").get<double>(), 0.0) << r.out;
    EXPECT_EQ(s.at("bit_identical"), true);
    EXPECT_EQ(s.at("motion_id"), "captured-1");
    EXPECT_TRUE(s.at("distance_m").is_number()) << r.out;  // the captured motion is in the archive
  }
  r = run_synergy("replay " + make_archive(dir, "t.h5", true) + " SC.DLS.annealer.captured-1.s1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("differs from the stored motion by 1e-07 m"), std::string::npos) << r.err;
  r = run_synergy("replay " + dir.file("a.h5") + " SD.JT.annealer.captured-1.s1");
  EXPECT_EQ(r.exit_code, 2);  // a failed run stores no motion
  EXPECT_NE(r.err.find("numerical failure at frame 3"), std::string::npos) << r.err;
  r = run_synergy("replay " + dir.file("a.h5") + " nope");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(CliArchive, MergeTakesFoldersFromOtherMachines) {
  TempDir dir("cli-merge");
  const std::string archive = make_archive(dir, "a.h5", false);
  const std::string other = dir.file("other.runs");
  archive::commit_run(other, testing::real_run("extra-run", 0, 40, 2), testing::no_sync());
  auto r = run_synergy("archive merge " + archive + " --from " + other);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 runs, 1 motions"), std::string::npos) << r.out;
  EXPECT_EQ(archive::ArchiveReader(archive).run_ids().size(), 3u);
  r = run_synergy("archive merge " + archive + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json merged = json::parse(r.out);
  EXPECT_EQ(merged.at("archive"), archive);
  EXPECT_EQ(merged.at("runs"), 3) << r.out;
  EXPECT_EQ(merged.at("motions"), 1);
  EXPECT_TRUE(merged.at("duplicate_runs").is_number_integer());
  EXPECT_TRUE(merged.at("sources").is_array());
  EXPECT_TRUE(merged.at("seconds").is_number());
  r = run_synergy("archive merge " + archive + " --from " + dir.file("missing.runs"));
  EXPECT_EQ(r.exit_code, 2);
}

TEST(CliArchive, MergeKilledBeforeItsRenameLeavesTheOldArchiveIntact) {
  TempDir dir("cli-kill");
  const std::string archive = make_archive(dir, "a.h5", false);
  archive::commit_run(archive::runs_folder(archive), testing::real_run("late-run", 0, 40, 2), testing::no_sync());
  // The environment hook makes the process SIGKILL itself between writing and renaming.
  const std::string cmd = "env SYNERGY_ARCHIVE_KILL_AT=merge:written:1 " + std::string(SYNERGY_EXE) +
                          " archive merge " + archive + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  EXPECT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the merge was not interrupted";
  {
    const archive::h5::File f = archive::h5::File::open_read(archive);  // still the previous, complete archive
    EXPECT_EQ(f.open_group("runs").children().size(), 2u);
  }
  auto r = run_synergy("archive merge " + archive);  // removes the dead merge's temporary file
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 runs"), std::string::npos) << r.out;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_NE(e.path().filename().string().rfind(".tmp~", 0), 0u) << e.path();
}

}  // namespace
}  // namespace synergy
