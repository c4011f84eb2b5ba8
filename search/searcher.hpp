// The searcher interface and its name registry: a searcher minimises an Objective's score within a
// budget of evaluations, so a study compares searchers the way it compares models. Built in:
//   "anneal"    the paper's population meta-heuristic (search/annealer.hpp)
//   "anneal_adaptive"  its variant with per-coordinate adaptive steps (search/adaptive_annealer.hpp):
//                      the default of studies, `synergy fit` and `synergy.fit`
//   "cmaes"     pagmo2's CMA-ES            "de"        pagmo2's differential evolution
//   "xnes"      pagmo2's exponential NES   "pagmo_sa"  pagmo2's simulated annealing (Corana)
//   "pso_gen"   pagmo2's particle swarm    "gaco"      pagmo2's ant colony (both batch-evaluated)
// Users subclass Searcher and register a factory; studies and archives then name it as a string.
#pragma once

#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <synergy/core/errors.hpp>
#include <synergy/core/options.hpp>

#include <synergy/search/engine.hpp>
#include <synergy/search/fit_summary.hpp>

namespace synergy::search {

/// The default searcher of studies, `synergy fit` and `synergy.fit`; the recovery benchmark
/// (study/recovery.hpp, docs/results.md) measures it against the others.
inline constexpr const char* kDefaultSearcher = "anneal_adaptive";


class Searcher {
 public:
  virtual ~Searcher() = default;
  virtual std::string name() const = 0;
  /// Minimises evaluator.objective()'s score within settings.budget evaluations. Deterministic in
  /// (objective, settings): never depends on engine.threads(). Throws InputError for
  /// settings it cannot honour (e.g. a budget below one generation), naming the field and value.
  virtual FitSummary fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) = 0;
};

using SearcherFactory = std::function<std::unique_ptr<Searcher>()>;

/// A searcher's registration: a one-line summary, the options a study sets in its
/// [searcher.NAME] table, and a factory that receives them (names and ranges already checked
/// against `options`; the factory validates the rest and throws InputError naming the
/// option).
struct SearcherEntry {
  std::string summary;
  std::vector<OptionSpec> options;
  std::function<std::unique_ptr<Searcher>(const OptionValues&)> make;
};

/// The entry of a searcher configured by an options struct `Options` (with describe_options and
/// validate()): `make(const Options&)` gets the defaults with the study's values assigned. `only`
/// restricts the options to those names (for a struct shared by several searchers).
template <class Options, class Make>
SearcherEntry searcher_entry(std::string summary, Make make, std::vector<std::string> only = {}) {
  std::vector<OptionSpec> specs;
  for (OptionSpec& s : option_specs<Options>())
    if (only.empty() || std::find(only.begin(), only.end(), s.name) != only.end()) specs.push_back(std::move(s));
  auto factory = [make, specs](const OptionValues& values) -> std::unique_ptr<Searcher> {
    for (const auto& [key, value] : values)
      if (std::none_of(specs.begin(), specs.end(), [&](const OptionSpec& s) { return s.name == key; })) {
        std::string known;
        for (const OptionSpec& s : specs) known += (known.empty() ? "" : ", ") + s.name;
        throw InputError(key + ": unknown option (known: " + (known.empty() ? "none" : known) + ")");
      }
    Options o;
    if (const std::string e = assign_options(o, values); !e.empty()) throw InputError(e);
    if (const std::string e = o.validate(); !e.empty()) throw InputError(e);
    return make(o);
  };
  return {std::move(summary), std::move(specs), std::move(factory)};
}

/// Registers (or replaces) a searcher under `name`.
void register_searcher(const std::string& name, SearcherEntry entry);
/// Registers (or replaces) a searcher that takes no options.
void register_searcher(const std::string& name, SearcherFactory factory);
/// Every registered name, built-ins included, sorted.
std::vector<std::string> searcher_names();
/// The registration of `name`; throws InputError listing the known names when unknown.
SearcherEntry searcher_registration(std::string_view name);
/// A searcher with `options` (its [searcher.NAME] values). Throws InputError for an
/// unknown name ("searcher: 'x': unknown (known: …)") or option ("anneal: initial_stepp: …").
std::unique_ptr<Searcher> make_searcher(std::string_view name, const OptionValues& options = {});

/// Convenience: builds the objective, runs `searcher` (with `options`, its [searcher.NAME] values)
/// on it in `engine`.
FitSummary fit(Engine& engine, const FitProblem& problem, std::string_view searcher, const SearchSettings& settings,
               const OptionValues& options = {});

}  // namespace synergy::search
