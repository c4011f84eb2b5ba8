#include "search/searcher.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <stdexcept>

#include "search/annealer.hpp"
#include "search/pagmo_searchers.hpp"

namespace synergy::search {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, SearcherFactory, std::less<>> factories;
};

Registry& registry() {
  static Registry r;
  static const bool built_in = [] {
    r.factories["anneal"] = [] { return std::make_unique<AnnealSearcher>(); };
    for (const PagmoKind k : {PagmoKind::Cmaes, PagmoKind::De, PagmoKind::Xnes, PagmoKind::SimulatedAnnealing})
      r.factories[std::string(pagmo_kind_name(k))] = [k] { return std::make_unique<PagmoSearcher>(k); };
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
  if (name.empty()) throw std::invalid_argument("register_searcher: empty name");
  if (!factory) throw std::invalid_argument("register_searcher: '" + name + "': empty factory");
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  r.factories[name] = std::move(factory);
}

std::vector<std::string> searcher_names() {
  Registry& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, f] : r.factories) names.push_back(name);
  return names;
}

std::unique_ptr<Searcher> make_searcher(std::string_view name) {
  SearcherFactory factory;
  {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    const auto it = r.factories.find(name);
    if (it != r.factories.end()) factory = it->second;
  }
  if (!factory) {
    std::string known;
    for (const std::string& n : searcher_names()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("searcher: '" + std::string(name) + "': unknown (known: " + known + ")");
  }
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
