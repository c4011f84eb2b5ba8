// Tasks: the sequence of 3-D targets a motion moves to (a reach, then the return to rest), each
// sub-movement with the frame it begins at, and a motion paired with the task it performs. The
// controller moves towards the targets in order (core/controller.hpp); a captured motion's task
// comes from its dataset's own segmentation (task_from_tags here) or from its hand speed profile
// (prep/segmentation.hpp).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/motion.hpp>

namespace synergy {

/// One target of a task; begin_frame schedules the switch to it (scoring against captured
/// segments), −1 switches on reach. The first sub-movement always begins at frame 0.
struct SubMovement {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  int begin_frame = -1;
};

/// A sequence of targets, e.g. reach then return to rest.
struct Task {
  std::vector<SubMovement> targets;
  /// Empty when valid; begin frames must increase.
  std::string validate() const;
};

/// A motion and the task it performs.
struct SegmentedMotion {
  Motion motion;
  Task task;
};

/// A single pre-segmented movement: one target, the hand's position at the last frame.
Task task_of_single_segment(const Motion& motion);

/// The task a motion's tags record, from its dataset's own segmentation: tagged "segmented" =
/// "true" (one movement, e.g. a HuG-MP motion) it is one target; tagged "switch_frames"
/// (comma-separated frames, written by concatenate_segments) it switches there, each target being
/// the hand's position on the frame before a switch (and at the end). nullopt without such tags.
/// Throws InputError for a malformed switch_frames tag.
std::optional<Task> task_from_tags(const Motion& motion);

/// Frames of a then b (same roles and rate; b usually starts where a ended) with the task
/// [a's last hand position, b's last hand position], switching at frame a.frames(). Angles are kept
/// when both have them. Tags: a's, with name "<a>+<b>", "segmented" removed and "switch_frames" set.
/// Throws InputError when the motions do not fit together.
SegmentedMotion concatenate_segments(const Motion& a, const Motion& b);

}  // namespace synergy
