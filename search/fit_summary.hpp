// What every searcher is given (SearchSettings: budget, seed, cell) and what it returns
// (FitSummary: best parameters and score, counts, wall time, why it stopped and a per-generation
// history). One FitSummary maps onto one archived fit.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace synergy::search {

/// Settings common to every searcher.
struct SearchSettings {
  std::int64_t budget = 20000;  ///< evaluations (one evaluation = one training motion synthesised)
  std::uint64_t seed = 1;       ///< study seed; streams derive from (seed, cell, member, generation)
  std::uint64_t cell = 0;       ///< index of the cell in its study (keys the random streams)
  int population = 0;           ///< population size; 0 = the searcher's own default
  /// Warm starts (a nested fit's smaller models' best parameters, embedded in this model's space):
  /// a searcher puts each, clamped into the bounds, into its first generation as an evaluated
  /// member, and keeps the best evaluation it made, so its best is never worse than theirs. Every
  /// built-in searcher does; a user searcher should (the study report counts fits that end worse).
  std::vector<Eigen::VectorXd> initial;

  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

enum class FitStop {
  Stable,          ///< the population's mean score stopped changing (the stability rule)
  Budget,          ///< the evaluation budget is spent
  MaxGenerations,  ///< the generation limit was reached
  Converged        ///< the searcher's own convergence test (pagmo's ftol / xtol)
};
std::string_view fit_stop_name(FitStop stop);

/// One generation. For the paper's meta-heuristic these are the population's statistics; for the
/// pagmo searchers they are statistics of the candidates evaluated in that generation.
struct GenerationRecord {
  double best = 0.0;         ///< best score so far (sum over training motions, metres)
  double mean = 0.0;         ///< mean score of the population / of the generation's candidates
  double worst = 0.0;        ///< worst score of the population / of the generation's candidates
  double acceptance = 0.0;   ///< fraction of perturbations kept (pagmo: candidates improving the best)
  double step = 0.0;         ///< variation size as a fraction of the bound width (0 when unknown)
  std::int64_t evaluations = 0;  ///< evaluations spent so far

  bool operator==(const GenerationRecord&) const = default;
};

struct FitSummary {
  std::string searcher;
  Eigen::VectorXd best_params;  ///< within the bounds
  double best_score = 0.0;      ///< Σ_r d_r at best_params (metres)
  double best_distance = 0.0;   ///< best_score / number of training motions (metres)
  int generations = 0;          ///< generations after generation 0
  std::int64_t evaluations = 0;
  double seconds = 0.0;         ///< wall time of the fit
  FitStop stop = FitStop::Budget;
  std::string message;
  std::uint64_t seed = 0;       ///< the study seed
  std::int64_t pagmo_seed = -1; ///< the seed handed to pagmo (−1 when pagmo was not used)
  std::vector<GenerationRecord> history;  ///< generation 0 first
};

}  // namespace synergy::search
