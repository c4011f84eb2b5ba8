#include <synergy/io/arm_extraction.hpp>

#include <numbers>

#include <gtest/gtest.h>

#include <synergy/io/load_motion.hpp>
#include "io_test_support.hpp"

namespace synergy::io {
namespace {

using testing::bvh_path;

std::string joint_of(const Motion& m, Role r) {
  const auto it = m.tags.find("joint." + std::string(role_name(r)));
  return it == m.tags.end() ? std::string() : it->second;
}

struct Expect {
  std::string file;
  std::string convention, trunk, clavicle, shoulder, elbow, wrist, end_effector;
};

TEST(ArmExtraction, FindsEveryRoleInEverySharedSource) {
  SYNERGY_REQUIRE_MOCAP("bvh");
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR");
  const std::vector<Expect> expect = {
      {bvh_path("mocapbank_sample.bvh"), "collar", "Chest2", "RightCollar", "RightShoulder", "RightElbow", "RightWrist",
       "RightWrist_EndSite"},
      {bvh_path("mixamo_sample.bvh"), "shoulder-arm-forearm-hand", "mixamorig:Spine2", "mixamorig:RightShoulder",
       "mixamorig:RightArm", "mixamorig:RightForeArm", "mixamorig:RightHand", "mixamorig:RightHandMiddle1"},
      {bvh_path("AV_8Walk_Meredith_HVHA_Rep1.bvh"), "shoulder-arm-forearm-hand", "Spine", "RightShoulder", "RightArm",
       "RightForeArm", "RightHand", "RightHand_End"},
      {testing::hdm05_dir() + "/amc/HDM_bd_grabHighR_001_120.amc", "acclaim", "thorax", "rclavicle", "rhumerus",
       "rradius", "rhand", "rfingers"},
  };
  for (const Expect& e : expect) {
    const std::vector<Motion> motions = load_any_motion(e.file);
    ASSERT_EQ(motions.size(), 1u);
    const Motion& m = motions[0];
    EXPECT_EQ(m.validate(), "");
    EXPECT_EQ(m.points(), 5) << e.file;
    EXPECT_EQ(m.tags.at("convention"), e.convention) << e.file;
    EXPECT_EQ(m.tags.at("trunk_joint"), e.trunk) << e.file;
    EXPECT_EQ(m.tags.at("lacking_roles"), "") << e.file;
    EXPECT_EQ(joint_of(m, Role::Clavicle), e.clavicle);
    EXPECT_EQ(joint_of(m, Role::Shoulder), e.shoulder);
    EXPECT_EQ(joint_of(m, Role::Elbow), e.elbow);
    EXPECT_EQ(joint_of(m, Role::Wrist), e.wrist);
    EXPECT_EQ(joint_of(m, Role::EndEffector), e.end_effector);
    // Trunk frame: the clavicle is the origin, the right shoulder lies to the right (−y), the hand
    // starts below the shoulder; segment lengths are human.
    const int f0 = 0;
    EXPECT_LT(m.point(f0, 0).norm(), 1e-9) << e.file;
    EXPECT_LT(m.point(f0, 1).y(), -0.1) << e.file;
    EXPECT_LT(m.point(f0, 4).z(), m.point(f0, 1).z()) << e.file;
    const double upper = (m.point(f0, 2) - m.point(f0, 1)).norm();
    const double fore = (m.point(f0, 3) - m.point(f0, 2)).norm();
    EXPECT_GT(upper, 0.2) << e.file;
    EXPECT_LT(upper, 0.4) << e.file;
    EXPECT_GT(fore, 0.18) << e.file;
    EXPECT_LT(fore, 0.35) << e.file;
    // Rigid segments keep their length in every frame.
    for (int f = 0; f < m.frames(); ++f) ASSERT_NEAR((m.point(f, 2) - m.point(f, 1)).norm(), upper, 1e-9);
  }
}

TEST(ArmExtraction, LeftArmIsOnTheLeft) {
  SYNERGY_REQUIRE_MOCAP("bvh/mocapbank_sample.bvh");
  LoadOptions o;
  o.arm.side = Side::Left;
  const Motion m = load_any_motion(bvh_path("mocapbank_sample.bvh"), o).at(0);
  EXPECT_EQ(joint_of(m, Role::Shoulder), "LeftShoulder");
  EXPECT_GT(m.point(0, 1).y(), 0.1);
  EXPECT_EQ(m.tags.at("arm"), "left");
}

TEST(ArmExtraction, TrunkFrameRemovesWholeBodyMotion) {
  SYNERGY_REQUIRE_MOCAP("bvh/mocapbank_sample.bvh");
  // mocapbank's root rotates Z X Y, so adding to its Zrotation turns the whole body about the world
  // z axis; with a root shift, the body moves rigidly and the arm must not change.
  Capture c = read_bvh(bvh_path("mocapbank_sample.bvh"));
  const Motion before = extract_arm(c);
  const SkeletonJoint& root = c.skeleton.joint(0);
  ASSERT_EQ(root.channels[3].type, ChannelType::Zrotation);
  for (int f = 0; f < c.motion.frames(); ++f) {
    c.motion.values(root.channels[0].index, f) += 0.7 + 0.001 * f;
    c.motion.values(root.channels[2].index, f) -= 0.3;
    c.motion.values(root.channels[3].index, f) += 0.5 + 0.002 * f;
  }
  const Motion after = extract_arm(c);
  EXPECT_LT((after.positions - before.positions).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ArmExtraction, Hdm05StepTowardTheShelfIsNotArmMotion) {
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR");
  // bd_002 steps 0.72 m; rclavicle is not animated, so the shoulder is fixed in the trunk frame,
  // and the hand reaches above the shoulder.
  const Motion m = load_any_motion(testing::hdm05_dir() + "/amc/HDM_bd_grabHighR_002_120.amc").at(0);
  const int s = m.role_index(Role::Shoulder), h = m.role_index(Role::EndEffector);
  double top = -1e9;
  for (int f = 0; f < m.frames(); ++f) {
    ASSERT_LT((m.point(f, s) - m.point(0, s)).norm(), 1e-9);
    top = std::max(top, m.point(f, h).z() - m.point(f, s).z());
  }
  EXPECT_GT(top, 0.1);
  EXPECT_EQ(m.angles.rows(), 9);  // rclavicle 2, rhumerus 3, rradius 1, rwrist 1, rhand 2
  EXPECT_EQ(m.dof_names.front(), "rclavicle.Zrotation");
}

TEST(ArmExtraction, ExplicitNamesOverrideAndUnknownNamesThrow) {
  SYNERGY_REQUIRE_MOCAP("bvh/AV_8Walk_Meredith_HVHA_Rep1.bvh");
  const Capture c = read_bvh(bvh_path("AV_8Walk_Meredith_HVHA_Rep1.bvh"));
  ArmOptions o;
  o.end_effector = "RightHandThumb1";
  const ArmMapping m = find_arm(c.skeleton, o);
  EXPECT_EQ(c.skeleton.joint(m.joint_of(Role::EndEffector)).name, "RightHandThumb1");
  EXPECT_EQ(m.convention, "shoulder-arm-forearm-hand+explicit");
  o.end_effector = "NoSuchJoint";
  testing::expect_io_error([&] { find_arm(c.skeleton, o); }, c.skeleton.name(), "NoSuchJoint");
  ArmOptions wrong;
  wrong.shoulder = "LeftArm";  // not above RightForeArm
  testing::expect_io_error([&] { find_arm(c.skeleton, wrong); }, c.skeleton.name(), "not below");
}

TEST(ArmExtraction, ReportsLackingRolesAndRejectsArmlessSkeletons) {
  // A skeleton with RightArm/RightForeArm/RightHand but no clavicle and no hand end.
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT Chest\n{\nOFFSET 0 40 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT RightArm\n{\nOFFSET -20 10 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
      "JOINT RightForeArm\n{\nOFFSET -30 0 0\nCHANNELS 1 Zrotation\n"
      "JOINT RightHand\n{\nOFFSET -25 0 0\nCHANNELS 1 Zrotation\n}\n}\n}\n"
      "JOINT Head\n{\nOFFSET 0 100 0\nCHANNELS 0\n}\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0 0 0\n";
  BvhOptions cm;
  cm.metres_per_unit = 0.01;
  const Capture c = parse_bvh(text, "noclav.bvh", cm);
  const ArmMapping m = find_arm(c.skeleton);
  EXPECT_EQ(m.lacking(), (std::vector<Role>{Role::Clavicle, Role::EndEffector}));
  const Motion arm = extract_arm(c, m);
  EXPECT_EQ(arm.tags.at("lacking_roles"), "clavicle,end_effector");
  EXPECT_EQ(arm.points(), 3);
  // Origin at the trunk joint (Chest) when there is no clavicle: the shoulder is 0.2 m right, 0.1 m up.
  EXPECT_NEAR((arm.point(0, 0) - Eigen::Vector3d(0, -0.2, 0.1)).norm(), 0.0, 1e-12);
  // Facing +z with the left side at +x: the forearm points to −y (right) in the trunk frame.
  EXPECT_NEAR((arm.point(0, 1) - Eigen::Vector3d(0, -0.5, 0.1)).norm(), 0.0, 1e-12);
  ArmOptions left;
  left.side = Side::Left;
  testing::expect_io_error([&] { find_arm(c.skeleton, left); }, "noclav.bvh", "no left arm found");
  EXPECT_TRUE(m.warnings.empty());
  EXPECT_EQ(arm.tags.count("warnings"), 0u);
  // A zero-length forearm is legal but suspicious: a warning, carried to the motion's tags.
  std::string zero = text;
  zero.replace(zero.find("OFFSET -25 0 0"), 14, "OFFSET 0 0 0");
  const Capture z = parse_bvh(zero, "zero.bvh", cm);
  const ArmMapping zm = find_arm(z.skeleton);
  ASSERT_EQ(zm.warnings.size(), 1u);
  EXPECT_EQ(zm.warnings[0], "zero.bvh: warning: the arm segment from the elbow 'RightForeArm' to the wrist "
                            "'RightHand' has zero length in the rest pose");
  EXPECT_EQ(extract_arm(z, zm).tags.at("warnings"), zm.warnings[0]);
}

TEST(LoadMotion, FindsTheAsfBesideAnAmcAndRejectsUnknownTypes) {
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR");
  const std::string amc = testing::hdm05_dir() + "/amc/HDM_dg_grabHighR_011_120.amc";
  EXPECT_EQ(std::filesystem::path(find_skeleton_for_amc(amc)).filename(), "HDM_dg.asf");
  const auto c = load_capture(amc);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->format, "ASF/AMC");
  testing::expect_io_error([] { load_any_motion("motion.xyz"); }, "motion.xyz", "unknown motion file type");
  testing::expect_io_error([] { find_skeleton_for_amc("/nonexistent/dir/x.amc"); }, "/nonexistent/dir/x.amc",
                           "--skeleton");
}

}  // namespace
}  // namespace synergy::io
