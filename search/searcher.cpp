#include <synergy/search/searcher.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <stdexcept>

#include <synergy/core/registry.hpp>
#include <synergy/search/adaptive_annealer.hpp>
#include <synergy/search/annealer.hpp>
#include <synergy/search/pagmo_searchers.hpp>

namespace synergy::search {
namespace {

FactoryRegistry<SearcherEntry>& registry() {
  static FactoryRegistry<SearcherEntry> r;
  // The built-in searchers: one registration line each.
  static const bool built_in = [] {
    r.add_builtin("anneal",
          searcher_entry<AnnealerOptions>("the paper's population meta-heuristic (search/annealer.hpp)",
                                          [](const AnnealerOptions& o) { return std::make_unique<AnnealSearcher>(o); }));
    r.add_builtin("anneal_adaptive",
          searcher_entry<AdaptiveAnnealerOptions>(
              "the paper's meta-heuristic with per-coordinate adaptive steps, line steps and restarts "
              "(search/adaptive_annealer.hpp)",
              [](const AdaptiveAnnealerOptions& o) { return std::make_unique<AdaptiveAnnealSearcher>(o); }));
    const std::pair<PagmoKind, const char*> pagmo[] = {
        {PagmoKind::Cmaes, "pagmo2's CMA-ES with IPOP restarts"},
        {PagmoKind::De, "pagmo2's differential evolution"},
        {PagmoKind::Xnes, "pagmo2's exponential natural evolution strategies with IPOP restarts"},
        {PagmoKind::SimulatedAnnealing, "pagmo2's simulated annealing (Corana)"},
        {PagmoKind::PsoGen, "pagmo2's generational particle swarm, a generation per batch fitness call"},
        {PagmoKind::Gaco, "pagmo2's extended ant colony optimisation, a generation per batch fitness call"}};
    for (const auto& [k, summary] : pagmo)
      r.add_builtin(std::string(pagmo_kind_name(k)),
            searcher_entry<PagmoOptions>(
                summary, [k](const PagmoOptions& o) { return std::make_unique<PagmoSearcher>(k, o); },
                pagmo_option_names(k)));
    return true;
  }();
  (void)built_in;
  return r;
}

}  // namespace

std::string SearchSettings::validate() const {
  if (budget < 1) return "budget: " + std::to_string(budget) + ": must be >= 1 evaluation";
  if (population < 0 || population > 100000)
    return "population: " + std::to_string(population) + ": must be in [0, 100000] (0 = searcher default)";
  return {};
}

std::string_view fit_stop_name(FitStop stop) {
  switch (stop) {
    case FitStop::Stable: return "stable";
    case FitStop::Budget: return "budget";
    case FitStop::MaxGenerations: return "max_generations";
    case FitStop::Converged: return "converged";
  }
  return "unknown";
}

void register_searcher(const std::string& name, SearcherEntry entry) {
  if (!entry.make) throw InputError("register_searcher: '" + name + "': empty factory");
  registry().add(name, std::move(entry), "register_searcher");
}

void register_searcher(const std::string& name, SearcherFactory factory) {
  if (!factory) throw InputError("register_searcher: '" + name + "': empty factory");
  register_searcher(name, SearcherEntry{"a user-registered searcher", {},
                                        [name, factory](const OptionValues& values) -> std::unique_ptr<Searcher> {
                                          if (!values.empty())
                                            throw InputError(values.begin()->first +
                                                                        ": unknown option (known: none)");
                                          return factory();
                                        }});
}

std::vector<std::string> searcher_names() { return registry().names(); }

SearcherEntry searcher_registration(std::string_view name) {
  SearcherEntry entry = registry().find(name);
  if (!entry.make)
    throw InputError("searcher: '" + std::string(name) + "': unknown (known: " + registry().known() + ")");
  return entry;
}

std::unique_ptr<Searcher> make_searcher(std::string_view name, const OptionValues& options) {
  const SearcherEntry entry = searcher_registration(name);
  try {
    return entry.make(options);
  } catch (const InputError& e) {
    throw InputError(std::string(name) + ": " + e.what());
  }
}

FitSummary fit(Engine& engine, const FitProblem& problem, std::string_view searcher, const SearchSettings& settings,
               const OptionValues& options) {
  if (const std::string e = settings.validate(); !e.empty()) throw InputError("search settings: " + e);
  auto s = make_searcher(searcher, options);
  const Objective objective(problem);
  Evaluator evaluator(objective, engine.stop_flag(), engine.evaluation_counter());
  return s->fit(engine, evaluator, settings);
}

}  // namespace synergy::search
