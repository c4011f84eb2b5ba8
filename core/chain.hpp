// Kinematic arm chain: an immutable description of joints, their revolute DoFs, offsets and limits.
// Frames compose as  T_i = T_{i-1} · Trans(offset_i) · Rot(a_i1, θ_i1) · … · Rot(a_ik, θ_ik),
// the end effector sits at T_last · end_offset. Axes are unit vectors in the joint's frame after the
// joint's earlier DoFs have turned. The chain's root frame is the trunk frame: x forward, y left,
// z up, metres. The paper's synthesis arm is default_arm_chain() (4 joints, 7 DoFs).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/errors.hpp>
#include <synergy/core/options.hpp>
#include <synergy/core/types.hpp>

namespace synergy {

/// Anatomical role of a point of an arm. Distances match points by role.
enum class Role { Clavicle = 0, Shoulder = 1, Elbow = 2, Wrist = 3, EndEffector = 4 };
inline constexpr int kRoleCount = 5;

std::string_view role_name(Role role);
/// Parses "clavicle", "shoulder", "elbow", "wrist", "end_effector" (also "hand", "ee").
std::optional<Role> parse_role(std::string_view text);

/// One revolute degree of freedom: unit axis in the joint frame and limits in radians.
struct Dof {
  std::string name;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double lower = -3.141592653589793;
  double upper = 3.141592653589793;
};

/// One joint: a fixed offset from its parent (metres, parent frame), then 1–3 DoFs.
struct Joint {
  std::string name;
  Role role = Role::Shoulder;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<Dof> dofs;
};

/// Thrown for an invalid chain description; the message names the place and the problem. Bad
/// input (ErrorKind::Input, exit code 2).
class ChainError : public InputError {
 public:
  using InputError::InputError;
};

/// Immutable chain. Construction validates (axes normalised, limits ordered, sizes bounded) and
/// precomputes what forward kinematics needs. Cheap to share between threads.
class Chain {
 public:
  Chain(std::string name, std::vector<Joint> joints, Eigen::Vector3d end_offset);

  const std::string& name() const { return name_; }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  int num_dofs() const { return num_dofs_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const Joint& joint(int i) const { return joints_[static_cast<size_t>(i)]; }
  const Eigen::Vector3d& end_offset() const { return end_offset_; }

  /// Index of joint i's first DoF in Θ.
  int first_dof(int joint) const { return first_dof_[static_cast<size_t>(joint)]; }
  /// Joint that DoF k belongs to.
  int joint_of_dof(int dof) const { return joint_of_dof_[static_cast<size_t>(dof)]; }
  const Dof& dof(int k) const;
  std::string dof_label(int k) const;  ///< "joint.dof"

  const VectorQ& lower() const { return lower_; }
  const VectorQ& upper() const { return upper_; }
  /// Θ clamped into the joint limits (the controller's clamp rule).
  void clamp(VectorQ& theta) const;

  /// Unit axes and their outer products, flattened per DoF, for forward kinematics.
  const Eigen::Vector3d& axis(int dof) const { return axes_[static_cast<size_t>(dof)]; }
  /// 0, 1 or 2 when DoF k turns about ±x, ±y or ±z exactly (a fast path in FK), −1 otherwise.
  int aligned_axis(int dof) const { return aligned_[static_cast<size_t>(dof)]; }

  /// Points of the chain in output order: one per joint, then the end effector.
  int num_points() const { return num_joints() + 1; }
  Role point_role(int point) const;

  /// Total length from the root to the end effector with all DoFs at zero (metres).
  double reach() const;

 private:
  std::string name_;
  std::vector<Joint> joints_;
  Eigen::Vector3d end_offset_;
  int num_dofs_ = 0;
  std::vector<int> first_dof_;
  std::vector<int> joint_of_dof_;
  std::vector<Eigen::Vector3d> axes_;
  std::vector<int> aligned_;
  VectorQ lower_, upper_;
};

/// Segment lengths of the default arm (metres), settable per subject.
struct ArmDimensions {
  double clavicle = 0.17;   ///< sterno-clavicular joint to gleno-humeral joint
  double upper_arm = 0.30;  ///< shoulder to elbow
  double forearm = 0.26;    ///< elbow to wrist
  double hand = 0.08;       ///< wrist to the hand's end effector
  bool right = true;        ///< right arm (clavicle towards −y) or left arm (towards +y)

  /// Empty when valid, otherwise a message naming the bad field.
  std::string validate() const;
};

/// ArmDimensions' lengths (core/options.hpp): the defaults for lengths a capture cannot measure.
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, ArmDimensions>
void describe_options(V& v, O& o) {
  v.real(o.clavicle, {"clavicle", "m", "sterno-clavicular to gleno-humeral joint", Range::closed(0, 2)});
  v.real(o.upper_arm, {"upper_arm", "m", "shoulder to elbow", Range::open_closed(0, 2)});
  v.real(o.forearm, {"forearm", "m", "elbow to wrist", Range::open_closed(0, 2)});
  v.real(o.hand, {"hand", "m", "wrist to the hand's end effector", Range::closed(0, 2)});
}

/// The paper's synthesis arm: clavicle 2 DoFs (elevation, protraction), shoulder 3 (flexion,
/// abduction, internal rotation), elbow 1 (flexion), wrist 1 (flexion). At Θ = 0 the arm hangs
/// straight down beside the trunk. Limits are anatomical ranges of motion (see chain.cpp).
Chain default_arm_chain(const ArmDimensions& dims = {});

/// Parses the text chain format (docs in README "Chain files"). `source` names the input in
/// error messages ("file.chain:12: ..."). Throws ChainError.
Chain parse_chain(std::string_view text, std::string_view source = "<chain>");
/// Writes the text chain format; parse_chain(format_chain(c)) reproduces c exactly.
std::string format_chain(const Chain& chain);

}  // namespace synergy
