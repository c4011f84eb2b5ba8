// The motion controller: an iterative IK loop that synthesises one frame per iteration.
//
// Time and the update law. Frame k is at t = k·dt, dt = 1/f, where k counts frames since the
// current sub-movement began (t resets when the task switches target). Frame 0 is the initial
// posture Θ_0. For every frame k the controller computes FK at Θ_k, then
//     ΔX_k  = target − x_ee(Θ_k)
//     ΔΘ_k  = dt · S(t_k, Θ_k, O(J(Θ_k), ΔX_k))       S(t, Θ, v)_i = φ_i(t)·(M·v)_i
//     Θ_k+1 = clamp(Θ_k + ΔΘ_k)                        clamp into the joint limits (clamp rule)
// Task switches: a sub-movement with a begin frame starts at that frame; one without starts on
// the frame after the previous target is reached (‖ΔX‖ ≤ reach_tolerance).
// A model that shapes the target (SynergyModel::shapes_target, the minimum-jerk baseline MJ) is
// steered towards ΔX_k = x*(t_k) − x_ee(Θ_k), x* = shaped_target(t, x_ee at the sub-movement's
// first frame, target); the reach test and the hold rule still use the target itself.
//
// Free mode stops on reaching the last target, a stall, or the frame limit. Scoring mode
// synthesises exactly N frames (the captured motion's count and rate) and, under the hold rule,
// keeps Θ fixed once the last target is reached, so no parameter vector can shorten a comparison.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/kinematics.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/core/task.hpp>

namespace synergy {

struct ControllerOptions {
  double rate_hz = 100.0;          ///< f; dt = 1/f (s)
  double reach_tolerance = 0.005;  ///< a target is reached when ‖ΔX‖ ≤ this (m)
  bool clamp_limits = true;        ///< clamp Θ into the joint limits after every update
  bool hold_on_reach = true;       ///< scoring mode: hold Θ once the last target is reached
  int max_frames = 2000;           ///< free mode: frame limit (frames after frame 0)
  double stall_speed = 0.001;      ///< free mode: stall when the hand moves slower (m/s) …
  int stall_frames = 25;           ///< … for this many consecutive frames, after the first second

  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

/// ControllerOptions' fields (core/options.hpp). A study sets only those that change scoring; the
/// rate of a scoring-mode synthesis is always its captured motion's.
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, ControllerOptions>
void describe_options(V& v, O& o) {
  v.real(o.rate_hz, {"rate_hz", "Hz", "frame rate f; dt = 1/f (scoring: the captured motion's rate)",
                     Range::open_closed(0, 10000), false});
  v.real(o.reach_tolerance, {"reach_tolerance", "m", "a target is reached when ‖ΔX‖ ≤ this", Range::non_negative()});
  v.boolean(o.clamp_limits, {"clamp_limits", "", "clamp Θ into the joint limits after every update"});
  v.boolean(o.hold_on_reach, {"hold_on_reach", "", "scoring mode: hold Θ once the last target is reached"});
  v.integer(o.max_frames, {"max_frames", "frames", "free mode: frame limit", Range::closed(1, 1e7), false});
  v.real(o.stall_speed, {"stall_speed", "m/s", "free mode: a stall is a hand slower than this …",
                         Range::non_negative(), false});
  v.integer(o.stall_frames, {"stall_frames", "frames", "… for this many frames, after the first second",
                             Range::at_least(1), false});
}

enum class StopReason {
  Reached,          ///< free mode: last target reached
  Stalled,          ///< free mode: hand speed stayed below stall_speed
  FrameLimit,       ///< free mode: max_frames synthesised
  FramesComplete,   ///< scoring mode: all N frames synthesised
  NumericalFailure  ///< the optimiser or model produced a non-finite update
};
std::string_view stop_reason_name(StopReason reason);

struct SynthesisSummary {
  StopReason stop = StopReason::FramesComplete;
  int frames = 0;               ///< frames in the motion, frame 0 included
  int sub_movements_begun = 0;  ///< how many targets the controller moved towards
  int held_from_frame = -1;     ///< scoring mode: first held frame, −1 if never held
  double final_error = 0.0;     ///< ‖ΔX‖ to the last active target at the last frame (m)
  std::string message;
};

/// Receives every synthesised frame (posture and its kinematics). Implementations must not
/// allocate in frame() when used for scoring.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void frame(int k, const VectorQ& theta, const KinematicsWorkspace& ws) = 0;
};

/// Runs the loop for one chain; holds the preallocated workspace, so keep one per thread.
class Controller {
 public:
  explicit Controller(const Chain& chain);

  const Chain& chain() const { return *chain_; }
  /// frames > 0: scoring mode with exactly that many frames; frames ≤ 0: free mode.
  SynthesisSummary run(const VectorQ& theta0, const Task& task, IkOptimiser& optimiser,
                       const SynergyModel& model, const Params& params,
                       const ControllerOptions& options, int frames, FrameSink& sink);

 private:
  const Chain* chain_;
  KinematicsWorkspace ws_;
};

/// Free mode: synthesise until the last target is reached, a stall or the frame limit.
Motion synthesize(const Chain& chain, const VectorQ& theta0, const Task& task,
                  IkOptimiser& optimiser, const SynergyModel& model, const Params& params,
                  const ControllerOptions& options = {}, SynthesisSummary* summary = nullptr);

/// The most frames a scoring-mode synthesis may have (10^6: 2.8 hours at 100 Hz, 176 MB stored for
/// the paper's arm), so that a mistyped count is refused instead of exhausting memory.
inline constexpr int kMaxScoringFrames = 1'000'000;

/// Scoring mode: exactly `frames` frames (hold rule applies), 1 ≤ frames ≤ kMaxScoringFrames.
Motion synthesize_frames(const Chain& chain, const VectorQ& theta0, const Task& task,
                         IkOptimiser& optimiser, const SynergyModel& model, const Params& params,
                         const ControllerOptions& options, int frames,
                         SynthesisSummary* summary = nullptr);

/// What every synthesis checks before its first frame (Controller::run, BatchScorer): Θ0's size
/// and finiteness, the task and the options. Throws InputError naming the problem.
void check_synthesis_inputs(const Chain& chain, const VectorQ& theta0, const Task& task,
                            const ControllerOptions& options);
/// What a scoring synthesis against `captured` checks (score_against, BatchScorer): it has frames
/// and options.rate_hz is its rate. Throws InputError.
void check_scoring_target(const Motion& captured, const ControllerOptions& options);

/// The options of a scoring-mode synthesis against `captured`: `options` at the captured motion's
/// rate. A synthesis is scored at the rate its captured motion was recorded at, and the archive
/// records that rate with every synthesis (docs/archive.md).
ControllerOptions scoring_options(const ControllerOptions& options, const Motion& captured);

/// Scoring mode against a captured motion, streaming: synthesises captured.frames() frames and
/// returns the paper's distance (m) without storing the synthesised motion. options.rate_hz must
/// be captured.rate_hz (scoring_options); throws InputError otherwise, so no rate is
/// overridden behind the caller's back. Allocation-free after the first call on this controller.
/// Returns +inf on a numerical failure.
double score_against(Controller& controller, const Motion& captured, const VectorQ& theta0,
                     const Task& task, IkOptimiser& optimiser, const SynergyModel& model,
                     const Params& params, const ControllerOptions& options,
                     SynthesisSummary* summary = nullptr);

/// The two measures of a scoring synthesis (score_parts_against): the paper's distance (m) and the
/// speed error mean_f |v_syn(f) − v_cap(f)| (m/s) of the hand speed profiles (core/speed_profile.hpp).
struct ScoreParts {
  double distance = std::numeric_limits<double>::infinity();
  double speed_error = std::numeric_limits<double>::infinity();
};

/// As score_against, also measuring the speed error against `captured_speed`, the captured
/// motion's hand_speed_profile (captured.frames() values), streaming: the synthesised profile is
/// computed frame by frame as hand_speed_profile computes it on the stored motion (central
/// differences, one-sided at the first and last frame), so the value equals
/// mean |hand_speed_profile(synthesis) − captured_speed| exactly. Both +inf on a numerical failure.
ScoreParts score_parts_against(Controller& controller, const Motion& captured, const Eigen::VectorXd& captured_speed,
                               const VectorQ& theta0, const Task& task, IkOptimiser& optimiser,
                               const SynergyModel& model, const Params& params, const ControllerOptions& options,
                               SynthesisSummary* summary = nullptr);

/// mean_f |a(f) − b(f)| over the frames both profiles have (m/s); +inf when either is empty.
double speed_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

}  // namespace synergy
