#include <synergy/core/chain.hpp>

#include <numbers>

#include <gtest/gtest.h>

#include <synergy/core/kinematics.hpp>
#include "random_chains.hpp"

namespace synergy {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Chain, DefaultArmIsThePapersFourJointsSevenDofs) {
  const Chain c = default_arm_chain();
  ASSERT_EQ(c.num_joints(), 4);
  EXPECT_EQ(c.num_dofs(), 7);
  EXPECT_EQ(c.joint(0).role, Role::Clavicle);
  EXPECT_EQ(c.joint(0).dofs.size(), 2u);
  EXPECT_EQ(c.joint(1).role, Role::Shoulder);
  EXPECT_EQ(c.joint(1).dofs.size(), 3u);
  EXPECT_EQ(c.joint(2).role, Role::Elbow);
  EXPECT_EQ(c.joint(2).dofs.size(), 1u);
  EXPECT_EQ(c.joint(3).role, Role::Wrist);
  EXPECT_EQ(c.joint(3).dofs.size(), 1u);
  EXPECT_EQ(c.num_points(), 5);
  EXPECT_EQ(c.point_role(4), Role::EndEffector);
  EXPECT_EQ(c.dof_label(5), "elbow.flexion");
  EXPECT_EQ(c.first_dof(2), 5);
  EXPECT_EQ(c.joint_of_dof(4), 1);
}

TEST(Chain, SegmentLengthsAreSettablePerSubject) {
  ArmDimensions d;
  d.clavicle = 0.2;
  d.upper_arm = 0.33;
  d.forearm = 0.28;
  d.hand = 0.1;
  const Chain c = default_arm_chain(d);
  KinematicsWorkspace ws(c);
  forward_kinematics(c, ws, VectorQ::Zero(7));
  // Θ = 0: the arm hangs straight down from a shoulder 0.2 m to the right of the sternum.
  EXPECT_NEAR((ws.end_effector - Eigen::Vector3d(0, -0.2, -0.71)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(c.reach(), 0.2 + 0.33 + 0.28 + 0.1, 1e-15);
  d.upper_arm = -1;
  EXPECT_THROW(default_arm_chain(d), ChainError);
}

TEST(Chain, AnatomicalSignsOfTheDefaultArm) {
  const Chain c = default_arm_chain();
  KinematicsWorkspace ws(c);
  VectorQ q = VectorQ::Zero(7);
  q[2] = 90 * kDeg;  // shoulder flexion: the arm points forward
  forward_kinematics(c, ws, q);
  EXPECT_NEAR((ws.end_effector - Eigen::Vector3d(0.64, -0.17, 0)).norm(), 0.0, 1e-12);
  q.setZero();
  q[3] = 90 * kDeg;  // abduction: the right arm points to the right (−y)
  forward_kinematics(c, ws, q);
  EXPECT_NEAR((ws.end_effector - Eigen::Vector3d(0, -0.81, 0)).norm(), 0.0, 1e-12);
  q.setZero();
  q[5] = 90 * kDeg;  // elbow flexion: the forearm points forward
  forward_kinematics(c, ws, q);
  EXPECT_NEAR((ws.end_effector - Eigen::Vector3d(0.34, -0.17, -0.30)).norm(), 0.0, 1e-12);
  q[4] = 90 * kDeg;  // internal rotation swings the flexed forearm towards the body (+y)
  forward_kinematics(c, ws, q);
  EXPECT_NEAR((ws.end_effector - Eigen::Vector3d(0, 0.17, -0.30)).norm(), 0.0, 1e-12);
  q.setZero();
  q[0] = 30 * kDeg;  // clavicle elevation raises the shoulder
  forward_kinematics(c, ws, q);
  EXPECT_GT(ws.joint_position[1].z(), 0.08);
}

TEST(Chain, LeftArmIsTheMirrorImageOfTheRight) {
  ArmDimensions d;
  const Chain right = default_arm_chain(d);
  d.right = false;
  const Chain left = default_arm_chain(d);
  testing::TestRng rng(7);
  KinematicsWorkspace wr(right), wl(left);
  for (int i = 0; i < 20; ++i) {
    const VectorQ q = testing::random_posture(right, rng);
    forward_kinematics(right, wr, q);
    forward_kinematics(left, wl, q);
    for (int p = 0; p < right.num_points(); ++p) {
      const Eigen::Vector3d mirrored(wr.point(p).x(), -wr.point(p).y(), wr.point(p).z());
      EXPECT_NEAR((wl.point(p) - mirrored).norm(), 0.0, 1e-12) << "point " << p;
    }
  }
}

TEST(Chain, FormatThenParseReproducesTheChainExactly) {
  testing::TestRng rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Chain a = trial == 0 ? default_arm_chain() : testing::random_chain(rng, 1 + trial % 4);
    const Chain b = parse_chain(format_chain(a), "roundtrip");
    ASSERT_EQ(a.num_dofs(), b.num_dofs());
    ASSERT_EQ(a.num_joints(), b.num_joints());
    EXPECT_EQ(a.name(), b.name());
    for (int j = 0; j < a.num_joints(); ++j) {
      EXPECT_EQ(a.joint(j).name, b.joint(j).name);
      EXPECT_EQ(a.joint(j).role, b.joint(j).role);
      EXPECT_EQ(a.joint(j).offset, b.joint(j).offset);
    }
    for (int k = 0; k < a.num_dofs(); ++k) {
      EXPECT_EQ(a.axis(k), b.axis(k));
      EXPECT_EQ(a.lower()[k], b.lower()[k]);
      EXPECT_EQ(a.upper()[k], b.upper()[k]);
    }
    EXPECT_EQ(a.end_offset(), b.end_offset());
    EXPECT_EQ(format_chain(a), format_chain(b));
  }
}

TEST(Chain, ParsesTheDocumentedFormatWithDegreesAndComments) {
  const Chain c = parse_chain(
      "# a planar two-link arm\r\n"
      "chain planar\n"
      "joint shoulder role shoulder offset 0 0 0   # at the origin\n"
      "\tdof flexion axis 0 -2 0 limits -90 180\n"
      "joint elbow role elbow offset 0 0 -0.3\n"
      "  dof flexion axis 0 -1 0 limits_rad 0 2.5\n"
      "end_effector offset 0 0 -0.25\n",
      "planar.chain");
  EXPECT_EQ(c.name(), "planar");
  EXPECT_EQ(c.num_dofs(), 2);
  EXPECT_EQ(c.axis(0), Eigen::Vector3d(0, -1, 0));  // normalised
  EXPECT_DOUBLE_EQ(c.lower()[0], -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(c.upper()[1], 2.5);
}

void expect_parse_error(const std::string& text, const std::string& fragment) {
  try {
    parse_chain(text, "bad.chain");
    FAIL() << "no error for: " << text;
  } catch (const ChainError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Chain, ParseErrorsNameTheLineAndTheProblem) {
  const std::string j = "joint s role shoulder offset 0 0 0\n";
  const std::string d = "dof f axis 0 1 0 limits -90 90\n";
  const std::string e = "end_effector offset 0 0 -1\n";
  expect_parse_error(j + d + "bogus 1 2\n" + e, "bad.chain:3: unknown keyword 'bogus'");
  expect_parse_error(j + "dof f axis 0 1 x limits -90 90\n" + e, "bad.chain:2: bad axis 'x'");
  expect_parse_error(j + "dof f axis 0 1 0 limits -90 nan\n" + e, "bad.chain:2: bad upper limit 'nan'");
  expect_parse_error(j + "dof f axis 0 0 0 limits -90 90\n" + e, "axis is zero");
  expect_parse_error(j + "dof f axis 0 1 0 limits 90 -90\n" + e, "not finite and ordered");
  expect_parse_error(j + d + d + d + d + e, "bad.chain:5: joint 's' has more than 3 DoFs");
  expect_parse_error(d + j + e, "bad.chain:1: 'dof' before any 'joint'");
  expect_parse_error(j + d, "missing 'end_effector");
  expect_parse_error(j + e, "0 DoFs");
  expect_parse_error(j + d + "joint s role elbow offset 0 0 1\n" + d + e, "duplicate joint name");
  expect_parse_error(j + d + "joint t role shoulder offset 0 0 1\n" + d + e, "role 'shoulder' used twice");
  expect_parse_error("joint s role knee offset 0 0 0\n", "bad.chain:1: unknown role 'knee'");
  expect_parse_error(j + d + e + e, "bad.chain:4: 'end_effector' given twice");
  expect_parse_error(j + "dof f axis 0 1 0 limits -90 1e999\n" + e, "bad upper limit");
  std::string many;
  for (int i = 0; i < 9; ++i) many += "joint j" + std::to_string(i) + " role shoulder offset 0 0 0\n" + d;
  expect_parse_error(many + e, "more than 8 joints");
}

TEST(Chain, ClampKeepsPosturesInsideTheLimits) {
  const Chain c = default_arm_chain();
  VectorQ q = VectorQ::Constant(7, 10.0);
  c.clamp(q);
  EXPECT_EQ(q, c.upper());
  q = VectorQ::Constant(7, -10.0);
  c.clamp(q);
  EXPECT_EQ(q, c.lower());
}

TEST(Chain, RoleNamesRoundTrip) {
  for (int r = 0; r < kRoleCount; ++r) EXPECT_EQ(parse_role(role_name(static_cast<Role>(r))), static_cast<Role>(r));
  EXPECT_EQ(parse_role("hand"), Role::EndEffector);
  EXPECT_FALSE(parse_role("knee"));
}

}  // namespace
}  // namespace synergy
