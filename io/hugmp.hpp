// HuG-MP reader (Bianchin et al., ICORR 2025; TUM-ITR/HuG-MP, MIT licence): seated right-arm reaching
// recorded as the 4 joint angles of the NESM exoskeleton (degrees, 100 Hz), one segmented single
// movement per motion. Hand positions come from forward kinematics through the exoskeleton's 4-DoF
// chain with assumed segment lengths (the dataset gives none), in the trunk frame with the shoulder
// at a settable point. The dataset has no clavicle, wrist or hand DoF: motions hold Shoulder, Elbow
// and EndEffector only.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/core/options.hpp>
#include <synergy/core/task.hpp>

namespace synergy::io {

/// Segment lengths and placement of the exoskeleton chain. The dataset gives no lengths; the
/// defaults are typical adult values (upper arm 0.30 m as core ArmDimensions; forearm 0.26 m plus
/// about 0.09 m to the centre of the grasped handle = 0.35 m). Override per subject where known.
struct HugmpArm {
  double upper_arm = 0.30;     ///< gleno-humeral centre to elbow (m)
  double forearm_hand = 0.35;  ///< elbow to the hand's end effector (m); no wrist DoF in the data
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();  ///< shoulder centre in the trunk frame (m)
  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

/// The dataset's chain as a core Chain ("hugmp_right_arm"), trunk frame x forward, y left, z up.
/// At q = 0 the arm hangs straight down. Shoulder joint (Role::Shoulder) with three DoFs applied in
/// order, each about an axis of the frame left by the previous ones (intrinsic X-Y-Z):
///   q1  about +x (forward): negative = abduction (the right arm swings out to −y)
///   q2  about +y (left):    negative = flexion (the arm swings forward)
///   q3  about −z (along the humerus, shoulder → elbow): positive = external rotation
/// Elbow (Role::Elbow) at upper_arm below the shoulder, one DoF
///   q4  about −y:           positive = flexion (the forearm swings forward)
/// End effector forearm_hand below the elbow. The signs are the ones under which the mean end
/// positions of the reaches form the documented 3×4 board in front of the subject
/// (tests/io/board_test.cpp); they agree with SOURCES.md's observations (q2 more negative when
/// reaching forward, q4 larger with elbow flexion).
Chain hugmp_chain(const HugmpArm& arm = {});

/// One row of motions.csv: what a motion id means.
struct HugmpMotionInfo {
  int motion_id = 0;
  int task = 0;
  int motion_in_task = 0;
  std::string from;  ///< posture code: R rest, K knee, M mouth, S opposite shoulder, 1–12 board targets
  std::string to;
  std::string kind;  ///< reach, return, target_to_target, drinking_to_mouth, …
};

/// Parses motions.csv (header motion_id,task,motion_in_task,from,to,kind). Throws IoError.
std::vector<HugmpMotionInfo> parse_hugmp_motions(std::string_view text, const std::string& source);
std::vector<HugmpMotionInfo> read_hugmp_motions(const std::string& path);
/// Entry of a motion id, or nullptr.
const HugmpMotionInfo* find_motion_info(const std::vector<HugmpMotionInfo>& table, int motion_id);

/// Kind of a movement from its posture codes when no table is given: R→digit "reach",
/// digit→R "return", digit→digit "target_to_target", anything else "other".
std::string hugmp_kind_from_codes(std::string_view from, std::string_view to);

struct HugmpOptions {
  HugmpArm arm;
  double rate_hz = 100.0;  ///< the dataset's sampling rate
  /// Subject tag; empty takes the file name's leading "S<digits>" ("S01_trajs.csv" → "S01").
  std::string subject;
  /// motions.csv entries; when given, every motion id must be listed and its from/to must agree,
  /// and the kind tag comes from it (otherwise from hugmp_kind_from_codes).
  std::vector<HugmpMotionInfo> table;
  std::size_t max_bytes = std::size_t{1} << 30;
  int max_samples_per_motion = 1'000'000;  ///< longer motions are rejected as absurd
  int max_motions = 100'000;
  double max_abs_angle_deg = 360.0;  ///< larger |q| is rejected as absurd
  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

/// The simple-valued fields of HugmpOptions (core/options.hpp): the format's options, which a study
/// source's `options` table and `--format-option` set. The shoulder's placement, the subject and
/// the motions table are not simple values and stay in the struct.
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, HugmpOptions>
void describe_options(V& v, O& o) {
  v.real(o.arm.upper_arm, {"upper_arm", "m", "gleno-humeral centre to elbow of the exoskeleton chain",
                           Range::open_closed(0.05, 1.0)});
  v.real(o.arm.forearm_hand, {"forearm_hand", "m", "elbow to the hand's end effector (no wrist DoF in the data)",
                              Range::open_closed(0.05, 1.5)});
  v.real(o.rate_hz, {"rate_hz", "Hz", "the dataset's sampling rate", Range::open_closed(0, 1e5)});
  v.integer(o.max_samples_per_motion, {"max_samples_per_motion", "", "longer motions are rejected as absurd",
                                       Range::closed(2, 1e9)});
  v.integer(o.max_motions, {"max_motions", "", "more motions in a file are rejected as absurd", Range::closed(1, 1e9)});
  v.real(o.max_abs_angle_deg, {"max_abs_angle_deg", "deg", "larger |q| is rejected as absurd", Range::positive()});
}

/// "S01_t4_r03_m19": subject, task, repetition, motion id.
std::string hugmp_motion_name(std::string_view subject, int task, int repetition, int motion_id);

/// Parses one subject's S0i_trajs.csv. Each single movement becomes one Motion named by
/// hugmp_motion_name, with roles Shoulder, Elbow, EndEffector (positions from hugmp_chain),
/// Motion::angles = q1..q4 in radians (dof_names q1_sh_abd_add … q4_elbow_flex_ext) and tags
/// source, subject, task, repetition, motion_id, from, to, kind. Motions keep file order. Rejects
/// malformed input with IoError "file:line: problem": wrong header, wrong field count,
/// non-numeric or non-finite values, absurd sizes or angles, samples not 0,1,2,… within a motion,
/// a motion appearing twice, from/to changing inside a motion or disagreeing with the table.
std::vector<Motion> parse_hugmp_csv(std::string_view text, const std::string& source,
                                    const HugmpOptions& options = {});
std::vector<Motion> read_hugmp_csv(const std::string& path, const HugmpOptions& options = {});

/// True when the text starts with the HuG-MP CSV header ("task,repetition,motion_id,").
bool looks_like_hugmp_csv(std::string_view text);

/// Reads one subject's CSV for load_any_motion: when options.table is empty, the motions.csv of the
/// dataset folder (<dir>/motions.csv for <dir>/csv/S0i_trajs.csv, or beside the file) is used if present.
std::vector<Motion> read_hugmp_file(const std::string& path, const HugmpOptions& options = {});

/// Reads a HuG-MP folder laid out as in the shared copy: <dir>/csv/S*_trajs.csv and, when present,
/// <dir>/motions.csv as the table (options.table, if not empty, takes precedence). Subjects in
/// file-name order. Throws IoError when no trajectory file is found.
std::vector<Motion> read_hugmp_dir(const std::string& dir, const HugmpOptions& options = {});

/// Recomputes positions from Motion::angles through `chain` (a hugmp_chain with other lengths).
void hugmp_recompute_positions(const Chain& chain, Motion& motion);

/// Which motions to keep; unset fields match everything.
struct HugmpSelection {
  std::optional<std::string> subject;
  std::optional<int> task;
  std::optional<int> repetition;
  std::optional<int> motion_id;
  std::optional<std::string> kind;
  std::optional<std::string> to;  ///< end posture code, e.g. "3" or "R"
  bool matches(const Motion& motion) const;
};

/// Motions matching `selection`, in input order (copies).
std::vector<Motion> select_motions(const std::vector<Motion>& motions, const HugmpSelection& selection);

/// Integer tag of a HuG-MP motion ("task", "repetition", "motion_id"); throws InputError
/// when missing or not an integer.
int hugmp_int_tag(const Motion& motion, const std::string& key);

/// The reach `reach_id` of (subject, task, repetition) and the motion that follows it in that task
/// (motion id + 1, which must start where the reach ended), as one motion with the task
/// [reach target, rest] and the switch at the reach's length (core concatenate_segments). Throws
/// InputError naming what is missing.
SegmentedMotion hugmp_reach_and_return(const std::vector<Motion>& motions, std::string_view subject,
                                       int task, int repetition, int reach_id);

}  // namespace synergy::io
