#include <synergy/core/speed_profile.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <synergy/core/errors.hpp>

namespace synergy {

Eigen::VectorXd hand_speed_profile(const Motion& motion) { return end_effector_speed(motion); }

SpeedPeak speed_peak(const Eigen::VectorXd& speed, double rate_hz, int first, int last) {
  const int n = static_cast<int>(speed.size());
  if (n == 0) throw InputError("speed_peak: an empty profile");
  if (last < 0 || last >= n) last = n - 1;
  first = std::clamp(first, 0, last);
  SpeedPeak p;
  p.frame = first;
  for (int f = first; f <= last; ++f)
    if (speed[f] > speed[p.frame]) p.frame = f;
  p.speed = speed[p.frame];
  p.time_s = p.frame / rate_hz;
  return p;
}

double speed_correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::Index n = std::min(a.size(), b.size());
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::ArrayXd x = a.head(n).array() - a.head(n).mean(), y = b.head(n).array() - b.head(n).mean();
  const double sxx = (x * x).sum(), syy = (y * y).sum();
  if (!(sxx > 0.0) || !(syy > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return (x * y).sum() / std::sqrt(sxx * syy);
}

}  // namespace synergy
