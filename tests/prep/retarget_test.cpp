// Retargeting onto the synthesis chain: lengths recovered from joint positions, Θ0 recovered from
// a posture the chain can reach, root placement without a clavicle, and real sources (HuG-MP,
// HDM05 ASF/AMC, BVH; skipped without ../shared/mocap) with their residuals printed.
#include <synergy/prep/retarget.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>

#include <gtest/gtest.h>

#include <synergy/core/kinematics.hpp>
#include <synergy/io/hugmp.hpp>
#include <synergy/io/load_motion.hpp>
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/core/errors.hpp>
#include "tests/test_support.hpp"

namespace synergy::prep {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// Positions of every point of `chain` for the postures in `thetas`, shifted by `root`.
Motion motion_of(const Chain& chain, const std::vector<VectorQ>& thetas, const Eigen::Vector3d& root,
                 const std::vector<Role>& keep) {
  Motion m;
  m.name = "synthetic";
  m.resize(static_cast<int>(thetas.size()), keep);
  KinematicsWorkspace ws(chain);
  for (std::size_t f = 0; f < thetas.size(); ++f) {
    forward_kinematics(chain, ws, thetas[f]);
    for (int p = 0; p < chain.num_points(); ++p) {
      const int i = m.role_index(chain.point_role(p));
      if (i >= 0) m.point(static_cast<int>(f), i) = ws.point(p) + root;
    }
  }
  return m;
}

VectorQ posture(std::initializer_list<double> deg) {
  VectorQ q(static_cast<int>(deg.size()));
  int k = 0;
  for (const double d : deg) q[k++] = d * kDeg;
  return q;
}

const std::vector<Role> kAll = {Role::Clavicle, Role::Shoulder, Role::Elbow, Role::Wrist, Role::EndEffector};

TEST(Retarget, RecoversLengthsAndPostureOfTheChainItself) {
  ArmDimensions d;
  d.clavicle = 0.16;
  d.upper_arm = 0.33;
  d.forearm = 0.27;
  d.hand = 0.09;
  const Chain c = default_arm_chain(d);
  const std::vector<VectorQ> thetas = {posture({10, 5, 40, 15, 20, 70, 10}), posture({0, 0, 60, 10, 0, 30, 0}),
                                       posture({5, 0, 20, 30, -10, 90, -20})};
  const Eigen::Vector3d root(0.1, -0.05, 1.3);
  const Motion m = motion_of(c, thetas, root, kAll);
  const SegmentLengths l = measure_segment_lengths(m);
  EXPECT_NEAR(l.clavicle, 0.16, 1e-12);
  EXPECT_NEAR(l.upper_arm, 0.33, 1e-12);
  EXPECT_NEAR(l.forearm, 0.27, 1e-12);
  EXPECT_NEAR(l.hand, 0.09, 1e-12);
  Chain built = default_arm_chain();
  const RetargetResult r = retarget(m, {}, {}, &built);
  EXPECT_NEAR(built.joint(2).offset.z(), -0.33, 1e-12);
  EXPECT_FALSE(r.clavicle_fixed);
  EXPECT_TRUE(r.root.isApprox(root, 1e-12));
  EXPECT_LT(r.rms_residual, 1e-5) << r.message;
  EXPECT_EQ(r.points_fitted, 5);
  // The points, not necessarily the angles, are what must agree (the chain may be redundant), but
  // this posture is away from singularities: the shoulder and elbow angles come back.
  for (int k = 2; k < 6; ++k) EXPECT_NEAR(r.theta0[k], thetas[0][k], 1e-3) << c.dof_label(k);
  std::cout << "[retarget] chain's own posture: rms residual " << r.rms_residual << " m after " << r.iterations
            << " iterations\n";
}

TEST(Retarget, WithoutClavicleTheShouldersCoincide) {
  const Chain c = default_arm_chain();
  const Eigen::Vector3d root(0, 0.2, 0.5);
  const Motion m = motion_of(c, {posture({0, 0, 70, 20, 10, 50, 0})}, root,
                             {Role::Shoulder, Role::Elbow, Role::EndEffector});
  const RetargetResult r = fit_initial_posture(c, m, ArmDimensions{});
  EXPECT_TRUE(r.clavicle_fixed);
  EXPECT_EQ(r.theta0[0], 0.0);
  EXPECT_EQ(r.theta0[1], 0.0);
  KinematicsWorkspace ws(c);
  forward_kinematics(c, ws, r.theta0);
  EXPECT_TRUE((ws.point(1) + r.root).isApprox(m.point(0, 0), 1e-12));
  EXPECT_LT(r.rms_residual, 1e-4);
  const Motion moved = to_chain_frame(m, r.root);
  EXPECT_TRUE(moved.point(0, 0).isApprox(ws.point(1), 1e-12));
}

TEST(Retarget, AnUnreachablePointLeavesAResidual) {
  const Chain c = default_arm_chain();
  Motion m = motion_of(c, {posture({0, 0, 30, 0, 0, 40, 0})}, Eigen::Vector3d::Zero(), kAll);
  m.point(0, 4) += Eigen::Vector3d(0, 0, 0.5);  // hand 0.5 m away from where the arm can put it
  const RetargetResult r = fit_initial_posture(c, m, ArmDimensions{});
  EXPECT_GT(r.max_residual, 0.05);
  EXPECT_GT(r.rms_residual, 0.02);
}

TEST(Retarget, RejectsMotionsItCannotAnchorOrFit) {
  const Chain c = default_arm_chain();
  Motion m = motion_of(c, {posture({0, 0, 0, 0, 0, 0, 0})}, Eigen::Vector3d::Zero(), {Role::Elbow, Role::EndEffector});
  EXPECT_THROW(fit_initial_posture(c, m, ArmDimensions{}), InputError);
  Motion only_shoulder = motion_of(c, {posture({0, 0, 0, 0, 0, 0, 0})}, Eigen::Vector3d::Zero(), {Role::Shoulder});
  EXPECT_THROW(fit_initial_posture(c, only_shoulder, ArmDimensions{}), InputError);
  RetargetOptions o;
  o.frame = 5;
  Motion ok = motion_of(c, {posture({0, 0, 0, 0, 0, 0, 0})}, Eigen::Vector3d::Zero(), kAll);
  EXPECT_THROW(fit_initial_posture(c, ok, ArmDimensions{}, o), InputError);
  o = {};
  o.starts = 0;
  EXPECT_FALSE(o.validate().empty());
  o = {};
  o.initial = VectorQ::Zero(3);  // the chain has 7 DoFs
  EXPECT_THROW(fit_initial_posture(c, ok, ArmDimensions{}, o), InputError);
  EXPECT_THROW(track_motion(c, ok, VectorQ::Zero(3)), InputError);
}

TEST(Retarget, TrackingAMotionOfTheChainReproducesItFrameByFrame) {
  const Chain c = default_arm_chain();
  std::vector<VectorQ> thetas;
  for (int f = 0; f < 20; ++f) thetas.push_back(posture({5, 3, 30.0 + 2 * f, 10, 5, 40.0 + f, 10}));
  const Motion m = motion_of(c, thetas, Eigen::Vector3d::Zero(), kAll);
  const TrackResult t = track_motion(c, m, thetas[0]);
  ASSERT_EQ(t.angles.cols(), 20);
  EXPECT_LT(t.max_residual, 1e-4);
  EXPECT_NEAR(t.mean_rms, t.rms.mean(), 1e-15);
  for (int f = 0; f < 20; ++f) EXPECT_NEAR(t.angles(2, f), thetas[static_cast<std::size_t>(f)][2], 1e-3) << f;
}

void report(const char* source, const std::vector<double>& res) {
  double mean = 0, worst = 0;
  for (const double r : res) {
    mean += r;
    worst = std::max(worst, r);
  }
  mean /= static_cast<double>(res.size());
  std::cout << "[retarget] " << source << ": " << res.size() << " motions, Θ0 rms residual mean " << mean
            << " m, max " << worst << " m\n";
  ::testing::Test::RecordProperty(std::string("retarget_") + source + "_mean_m", std::to_string(mean));
  ::testing::Test::RecordProperty(std::string("retarget_") + source + "_max_m", std::to_string(worst));
}

TEST(Retarget, SyntheticSetFitsWithinItsNoise) {
  // The 12-DoF capture arm's rest posture is reachable by the 7-DoF chain; 1.5 mm noise remains.
  SyntheticReachingOptions o;
  o.subjects = 2;
  const auto trials = generate_synthetic_reaching(o);
  std::vector<double> res;
  for (const auto& t : trials) {
    const RetargetResult r = retarget(t.motion);
    EXPECT_FALSE(r.clavicle_fixed);
    res.push_back(r.rms_residual);
    EXPECT_LT(r.rms_residual, 0.01) << t.motion.name;
  }
  report("synthetic_2_subjects", res);
}

TEST(RetargetShared, HugmpFirstFramesFitExactly) {
  SYNERGY_REQUIRE_MOCAP("hug_mp/csv/S01_trajs.csv");
  const auto all = io::read_hugmp_csv((testing::mocap_dir() / "hug_mp/csv/S01_trajs.csv").string());
  io::HugmpSelection s;
  s.task = 4;
  const auto ms = io::select_motions(all, s);
  ASSERT_FALSE(ms.empty());
  std::vector<double> res;
  for (const Motion& m : ms) {
    const RetargetResult r = retarget(m);
    EXPECT_TRUE(r.clavicle_fixed);
    EXPECT_NEAR(r.dimensions.upper_arm, io::HugmpArm{}.upper_arm, 1e-9);
    EXPECT_NEAR(r.dimensions.forearm + r.dimensions.hand, io::HugmpArm{}.forearm_hand, 1e-9);
    res.push_back(r.rms_residual);
  }
  report("hugmp_S01_task4", res);
  for (const double r : res) EXPECT_LT(r, 0.005);
}

TEST(RetargetShared, Hdm05AndBvhFitClosely) {
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR/amc");
  namespace fs = std::filesystem;
  std::vector<double> res;
  for (const auto& e : fs::directory_iterator(testing::mocap_dir() / "hdm05_grabHighR/amc")) {
    if (e.path().extension() != ".amc") continue;
    const auto ms = io::load_any_motion(e.path().string());
    ASSERT_EQ(ms.size(), 1u);
    const RetargetResult r = retarget(ms[0]);
    res.push_back(r.rms_residual);
    EXPECT_LT(r.rms_residual, 0.03) << e.path() << ": " << r.message;
  }
  ASSERT_FALSE(res.empty());
  report("hdm05", res);
  const fs::path bvh = testing::mocap_dir() / "bvh/mocapbank_sample.bvh";
  if (fs::exists(bvh)) {
    const auto ms = io::load_any_motion(bvh.string());
    ASSERT_FALSE(ms.empty());
    const RetargetResult r = retarget(ms[0]);
    report("bvh_mocapbank", {r.rms_residual});
    EXPECT_LT(r.rms_residual, 0.03) << r.message;
  }
}

}  // namespace
}  // namespace synergy::prep
