// The bundled SYNTHETIC reaching set: the generator is deterministic, its hands reach the board,
// the CSV reads back with its tasks, malformed files are rejected, and the committed
// datasets/synthetic_reaching/reaching.csv is exactly what the generator writes.
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/io/synthetic_csv.hpp>
#include <synergy/prep/segmentation.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include <synergy/io/load_motion.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/core/errors.hpp>
#include "tests/test_support.hpp"

namespace synergy::prep {
namespace {

SyntheticReachingOptions small() {
  SyntheticReachingOptions o;
  o.subjects = 1;
  return o;
}

TEST(SyntheticReaching, CaptureArmHasTwelveDofs) {
  const Chain c = capture_arm_chain(ArmDimensions{});
  EXPECT_EQ(c.num_joints(), 4);
  EXPECT_EQ(c.num_dofs(), 12);
  for (int j = 0; j < 4; ++j) EXPECT_EQ(c.joint(j).dofs.size(), 3u);
}

TEST(SyntheticReaching, DeterministicForASeedAndDifferentAcrossSeeds) {
  const auto a = generate_synthetic_reaching(small());
  const auto b = generate_synthetic_reaching(small());
  ASSERT_EQ(a.size(), 12u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].motion.positions, b[i].motion.positions);
  SyntheticReachingOptions o = small();
  o.seed += 1;
  const auto c = generate_synthetic_reaching(o);
  EXPECT_NE(a[0].motion.positions, c[0].motion.positions);
}

TEST(SyntheticReaching, HandsReachTheBoardAndComeBack) {
  SyntheticReachingOptions o = small();
  const auto trials = generate_synthetic_reaching(o);
  for (const SegmentedMotion& sm : trials) {
    const int t = std::stoi(sm.motion.tags.at("target"));
    ASSERT_EQ(sm.task.targets.size(), 2u);
    const int sw = sm.task.targets[1].begin_frame;
    EXPECT_GT(sw, 50);
    // Within the pointing jitter (1 cm per coordinate) plus noise of the nominal target.
    EXPECT_LT((sm.motion.end_effector(sw - 1) - synthetic_board_target(o, t)).norm(), 0.06) << sm.motion.name;
    EXPECT_LT((sm.motion.end_effector(sm.motion.frames() - 1) - sm.motion.end_effector(0)).norm(), 0.02);
    // Segment lengths stay those of the subject's arm (noise only).
    const ArmDimensions d = synthetic_subject_arm(o, 0);
    const int e = sm.motion.role_index(Role::Elbow), s = sm.motion.role_index(Role::Shoulder);
    EXPECT_NEAR((sm.motion.point(sw, e) - sm.motion.point(sw, s)).norm(), d.upper_arm, 0.01);
    EXPECT_TRUE(sm.motion.validate().empty());
  }
  // Target 1 is left (+y) of 4 and above 9.
  EXPECT_GT(synthetic_board_target(o, 1).y(), synthetic_board_target(o, 4).y());
  EXPECT_GT(synthetic_board_target(o, 1).z(), synthetic_board_target(o, 9).z());
}

TEST(SyntheticReaching, CsvRoundTripKeepsPositionsAndTasks) {
  const SyntheticReachingOptions o = small();
  const auto trials = generate_synthetic_reaching(o);
  std::ostringstream out;
  write_synthetic_reaching_csv(out, trials, o);
  EXPECT_TRUE(io::looks_like_synthetic_reaching(out.str()));
  const auto back = io::parse_synthetic_reaching_csv(out.str(), "mem.csv");
  ASSERT_EQ(back.size(), trials.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].motion.frames(), trials[i].motion.frames());
    EXPECT_LT((back[i].motion.positions - trials[i].motion.positions).cwiseAbs().maxCoeff(), 0.51e-4);
    ASSERT_EQ(back[i].task.targets.size(), 2u);
    EXPECT_EQ(back[i].task.targets[1].begin_frame, trials[i].task.targets[1].begin_frame);
    EXPECT_EQ(back[i].motion.tags.at("subject"), "P01");
    EXPECT_DOUBLE_EQ(back[i].motion.rate_hz, 100.0);
  }
}

TEST(SyntheticReaching, RejectsMalformedFiles) {
  const SyntheticReachingOptions o = small();
  auto trials = generate_synthetic_reaching(o);
  trials.resize(2);
  std::ostringstream out;
  write_synthetic_reaching_csv(out, trials, o);
  const std::string good = out.str();
  const auto line_of = [&](int l) {
    std::size_t p = 0;
    for (int i = 1; i < l; ++i) p = good.find('\n', p) + 1;
    return std::make_pair(p, good.find('\n', p));
  };
  const auto reject = [&](int l, const std::string& replacement, const std::string& what) {
    auto [a, b] = line_of(l);
    std::string s = good;
    s.replace(a, b - a, replacement);
    try {
      io::parse_synthetic_reaching_csv(s, "d.csv");
      ADD_FAILURE() << "accepted " << replacement;
    } catch (const io::IoError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("d.csv:" + std::to_string(l) + ": ", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  reject(3, "subject,trial,target,frame", "bad header");
  const std::string row5 = good.substr(line_of(5).first, line_of(5).second - line_of(5).first);
  std::string r = row5;
  reject(5, r.replace(r.find(",reach,"), 7, ",sideways,"), "phase");
  r = row5;
  reject(5, r + ",1", "fields");
  r = row5;
  reject(5, r.substr(0, r.rfind(',')) + ",nan", "position");
  r = row5;
  reject(5, r.substr(0, r.rfind(',')) + ",99", "beyond");
  r = row5;
  reject(5, r.replace(r.find(",reach,") + 7, 1, "7"), "out of order");
  EXPECT_THROW(io::parse_synthetic_reaching_csv("", "d.csv"), io::IoError);
  EXPECT_THROW(io::read_synthetic_reaching_csv("/nonexistent.csv"), io::IoError);
  SyntheticReachingOptions bad;
  bad.subjects = 0;
  EXPECT_THROW(generate_synthetic_reaching(bad), InputError);
}

TEST(SyntheticReaching, BundledFileIsWhatTheGeneratorWrites) {
  const auto path = testing::source_dir() / "datasets/synthetic_reaching/reaching.csv";
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " (regenerate: synergy dataset generate)";
  const SyntheticReachingOptions o;
  std::ostringstream out;
  write_synthetic_reaching_csv(out, generate_synthetic_reaching(o), o);
  const std::string bundled = io::read_text_file(path.string());
  EXPECT_EQ(bundled.size(), out.str().size());
  EXPECT_TRUE(bundled == out.str()) << "datasets/synthetic_reaching/reaching.csv differs from the generator's output";
  EXPECT_LT(bundled.size(), std::size_t{2} << 20);
  const auto trials = io::read_synthetic_reaching_csv(path.string());
  EXPECT_EQ(trials.size(), 48u);
  // Through the generic loader the motions keep their tasks (switch_frames tag).
  const auto motions = io::load_any_motion(path.string());
  ASSERT_EQ(motions.size(), 48u);
  for (std::size_t i = 0; i < motions.size(); ++i) {
    const Task t = extract_task(motions[i]);
    ASSERT_EQ(t.targets.size(), 2u);
    EXPECT_EQ(t.targets[1].begin_frame, trials[i].task.targets[1].begin_frame);
    EXPECT_TRUE(t.targets[0].target.isApprox(trials[i].task.targets[0].target));
  }
}

}  // namespace
}  // namespace synergy::prep
