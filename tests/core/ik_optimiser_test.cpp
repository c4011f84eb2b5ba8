#include <synergy/core/ik_optimiser.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include <synergy/core/kinematics.hpp>
#include <synergy/core/errors.hpp>
#include "random_chains.hpp"

namespace synergy {
namespace {

/// Pseudo-inverse from Eigen's JacobiSVD, truncating singular values below `min_singular`.
Eigen::VectorXd reference_pinv(const Jacobian& j, const Eigen::Vector3d& dx, double min_singular) {
  const Eigen::MatrixXd jd = j;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jd, Eigen::ComputeThinU | Eigen::ComputeThinV);
  Eigen::VectorXd inv = svd.singularValues();
  for (Eigen::Index i = 0; i < inv.size(); ++i) inv[i] = inv[i] >= min_singular ? 1.0 / inv[i] : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose() * dx;
}

struct Fixture {
  Chain chain = default_arm_chain();
  KinematicsWorkspace ws{chain};
  testing::TestRng rng{21};
  Eigen::Vector3d dx;
  void next() {
    forward_kinematics_and_jacobian(chain, ws, testing::random_posture(chain, rng));
    dx = rng.vector(0.3);
  }
};

TEST(IkOptimiser, JacobianTransposeIsGainTimesJtDx) {
  Fixture f;
  JacobianTranspose jt(2.5);
  VectorQ v;
  for (int i = 0; i < 20; ++i) {
    f.next();
    ASSERT_TRUE(jt.velocities(f.ws.jacobian, f.dx, v));
    const Eigen::VectorXd want = 2.5 * f.ws.jacobian.transpose() * f.dx;
    EXPECT_NEAR((v - want).norm(), 0, 1e-14);
  }
}

TEST(IkOptimiser, NormalisedTransposeMovesAtFixedJointSpeed) {
  Fixture f;
  NormalisedTranspose njt(0.7);
  VectorQ v;
  for (int i = 0; i < 20; ++i) {
    f.next();
    ASSERT_TRUE(njt.velocities(f.ws.jacobian, f.dx, v));
    EXPECT_NEAR(v.norm(), 0.7, 1e-14);
    const Eigen::VectorXd g = f.ws.jacobian.transpose() * f.dx;
    EXPECT_NEAR(v.dot(g) / (v.norm() * g.norm()), 1.0, 1e-14);  // same direction as JᵀΔX
  }
  ASSERT_TRUE(njt.velocities(f.ws.jacobian, Eigen::Vector3d::Zero(), v));
  EXPECT_EQ(v.norm(), 0.0);  // at the target it stands still
}

TEST(IkOptimiser, PseudoInverseEqualsJacobiSvdAwayFromSingularities) {
  Fixture f;
  PseudoInverse svd(1.0, 1e-3);
  VectorQ v;
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    f.next();
    const Eigen::JacobiSVD<Eigen::MatrixXd> s{Eigen::MatrixXd(f.ws.jacobian)};
    if (s.singularValues().minCoeff() < 0.05) continue;  // near a singularity: tested below
    ASSERT_TRUE(svd.velocities(f.ws.jacobian, f.dx, v));
    EXPECT_NEAR((v - reference_pinv(f.ws.jacobian, f.dx, 0.0)).norm(), 0, 1e-9);
    // It solves J·v = ΔX exactly (3 ≤ n, full row rank).
    EXPECT_NEAR((f.ws.jacobian * v - f.dx).norm(), 0, 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(IkOptimiser, PseudoInverseTruncatesNearSingularities) {
  // Outstretched arm: the end effector cannot move along the arm, one singular value is zero.
  const Chain chain = default_arm_chain();
  KinematicsWorkspace ws(chain);
  VectorQ q = VectorQ::Zero(7);
  q[0] = q[1] = 0.0;
  // Freeze all but the shoulder and elbow flexions to force a rank-deficient planar problem.
  forward_kinematics_and_jacobian(chain, ws, q);
  Jacobian j = ws.jacobian;
  j.col(0).setZero();
  j.col(1).setZero();
  j.col(3).setZero();
  j.col(4).setZero();
  j.col(6).setZero();
  const Eigen::JacobiSVD<Eigen::MatrixXd> s{Eigen::MatrixXd(j)};
  ASSERT_LT(s.singularValues().minCoeff(), 1e-12);
  const Eigen::Vector3d dx(0.1, 0.05, -0.2);
  for (const double threshold : {1e-3, 0.1}) {
    PseudoInverse svd(1.0, threshold);
    VectorQ v;
    ASSERT_TRUE(svd.velocities(j, dx, v));
    EXPECT_NEAR((v - reference_pinv(j, dx, threshold)).norm(), 0, 1e-9) << threshold;
    EXPECT_TRUE(v.allFinite());
  }
}

TEST(IkOptimiser, DampedLeastSquaresMatchesItsFormula) {
  Fixture f;
  DampedLeastSquares dls(1.5, 0.05);
  VectorQ v;
  for (int i = 0; i < 20; ++i) {
    f.next();
    ASSERT_TRUE(dls.velocities(f.ws.jacobian, f.dx, v));
    const Eigen::MatrixXd j = f.ws.jacobian;
    const Eigen::Matrix3d a = j * j.transpose() + 0.05 * 0.05 * Eigen::Matrix3d::Identity();
    const Eigen::VectorXd want = 1.5 * j.transpose() * a.inverse() * f.dx;
    EXPECT_NEAR((v - want).norm(), 0, 1e-10);
  }
}

TEST(IkOptimiser, RegistryCreatesBuiltInsAndUserOptimisers) {
  for (const char* name : {"JT", "NJT", "SVD", "DLS"}) EXPECT_EQ(make_ik_optimiser(name)->name(), name);
  try {
    make_ik_optimiser("XYZ");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown IK optimiser 'XYZ' (known: DLS, JT, NJT, SVD"), std::string::npos)
        << e.what();
  }
  class Zero final : public IkOptimiser {
   public:
    std::string name() const override { return "ZERO"; }
    bool velocities(const Jacobian& j, const Eigen::Vector3d&, VectorQ& v) override {
      v.setZero(j.cols());
      return true;
    }
  };
  register_ik_optimiser("ZERO", [](const IkOptions&) { return std::make_unique<Zero>(); });
  EXPECT_EQ(make_ik_optimiser("ZERO")->name(), "ZERO");
  const auto names = ik_optimiser_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "ZERO"), names.end());
}

TEST(IkOptimiser, InvalidOptionsAreRejectedWithFieldAndValue) {
  IkOptions o;
  EXPECT_EQ(o.validate(), "");
  o.jt_gain = -1;
  EXPECT_EQ(o.validate(), "jt_gain: -1: must be > 0");
  o = {};
  o.dls_damping = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(o.validate().find("dls_damping: nan"), std::string::npos);
  o = {};
  o.svd_min_singular = -0.5;
  EXPECT_THROW(make_ik_optimiser("SVD", o), InputError);
}

}  // namespace
}  // namespace synergy
