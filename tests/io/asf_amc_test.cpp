#include <synergy/io/asf_amc.hpp>

#include <cmath>
#include <map>
#include <numbers>

#include <gtest/gtest.h>

#include "io_test_support.hpp"

namespace synergy::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A two-bone arm hanging from the root along −y, CRLF, a Latin-1 byte in a comment.
const char* kAsf =
    "# tiny skeleton \xfc\r\n"
    ":version 1.10\r\n:name tiny\r\n"
    ":units\r\n  mass 1.0\r\n  length 0.45\r\n  angle deg\r\n"
    ":documentation\r\n  free text\r\n"
    ":root\r\n  order TX TY TZ RX RY RZ\r\n  axis XYZ\r\n  position 0 0 0\r\n  orientation 0 0 0\r\n"
    ":bonedata\r\n"
    "  begin\r\n    id 1\r\n    name upper\r\n    direction 0 -1 0\r\n    length 10\r\n    axis 0 0 90 XYZ\r\n"
    "    dof rx ry rz\r\n    limits (-180 180)\r\n           (-180 180)\r\n           (-180 180)\r\n  end\r\n"
    "  begin\r\n    id 2\r\n    name lower\r\n    direction 0 -1 0\r\n    length 5\r\n    axis 0 0 0 XYZ\r\n"
    "    dof rx\r\n    limits (-10 170)\r\n  end\r\n"
    ":hierarchy\r\n  begin\r\n    root upper\r\n    upper lower\r\n  end\r\n";

const char* kAmc =
    "#!OML:ASF tiny \xfc\r\n:FULLY-SPECIFIED\r\n:DEGREES\r\n"
    "1\r\nroot 1 2 3 0 0 0\r\nupper 0 0 0\r\nlower 0\r\n"
    "2\r\nroot 1 2 3 0 0 0\r\nupper 90 0 0\r\nlower 90\r\n"
    "3\r\nroot 1 2 3 0 0 0\r\nupper 179 0 0\r\nlower 0\r\n"
    "4\r\nroot 1 2 3 0 0 0\r\nupper -179 0 0\r\nlower 0\r\n";

Eigen::Vector3d position(const Capture& c, const std::string& joint, int frame) {
  SkeletonPose pose;
  const auto col = c.motion.values.col(frame);
  evaluate_pose(c.skeleton, std::span<const double>(col.data(), static_cast<std::size_t>(col.size())), pose);
  const int j = c.skeleton.find(joint);
  EXPECT_GE(j, 0) << joint;
  return pose.position[static_cast<std::size_t>(j)];
}

TEST(AsfAmc, DefaultOptionsAreValid) {
  EXPECT_EQ(AsfOptions{}.validate(), "");
  EXPECT_EQ(AmcOptions{}.validate(), "");
}

TEST(AsfAmc, UnitsAxisAndDofsOfATinySkeleton) {
  const AsfSkeleton asf = parse_asf(kAsf, "tiny.asf");
  const double m = 0.0254 / 0.45;
  EXPECT_DOUBLE_EQ(asf.metres_per_unit, m);
  // root, upper, lower, lower's end site.
  ASSERT_EQ(asf.skeleton.num_joints(), 4);
  EXPECT_EQ(asf.skeleton.channel_count(), 10);
  const Capture c = parse_amc(kAmc, "tiny_30.amc", asf);
  EXPECT_EQ(c.motion.frames(), 4);
  EXPECT_DOUBLE_EQ(c.motion.rate_hz, 30.0);  // from the "_30" in the name
  const Eigen::Vector3d root(1 * m, 2 * m, 3 * m);
  EXPECT_NEAR((position(c, "upper", 0) - root).norm(), 0.0, 1e-12);
  EXPECT_NEAR((position(c, "lower", 0) - (root + Eigen::Vector3d(0, -10 * m, 0))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((position(c, "lower_end", 0) - (root + Eigen::Vector3d(0, -15 * m, 0))).norm(), 0.0, 1e-12);
  // Frame 2: upper rx = 90° about its local x, which the axis (rz 90°) turns to world y, so the
  // upper bone along −y stays put but its frame turns; lower rx = 90° swings the forearm from −y
  // to −z in that turned frame, which is −x in the world.
  EXPECT_NEAR((position(c, "lower", 1) - (root + Eigen::Vector3d(0, -10 * m, 0))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((position(c, "lower_end", 1) - (root + Eigen::Vector3d(-5 * m, -10 * m, 0))).norm(), 0.0, 1e-12);
}

TEST(AsfAmc, UnwrapsEulerAnglesAcrossFrames) {
  const AsfSkeleton asf = parse_asf(kAsf, "tiny.asf");
  const Capture c = parse_amc(kAmc, "tiny.amc", asf);
  const int upper_rx = asf.amc_bones[1].first_column;
  EXPECT_EQ(asf.amc_bones[1].name, "upper");
  EXPECT_NEAR(c.motion.values(upper_rx, 3) / kDeg, 181.0, 1e-9);  // −179° after 179° → 181°
  // Unwrapping does not move any joint.
  AmcOptions raw;
  raw.unwrap = false;
  const Capture r = parse_amc(kAmc, "tiny.amc", asf, raw);
  EXPECT_NEAR(r.motion.values(upper_rx, 3) / kDeg, -179.0, 1e-9);
  EXPECT_NEAR((position(c, "lower_end", 3) - position(r, "lower_end", 3)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.motion.rate_hz, 120.0);  // default
}

TEST(AsfAmc, RadiansAndExplicitUnit) {
  std::string asf_text = kAsf;
  asf_text.replace(asf_text.find("angle deg"), 9, "angle rad");
  AsfOptions o;
  o.metres_per_unit = 0.01;
  const AsfSkeleton asf = parse_asf(asf_text, "rad.asf", o);
  EXPECT_FALSE(asf.degrees);
  EXPECT_DOUBLE_EQ(asf.metres_per_unit, 0.01);
  std::string amc = "1\nroot 0 0 0 0 0 0\nupper 0 0 0\nlower 1.5707963267948966\n";
  const Capture c = parse_amc(amc, "rad.amc", asf);
  EXPECT_NEAR((position(c, "lower_end", 0) - Eigen::Vector3d(0, -0.10, -0.05)).norm(), 0.0, 1e-12);
}

// Frame counts and peak right-hand heights (m) from SOURCES.md.
const std::map<std::string, std::pair<int, double>> kClips = {
    {"bd_grabHighR_001", {253, 1.67}}, {"bd_grabHighR_002", {246, 1.69}}, {"bd_grabHighR_003", {255, 1.67}},
    {"bd_grabHighR_004", {238, 1.64}}, {"bk_grabHighR_005", {223, 1.80}}, {"bk_grabHighR_006", {260, 1.75}},
    {"bk_grabHighR_007", {257, 1.80}}, {"bk_grabHighR_008", {170, 1.71}}, {"bk_grabHighR_009", {243, 1.70}},
    {"bk_grabHighR_010", {174, 1.72}}, {"dg_grabHighR_011", {253, 1.65}}, {"dg_grabHighR_012", {262, 1.66}},
    {"dg_grabHighR_013", {258, 1.66}}, {"dg_grabHighR_014", {241, 1.64}}, {"dg_grabHighR_015", {340, 1.66}},
    {"dg_grabHighR_016", {206, 1.65}}, {"mm_grabHighR_017", {252, 1.67}}, {"mm_grabHighR_018", {460, 1.65}},
    {"mm_grabHighR_019", {220, 1.71}}, {"mm_grabHighR_020", {449, 1.66}}, {"mm_grabHighR_021", {213, 1.65}},
    {"mm_grabHighR_022", {337, 1.64}}};

TEST(AsfAmc, AllHdm05ClipsLoadAndTheHandReachesTheShelf) {
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR");
  const std::string dir = testing::hdm05_dir();
  std::map<std::string, AsfSkeleton> asfs;
  int loaded = 0;
  for (const auto& [clip, expect] : kClips) {
    const std::string actor = clip.substr(0, 2);
    if (!asfs.count(actor)) asfs[actor] = read_asf(dir + "/asf/HDM_" + actor + ".asf");
    const Capture c = read_amc(dir + "/amc/HDM_" + clip + "_120.amc", asfs[actor]);
    EXPECT_EQ(c.motion.frames(), expect.first) << clip;
    EXPECT_DOUBLE_EQ(c.motion.rate_hz, 120.0);
    const int hand = c.skeleton.find("rfingers");  // the end of rhand
    ASSERT_GE(hand, 0);
    SkeletonPose pose;
    double top = -1e9;
    for (int f = 0; f < c.motion.frames(); ++f) {
      const auto col = c.motion.values.col(f);
      evaluate_pose(c.skeleton, std::span<const double>(col.data(), static_cast<std::size_t>(col.size())), pose);
      top = std::max(top, pose.position[static_cast<std::size_t>(hand)].y());
    }
    EXPECT_GE(top, 1.62) << clip;
    EXPECT_LE(top, 1.82) << clip;
    EXPECT_NEAR(top, expect.second, 0.02) << clip;
    ++loaded;
  }
  EXPECT_EQ(loaded, 22);
}

TEST(AsfAmc, Hdm05RightArmDofsMatchTheManifest) {
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR/asf/HDM_bd.asf");
  const AsfSkeleton asf = read_asf(testing::hdm05_dir() + "/asf/HDM_bd.asf");
  std::map<std::string, int> dofs;
  for (const AmcBone& b : asf.amc_bones) dofs[b.name] = b.count;
  EXPECT_EQ(dofs["root"], 6);
  EXPECT_EQ(dofs["rclavicle"], 2);
  EXPECT_EQ(dofs["rhumerus"], 3);
  EXPECT_EQ(dofs["rradius"], 1);
  EXPECT_EQ(dofs["rwrist"], 1);
  EXPECT_EQ(dofs["rhand"], 2);
  const Skeleton& s = asf.skeleton;
  EXPECT_TRUE(s.is_ancestor(s.find("thorax"), s.find("rclavicle")));
  EXPECT_EQ(s.joint(s.find("rfingers")).parent, s.find("rhand"));
  EXPECT_EQ(s.joint(s.find("rthumb")).parent, s.find("rwrist"));
}

}  // namespace
}  // namespace synergy::io
