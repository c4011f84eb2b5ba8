#include <synergy/io/skeleton.hpp>

#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include <synergy/core/errors.hpp>

namespace synergy::io {

std::string_view channel_type_name(ChannelType type) {
  switch (type) {
    case ChannelType::Xposition: return "Xposition";
    case ChannelType::Yposition: return "Yposition";
    case ChannelType::Zposition: return "Zposition";
    case ChannelType::Xrotation: return "Xrotation";
    case ChannelType::Yrotation: return "Yrotation";
    case ChannelType::Zrotation: return "Zrotation";
  }
  return "?";
}

Skeleton::Skeleton(std::string name, std::vector<SkeletonJoint> joints, int channel_count, int up_axis)
    : name_(std::move(name)), joints_(std::move(joints)), channel_count_(channel_count), up_axis_(up_axis) {
  if (channel_count_ < 0) throw InputError("skeleton '" + name_ + "': negative channel count");
  if (up_axis_ < 0 || up_axis_ > 2) throw InputError("skeleton '" + name_ + "': up axis must be 0, 1 or 2");
  if (joints_.empty()) throw InputError("skeleton '" + name_ + "' has no joints");
  std::vector<bool> used(static_cast<std::size_t>(channel_count_), false);
  children_.assign(joints_.size(), {});
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const SkeletonJoint& j = joints_[i];
    const std::string who = "skeleton '" + name_ + "', joint '" + j.name + "': ";
    if (j.parent >= static_cast<int>(i)) throw InputError(who + "parent must precede the joint");
    if (j.parent < -1) throw InputError(who + "bad parent index");
    if (!j.offset.allFinite() || !j.pre_rotation.allFinite()) throw InputError(who + "non-finite offset or axis");
    if (j.end_site && !j.channels.empty()) throw InputError(who + "an end site has no channels");
    for (const Channel& c : j.channels) {
      if (c.index < 0 || c.index >= channel_count_) throw InputError(who + "channel column out of range");
      if (used[static_cast<std::size_t>(c.index)]) throw InputError(who + "channel column used twice");
      used[static_cast<std::size_t>(c.index)] = true;
    }
    if (j.parent >= 0) children_[static_cast<std::size_t>(j.parent)].push_back(static_cast<int>(i));
  }
}

int Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == name) return static_cast<int>(i);
  return -1;
}

bool Skeleton::is_ancestor(int ancestor, int j) const {
  for (int p = joints_[static_cast<std::size_t>(j)].parent; p >= 0; p = joints_[static_cast<std::size_t>(p)].parent)
    if (p == ancestor) return true;
  return false;
}

int Skeleton::num_moving_joints() const {
  int n = 0;
  for (const SkeletonJoint& j : joints_) n += (!j.end_site && !j.channels.empty()) ? 1 : 0;
  return n;
}

Eigen::Matrix3d axis_rotation(int axis, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d r;
  switch (axis) {
    case 0: r << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case 1: r << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: r << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return r;
}

void evaluate_pose(const Skeleton& skeleton, std::span<const double> values, SkeletonPose& pose) {
  const int n = skeleton.num_joints();
  if (static_cast<int>(pose.position.size()) != n) pose.resize(n);
  if (static_cast<int>(values.size()) < skeleton.channel_count())
    throw InputError("evaluate_pose: " + std::to_string(values.size()) + " values for " +
                     std::to_string(skeleton.channel_count()) + " channels");
  for (int i = 0; i < n; ++i) {
    const SkeletonJoint& j = skeleton.joint(i);
    Eigen::Vector3d t = j.offset;
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    bool rotated = false;
    for (const Channel& c : j.channels) {
      const double v = values[static_cast<std::size_t>(c.index)];
      if (is_rotation(c.type)) {
        r = r * axis_rotation(channel_axis(c.type), v);
        rotated = true;
      } else {
        t[channel_axis(c.type)] = v;
      }
    }
    if (rotated && !j.pre_rotation.isIdentity(0.0)) r = j.pre_rotation * r * j.pre_rotation.transpose();
    const auto k = static_cast<std::size_t>(i);
    if (j.parent < 0) {
      pose.position[k] = t;
      pose.rotation[k] = r;
    } else {
      const auto p = static_cast<std::size_t>(j.parent);
      pose.position[k] = pose.position[p] + pose.rotation[p] * t;
      pose.rotation[k] = pose.rotation[p] * r;
    }
  }
}

void evaluate_rest_pose(const Skeleton& skeleton, SkeletonPose& pose) {
  // Rotations at zero; translation channels (which replace the offset's axis) at the offset's
  // value, so a skeleton animated by translations (our BVH export) does not collapse to a point.
  std::vector<double> rest(static_cast<std::size_t>(skeleton.channel_count()), 0.0);
  for (const SkeletonJoint& j : skeleton.joints())
    for (const Channel& c : j.channels)
      if (!is_rotation(c.type)) rest[static_cast<std::size_t>(c.index)] = j.offset[channel_axis(c.type)];
  evaluate_pose(skeleton, rest, pose);
}

void unwrap_rotations(const Skeleton& skeleton, SkeletonMotion& motion) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  for (const SkeletonJoint& j : skeleton.joints())
    for (const Channel& c : j.channels) {
      if (!is_rotation(c.type)) continue;
      auto row = motion.values.row(c.index);
      double shift = 0.0, prev_raw = row.size() > 0 ? row[0] : 0.0;
      for (Eigen::Index f = 1; f < row.size(); ++f) {
        const double raw = row[f];
        shift -= two_pi * std::round((raw - prev_raw) / two_pi);
        prev_raw = raw;
        row[f] = raw + shift;
      }
    }
}

}  // namespace synergy::io

namespace synergy::io {

double detect_length_unit(const Skeleton& skeleton, std::string* name, double* extent_m) {
  SkeletonPose pose;
  evaluate_rest_pose(skeleton, pose);
  Eigen::Vector3d lo = pose.position[0], hi = pose.position[0];
  for (const Eigen::Vector3d& p : pose.position) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).maxCoeff();
  struct Unit { double scale; const char* name; };
  static constexpr Unit kUnits[] = {{1.0, "m"}, {0.01, "cm"}, {0.001, "mm"}, {0.0254, "inch"}};
  Unit best = kUnits[0];
  double best_cost = 1e300;
  for (const Unit& u : kUnits) {
    const double scaled = extent * u.scale;
    const double cost = scaled > 0.0 ? std::abs(std::log(scaled / 1.7)) : 1e300;
    if (cost < best_cost) {
      best_cost = cost;
      best = u;
    }
  }
  if (name) *name = best.name;
  if (extent_m) *extent_m = extent * best.scale;
  return best.scale;
}

void scale_lengths(Capture& capture, double scale) {
  std::vector<SkeletonJoint> joints = capture.skeleton.joints();
  for (SkeletonJoint& j : joints) {
    j.offset *= scale;
    for (const Channel& c : j.channels)
      if (!is_rotation(c.type)) capture.motion.values.row(c.index) *= scale;
  }
  capture.skeleton = Skeleton(capture.skeleton.name(), std::move(joints), capture.skeleton.channel_count(),
                              capture.skeleton.up_axis());
  capture.metres_per_unit *= scale;
}

}  // namespace synergy::io
