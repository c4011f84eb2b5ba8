// A captured skeleton (the Model) and its motion: a tree of named joints, each placed at a fixed
// offset from its parent (metres, parent frame) and moved by its channels, and per-frame channel
// values. Joint j's world transform is  W_j = W_parent · Trans(t_j) · P_j · R_j(values) · P_j⁻¹,
// with t_j the offset (an axis with a position channel takes the channel's value instead),
// R_j = product of its rotation channels in listed order (BVH semantics; the ASF reader lists
// Acclaim dofs so that this product equals Acclaim's C·M·C⁻¹ with P_j = C). Positions come out in
// the file's world frame scaled to metres; `up_axis` says which world axis is up.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace synergy::io {

enum class ChannelType { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

/// "Xposition" … "Zrotation".
std::string_view channel_type_name(ChannelType type);
inline bool is_rotation(ChannelType t) { return t >= ChannelType::Xrotation; }
/// 0, 1, 2 for X, Y, Z.
inline int channel_axis(ChannelType t) { return static_cast<int>(t) % 3; }

/// One channel of a joint: what it moves and which column of a frame holds its value.
struct Channel {
  ChannelType type = ChannelType::Xrotation;
  int index = 0;  ///< column in SkeletonMotion::values (metres or radians)
};

struct SkeletonJoint {
  std::string name;
  int parent = -1;                                  ///< index of the parent joint, −1 for a root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< metres, in the parent's frame
  /// Applied in this order (R = R_c0 · R_c1 · …); translations replace the offset's axis.
  std::vector<Channel> channels;
  /// Constant frame rotation P (Acclaim "axis"); identity for BVH.
  Eigen::Matrix3d pre_rotation = Eigen::Matrix3d::Identity();
  bool end_site = false;  ///< a leaf marker (BVH "End Site", end of an Acclaim leaf bone): no channels
};

/// Immutable after construction; joints are stored parents first.
class Skeleton {
 public:
  Skeleton() = default;
  /// Validates (parents precede children, channel columns in range and distinct, finite values).
  /// Throws InputError naming the joint.
  Skeleton(std::string name, std::vector<SkeletonJoint> joints, int channel_count, int up_axis = 1);

  const std::string& name() const { return name_; }
  int num_joints() const { return static_cast<int>(joints_.size()); }
  int channel_count() const { return channel_count_; }
  int up_axis() const { return up_axis_; }
  const std::vector<SkeletonJoint>& joints() const { return joints_; }
  const SkeletonJoint& joint(int i) const { return joints_[static_cast<std::size_t>(i)]; }
  /// Index of a joint by exact name, or −1.
  int find(std::string_view name) const;
  /// Children of joint i in storage order.
  const std::vector<int>& children(int i) const { return children_[static_cast<std::size_t>(i)]; }
  bool is_ancestor(int ancestor, int joint) const;
  /// Joints with a channel, excluding end sites.
  int num_moving_joints() const;

 private:
  std::string name_;
  std::vector<SkeletonJoint> joints_;
  std::vector<std::vector<int>> children_;
  int channel_count_ = 0;
  int up_axis_ = 1;
};

/// Frames of channel values (metres for positions, radians for rotations) at a fixed rate.
struct SkeletonMotion {
  std::string source;    ///< file the frames came from
  double rate_hz = 0.0;  ///< frames per second
  /// channel_count × frames; column f is frame f.
  Eigen::MatrixXd values;
  int frames() const { return static_cast<int>(values.cols()); }
};

/// World placement of every joint for one frame (the Data of the Model/Data split).
struct SkeletonPose {
  std::vector<Eigen::Vector3d> position;  ///< metres, file world frame
  std::vector<Eigen::Matrix3d> rotation;  ///< joint frame after its own channels
  void resize(int joints) {
    position.resize(static_cast<std::size_t>(joints));
    rotation.resize(static_cast<std::size_t>(joints));
  }
};

/// Rotation about the X, Y or Z axis (0, 1, 2) by θ radians.
Eigen::Matrix3d axis_rotation(int axis, double theta);

/// Evaluates every joint for one frame of channel values (size channel_count()). Allocates nothing
/// once `pose` has been sized for the skeleton.
void evaluate_pose(const Skeleton& skeleton, std::span<const double> values, SkeletonPose& pose);

/// Rest pose: every channel zero (and translation channels at zero too).
void evaluate_rest_pose(const Skeleton& skeleton, SkeletonPose& pose);

/// Adds multiples of 2π to each rotation channel so consecutive frames differ by at most π.
/// Positions are unchanged (a rotation by θ + 2πk is the same rotation); angle curves become continuous.
void unwrap_rotations(const Skeleton& skeleton, SkeletonMotion& motion);

}  // namespace synergy::io

namespace synergy::io {

/// What a motion-capture reader returns: the skeleton, its frames, and the unit it applied.
struct Capture {
  Skeleton skeleton;
  SkeletonMotion motion;
  double metres_per_unit = 1.0;  ///< scale applied to the file's lengths
  std::string unit;              ///< how it was chosen, e.g. "inch (detected from body height 1.73 m)"
};

/// Length-unit detection for files that state none (BVH): the rest-pose extent of the whole
/// skeleton (largest side of the bounding box of all joints and end sites, which is the body height
/// or the T-pose arm span) is compared with 1.7 m for each candidate unit (m, cm, mm, inch); the
/// unit whose scaled extent is nearest in ratio wins. Assumes a whole human body; give the scale
/// explicitly for partial skeletons (an exported arm, say). Returns metres per unit; `name` gets the unit.
double detect_length_unit(const Skeleton& skeleton_in_file_units, std::string* name = nullptr,
                          double* extent_m = nullptr);

/// Copy of `capture` with every length (offsets, translation channels) multiplied by `scale`.
void scale_lengths(Capture& capture, double scale);

}  // namespace synergy::io
