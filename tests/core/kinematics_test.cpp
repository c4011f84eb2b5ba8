#include <synergy/core/kinematics.hpp>

#include <Eigen/LU>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <gtest/gtest.h>

#include "tests/kdl_reference.hpp"
#include "random_chains.hpp"

namespace synergy {
namespace {

std::vector<Chain> test_chains() {
  testing::TestRng rng(11);
  std::vector<Chain> chains{default_arm_chain()};
  ArmDimensions left;
  left.right = false;
  left.upper_arm = 0.34;
  chains.push_back(default_arm_chain(left));
  for (int j = 1; j <= 4; ++j) chains.push_back(testing::random_chain(rng, j));
  return chains;
}

TEST(Kinematics, AxisAngleIsARotation) {
  testing::TestRng rng(1);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d a = rng.vector(1).normalized();
    const double t = rng.uniform(-4, 4);
    const Eigen::Matrix3d r = axis_angle(a, t);
    EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    EXPECT_NEAR((r * a - a).norm(), 0, 1e-14);  // the axis is fixed
    EXPECT_NEAR(r.trace(), 1 + 2 * std::cos(t), 1e-14);
  }
}

TEST(Kinematics, JacobianEqualsCentralFiniteDifferences) {
  testing::TestRng rng(5);
  for (const Chain& chain : test_chains()) {
    KinematicsWorkspace ws(chain), fd(chain);
    for (int trial = 0; trial < 10; ++trial) {
      const VectorQ q = testing::random_posture(chain, rng);
      forward_kinematics_and_jacobian(chain, ws, q);
      const double h = 1e-6;
      for (int k = 0; k < chain.num_dofs(); ++k) {
        VectorQ qp = q, qm = q;
        qp[k] += h;
        qm[k] -= h;
        forward_kinematics(chain, fd, qp);
        const Eigen::Vector3d xp = fd.end_effector;
        forward_kinematics(chain, fd, qm);
        const Eigen::Vector3d column = (xp - fd.end_effector) / (2 * h);
        EXPECT_NEAR((ws.jacobian.col(k) - column).norm(), 0, 1e-8) << chain.name() << " dof " << k;
      }
    }
  }
}

TEST(Kinematics, ForwardKinematicsAndJacobianMatchOrocosKdl) {
  testing::TestRng rng(9);
  for (const Chain& chain : test_chains()) {
    const KDL::Chain kdl = testing::to_kdl(chain);
    ASSERT_EQ(kdl.getNrOfJoints(), static_cast<unsigned>(chain.num_dofs()));
    KDL::ChainFkSolverPos_recursive fk(kdl);
    KDL::ChainJntToJacSolver jac(kdl);
    KinematicsWorkspace ws(chain);
    for (int trial = 0; trial < 25; ++trial) {
      const VectorQ q = testing::random_posture(chain, rng);
      forward_kinematics_and_jacobian(chain, ws, q);
      const KDL::JntArray kq = testing::to_kdl(q);
      KDL::Frame tip;
      ASSERT_GE(fk.JntToCart(kq, tip), 0);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(ws.end_effector[c], tip.p(c), 1e-10) << chain.name();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(ws.end_rotation(r, c), tip.M(r, c), 1e-10);
      // Every joint position: KDL's frame at the end of each joint's offset segment.
      int segment = 0;
      for (int j = 0; j < chain.num_joints(); ++j) {
        KDL::Frame f;
        ASSERT_GE(fk.JntToCart(kq, f, segment + 1), 0);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(ws.joint_position[static_cast<size_t>(j)][c], f.p(c), 1e-10);
        segment += 1 + static_cast<int>(chain.joint(j).dofs.size());
      }
      KDL::Jacobian kj(kdl.getNrOfJoints());
      ASSERT_GE(jac.JntToJac(kq, kj), 0);
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < chain.num_dofs(); ++k)
          EXPECT_NEAR(ws.jacobian(r, k), kj(static_cast<unsigned>(r), static_cast<unsigned>(k)), 1e-10);
    }
  }
}

TEST(Kinematics, WorkspacePointsFollowTheChainsPointOrder) {
  const Chain chain = default_arm_chain();
  KinematicsWorkspace ws(chain);
  forward_kinematics(chain, ws, VectorQ::Zero(7));
  EXPECT_EQ(ws.point(0), Eigen::Vector3d::Zero());                    // sterno-clavicular joint
  EXPECT_NEAR((ws.point(1) - Eigen::Vector3d(0, -0.17, 0)).norm(), 0, 1e-15);  // shoulder
  EXPECT_NEAR((ws.point(2) - Eigen::Vector3d(0, -0.17, -0.30)).norm(), 0, 1e-15);  // elbow
  EXPECT_NEAR((ws.point(3) - Eigen::Vector3d(0, -0.17, -0.56)).norm(), 0, 1e-15);  // wrist
  EXPECT_NEAR((ws.point(4) - Eigen::Vector3d(0, -0.17, -0.64)).norm(), 0, 1e-15);  // hand
}

}  // namespace
}  // namespace synergy
