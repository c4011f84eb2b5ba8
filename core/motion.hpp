// A motion: positions of an arm's points (matched by Role) per frame at a fixed frame rate, with the
// joint angles that produced them where known. Captured and synthesised motions share this type,
// which is what the distance compares. Positions are metres in the trunk frame.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>

namespace synergy {

struct Motion {
  std::string name;
  double rate_hz = 100.0;
  /// Role of each stored point, in storage order (at most one point per role).
  std::vector<Role> roles;
  /// 3 × (frames · points): column f·points + p is point p at frame f.
  Eigen::Matrix3Xd positions;
  /// dofs × frames joint angles in radians; empty when the source has none.
  Eigen::MatrixXd angles;
  std::vector<std::string> dof_names;
  /// Free-form provenance: subject, task, repetition, source file, …
  std::map<std::string, std::string> tags;

  int frames() const;
  int points() const { return static_cast<int>(roles.size()); }
  double duration() const;  ///< seconds from the first to the last frame
  /// Allocates `frames` frames of the given roles, positions zeroed, angles cleared.
  void resize(int frames, std::vector<Role> point_roles);
  auto point(int frame, int p) { return positions.col(frame * points() + p); }
  auto point(int frame, int p) const { return positions.col(frame * points() + p); }
  /// Storage index of a role, or −1 when the motion lacks it.
  int role_index(Role role) const;
  bool has_role(Role role) const { return role_index(role) >= 0; }
  /// End-effector position at a frame; throws std::logic_error when the motion has no end effector.
  Eigen::Vector3d end_effector(int frame) const;
  /// Empty when consistent, otherwise the problem (sizes, duplicate roles, non-finite values).
  std::string validate() const;
  /// Frames [first, last] (inclusive) as a new motion; angles and tags kept. Throws InputError for
  /// a range outside the motion.
  Motion slice(int first, int last) const;
};

/// Hand (end-effector) speed in m/s per frame, by central differences (one-sided at the ends).
Eigen::VectorXd end_effector_speed(const Motion& motion);

}  // namespace synergy
