// Resolution of a study's sources into training groups: every source is loaded and its
// selection applied, the motions are grouped ([fit] grouping), each group gets one synthesis arm
// from the median segment lengths of its motions, and each motion is retargeted onto it (Θ0
// fitted to its first frame, positions and targets moved into the chain's frame; prep/retarget.hpp)
// with the task its dataset's segmentation or its hand speed gives (prep/segmentation.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <synergy/core/chain.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/core/task.hpp>
#include <synergy/prep/retarget.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/study/config.hpp>

namespace synergy::study {

/// One captured motion ready for fitting: in the synthesis chain's frame, with its Θ0 and task.
struct TrainingMotion {
  std::string id;          ///< unique, usable as an archive id
  Motion captured;         ///< chain frame (positions − root)
  VectorQ theta0;
  Task task;               ///< chain frame
  std::string subject, target;
  prep::RetargetResult fit;  ///< residuals of Θ0
  /// The capture files it was read from, with the SHA-256 of their bytes: its own file and every
  /// other file its source read (an index such as HuG-MP's motions.csv, an AMC's skeleton, the
  /// files of motions the selection left out). Empty for a motion given in memory (Python).
  std::vector<io::FileDigest> files;
};

/// The motions fitted together, on one chain (median segment lengths of its motions).
struct TrainingGroup {
  std::string id;
  std::string label;  ///< "motion S01_…", "subject S01", "target 3", "all"
  std::shared_ptr<const Chain> chain;
  ArmDimensions dimensions;
  std::vector<TrainingMotion> motions;
};

/// The motions one source selects, each with its task (trunk frame, not yet retargeted), in
/// the order resolve_training_groups uses them; `limit` applied. Throws IoError naming the study
/// file and the source's line when the source cannot be read or selects nothing.
std::vector<SegmentedMotion> load_source(const StudyConfig& study, const MotionSource& source);
/// Loads every source, applies the selections, groups and retargets. Throws IoError naming the
/// study file and the source's line when a source cannot be read or selects nothing.
std::vector<TrainingGroup> resolve_training_groups(const StudyConfig& study);

/// A new group of already-resolved motions (for instance the training set of a generalisation
/// fold): one chain from the median segment lengths of `motions`, each motion retargeted onto it
/// again (Θ0 refitted, positions and targets moved into the new chain frame). Ids are kept,
/// except for a motion whose chain frame moved (its root is not at the origin of its old frame):
/// it becomes "ID.GROUP", since it is no longer the same captured motion.
TrainingGroup regroup(const StudyConfig& study, std::string id, std::string label,
                      const std::vector<const TrainingMotion*>& motions);


}  // namespace synergy::study
