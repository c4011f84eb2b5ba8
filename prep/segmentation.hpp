// Segmentation: the task a captured motion performs, as a core Task (targets with scheduled switch
// frames), so a synthesised motion can be scored against it. From the dataset's own segmentation
// where it has one (a HuG-MP motion is one segment; a concatenated reach + return switches at the
// reach's length), otherwise from the hand speed profile: speed smoothed over a centred window, segments where it
// stays at or above a fraction of the peak, a reach being a segment in which the hand rises by more
// than min_rise and a return one in which it falls by more (the method of shared SOURCES.md, §2;
// runs split by a dip of a few frames are merged).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/motion.hpp>
#include <synergy/core/task.hpp>
#include <synergy/io/arm_extraction.hpp>
#include <synergy/io/skeleton.hpp>

namespace synergy::prep {

struct SpeedSegmentationOptions {
  int smoothing_frames = 9;          ///< centred moving-average window of the hand speed (odd, frames)
  double threshold_fraction = 0.10;  ///< segments are runs with smoothed speed ≥ this × peak
  double min_rise = 0.30;            ///< a reach rises, a return falls, by more than this (m)
  int min_frames = 3;                ///< shorter runs are ignored (noise)
  /// Runs separated by at most this many frames below the threshold are one segment (a brief dip
  /// of the speed inside one movement). 5 reproduces SOURCES.md's HDM05 table on all 22 clips.
  int merge_gap_frames = 5;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< direction of "rises" in the motion's frame
  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

enum class SegmentKind { Reach, Return, Other };
std::string_view segment_kind_name(SegmentKind kind);

/// A run of frames [first, last] (0-based, inclusive) in which the hand moves.
struct HandSegment {
  int first = 0;
  int last = 0;
  double rise = 0.0;  ///< (x_ee(last) − x_ee(first))·up (m)
  SegmentKind kind = SegmentKind::Other;
};

/// Hand speed (m/s, core end_effector_speed) smoothed by a centred moving average of `window`
/// frames (shrunk at the ends).
Eigen::VectorXd smoothed_hand_speed(const Motion& motion, int window);

/// Movement segments of the hand, in time order. Throws InputError for bad options or a
/// motion without an end effector.
std::vector<HandSegment> segment_by_speed(const Motion& motion, const SpeedSegmentationOptions& options = {});

/// The hand (the mapping's end-effector joint) in the capture's world frame, metres, rotated so the
/// file's up axis becomes +z (x, y keep a right-handed frame): one EndEffector point per frame. The
/// speed profile of a whole-body capture is defined on this (a step or a lean moves the hand too);
/// segment it with the default up = +z, and build the task on the trunk-frame arm motion from the
/// same frames, e.g. task_from_segments(extract_arm(c, m), segment_by_speed(world_hand_motion(c, m))).
Motion world_hand_motion(const io::Capture& capture, const io::ArmMapping& mapping);

/// A task from segments: one target per reach or return segment (the hand's position at its last
/// frame); the first begins at frame 0, every later one at its segment's first frame. Other
/// segments are skipped. Empty when there is no reach or return.
Task task_from_segments(const Motion& motion, const std::vector<HandSegment>& segments);

/// The task of a motion: the one its tags record (core task_from_tags: a dataset's own
/// segmentation), otherwise task_from_segments of segment_by_speed.
Task extract_task(const Motion& motion, const SpeedSegmentationOptions& options = {});

}  // namespace synergy::prep
