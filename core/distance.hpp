// The paper's distance between two motions (section 4):
//   d(A, B) = (1/F) Σ_f (1/P) Σ_p ‖a_p(f) − b_p(f)‖
// over the P points both motions have (matched by role: the l joints and the end effector, so
// P = l + 1 for the paper's chain) and the F frames of the shorter motion. When the frame rates
// differ, the lower-rate motion is first resampled (linear interpolation) to the higher rate.
// Metres in the trunk frame.
#pragma once

#include <utility>
#include <vector>

#include <synergy/core/motion.hpp>

namespace synergy {

/// Index pairs (point in A, point in B) of the roles both have, in Role order.
struct RoleMatch {
  std::vector<std::pair<int, int>> pairs;
  std::vector<Role> roles;
};

/// Throws InputError when the two have no role in common.
RoleMatch match_roles(const std::vector<Role>& a, const std::vector<Role>& b);

/// Motion resampled to `rate_hz` by linear interpolation of positions and angles over the same
/// duration (the last frame is kept when it falls on the new grid).
Motion resample(const Motion& motion, double rate_hz);

/// Per-frame distance (1/P) Σ_p ‖a_p(f) − b_p(f)‖ over the common frames, after resampling.
Eigen::VectorXd frame_distances(const Motion& a, const Motion& b);

/// The paper's d(A, B) in metres. Throws InputError on empty motions or no common role.
double distance(const Motion& a, const Motion& b);

}  // namespace synergy
