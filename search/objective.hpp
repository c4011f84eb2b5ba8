// The fitting objective (paper section 4): the score of a parameter vector p is
//   E(p) = Σ_r d(M_r, synth(Θ0_r, task_r; p))
// summed over the training motions r in their fixed order, where one *evaluation* is one
// scoring-mode synthesis of one training motion plus its distance (core::score_against).
// Budgets are counted in evaluations. Parameters outside the model's bounds are clamped into them
// first (the rule of core::clamp_parameters), so searchers may propose any finite vector.
//
// With a speed weight w > 0 (FitProblem::speed_weight) a training motion's term is
//   J_r(p) = d_r + w · mean_f |v_syn(f) − v_cap(f)|
// (metres + seconds × m/s), the hand speed profiles of core/speed_profile.hpp.
//
// Two ways to evaluate (FitProblem::evaluation). Scalar: core::score_against, one vector at a time.
// Batched: core::BatchScorer, K vectors per training motion in lockstep (one SIMD lane each), for
// every gain x time model with a built-in optimiser; other models and optimisers fall back to the
// scalar path (Objective::batch_refusal says why). A batched value equals the scalar one up to
// rounding (core/batch_scorer.hpp), and is bit-identical for any batch, thread count and
// instruction set, so a batched search is as deterministic as a scalar one, but not the same search.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/batch_scorer.hpp>
#include <synergy/core/chain.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/core/synergy_model.hpp>

namespace synergy::search {

/// One training motion: the captured motion, the initial posture Θ0 and the task it performed.
struct Reference {
  Motion captured;
  VectorQ theta0;
  Task task;
};

/// How an objective evaluates parameter vectors.
enum class Evaluation { Scalar, Batched };
std::string_view evaluation_name(Evaluation evaluation);  ///< "scalar", "batched"
/// The evaluation named "scalar" or "batched"; nullopt for any other name.
std::optional<Evaluation> parse_evaluation(std::string_view name);

/// Everything a fit needs apart from the searcher: the arm, the model and optimiser by name, the
/// controller options and the training motions. Each training motion is synthesised at its own
/// captured rate (core scoring_options); controller.rate_hz is not used for scoring.
struct FitProblem {
  std::shared_ptr<const Chain> chain;
  std::string model = "SC";
  std::string ik = "JT";
  IkOptions ik_options;
  ControllerOptions controller;
  std::vector<Reference> references;
  /// Batched where the model and optimiser allow it (the scalar path otherwise), or always scalar.
  Evaluation evaluation = Evaluation::Scalar;
  /// w (seconds): the speed-aware objective J_r = d_r + w·mean_f |v_syn(f) − v_cap(f)| of the
  /// hand speed profiles (core score_parts_against); 0 = the paper's distance alone. With w > 0
  /// the scalar path evaluates (the batched kernel scores the distance only).
  double speed_weight = 0.0;

  /// Empty when valid, otherwise the first problem, naming the field (and reference) and value.
  std::string validate() const;
};

/// A reference for a captured motion that stores joint angles: Θ0 is its first frame (the chain
/// must have as many DoFs) and the task is one reach to `target` starting at frame 0.
/// Throws InputError naming the motion when it has no usable angles.
Reference reference_from_motion(const Chain& chain, Motion captured, const Eigen::Vector3d& target);

/// The immutable objective: a validated FitProblem plus the model instance and its bounds.
/// Shared read-only by every thread; each thread evaluates through its own Workspace.
class Objective {
 public:
  /// Throws InputError (message from FitProblem::validate) on a bad problem.
  explicit Objective(FitProblem problem);

  /// Per-thread mutable state: a controller, an optimiser and a parameter buffer; for batched
  /// evaluation one BatchScorer per training motion and a block of clamped vectors.
  struct Workspace {
    explicit Workspace(const Objective& objective);
    Controller controller;
    std::unique_ptr<IkOptimiser> optimiser;
    Params clamped;
    std::vector<BatchScorer> batch;
    Eigen::MatrixXd batch_clamped;  ///< dimension × lanes
  };

  const FitProblem& problem() const { return problem_; }
  const Chain& chain() const { return *problem_.chain; }
  const SynergyModel& model() const { return *model_; }
  int dimension() const { return static_cast<int>(lower_.size()); }
  int num_references() const { return static_cast<int>(problem_.references.size()); }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  std::vector<std::string> parameter_names() const;

  /// How this objective evaluates: Batched only when the problem asked for it and the kernel
  /// covers its model, optimiser and tasks.
  Evaluation evaluation() const { return batch_prototypes_.empty() ? Evaluation::Scalar : Evaluation::Batched; }
  /// Why a problem that asked for batched evaluation is evaluated by the scalar path (empty when
  /// it is batched, or asked for scalar).
  const std::string& batch_refusal() const { return batch_refusal_; }
  /// Batched: the instruction set and its lanes per batch (Generic and 1 when scalar).
  SimdIsa batch_isa() const { return isa_; }
  int batch_lanes() const { return evaluation() == Evaluation::Batched ? simd_lanes(isa_) : 1; }

  /// p clamped into the bounds (allocates; not for the hot path).
  Params clamp(const Params& p) const;
  /// One evaluation: d(captured_r, synthesised) in metres for p clamped into the bounds (with a
  /// speed weight, J_r); +inf on a numerical failure. Allocation-free after the workspace's first call.
  double evaluate(Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& p, int reference) const;
  /// Batched evaluation (evaluation() == Batched): the columns of `p` (dimension() rows, at most
  /// batch_lanes() columns) against training motion `reference`, into out[0 .. cols−1], clamped as
  /// evaluate() clamps. Allocation-free after the workspace's first call.
  void evaluate_batch(Workspace& ws, const Eigen::Ref<const Eigen::MatrixXd>& p, int reference, double* out) const;
  /// Serial score: Σ_r evaluate(ws, p, r) in reference order (num_references() evaluations).
  double score(Workspace& ws, const Params& p) const;

 private:
  FitProblem problem_;
  std::vector<ControllerOptions> scoring_;  ///< per reference: the controller at its captured rate
  std::unique_ptr<SynergyModel> model_;
  Eigen::VectorXd lower_, upper_;
  SimdIsa isa_ = SimdIsa::Generic;
  std::vector<BatchScorer> batch_prototypes_;  ///< one per reference when batched, copied per thread
  std::vector<Eigen::VectorXd> captured_speed_;  ///< per reference, with a speed weight
  std::string batch_refusal_;
};

}  // namespace synergy::search
