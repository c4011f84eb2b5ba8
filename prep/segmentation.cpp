#include <synergy/prep/segmentation.hpp>

#include <synergy/core/errors.hpp>

#include <cmath>
#include <span>
#include <stdexcept>

namespace synergy::prep {

std::string SpeedSegmentationOptions::validate() const {
  if (smoothing_frames < 1 || smoothing_frames % 2 == 0 || smoothing_frames > 1001)
    return "smoothing_frames: " + std::to_string(smoothing_frames) + ": must be odd, in [1, 1001]";
  if (!(threshold_fraction > 0.0 && threshold_fraction < 1.0))
    return "threshold_fraction: " + std::to_string(threshold_fraction) + ": must be in (0, 1)";
  if (!std::isfinite(min_rise) || min_rise < 0.0) return "min_rise: " + std::to_string(min_rise) + ": must be ≥ 0";
  if (min_frames < 1) return "min_frames: " + std::to_string(min_frames) + ": must be ≥ 1";
  if (merge_gap_frames < 0) return "merge_gap_frames: " + std::to_string(merge_gap_frames) + ": must be ≥ 0";
  if (!up.allFinite() || std::abs(up.norm() - 1.0) > 1e-6) return "up: must be a unit vector";
  return {};
}

std::string_view segment_kind_name(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::Reach: return "reach";
    case SegmentKind::Return: return "return";
    case SegmentKind::Other: break;
  }
  return "other";
}

Eigen::VectorXd smoothed_hand_speed(const Motion& motion, int window) {
  const Eigen::VectorXd v = end_effector_speed(motion);
  const Eigen::Index n = v.size();
  Eigen::VectorXd out(n);
  const Eigen::Index h = window / 2;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index a = std::max<Eigen::Index>(0, i - h), b = std::min<Eigen::Index>(n - 1, i + h);
    out[i] = v.segment(a, b - a + 1).mean();
  }
  return out;
}

std::vector<HandSegment> segment_by_speed(const Motion& motion, const SpeedSegmentationOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw InputError("segmentation: " + e);
  const int ee = motion.role_index(Role::EndEffector);
  if (ee < 0) throw InputError("motion '" + motion.name + "' has no end effector");
  std::vector<HandSegment> out;
  if (motion.frames() < 2) return out;
  const Eigen::VectorXd s = smoothed_hand_speed(motion, options.smoothing_frames);
  const double peak = s.maxCoeff();
  if (!(peak > 0.0)) return out;
  const double threshold = options.threshold_fraction * peak;
  const int n = motion.frames();
  std::vector<std::pair<int, int>> runs;
  for (int f = 0; f < n;) {
    if (s[f] < threshold) {
      ++f;
      continue;
    }
    int g = f;
    while (g + 1 < n && s[g + 1] >= threshold) ++g;
    if (!runs.empty() && f - runs.back().second - 1 <= options.merge_gap_frames) runs.back().second = g;
    else runs.emplace_back(f, g);
    f = g + 1;
  }
  for (const auto& [first, last] : runs) {
    if (last - first + 1 < options.min_frames) continue;
    HandSegment seg;
    seg.first = first;
    seg.last = last;
    seg.rise = (motion.point(last, ee) - motion.point(first, ee)).dot(options.up);
    seg.kind = seg.rise > options.min_rise    ? SegmentKind::Reach
               : seg.rise < -options.min_rise ? SegmentKind::Return
                                              : SegmentKind::Other;
    out.push_back(seg);
  }
  return out;
}

Motion world_hand_motion(const io::Capture& c, const io::ArmMapping& mapping) {
  const io::Skeleton& s = c.skeleton;
  const int hand = mapping.joint_of(Role::EndEffector);
  if (hand < 0 || hand >= s.num_joints())
    throw InputError("world_hand_motion: '" + c.motion.source + "': the arm has no end effector");
  // Cyclic permutation taking the up axis to z: up = y gives (x, y, z) → (z, x, y).
  Eigen::Matrix3d to_z_up = Eigen::Matrix3d::Zero();
  const int u = s.up_axis();
  to_z_up(2, u) = 1.0;
  to_z_up(0, (u + 1) % 3) = 1.0;
  to_z_up(1, (u + 2) % 3) = 1.0;
  Motion out;
  out.name = c.motion.source;
  out.rate_hz = c.motion.rate_hz;
  out.resize(c.motion.frames(), {Role::EndEffector});
  io::SkeletonPose pose;
  pose.resize(s.num_joints());
  for (int f = 0; f < c.motion.frames(); ++f) {
    const auto col = c.motion.values.col(f);
    io::evaluate_pose(s, std::span<const double>(col.data(), static_cast<std::size_t>(col.size())), pose);
    out.point(f, 0) = to_z_up * pose.position[static_cast<std::size_t>(hand)];
  }
  out.tags["source"] = c.motion.source;
  out.tags["frame"] = "world, z up";
  return out;
}

Task task_from_segments(const Motion& motion, const std::vector<HandSegment>& segments) {
  Task task;
  for (const HandSegment& seg : segments) {
    if (seg.kind == SegmentKind::Other) continue;
    if (seg.last >= motion.frames() || seg.first < 0 || seg.first > seg.last)
      throw InputError("motion '" + motion.name + "': segment [" + std::to_string(seg.first) + ", " +
                                  std::to_string(seg.last) + "] outside its frames");
    task.targets.push_back({motion.end_effector(seg.last), task.targets.empty() ? 0 : seg.first});
  }
  return task;
}

Task extract_task(const Motion& motion, const SpeedSegmentationOptions& options) {
  if (std::optional<Task> task = task_from_tags(motion)) return *task;
  return task_from_segments(motion, segment_by_speed(motion, options));
}

}  // namespace synergy::prep
