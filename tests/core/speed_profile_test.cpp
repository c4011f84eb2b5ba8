// The hand speed profile (core/speed_profile.hpp) on hand-computed motions.
#include <synergy/core/speed_profile.hpp>

#include <cmath>

#include <synergy/core/controller.hpp>
#include <synergy/core/errors.hpp>

#include <gtest/gtest.h>

namespace synergy {
namespace {

Motion line(const std::vector<double>& x, double rate) {
  Motion m;
  m.rate_hz = rate;
  m.resize(static_cast<int>(x.size()), {Role::EndEffector});
  for (int f = 0; f < m.frames(); ++f) m.point(f, 0) = Eigen::Vector3d(x[static_cast<size_t>(f)], 0, 0);
  return m;
}

TEST(SpeedProfile, CentralDifferencesInMetresPerSecondOneSidedAtTheEnds) {
  // x = 0, 0.01, 0.03, 0.06, 0.10 m at 100 Hz.
  const Eigen::VectorXd v = hand_speed_profile(line({0, 0.01, 0.03, 0.06, 0.10}, 100));
  ASSERT_EQ(v.size(), 5);
  EXPECT_NEAR(v[0], 1.0, 1e-12);  // (0.01 − 0) · 100
  EXPECT_NEAR(v[1], 1.5, 1e-12);  // (0.03 − 0) · 100 / 2
  EXPECT_NEAR(v[2], 2.5, 1e-12);
  EXPECT_NEAR(v[3], 3.5, 1e-12);
  EXPECT_NEAR(v[4], 4.0, 1e-12);
  const SpeedPeak all = speed_peak(v, 100);
  EXPECT_EQ(all.frame, 4);
  EXPECT_NEAR(all.time_s, 0.04, 1e-15);
  const SpeedPeak reach = speed_peak(v, 100, 0, 2);  // the first sub-movement only
  EXPECT_EQ(reach.frame, 2);
  EXPECT_EQ(reach.speed, v[2]);
}

TEST(SpeedProfile, CorrelationIsPearsonsOverTheCommonFrames) {
  Eigen::VectorXd a(4), b(5);
  a << 1, 2, 3, 4;
  b << 2, 4, 6, 8, 100;  // the fifth frame is beyond a's end
  EXPECT_NEAR(speed_correlation(a, b), 1.0, 1e-12);
  EXPECT_NEAR(speed_correlation(a, -b), -1.0, 1e-12);
  Eigen::VectorXd c(4);
  c << 1, -1, -1, 1;  // orthogonal to a's trend: 1·(−1.5) − 1·(−0.5) − 1·0.5 + 1·1.5 = 0
  EXPECT_NEAR(speed_correlation(a, c), 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(speed_correlation(a, Eigen::VectorXd::Constant(4, 2.0))));
}

TEST(SpeedProfile, SpeedErrorIsTheMeanAbsoluteDifferenceOverTheCommonFrames) {
  // Profiles 1, 1.5, 2.5, 3.5, 4 (above) and 1, 1, 1: |0| + |0.5| + |1.5| over 3 frames.
  const Eigen::VectorXd a = hand_speed_profile(line({0, 0.01, 0.03, 0.06, 0.10}, 100));
  const Eigen::VectorXd b = hand_speed_profile(line({0, 0.01, 0.02}, 100));
  EXPECT_NEAR(speed_error(a, b), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(speed_error(a, a), 0.0);
  EXPECT_TRUE(std::isinf(speed_error(a, Eigen::VectorXd())));
}

TEST(SpeedProfile, TheStreamedSpeedErrorOfAScoringSynthesisEqualsTheStoredProfilesOne) {
  // score_parts_against measures the speed error frame by frame; it must equal the profile of
  // the stored synthesis against the captured one, bit for bit, and its distance score_against's.
  const Chain chain = default_arm_chain();
  VectorQ q0(7);
  q0 << 0, 0, 0.2, 0.15, 0, 1.4, 0;
  Task task;
  task.targets.push_back({Eigen::Vector3d(0.35, -0.2, -0.1), -1});
  task.targets.push_back({Eigen::Vector3d(0.3, -0.3, 0.1), 90});
  auto jt = make_ik_optimiser("JT");
  const auto sc = make_synergy_model("SC");
  Params truth(9), other(9);
  truth << 1.5, 0.5, 2.0, 1.0, 0.7, 1.2, 0.3, 3.0, 8.0;
  other << 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 6.0;
  const Motion captured = synthesize_frames(chain, q0, task, *jt, *sc, truth, {}, 160);
  const Eigen::VectorXd cap = hand_speed_profile(captured);
  Controller controller(chain);
  const ScoreParts same = score_parts_against(controller, captured, cap, q0, task, *jt, *sc, truth, {});
  EXPECT_EQ(same.distance, 0.0);
  EXPECT_EQ(same.speed_error, 0.0);
  const ScoreParts parts = score_parts_against(controller, captured, cap, q0, task, *jt, *sc, other, {});
  const Motion synthesised = synthesize_frames(chain, q0, task, *jt, *sc, other, {}, 160);
  EXPECT_EQ(parts.speed_error, speed_error(hand_speed_profile(synthesised), cap));
  EXPECT_GT(parts.speed_error, 0.005);
  EXPECT_EQ(parts.distance, score_against(controller, captured, q0, task, *jt, *sc, other, {}));
  // One frame: no speed, so the error is the captured speed (0 for a single frame).
  const Motion one = synthesize_frames(chain, q0, task, *jt, *sc, truth, {}, 1);
  EXPECT_EQ(score_parts_against(controller, one, hand_speed_profile(one), q0, task, *jt, *sc, other, {}).speed_error,
            0.0);
  EXPECT_THROW(score_parts_against(controller, captured, Eigen::VectorXd::Zero(3), q0, task, *jt, *sc, other, {}),
               InputError);
}

}  // namespace
}  // namespace synergy
