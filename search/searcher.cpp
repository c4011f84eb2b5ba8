#include <synergy/search/searcher.hpp>

#include <algorithm>
#include <stdexcept>

#include <synergy/core/registry.hpp>
#include <synergy/search/annealer.hpp>
#include <synergy/search/pagmo_searchers.hpp>

namespace synergy::search {
namespace {

FactoryRegistry<SearcherFactory>& registry() {
  static FactoryRegistry<SearcherFactory> r;
  static const bool built_in = [] {
    r.add("anneal", [] { return std::make_unique<AnnealSearcher>(); }, "register_searcher");
    for (const PagmoKind k : {PagmoKind::Cmaes, PagmoKind::De, PagmoKind::Xnes, PagmoKind::SimulatedAnnealing})
      r.add(std::string(pagmo_kind_name(k)), [k] { return std::make_unique<PagmoSearcher>(k); }, "register_searcher");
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

void register_searcher(const std::string& name, SearcherFactory factory) {
  registry().add(name, std::move(factory), "register_searcher");
}

std::vector<std::string> searcher_names() { return registry().names(); }

std::unique_ptr<Searcher> make_searcher(std::string_view name) {
  const SearcherFactory factory = registry().find(name);
  if (!factory)
    throw std::invalid_argument("searcher: '" + std::string(name) + "': unknown (known: " + registry().known() + ")");
  return factory();
}

FitSummary fit(Engine& engine, const FitProblem& problem, std::string_view searcher, const SearchSettings& settings) {
  if (const std::string e = settings.validate(); !e.empty()) throw std::invalid_argument("search settings: " + e);
  auto s = make_searcher(searcher);
  const Objective objective(problem);
  Evaluator evaluator(objective);
  return s->fit(engine, evaluator, settings);
}

}  // namespace synergy::search
