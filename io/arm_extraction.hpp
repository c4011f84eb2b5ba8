// Picking one arm out of a captured skeleton and expressing it in the trunk frame as a Motion.
// Joints are found by name convention (Acclaim rclavicle/rhumerus/rradius/rhand, the wrist point
// being the start of rhand, since rwrist is the twisting distal forearm;
// RightCollar/RightShoulder/RightElbow/RightWrist; RightShoulder(=clavicle)/RightArm/RightForeArm/
// RightHand, with or without "mixamorig:" prefixes) or named explicitly. The trunk frame is rigid
// with the joint the arm hangs from (thorax, chest): its axes are fixed in that joint's frame from
// the rest pose (z = world up, y = towards the other shoulder, x = y × z forward), so a step toward
// a shelf or a swaying pelvis is not arm motion; the origin is the arm's sterno-clavicular point.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/io/skeleton.hpp>

namespace synergy::io {

enum class Side { Right, Left };

struct ArmOptions {
  Side side = Side::Right;
  /// Explicit joint names (exact skeleton names), each overriding detection for its role.
  std::string clavicle, shoulder, elbow, wrist, end_effector;
  /// Joint whose frame carries the trunk frame; empty = the parent of the arm's first joint.
  std::string trunk;
  /// Trunk-frame origin at the arm's clavicle (sterno-clavicular) point, which is where the
  /// synthesis chain's root sits; without a clavicle (or when false), at the trunk joint.
  bool origin_at_clavicle = true;
  std::string validate() const { return {}; }
};

/// Which skeleton joints play which role, and the trunk frame fixed in the trunk joint.
struct ArmMapping {
  Side side = Side::Right;
  std::string convention;  ///< "acclaim", "collar", "shoulder-arm-forearm-hand", "upperarm-lowerarm", "explicit"
  std::array<int, kRoleCount> joint{-1, -1, -1, -1, -1};  ///< skeleton joint per Role, −1 when lacking
  int trunk = -1;                                         ///< joint carrying the trunk frame
  /// Trunk axes (columns x forward, y left, z up) and origin, in the trunk joint's frame.
  Eigen::Matrix3d axes_in_trunk = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin_in_trunk = Eigen::Vector3d::Zero();
  /// Joints from the arm's first role joint to the end effector's parent (their channels are the arm's DoFs).
  std::vector<int> arm_joints;
  /// Legal but suspicious findings, one line each ("skeleton: warning: the arm segment from the
  /// shoulder 'rhumerus' to the elbow 'rradius' has zero length in the rest pose"); extract_arm
  /// copies them into the motion's tag "warnings" (lines joined by newlines).
  std::vector<std::string> warnings;

  int joint_of(Role r) const { return joint[static_cast<std::size_t>(r)]; }
  std::vector<Role> present() const;
  std::vector<Role> lacking() const;
};

/// Finds the arm; throws IoError naming the skeleton when no convention matches, an explicit name
/// is unknown, or the joints are not a parent-to-child chain.
ArmMapping find_arm(const Skeleton& skeleton, const ArmOptions& options = {});

/// Positions of the mapped roles per frame in the trunk frame (metres), joint angles of the arm's
/// channels (radians, "joint.Xrotation" names) and provenance tags. Allocation happens up front.
Motion extract_arm(const Capture& capture, const ArmMapping& mapping);
Motion extract_arm(const Capture& capture, const ArmOptions& options = {});

}  // namespace synergy::io
