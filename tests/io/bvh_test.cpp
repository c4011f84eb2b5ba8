#include <synergy/io/bvh.hpp>

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "io_test_support.hpp"

namespace synergy::io {
namespace {

using testing::bvh_path;

constexpr double kDeg = std::numbers::pi / 180.0;

// Root with all six channels in a non-default order, a child, an end site.
const char* kTiny =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 5 6 7\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Arm\n"
    "  {\n"
    "    OFFSET 0 1 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 1 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.01\n"
    "1 2 3 0 0 0 90 90 0\n"
    "1 2 3 90 0 0 0 0 0\n";

Eigen::Vector3d position(const Capture& c, const std::string& joint, int frame) {
  SkeletonPose pose;
  const auto col = c.motion.values.col(frame);
  evaluate_pose(c.skeleton, std::span<const double>(col.data(), static_cast<std::size_t>(col.size())), pose);
  return pose.position[static_cast<std::size_t>(c.skeleton.find(joint))];
}

BvhOptions metres() {
  BvhOptions o;
  o.metres_per_unit = 1.0;
  return o;
}

TEST(Bvh, DefaultOptionsAreValid) { EXPECT_EQ(BvhOptions{}.validate(), ""); }

TEST(Bvh, ChannelOrderAndPositionSemantics) {
  const Capture c = parse_bvh(kTiny, "tiny.bvh", metres());
  ASSERT_EQ(c.skeleton.num_joints(), 3);
  EXPECT_EQ(c.skeleton.channel_count(), 9);
  EXPECT_EQ(c.motion.frames(), 2);
  EXPECT_NEAR(c.motion.rate_hz, 100.0, 1e-9);
  // Position channels replace the root OFFSET.
  EXPECT_TRUE(position(c, "Hips", 0).isApprox(Eigen::Vector3d(1, 2, 3)));
  // Frame 0: Arm has Zrot 90 then Xrot 90, R = Rz·Rx: the end site (0,1,0) → Rx → (0,0,1) → Rz → (0,0,1).
  EXPECT_TRUE(position(c, "Arm", 0).isApprox(Eigen::Vector3d(1, 3, 3)));
  EXPECT_NEAR((position(c, "Arm_EndSite", 0) - Eigen::Vector3d(1, 3, 4)).norm(), 0.0, 1e-12);
  // Frame 1: root Zrot 90 turns the arm (0,1,0) to (−1,0,0).
  EXPECT_NEAR((position(c, "Arm", 1) - Eigen::Vector3d(0, 2, 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((position(c, "Arm_EndSite", 1) - Eigen::Vector3d(-1, 2, 3)).norm(), 0.0, 1e-12);
  // Rotations are stored in radians.
  EXPECT_NEAR(c.motion.values(6, 0), 90 * kDeg, 1e-15);
}

TEST(Bvh, CrlfTabsAndExplicitScaleGiveTheSamePose) {
  std::string crlf;
  for (const char ch : std::string(kTiny)) {
    if (ch == '\n') crlf += "\r\n";
    else if (ch == ' ') crlf += "\t";
    else crlf += ch;
  }
  BvhOptions cm;
  cm.metres_per_unit = 0.01;
  const Capture a = parse_bvh(kTiny, "a.bvh", metres());
  const Capture b = parse_bvh(crlf, "b.bvh", cm);
  for (int f = 0; f < 2; ++f)
    EXPECT_NEAR((position(a, "Arm_EndSite", f) * 0.01 - position(b, "Arm_EndSite", f)).norm(), 0.0, 1e-14);
  EXPECT_DOUBLE_EQ(b.metres_per_unit, 0.01);
}

TEST(Bvh, UnwrapsRotationsAcrossFrames) {
  const std::string text =
      "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 1 Yrotation\nEnd Site\n{\nOFFSET 1 0 0\n}\n}\n"
      "MOTION\nFrames: 3\nFrame Time: 0.1\n170\n-170\n-100\n";
  const Capture c = parse_bvh(text, "wrap.bvh", metres());
  EXPECT_NEAR(c.motion.values(0, 1) / kDeg, 190.0, 1e-9);
  EXPECT_NEAR(c.motion.values(0, 2) / kDeg, 260.0, 1e-9);
  BvhOptions raw = metres();
  raw.unwrap = false;
  EXPECT_NEAR(parse_bvh(text, "wrap.bvh", raw).motion.values(0, 1) / kDeg, -170.0, 1e-9);
}

TEST(Bvh, DetectsTheLengthUnitFromBodyHeight) {
  // A 1.75-unit, 175-unit and 69-unit tall stick figure: metres, centimetres, inches.
  for (const auto& [height, unit, scale] : {std::tuple{1.75, "m", 1.0}, std::tuple{175.0, "cm", 0.01},
                                           std::tuple{69.0, "inch", 0.0254}}) {
    const std::string text = "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Site\n{\nOFFSET 0 " +
                             std::to_string(height) + " 0\n}\n}\nMOTION\nFrames: 0\nFrame Time: 0.1\n";
    const Capture c = parse_bvh(text, "h.bvh");
    EXPECT_DOUBLE_EQ(c.metres_per_unit, scale) << unit;
    EXPECT_EQ(c.unit.rfind(unit, 0), 0u) << c.unit;
  }
}

TEST(Bvh, AllSharedFilesLoad) {
  SYNERGY_REQUIRE_MOCAP("bvh");
  struct Expect { const char* file; int frames; double rate; const char* unit; int joints; };
  for (const Expect& e : {Expect{"mocapbank_sample.bvh", 455, 30.0, "cm", 24}, Expect{"mixamo_sample.bvh", 69, 30.0, "cm", 70},
                          Expect{"AV_8Walk_Meredith_HVHA_Rep1.bvh", 1064, 120.0, "inch", 30}}) {
    const Capture c = read_bvh(bvh_path(e.file));
    EXPECT_EQ(c.motion.frames(), e.frames) << e.file;
    EXPECT_NEAR(c.motion.rate_hz, e.rate, 0.02) << e.file;
    EXPECT_EQ(c.unit.rfind(e.unit, 0), 0u) << e.file << ": " << c.unit;
    EXPECT_EQ(c.skeleton.num_joints(), e.joints) << e.file;
    EXPECT_TRUE(c.motion.values.allFinite());
    // Body height in metres at frame 0: standing adults.
    SkeletonPose pose;
    const auto col = c.motion.values.col(0);
    evaluate_pose(c.skeleton, std::span<const double>(col.data(), static_cast<std::size_t>(col.size())), pose);
    double lo = 1e9, hi = -1e9;
    for (const auto& p : pose.position) {
      lo = std::min(lo, p.y());
      hi = std::max(hi, p.y());
    }
    EXPECT_GT(hi - lo, 1.3) << e.file;
    EXPECT_LT(hi - lo, 2.1) << e.file;
  }
}

TEST(Bvh, MocapbankArmHasTwelveRotationChannels) {
  SYNERGY_REQUIRE_MOCAP("bvh/mocapbank_sample.bvh");
  const Capture c = read_bvh(bvh_path("mocapbank_sample.bvh"));
  int n = 0;
  for (const char* j : {"RightCollar", "RightShoulder", "RightElbow", "RightWrist"}) {
    const int i = c.skeleton.find(j);
    ASSERT_GE(i, 0) << j;
    const auto& ch = c.skeleton.joint(i).channels;
    ASSERT_EQ(ch.size(), 3u);
    EXPECT_EQ(ch[0].type, ChannelType::Zrotation);
    EXPECT_EQ(ch[1].type, ChannelType::Xrotation);
    EXPECT_EQ(ch[2].type, ChannelType::Yrotation);
    n += static_cast<int>(ch.size());
  }
  EXPECT_EQ(n, 12);
}

}  // namespace
}  // namespace synergy::io
