// The searcher interface and its name registry: a searcher minimises an Objective's score within a
// budget of evaluations, so a study compares searchers the way it compares models. Built in:
//   "anneal"    the paper's population meta-heuristic (search/annealer.hpp)
//   "cmaes"     pagmo2's CMA-ES            "de"        pagmo2's differential evolution
//   "xnes"      pagmo2's exponential NES   "pagmo_sa"  pagmo2's simulated annealing (Corana)
// Users subclass Searcher and register a factory; studies and archives then name it as a string.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <synergy/search/engine.hpp>
#include <synergy/search/fit_summary.hpp>

namespace synergy::search {

class Searcher {
 public:
  virtual ~Searcher() = default;
  virtual std::string name() const = 0;
  /// Minimises evaluator.objective()'s score within settings.budget evaluations. Deterministic in
  /// (objective, settings): never depends on engine.threads(). Throws std::invalid_argument for
  /// settings it cannot honour (e.g. a budget below one generation), naming the field and value.
  virtual FitSummary fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) = 0;
};

using SearcherFactory = std::function<std::unique_ptr<Searcher>()>;

/// Registers (or replaces) a searcher under `name`.
void register_searcher(const std::string& name, SearcherFactory factory);
/// Every registered name, built-ins included, sorted.
std::vector<std::string> searcher_names();
/// Throws std::invalid_argument listing the known names when `name` is unknown.
std::unique_ptr<Searcher> make_searcher(std::string_view name);

/// Convenience: builds the objective, runs `searcher` on it in `engine`.
FitSummary fit(Engine& engine, const FitProblem& problem, std::string_view searcher, const SearchSettings& settings);

}  // namespace synergy::search
