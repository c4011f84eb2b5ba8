// Retargeting a captured motion onto the synthesis chain (core default_arm_chain): the subject's
// segment lengths (median distance between consecutive role points over all frames), and the
// initial posture Θ0 as the least-squares fit of the chain's points to the first frame's points,
//     Θ0 = argmin_{lower ≤ Θ ≤ upper}  Σ_roles ‖x_r(Θ) + root − c_r‖² + ε‖Θ‖²
// solved by projected Levenberg-Marquardt with the analytic point Jacobians a_k × (x_r − p_k). Works
// on core::Motion role points only, so any source with role positions can be retargeted.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>
#include <synergy/core/motion.hpp>

namespace synergy::prep {

/// Median distances between consecutive captured role points (m); NaN where a pair is missing.
/// Without a wrist, elbow_to_end_effector holds the forearm-plus-hand length.
struct SegmentLengths {
  double clavicle = std::numeric_limits<double>::quiet_NaN();   ///< Clavicle–Shoulder
  double upper_arm = std::numeric_limits<double>::quiet_NaN();  ///< Shoulder–Elbow
  double forearm = std::numeric_limits<double>::quiet_NaN();    ///< Elbow–Wrist
  double hand = std::numeric_limits<double>::quiet_NaN();       ///< Wrist–EndEffector
  double elbow_to_end_effector = std::numeric_limits<double>::quiet_NaN();  ///< Elbow–EndEffector
  int frames = 0;  ///< frames measured
};

/// Medians over every frame. Throws InputError for an empty motion.
SegmentLengths measure_segment_lengths(const Motion& motion);

/// ArmDimensions for default_arm_chain from measured lengths: measured segments replace the
/// defaults; a missing clavicle keeps the default; a missing wrist splits elbow_to_end_effector
/// between forearm and hand in the defaults' proportion. Side comes from `defaults`.
ArmDimensions arm_dimensions_from(const SegmentLengths& lengths, const ArmDimensions& defaults = {});

struct RetargetOptions {
  int frame = 0;                 ///< captured frame to fit (the first: Θ0)
  int max_iterations = 200;      ///< LM iterations per start
  double tolerance = 1e-10;      ///< stop when the cost decreases by less than this (m²)
  double initial_damping = 1e-3; ///< LM λ at the start (m²)
  double regularisation = 1e-6;  ///< ε (m²/rad²): picks the smallest Θ among equal fits (redundant DoFs)
  int starts = 6;                ///< deterministic starting postures tried (first is Θ = 0 or `initial`)
  /// The first start when given (a warm start, e.g. the previous frame's fit when tracking).
  std::optional<VectorQ> initial;
  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

/// Where the chain's root goes and how well Θ0 fits.
struct RetargetResult {
  ArmDimensions dimensions;
  /// Position of the chain's root (its clavicle joint) in the motion's frame. With a captured
  /// clavicle it is that point; without one the root is placed so the chain's shoulder at zero
  /// clavicle angles coincides with the captured shoulder, and the clavicle DoFs are fixed at 0.
  Eigen::Vector3d root = Eigen::Vector3d::Zero();
  VectorQ theta0;
  bool clavicle_fixed = false;
  double rms_residual = 0.0;  ///< RMS over the fitted points of ‖x_r(Θ0) + root − c_r‖ (m)
  double max_residual = 0.0;  ///< largest point residual (m)
  std::array<double, kRoleCount> residual{};  ///< per role (m); 0 for roles not fitted
  int points_fitted = 0;
  int iterations = 0;         ///< LM iterations of the best start
  std::string message;
};

/// Fits `chain` (the synthesis arm, root = trunk frame) to frame options.frame of `motion`, with
/// the root placed as described in RetargetResult. `dimensions` records the arm the chain was
/// built from (it is copied into the result). The motion must have a Shoulder and at least one
/// point distal to it. Throws InputError naming the problem.
RetargetResult fit_initial_posture(const Chain& chain, const Motion& motion, const ArmDimensions& dimensions,
                                   const RetargetOptions& options = {});

/// Measures the subject's lengths, builds default_arm_chain with them (side from `defaults`) and
/// fits Θ0. The built chain is returned through `chain_out` when given.
RetargetResult retarget(const Motion& motion, const ArmDimensions& defaults = {}, const RetargetOptions& options = {},
                        Chain* chain_out = nullptr);

/// A captured motion followed frame by frame on a chain (the captured export of a run on the
/// synthesised motion's rig): per frame, the fit of fit_initial_posture warm-started from the
/// previous frame's angles (frame 0 from `start`), so the angles move continuously.
struct TrackResult {
  Eigen::Matrix3Xd root;    ///< per frame, where the chain's root goes (see RetargetResult::root)
  Eigen::MatrixXd angles;   ///< dofs × frames, radians
  Eigen::VectorXd rms;      ///< per frame, RMS point residual (m)
  double max_residual = 0;  ///< largest point residual over all frames (m)
  double mean_rms = 0;      ///< mean over frames of the RMS residual (m)
  bool clavicle_fixed = false;
};
/// `start` has the chain's DoF count (e.g. the run's Θ0). Throws InputError as fit_initial_posture.
TrackResult track_motion(const Chain& chain, const Motion& motion, const VectorQ& start,
                         const RetargetOptions& options = {});

/// Copy of `motion` moved into the chain's frame (positions − root), so that it can be compared
/// with motions synthesised on the retargeted chain.
Motion to_chain_frame(const Motion& motion, const Eigen::Vector3d& root);

}  // namespace synergy::prep
