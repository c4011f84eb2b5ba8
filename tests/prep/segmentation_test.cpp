// Task extraction: speed-profile segmentation on synthetic motions with known boundaries, tasks
// from a dataset's own segmentation, concatenation, and the HDM05 clips against SOURCES.md's table
// (±5 frames; skipped without ../shared/mocap).
#include <synergy/prep/segmentation.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>

#include <gtest/gtest.h>

#include <synergy/io/load_motion.hpp>
#include <synergy/core/errors.hpp>
#include "tests/test_support.hpp"

namespace synergy::prep {
namespace {

double min_jerk(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}

/// Still for `lead` frames, up by `rise` m in `move` frames, still for `hold`, down, still for `tail`.
Motion up_and_down(int lead, int move, int hold, int tail, double rise, double rate = 120.0) {
  Motion m;
  m.name = "up_and_down";
  m.rate_hz = rate;
  const int n = lead + move + hold + move + tail;
  m.resize(n, {Role::Shoulder, Role::EndEffector});
  for (int f = 0; f < n; ++f) {
    double h = 0;
    if (f >= lead && f < lead + move) h = rise * min_jerk(static_cast<double>(f - lead) / (move - 1));
    else if (f >= lead + move && f < lead + move + hold) h = rise;
    else if (f >= lead + move + hold && f < lead + 2 * move + hold)
      h = rise * (1 - min_jerk(static_cast<double>(f - lead - move - hold) / (move - 1)));
    m.point(f, 1) = Eigen::Vector3d(0.3 + 0.2 * h, -0.2, -0.5 + h);
  }
  return m;
}

TEST(SpeedSegmentation, FindsTheReachAndTheReturn) {
  const Motion m = up_and_down(20, 100, 40, 30, 0.7);
  const auto segs = segment_by_speed(m);
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_EQ(segs[0].kind, SegmentKind::Reach);
  EXPECT_EQ(segs[1].kind, SegmentKind::Return);
  // A minimum-jerk profile is at 10 % of its peak speed about 7.5 % into the movement; the
  // smoothing window moves that by under half a window.
  EXPECT_NEAR(segs[0].first, 20 + 7, 4);
  EXPECT_NEAR(segs[0].last, 119 - 7, 4);
  EXPECT_NEAR(segs[1].first, 160 + 7, 4);
  EXPECT_NEAR(segs[1].last, 259 - 7, 4);
  EXPECT_GT(segs[0].rise, 0.6);
  EXPECT_LT(segs[1].rise, -0.6);
  const Task t = task_from_segments(m, segs);
  ASSERT_EQ(t.targets.size(), 2u);
  EXPECT_EQ(t.targets[0].begin_frame, 0);
  EXPECT_EQ(t.targets[1].begin_frame, segs[1].first);
  EXPECT_TRUE(t.validate().empty());
  EXPECT_NEAR(t.targets[0].target.z(), 0.2, 0.01);
  EXPECT_NEAR(t.targets[1].target.z(), -0.5, 0.01);
  EXPECT_EQ(extract_task(m).targets.size(), 2u);
}

TEST(SpeedSegmentation, SmallMotionsAreNeitherReachNorReturn) {
  const Motion m = up_and_down(10, 60, 20, 10, 0.2);
  const auto segs = segment_by_speed(m);
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_EQ(segs[0].kind, SegmentKind::Other);
  EXPECT_TRUE(task_from_segments(m, segs).targets.empty());
  SpeedSegmentationOptions o;
  o.min_rise = 0.1;
  EXPECT_EQ(segment_by_speed(m, o)[0].kind, SegmentKind::Reach);
  o.up = -Eigen::Vector3d::UnitZ();
  EXPECT_EQ(segment_by_speed(m, o)[0].kind, SegmentKind::Return);
}

TEST(SpeedSegmentation, BriefDipsAreMergedLongPausesAreNot) {
  // Two 0.25 m rises separated by a still pause of `pause` frames.
  const auto two_steps = [](int pause) {
    Motion m;
    m.rate_hz = 120;
    const int move = 20, n = 10 + 2 * move + pause + 10;
    m.resize(n, {Role::EndEffector});
    for (int f = 0; f < n; ++f) {
      double h = 0.25 * min_jerk(static_cast<double>(f - 10) / (move - 1));
      if (f >= 10 + move + pause) h += 0.25 * min_jerk(static_cast<double>(f - 10 - move - pause) / (move - 1));
      m.point(f, 0) = Eigen::Vector3d(0, 0, h);
    }
    return m;
  };
  const auto merged = segment_by_speed(two_steps(4));
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].kind, SegmentKind::Reach);
  const auto apart = segment_by_speed(two_steps(30));
  ASSERT_EQ(apart.size(), 2u);
  EXPECT_EQ(apart[0].kind, SegmentKind::Other);
  SpeedSegmentationOptions o;
  o.merge_gap_frames = 0;
  EXPECT_EQ(segment_by_speed(two_steps(4), o).size(), 2u);
}

TEST(SpeedSegmentation, OptionsAreValidated) {
  SpeedSegmentationOptions o;
  EXPECT_TRUE(o.validate().empty());
  o.smoothing_frames = 4;
  EXPECT_FALSE(o.validate().empty());
  EXPECT_THROW(segment_by_speed(up_and_down(5, 20, 5, 5, 0.5), o), InputError);
  o = {};
  o.threshold_fraction = 1.5;
  EXPECT_FALSE(o.validate().empty());
  Motion no_hand;
  no_hand.resize(10, {Role::Shoulder});
  EXPECT_THROW(segment_by_speed(no_hand), InputError);
  // A still hand has no segments.
  Motion still;
  still.resize(10, {Role::EndEffector});
  EXPECT_TRUE(segment_by_speed(still).empty());
}

TEST(TaskExtraction, SegmentedAndConcatenatedMotions) {
  Motion a = up_and_down(0, 50, 0, 0, 0.4).slice(0, 49);
  a.name = "a";
  a.tags["segmented"] = "true";
  Motion b = up_and_down(0, 50, 0, 0, 0.4).slice(50, 99);
  b.name = "b";
  b.tags["segmented"] = "true";
  const Task ta = extract_task(a);
  ASSERT_EQ(ta.targets.size(), 1u);
  EXPECT_TRUE(ta.targets[0].target.isApprox(a.end_effector(49)));
  const SegmentedMotion ab = concatenate_segments(a, b);
  EXPECT_EQ(ab.motion.frames(), 100);
  EXPECT_EQ(ab.motion.name, "a+b");
  EXPECT_EQ(ab.motion.tags.count("segmented"), 0u);
  EXPECT_EQ(ab.motion.tags.at("switch_frames"), "50");
  ASSERT_EQ(ab.task.targets.size(), 2u);
  EXPECT_EQ(ab.task.targets[1].begin_frame, 50);
  EXPECT_TRUE(ab.task.targets[0].target.isApprox(a.end_effector(49)));
  EXPECT_TRUE(ab.task.targets[1].target.isApprox(b.end_effector(49)));
  // The tag reproduces the task.
  const Task again = extract_task(ab.motion);
  ASSERT_EQ(again.targets.size(), 2u);
  EXPECT_EQ(again.targets[1].begin_frame, 50);
  EXPECT_TRUE(again.targets[0].target.isApprox(ab.task.targets[0].target));
  Motion bad = ab.motion;
  bad.tags["switch_frames"] = "500";
  EXPECT_THROW(extract_task(bad), InputError);
  Motion other_rate = b;
  other_rate.rate_hz = 50;
  EXPECT_THROW(concatenate_segments(a, other_rate), InputError);
}

struct Hdm05Row {
  const char* file;
  int reach_first, reach_last, down_first, down_last;
};

// SOURCES.md §2, AMC frame numbers (1-based, inclusive).
const Hdm05Row kHdm05[] = {
    {"HDM_bd_grabHighR_001_120.amc", 1, 118, 168, 253}, {"HDM_bd_grabHighR_002_120.amc", 1, 115, 139, 244},
    {"HDM_bd_grabHighR_003_120.amc", 4, 109, 150, 255}, {"HDM_bd_grabHighR_004_120.amc", 2, 95, 135, 238},
    {"HDM_bk_grabHighR_005_120.amc", 1, 101, 134, 223}, {"HDM_bk_grabHighR_006_120.amc", 1, 120, 151, 260},
    {"HDM_bk_grabHighR_007_120.amc", 1, 126, 149, 257}, {"HDM_bk_grabHighR_008_120.amc", 1, 67, 89, 170},
    {"HDM_bk_grabHighR_009_120.amc", 1, 91, 195, 243},  {"HDM_bk_grabHighR_010_120.amc", 14, 102, 116, 174},
    {"HDM_dg_grabHighR_011_120.amc", 26, 121, 156, 252}, {"HDM_dg_grabHighR_012_120.amc", 1, 132, 156, 262},
    {"HDM_dg_grabHighR_013_120.amc", 1, 88, 117, 258},  {"HDM_dg_grabHighR_014_120.amc", 1, 106, 137, 241},
    {"HDM_dg_grabHighR_015_120.amc", 10, 147, 191, 312}, {"HDM_dg_grabHighR_016_120.amc", 1, 102, 138, 206},
    {"HDM_mm_grabHighR_017_120.amc", 1, 140, 170, 252}, {"HDM_mm_grabHighR_018_120.amc", 2, 148, 209, 390},
    {"HDM_mm_grabHighR_019_120.amc", 1, 90, 103, 220},  {"HDM_mm_grabHighR_020_120.amc", 87, 212, 246, 415},
    {"HDM_mm_grabHighR_021_120.amc", 3, 113, 144, 213}, {"HDM_mm_grabHighR_022_120.amc", 59, 174, 210, 337},
};

TEST(TaskExtractionShared, Hdm05ReachAndBringDownMatchTheManifest) {
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR/amc");
  int checked = 0;
  for (const Hdm05Row& row : kHdm05) {
    const auto path = testing::mocap_dir() / "hdm05_grabHighR/amc" / row.file;
    if (!std::filesystem::exists(path)) continue;
    const auto loaded = io::load_capture(path.string());
    ASSERT_TRUE(loaded.has_value()) << row.file;
    const auto segs = segment_by_speed(world_hand_motion(loaded->capture, loaded->arm));
    const Motion arm = io::extract_arm(loaded->capture, loaded->arm);
    const HandSegment* reach = nullptr;
    const HandSegment* down = nullptr;
    for (const HandSegment& s : segs) {
      std::cout << "  segment " << s.first + 1 << "-" << s.last + 1 << " rise " << s.rise << " "
                << segment_kind_name(s.kind) << "\n";
      if (s.kind == SegmentKind::Reach && !reach) reach = &s;
      if (s.kind == SegmentKind::Return) down = &s;
    }
    ASSERT_NE(reach, nullptr) << row.file;
    ASSERT_NE(down, nullptr) << row.file;
    // 0-based frames → AMC frame numbers.
    std::cout << "[hdm05] " << row.file << ": reach " << reach->first + 1 << "-" << reach->last + 1 << " (table "
              << row.reach_first << "-" << row.reach_last << "), down " << down->first + 1 << "-" << down->last + 1
              << " (table " << row.down_first << "-" << row.down_last << ")\n";
    EXPECT_NEAR(reach->first + 1, row.reach_first, 5) << row.file;
    EXPECT_NEAR(reach->last + 1, row.reach_last, 5) << row.file;
    EXPECT_NEAR(down->first + 1, row.down_first, 5) << row.file;
    EXPECT_NEAR(down->last + 1, row.down_last, 5) << row.file;
    const Task t = task_from_segments(arm, {*reach, *down});
    ASSERT_EQ(t.targets.size(), 2u) << row.file;
    EXPECT_EQ(t.targets[1].begin_frame, down->first);
    EXPECT_TRUE(t.targets[0].target.isApprox(arm.end_effector(reach->last)));
    EXPECT_TRUE(t.validate().empty());
    ++checked;
  }
  EXPECT_EQ(checked, 22);
}

}  // namespace
}  // namespace synergy::prep
