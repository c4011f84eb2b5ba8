#include <synergy/core/distance.hpp>

#include <synergy/core/errors.hpp>

#include <gtest/gtest.h>

namespace synergy {
namespace {

/// A motion whose points move on straight lines: point p at frame f is base_p + f·step.
Motion line_motion(int frames, double rate, std::vector<Role> roles, Eigen::Vector3d step, double shift = 0.0) {
  Motion m;
  m.rate_hz = rate;
  m.resize(frames, roles);
  for (int f = 0; f < frames; ++f)
    for (int p = 0; p < m.points(); ++p)
      m.point(f, p) = Eigen::Vector3d(p * 0.1 + shift, -p * 0.2, 1.0) + (f / rate) * step;
  return m;
}

const std::vector<Role> kArm{Role::Clavicle, Role::Shoulder, Role::Elbow, Role::Wrist, Role::EndEffector};

TEST(Distance, IdenticalMotionsAreAtZero) {
  const Motion a = line_motion(30, 100, kArm, {0.1, 0.2, 0.3});
  EXPECT_EQ(distance(a, a), 0.0);
}

TEST(Distance, HandComputedConstantOffset) {
  // Every point of B is 3 cm away from A's along x: d = 0.03 m exactly.
  const Motion a = line_motion(20, 100, kArm, {0, 0, 0.5});
  const Motion b = line_motion(20, 100, kArm, {0, 0, 0.5}, 0.03);
  EXPECT_NEAR(distance(a, b), 0.03, 1e-15);
  EXPECT_NEAR(distance(b, a), 0.03, 1e-15);
}

TEST(Distance, HandComputedPerFrameMeanOverPointsThenFrames) {
  Motion a, b;
  a.resize(2, {Role::Shoulder, Role::EndEffector});
  b.resize(2, {Role::Shoulder, Role::EndEffector});
  // Frame 0: distances 0 and 0.4 → mean 0.2. Frame 1: 0.3 and 0.5 → mean 0.4. d = 0.3.
  b.point(0, 1) = Eigen::Vector3d(0.4, 0, 0);
  b.point(1, 0) = Eigen::Vector3d(0, 0.3, 0);
  b.point(1, 1) = Eigen::Vector3d(0.3, 0.4, 0);
  const Eigen::VectorXd per = frame_distances(a, b);
  ASSERT_EQ(per.size(), 2);
  EXPECT_NEAR(per[0], 0.2, 1e-15);
  EXPECT_NEAR(per[1], 0.4, 1e-15);
  EXPECT_NEAR(distance(a, b), 0.3, 1e-15);
}

TEST(Distance, AveragesOverTheFramesOfTheShorterMotion) {
  Motion a = line_motion(10, 100, kArm, {0, 0, 0});
  Motion b = line_motion(25, 100, kArm, {0, 0, 0});
  for (int f = 10; f < 25; ++f)
    for (int p = 0; p < b.points(); ++p) b.point(f, p).x() += 5.0;  // beyond A's end: ignored
  EXPECT_EQ(frame_distances(a, b).size(), 10);
  EXPECT_EQ(distance(a, b), 0.0);
}

TEST(Distance, ComparesOnlyTheRolesBothMotionsHave) {
  Motion a = line_motion(5, 100, kArm, {0, 0, 0});
  // B lacks clavicle and wrist (like HuG-MP): those of A are ignored, whatever they hold.
  Motion b = line_motion(5, 100, {Role::Shoulder, Role::Elbow, Role::EndEffector}, {0, 0, 0});
  for (int f = 0; f < 5; ++f) {
    b.point(f, 0) = a.point(f, 1);
    b.point(f, 1) = a.point(f, 2) + Eigen::Vector3d(0, 0, 0.06);
    b.point(f, 2) = a.point(f, 4);
    a.point(f, 0).z() += 9;
    a.point(f, 3).z() += 9;
  }
  EXPECT_NEAR(distance(a, b), 0.02, 1e-15);  // (0 + 0.06 + 0) / 3
  const RoleMatch m = match_roles(a.roles, b.roles);
  EXPECT_EQ(m.roles, (std::vector<Role>{Role::Shoulder, Role::Elbow, Role::EndEffector}));
  Motion c;
  c.resize(5, {Role::Clavicle});
  EXPECT_THROW(distance(b, c), InputError);
}

TEST(Distance, ResamplesToTheHigherFrameRate) {
  // The same straight-line motion captured at 100 Hz and at 40 Hz over 1.5 s: linear
  // interpolation is exact on lines, so the distance is zero.
  const Motion fast = line_motion(151, 100, kArm, {0.2, -0.1, 0.4});
  const Motion slow = line_motion(61, 40, kArm, {0.2, -0.1, 0.4});
  EXPECT_NEAR(distance(fast, slow), 0.0, 1e-14);
  EXPECT_NEAR(distance(slow, fast), 0.0, 1e-14);
  const Motion up = resample(slow, 100);
  EXPECT_EQ(up.frames(), 151);
  EXPECT_NEAR((up.point(150, 4) - fast.point(150, 4)).norm(), 0, 1e-14);
  // A shifted copy at another rate keeps the shift.
  const Motion shifted = line_motion(61, 40, kArm, {0.2, -0.1, 0.4}, 0.05);
  EXPECT_NEAR(distance(fast, shifted), 0.05, 1e-14);
}

TEST(Distance, RejectsEmptyMotions) {
  Motion empty;
  empty.roles = kArm;
  const Motion a = line_motion(5, 100, kArm, {0, 0, 0});
  EXPECT_THROW(distance(a, empty), InputError);
}

TEST(Motion, ValidateSliceAndSpeed) {
  Motion m = line_motion(11, 10, kArm, {0.3, 0.4, 0});  // 0.5 m/s
  EXPECT_EQ(m.validate(), "");
  EXPECT_DOUBLE_EQ(m.duration(), 1.0);
  const Eigen::VectorXd v = end_effector_speed(m);
  for (int f = 0; f < 11; ++f) EXPECT_NEAR(v[f], 0.5, 1e-12);
  const Motion s = m.slice(2, 5);
  EXPECT_EQ(s.frames(), 4);
  EXPECT_EQ(s.point(0, 4), m.point(2, 4));
  EXPECT_THROW(m.slice(5, 20), InputError);
  m.point(3, 1).x() = std::nan("");
  EXPECT_EQ(m.validate(), "non-finite position");
  m.roles[1] = Role::Clavicle;
  EXPECT_NE(m.validate().find("appears twice"), std::string::npos);
}

}  // namespace
}  // namespace synergy
