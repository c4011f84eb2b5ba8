// Fixed-capacity Eigen types shared by the whole library.
// Chains have at most kMaxDofs degrees of freedom and kMaxJoints joints; vectors and Jacobians
// use Eigen's "dynamic size, fixed maximum" storage, so they live on the stack and the hot loops
// (one IK iteration, one synthesised frame) never touch the heap.
#pragma once

#include <Eigen/Core>

namespace synergy {

inline constexpr int kMaxDofs = 24;
inline constexpr int kMaxJoints = 8;

/// Joint-space vector Θ, ΔΘ or joint velocities (n ≤ kMaxDofs entries, radians or rad/s).
using VectorQ = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDofs, 1>;
/// 3×n position Jacobian ∂x_ee/∂Θ (metres per radian).
using Jacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxDofs>;
/// Synergy-model parameter vector (gains, offsets, slopes). Small, but user models may need more.
using Params = Eigen::VectorXd;

}  // namespace synergy
