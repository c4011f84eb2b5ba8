// Forward kinematics and the 3×n position Jacobian of a Chain, as free functions over a
// preallocated KinematicsWorkspace (the Model/Data split: the chain is shared, each thread owns
// its workspace). Column k of J is  a_k × (x_ee − p_k)  with a_k the world axis of DoF k and p_k
// the origin of its joint; nothing here allocates once the workspace exists.
#pragma once

#include <array>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>
#include <synergy/core/types.hpp>

namespace synergy {

/// Everything forward kinematics computes for one posture.
struct KinematicsWorkspace {
  explicit KinematicsWorkspace(const Chain& chain);

  int num_joints = 0;
  int num_dofs = 0;
  /// World position of each joint origin (after its offset, before its rotations).
  std::array<Eigen::Vector3d, kMaxJoints> joint_position{};
  /// World orientation of each joint's frame after all its DoFs.
  std::array<Eigen::Matrix3d, kMaxJoints> joint_rotation{};
  /// World axis of each DoF.
  std::array<Eigen::Vector3d, kMaxDofs> dof_axis{};
  Eigen::Vector3d end_effector = Eigen::Vector3d::Zero();
  Eigen::Matrix3d end_rotation = Eigen::Matrix3d::Identity();
  Jacobian jacobian;

  /// Point p of the chain (joints, then end effector), as in Chain::point_role.
  const Eigen::Vector3d& point(int p) const {
    return p < num_joints ? joint_position[static_cast<size_t>(p)] : end_effector;
  }
};

/// Rotation by angle θ (radians) about unit axis a (Rodrigues' formula).
Eigen::Matrix3d axis_angle(const Eigen::Vector3d& a, double theta);

/// Positions and axes of every joint and the end effector for posture Θ.
void forward_kinematics(const Chain& chain, KinematicsWorkspace& ws, const VectorQ& theta);

/// Forward kinematics plus the position Jacobian of the end effector (ws.jacobian).
void forward_kinematics_and_jacobian(const Chain& chain, KinematicsWorkspace& ws, const VectorQ& theta);

}  // namespace synergy
