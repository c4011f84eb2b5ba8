#include <synergy/core/distance.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace synergy {

RoleMatch match_roles(const std::vector<Role>& a, const std::vector<Role>& b) {
  RoleMatch m;
  for (int r = 0; r < kRoleCount; ++r) {
    const Role role = static_cast<Role>(r);
    const auto ia = std::find(a.begin(), a.end(), role), ib = std::find(b.begin(), b.end(), role);
    if (ia != a.end() && ib != b.end()) {
      m.pairs.emplace_back(static_cast<int>(ia - a.begin()), static_cast<int>(ib - b.begin()));
      m.roles.push_back(role);
    }
  }
  if (m.pairs.empty()) throw InputError("the two motions have no point role in common");
  return m;
}

Motion resample(const Motion& motion, double rate_hz) {
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0)
    throw InputError("resample: rate must be finite and > 0");
  const int n = motion.frames();
  if (n == 0 || rate_hz == motion.rate_hz) {
    Motion copy = motion;
    copy.rate_hz = rate_hz;
    return copy;
  }
  const double duration = motion.duration();
  // At most 10^7 frames (the archive's limit of a stored motion), checked before any cast.
  const double frames = std::floor(duration * rate_hz + 1e-9) + 1.0;
  if (!std::isfinite(frames) || frames > 1e7)
    throw InputError("resample: " + std::to_string(n) + " frames at " + std::to_string(motion.rate_hz) + " Hz to " +
                     std::to_string(rate_hz) + " Hz would give more than 10^7 frames");
  const int m = static_cast<int>(frames);
  Motion out;
  out.name = motion.name;
  out.tags = motion.tags;
  out.dof_names = motion.dof_names;
  out.resize(m, motion.roles);
  out.rate_hz = rate_hz;
  const bool has_angles = motion.angles.size() != 0;
  if (has_angles) out.angles.resize(motion.angles.rows(), m);
  const int p = motion.points();
  for (int j = 0; j < m; ++j) {
    const double x = std::min(j / rate_hz * motion.rate_hz, static_cast<double>(n - 1));
    const int i0 = std::min(static_cast<int>(std::floor(x)), n - 1);
    const int i1 = std::min(i0 + 1, n - 1);
    const double w = x - i0;
    for (int q = 0; q < p; ++q) out.point(j, q) = (1.0 - w) * motion.point(i0, q) + w * motion.point(i1, q);
    if (has_angles) out.angles.col(j) = (1.0 - w) * motion.angles.col(i0) + w * motion.angles.col(i1);
  }
  return out;
}

Eigen::VectorXd frame_distances(const Motion& a, const Motion& b) {
  if (a.frames() == 0 || b.frames() == 0) throw InputError("distance: empty motion");
  const RoleMatch match = match_roles(a.roles, b.roles);
  if (a.rate_hz != b.rate_hz) {
    const double rate = std::max(a.rate_hz, b.rate_hz);
    return a.rate_hz < rate ? frame_distances(resample(a, rate), b) : frame_distances(a, resample(b, rate));
  }
  const int frames = std::min(a.frames(), b.frames());
  Eigen::VectorXd d(frames);
  const double inv = 1.0 / static_cast<double>(match.pairs.size());
  for (int f = 0; f < frames; ++f) {
    double sum = 0.0;
    for (const auto& [pa, pb] : match.pairs) sum += (a.point(f, pa) - b.point(f, pb)).norm();
    d[f] = sum * inv;
  }
  return d;
}

double distance(const Motion& a, const Motion& b) { return frame_distances(a, b).mean(); }

}  // namespace synergy
