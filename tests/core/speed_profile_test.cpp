// The hand speed profile (core/speed_profile.hpp) on hand-computed motions.
#include <synergy/core/speed_profile.hpp>

#include <cmath>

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

}  // namespace
}  // namespace synergy
