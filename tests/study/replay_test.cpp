// Replay of archived runs (study/replay.hpp): bit-identical recomputation from the record alone,
// detection of any stored input that does not match, and an independent numpy implementation.
#include <synergy/study/replay.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <synergy/archive/archive.hpp>
#include <synergy/study/sweep.hpp>
#include <synergy/core/errors.hpp>
#include "archive/archive_fixtures.hpp"
#include "tests/test_support.hpp"

namespace synergy::study {
namespace {

using namespace synergy::archive;
using synergy::testing::TempDir;
namespace fs = std::filesystem;

TEST(Replay, StoredRunReplaysBitIdentically) {
  TempDir dir("replay");
  const std::string archive = dir.file("r.h5");
  const RunRecord run = synergy::testing::real_run("r1", 2, 200);
  ASSERT_EQ(run.syntheses[0].motion.frames(), 200);
  commit_provenance(runs_folder(archive), current_provenance(), synergy::testing::no_sync());
  commit_motion(runs_folder(archive), {"captured-2", synergy::testing::captured_motion(2, 200)},
                synergy::testing::no_sync());
  commit_run(runs_folder(archive), run, synergy::testing::no_sync());
  merge_archive(archive, {}, synergy::testing::no_sync());
  fs::remove_all(runs_folder(archive));
  const ArchiveReader reader(archive);
  const RunRecord stored = reader.run("r1");
  const ReferenceMotion captured = reader.motion("captured-2");
  const ReplayResult r =
      replay_run(stored, [&](const std::string& id) { return id == captured.id ? &captured.motion : nullptr; });
  ASSERT_EQ(r.syntheses.size(), 1u);
  EXPECT_TRUE(r.bit_identical);
  EXPECT_EQ(r.max_position_diff, 0.0);
  EXPECT_EQ(r.max_angle_diff, 0.0);
  EXPECT_EQ(r.syntheses[0].frames, 200);
  EXPECT_EQ(r.syntheses[0].distance, stored.syntheses[0].distance);
  EXPECT_GT(r.syntheses[0].distance, 1e-4);  // the fit is not the captured motion itself
}

TEST(Replay, DetectsAStoredMotionThatDoesNotMatchItsInputs) {
  const RunRecord run = synergy::testing::real_run("r2", 1, 120);
  RunRecord tampered = run;
  tampered.syntheses[0].motion.positions(2, 5 * 60 + 4) += 1e-6;
  ReplayResult r = replay_run(tampered);
  EXPECT_FALSE(r.bit_identical);
  EXPECT_NEAR(r.max_position_diff, 1e-6, 1e-12);
  EXPECT_FALSE(r.within(1e-9));
  // Every stored input matters: a different switch frame, rate, damping, start posture or
  // parameter changes the motion.
  for (int change = 0; change < 5; ++change) {
    RunRecord c = run;
    if (change == 0) c.syntheses[0].task.targets[1].begin_frame = 80;
    if (change == 1) c.syntheses[0].rate_hz = 120.0;
    if (change == 2) c.ik_options.dls_damping = 0.05;
    if (change == 3) c.syntheses[0].theta0[5] += 0.01;
    if (change == 4) c.best_parameters[0] += 0.01;
    EXPECT_GT(replay_run(c).max_position_diff, 1e-9) << "change " << change;
  }
  // The reach tolerance and hold rule: a looser tolerance holds Θ earlier on a long motion.
  RunRecord held = synergy::testing::real_run("r3", 1, 400, 2);
  ASSERT_EQ(replay_run(held).max_position_diff, 0.0);
  held.controller.reach_tolerance = 0.02;
  EXPECT_GT(replay_run(held).max_position_diff, 1e-9);
  held.controller.hold_on_reach = false;
  EXPECT_GT(replay_run(held).max_position_diff, 1e-9);
  RunRecord wrong = run;
  wrong.syntheses[0].frames = 100;
  EXPECT_EQ(replay_run(wrong).max_position_diff, std::numeric_limits<double>::infinity());
  wrong = run;
  wrong.ik = "NoSuchOptimiser";
  EXPECT_THROW(replay_run(wrong), InputError);
}

// docs/archive_replay.py re-implements chain, optimisers, models and controller in numpy from the
// documented layout alone; it must reproduce every optimiser × model kind to 1e-9 m.
TEST(Replay, IndependentPythonImplementationAgrees) {
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with h5py and numpy not available";
  TempDir dir("pyreplay");
  const std::string archive = dir.file("p.h5");
  const std::string folder = runs_folder(archive);
  commit_provenance(folder, current_provenance(), synergy::testing::no_sync());
  int i = 0;
  for (const char* model_name : {"SD", "MF-phiB", "MB-phiBellC"})
    for (const char* ik : {"JT", "NJT", "SVD", "DLS"}) {
      RunRecord r = synergy::testing::real_run("py" + std::to_string(i), i % 3, 100, 2);
      const auto model = make_synergy_model(model_name);
      const int n = static_cast<int>(r.syntheses[0].chain.dof_names.size());
      r.model = model_name;
      r.ik = ik;
      r.best_parameters = model->neutral(n);
      for (Eigen::Index k = 0; k < r.best_parameters.size(); ++k)
        r.best_parameters[k] *= 0.9 + 0.05 * static_cast<double>((k + i) % 4);
      if (r.model == "MF-phiB") r.best_parameters[1] = 0.2;  // couple two DoFs
      r.parameter_names = model->parameter_names(n);
      for (size_t k = 0; k < r.parameter_names.size(); ++k)  // bells that begin late, on DoFs of their own
        if (r.parameter_names[k].starts_with("t0"))
          r.best_parameters[static_cast<Eigen::Index>(k)] = 0.05 + 0.1 * static_cast<double>(k % 3);
      model->bounds(n, r.parameter_lower, r.parameter_upper);
      r.controller.clamp_limits = i % 2 == 0;
      if (i % 3 == 0) r.syntheses[0].task.targets[1].begin_frame = -1;  // switch on reach
      r.syntheses[0].motion = resynthesize(r, 0);
      commit_run(folder, r, synergy::testing::no_sync());
      ++i;
    }
  RunRecord tampered = synergy::testing::real_run("tampered", 0, 100, 2);
  tampered.syntheses[0].motion.positions(1, 100) += 1e-8;
  commit_run(folder, tampered, synergy::testing::no_sync());
  merge_archive(archive, {}, synergy::testing::no_sync());
  const std::string script = (synergy::testing::source_dir() / "docs/archive_replay.py").string();
  const std::string out = dir.file("out.txt");
  std::string runs;
  for (int k = 0; k < i; ++k) runs += " py" + std::to_string(k);
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + archive + runs + " > " + out).c_str()), 0);
  std::ifstream in(out);
  int lines = 0;
  for (std::string line; std::getline(in, line);) lines += line.find("max |dx|") != std::string::npos;
  EXPECT_EQ(lines, i);
  const int status = std::system(("/usr/bin/python3 " + script + " " + archive + " tampered > /dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
}

// An archive of format 1, written by wave 1's synergy (commit 76c0c79) for a synthetic motion at
// 120 Hz: its controller/rate_hz says 100 Hz (the defect), its stored motion the 120 Hz it was
// synthesised at. Readers take the rate from the motion, so it replays bit for bit.
TEST(Replay, AFormat1ArchiveAt120HzReplaysExactly) {
  const std::string archive = (synergy::testing::source_dir() / "tests/study/data/format1_120hz.h5").string();
  const ArchiveReader reader(archive);
  EXPECT_EQ(reader.provenance().format_version, 1);
  const RunRecord run = reader.run("P01_trial1_target1.SC.JT.anneal.s1");
  ASSERT_EQ(run.syntheses.size(), 1u);
  EXPECT_EQ(run.syntheses[0].rate_hz, 120.0);
  EXPECT_EQ(run.host, "");
  EXPECT_EQ(run.rank, -1);
  const ReplayResult r = replay_run(run);
  EXPECT_TRUE(r.bit_identical) << r.max_position_diff;
}

// A small sweep over real captures at two rates (HuG-MP at 100 Hz, HDM05 at 120 Hz): every stored
// run replays bit for bit with the library, and the independent numpy implementation agrees with
// every stored motion.
TEST(Replay, EveryRunOfASweepOverHugmpAndHdm05ReplaysExactly) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR/amc");
  if (std::system("/usr/bin/python3 -c 'import h5py, numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "/usr/bin/python3 with h5py and numpy not available";
  TempDir dir("realreplay");
  const std::string study_file = dir.file("real.toml");
  std::ofstream(study_file) << "[study]\nname = \"real\"\nseed = 3\noutput = \"real.h5\"\n[data]\nroot = \""
                            << synergy::testing::mocap_dir().string()
                            << "\"\n[[sources]]\nformat = \"hugmp\"\npath = \"hug_mp\"\nsubjects = [\"S01\"]\n"
                               "kinds = [\"reach\"]\nlimit = 1\n[[sources]]\nformat = \"amc\"\n"
                               "path = \"hdm05_grabHighR/amc\"\nsegment = \"reach\"\nlimit = 1\n"
                               "[fit]\nbudget = 64\npopulation = 8\n"
                               "[sweep]\nmodels = [\"SA\", \"SC\"]\nik = [\"JT\", \"SVD\"]\n";
  const StudyConfig study = read_study(study_file);
  const auto groups = resolve_training_groups(study);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].motions[0].captured.rate_hz, 100.0);
  EXPECT_EQ(groups[1].motions[0].captured.rate_hz, 120.0);
  run_sweep(study, groups, SweepOptions{});
  const ArchiveReader reader(study.output);
  ASSERT_EQ(reader.run_ids().size(), 8u);
  for (const std::string& id : reader.run_ids()) {
    const RunRecord run = reader.run(id);
    const ReferenceMotion captured = reader.motion(run.syntheses.at(0).motion_id);
    const ReplayResult r = replay_run(run, [&](const std::string&) { return &captured.motion; });
    EXPECT_TRUE(r.bit_identical) << id << " differs by " << r.max_position_diff << " m";
    EXPECT_EQ(r.syntheses[0].distance, run.syntheses[0].distance) << id;
  }
  const std::string script = (synergy::testing::source_dir() / "docs/archive_replay.py").string();
  EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + study.output + " > " + dir.file("py.txt")).c_str()), 0);
}

}  // namespace
}  // namespace synergy::study
