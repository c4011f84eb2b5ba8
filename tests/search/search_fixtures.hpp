// Synthetic training motions for the search tests and benchmarks: reaches of the paper's arm
// synthesised by the controller itself with known SC parameters, so a fit can recover them.
#pragma once

#include <memory>
#include <vector>

#include <synergy/core/chain.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/search/objective.hpp>

namespace synergy::testing {

/// Non-trivial SC parameters for the 7-DoF arm: unequal gains, sigmoid midpoint o/s = 0.3 s. With
/// JT the reaches of synthetic_references() come within about 1 cm of their targets after 1 s.
inline Params true_sc_parameters() {
  Params p(9);
  p << 1.5, 3.5, 2.5, 2.0, 4.5, 3.0, 1.25, 1.5, 5.0;
  return p;
}

/// Reach targets in front of the right shoulder (trunk frame, metres).
inline Eigen::Vector3d reach_target(int i) {
  static const Eigen::Vector3d targets[] = {
      {0.35, -0.20, -0.10}, {0.30, -0.35, 0.05}, {0.40, -0.10, -0.25}, {0.25, -0.25, 0.15},
      {0.45, -0.30, -0.05}, {0.30, -0.05, -0.05}, {0.20, -0.40, -0.20}, {0.38, -0.22, 0.10}};
  const Eigen::Vector3d base = targets[i % 8];
  const double shift = 0.03 * (i / 8);
  return base + Eigen::Vector3d(-shift, shift, shift);
}

/// A relaxed start posture away from the joint limits and the straight-elbow singularity: shoulder
/// slightly flexed and abducted, elbow flexed about 30°.
inline VectorQ start_posture() {
  VectorQ q = VectorQ::Zero(7);
  q << 0.0, 0.0, 0.2, 0.15, 0.0, 0.5, 0.0;
  return q;
}

/// `count` reaches of `frames` frames at 100 Hz, synthesised (scoring mode) from start_posture()
/// with the given model and parameters and the JT optimiser.
inline std::vector<search::Reference> synthetic_references(const Chain& chain, int count, int frames,
                                                           const std::string& model_name = "SC",
                                                           const Params& params = true_sc_parameters(),
                                                           const ControllerOptions& options = {}) {
  auto model = make_synergy_model(model_name);
  auto ik = make_ik_optimiser("JT");
  std::vector<search::Reference> refs;
  for (int i = 0; i < count; ++i) {
    search::Reference r;
    r.theta0 = start_posture();
    r.task.targets.push_back({reach_target(i), -1});
    r.captured = synthesize_frames(chain, r.theta0, r.task, *ik, *model, params, options, frames);
    r.captured.name = "reach" + std::to_string(i);
    refs.push_back(std::move(r));
  }
  return refs;
}

inline search::FitProblem synthetic_problem(int count, int frames, const std::string& fit_model = "SC",
                                           const ControllerOptions& options = {}) {
  search::FitProblem problem;
  problem.controller = options;
  problem.chain = std::make_shared<const Chain>(default_arm_chain());
  problem.model = fit_model;
  problem.ik = "JT";
  problem.references = synthetic_references(*problem.chain, count, frames, "SC", true_sc_parameters(), options);
  return problem;
}

/// Non-trivial SD parameters for the 7-DoF arm: SC's gains, one sigmoid per DoF with midpoints
/// o_i/s_i between 0.22 and 0.34 s and unequal slopes.
inline Params true_sd_parameters() {
  Params p(21);
  p << 1.5, 3.5, 2.5, 2.0, 4.5, 3.0, 1.25,  // g1..g7
      1.2, 2.0, 1.5, 0.9, 2.4, 1.8, 1.0,     // o1..o7
      4.0, 6.0, 5.0, 3.5, 7.0, 5.5, 4.5;     // s1..s7
  return p;
}

/// A problem whose `count` training motions were synthesised with `true_model` and `true_params`
/// on the arm `dims`, fitted with `fit_model` (the true model when empty), evaluated as asked.
inline search::FitProblem synthetic_problem_from(const std::string& true_model, const Params& true_params, int count,
                                                 int frames, const ArmDimensions& dims = {},
                                                 const std::string& fit_model = "",
                                                 search::Evaluation evaluation = search::Evaluation::Scalar) {
  search::FitProblem problem;
  problem.chain = std::make_shared<const Chain>(default_arm_chain(dims));
  problem.model = fit_model.empty() ? true_model : fit_model;
  problem.ik = "JT";
  problem.evaluation = evaluation;
  problem.references = synthetic_references(*problem.chain, count, frames, true_model, true_params);
  return problem;
}

}  // namespace synergy::testing
