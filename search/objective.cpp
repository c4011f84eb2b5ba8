#include <synergy/search/objective.hpp>

#include <synergy/core/errors.hpp>
#include <synergy/core/speed_profile.hpp>
#include <synergy/core/validation.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace synergy::search {

std::string FitProblem::validate() const {
  if (!chain) return "chain: missing";
  if (references.empty()) return "references: no training motions";
  if (const std::string e = ik_options.validate(); !e.empty()) return "ik_options: " + e;
  if (const std::string e = controller.validate(); !e.empty()) return "controller: " + e;
  if (!std::isfinite(speed_weight) || speed_weight < 0)
    return "speed_weight: " + exact_number(speed_weight) + ": must be finite and >= 0 (seconds)";
  try {
    (void)make_synergy_model(model);
    (void)make_ik_optimiser(ik, ik_options);
  } catch (const std::exception& e) {
    return e.what();
  }
  const int n = chain->num_dofs();
  for (size_t r = 0; r < references.size(); ++r) {
    const Reference& ref = references[r];
    const std::string who = "references[" + std::to_string(r) + "] ('" + ref.captured.name + "'): ";
    if (ref.captured.frames() < 1) return who + "captured motion has no frames";
    if (const std::string e = ref.captured.validate(); !e.empty()) return who + e;
    if (ref.theta0.size() != n)
      return who + "theta0 has " + std::to_string(ref.theta0.size()) + " angles, chain has " + std::to_string(n) +
             " DoFs";
    if (!ref.theta0.allFinite()) return who + "theta0 is not finite";
    if (const std::string e = ref.task.validate(); !e.empty()) return who + "task: " + e;
    bool shared = false;
    for (int p = 0; p < chain->num_points(); ++p) shared = shared || ref.captured.has_role(chain->point_role(p));
    if (!shared) return who + "captured motion shares no point role with chain '" + chain->name() + "'";
  }
  return {};
}

Reference reference_from_motion(const Chain& chain, Motion captured, const Eigen::Vector3d& target) {
  if (captured.frames() < 1) throw InputError("motion '" + captured.name + "': no frames");
  if (captured.angles.rows() != chain.num_dofs() || captured.angles.cols() < 1)
    throw InputError("motion '" + captured.name + "': needs joint angles for the " +
                                std::to_string(chain.num_dofs()) + " DoFs of chain '" + chain.name() +
                                "' to take the initial posture, has " + std::to_string(captured.angles.rows()));
  Reference ref;
  ref.theta0 = captured.angles.col(0);
  ref.task.targets.push_back({target, -1});
  ref.captured = std::move(captured);
  return ref;
}

std::string_view evaluation_name(Evaluation evaluation) {
  return evaluation == Evaluation::Batched ? "batched" : "scalar";
}

std::optional<Evaluation> parse_evaluation(std::string_view name) {
  for (const Evaluation e : {Evaluation::Scalar, Evaluation::Batched})
    if (name == evaluation_name(e)) return e;
  return std::nullopt;
}

Objective::Objective(FitProblem problem) : problem_(std::move(problem)) {
  if (const std::string e = problem_.validate(); !e.empty()) throw InputError("fit problem: " + e);
  model_ = make_synergy_model(problem_.model);
  model_->bounds(problem_.chain->num_dofs(), lower_, upper_);
  for (const Reference& ref : problem_.references) scoring_.push_back(scoring_options(problem_.controller, ref.captured));
  if (problem_.speed_weight > 0)
    for (const Reference& ref : problem_.references) captured_speed_.push_back(hand_speed_profile(ref.captured));
  if (problem_.evaluation == Evaluation::Batched && problem_.speed_weight > 0) {
    batch_refusal_ = "speed_weight " + exact_number(problem_.speed_weight) + ": the batched kernel scores the distance only";
  } else if (problem_.evaluation == Evaluation::Batched) {
    isa_ = default_simd_isa();  // SYNERGY_SIMD, checked
    const auto optimiser = make_ik_optimiser(problem_.ik, problem_.ik_options);
    if (!BatchScorer::supports(*optimiser, *model_)) {
      batch_refusal_ = "optimiser " + problem_.ik + " with model " + problem_.model + " has no batched kernel";
    } else {
      try {
        for (size_t r = 0; r < problem_.references.size(); ++r) {
          const Reference& ref = problem_.references[r];
          batch_prototypes_.emplace_back(*problem_.chain, ref.captured, ref.theta0, ref.task, *optimiser, *model_,
                                         scoring_[r], isa_);
        }
      } catch (const InputError& e) {  // e.g. a task longer than the kernel takes: the scalar path
        batch_prototypes_.clear();
        batch_refusal_ = e.what();
      }
    }
  }
}

Objective::Workspace::Workspace(const Objective& objective)
    : controller(objective.chain()),
      optimiser(make_ik_optimiser(objective.problem().ik, objective.problem().ik_options)),
      clamped(objective.lower()),
      batch(objective.batch_prototypes_),
      batch_clamped(objective.dimension(), objective.batch_lanes()) {}

std::vector<std::string> Objective::parameter_names() const { return model_->parameter_names(chain().num_dofs()); }

Params Objective::clamp(const Params& p) const {
  Params c = p;
  clamp_parameters(*model_, chain().num_dofs(), c);
  return c;
}

double Objective::evaluate(Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& p, int reference) const {
  if (p.size() != lower_.size())
    throw InputError("objective: model " + model_->name() + " takes " + std::to_string(lower_.size()) +
                                " parameters, got " + std::to_string(p.size()));
  // Same rule as core::clamp_parameters, against the cached bounds so nothing allocates.
  ws.clamped = p.cwiseMax(lower_).cwiseMin(upper_);
  if (!ws.clamped.allFinite()) return std::numeric_limits<double>::infinity();
  const Reference& ref = problem_.references[static_cast<size_t>(reference)];
  if (problem_.speed_weight > 0) {
    const ScoreParts parts = score_parts_against(ws.controller, ref.captured, captured_speed_[static_cast<size_t>(reference)],
                                                 ref.theta0, ref.task, *ws.optimiser, *model_, ws.clamped,
                                                 scoring_[static_cast<size_t>(reference)]);
    return parts.distance + problem_.speed_weight * parts.speed_error;
  }
  return score_against(ws.controller, ref.captured, ref.theta0, ref.task, *ws.optimiser, *model_, ws.clamped,
                       scoring_[static_cast<size_t>(reference)]);
}

void Objective::evaluate_batch(Workspace& ws, const Eigen::Ref<const Eigen::MatrixXd>& p, int reference,
                               double* out) const {
  if (evaluation() != Evaluation::Batched) throw std::logic_error("objective: evaluate_batch on a scalar objective");
  if (p.rows() != lower_.size() || p.cols() > ws.batch_clamped.cols())
    throw InputError("objective: a batch of " + std::to_string(p.cols()) + " vectors of " + std::to_string(p.rows()) +
                     " parameters (model " + model_->name() + " takes " + std::to_string(lower_.size()) + ", at most " +
                     std::to_string(ws.batch_clamped.cols()) + " per batch)");
  const Eigen::Index n = p.cols();
  // The clamp of evaluate(), column by column; BatchScorer gives +inf to a non-finite column.
  for (Eigen::Index c = 0; c < n; ++c) ws.batch_clamped.col(c) = p.col(c).cwiseMax(lower_).cwiseMin(upper_);
  ws.batch[static_cast<size_t>(reference)].score(ws.batch_clamped.leftCols(n), out);
}

double Objective::score(Workspace& ws, const Params& p) const {
  double total = 0.0;
  for (int r = 0; r < num_references(); ++r) total += evaluate(ws, p, r);
  return total;
}

}  // namespace synergy::search
