// pagmo2's single-objective algorithms behind the Searcher interface: CMA-ES ("cmaes"),
// differential evolution ("de"), exponential natural evolution strategies ("xnes"), Corana's
// simulated annealing ("pagmo_sa"), generational particle swarm ("pso_gen") and extended ant
// colony optimisation ("gaco"). The first four evaluate one candidate at a time, so each fitness
// call spreads its training motions over the engine (Evaluator::score). pso_gen and gaco take a
// batch fitness evaluator (pagmo::bfe): a whole generation goes to Evaluator::score_batch at once,
// batched in SIMD lanes when the objective is. pagmo draws its own random
// numbers from a seed derived from (seed, cell); the summary records it (pagmo_seed). The
// generation count is chosen so that the evaluations never exceed the budget; the history is our
// own bookkeeping of each generation's candidates. CMA-ES and xNES converge early on this
// multimodal objective, so by default they restart while budget remains, doubling the population
// each time (IPOP, Auger & Hansen 2005); restart r uses the seed pagmo_seed + r.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <synergy/search/searcher.hpp>

namespace synergy::search {

enum class PagmoKind { Cmaes, De, Xnes, SimulatedAnnealing, PsoGen, Gaco };
std::string_view pagmo_kind_name(PagmoKind kind);

struct PagmoOptions {
  int population = 16;         ///< candidates per generation (CMA-ES λ, DE NP, xNES λ, particles, ants); SA uses 1
  double sigma0 = 0.3;         ///< CMA-ES / xNES initial step, as a fraction of the bound widths
  double de_f = 0.8;           ///< DE weight F
  double de_cr = 0.9;          ///< DE crossover probability CR
  double sa_t_start = 1e-2;    ///< SA starting temperature (score units, metres)
  double sa_t_final = 1e-5;    ///< SA final temperature
  int sa_temperature_steps = 10;  ///< SA n_T_adj: temperature adjustments
  double sa_start_range = 1.0; ///< SA starting neighbourhood as a fraction of the bounds
  bool restarts = true;        ///< CMA-ES / xNES: IPOP restarts until the budget is spent

  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

/// PagmoOptions' fields (core/options.hpp); each algorithm's registration takes only its own
/// (pagmo_option_names). [fit] population, when not 0, overrides `population`.
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, PagmoOptions>
void describe_options(V& v, O& o) {
  v.integer(o.population, {"population", "", "candidates per generation (CMA-ES λ, DE NP, xNES λ, particles, ants)",
                           Range::closed(5, 100000)});
  v.real(o.sigma0, {"sigma0", "1", "initial step as a fraction of the bound widths", Range::open_closed(0, 1)});
  v.real(o.de_f, {"de_f", "1", "DE weight F", Range::open_closed(0, 1)});
  v.real(o.de_cr, {"de_cr", "1", "DE crossover probability CR", Range::closed(0, 1)});
  v.real(o.sa_t_start, {"sa_t_start", "m", "starting temperature (score units)", Range::positive()});
  v.real(o.sa_t_final, {"sa_t_final", "m", "final temperature (≤ sa_t_start)", Range::positive()});
  v.integer(o.sa_temperature_steps, {"sa_temperature_steps", "", "temperature adjustments", Range::at_least(1)});
  v.real(o.sa_start_range,
         {"sa_start_range", "1", "starting neighbourhood as a fraction of the bounds", Range::open_closed(0, 1)});
  v.boolean(o.restarts, {"restarts", "", "CMA-ES, xNES: IPOP restarts while budget remains"});
}

/// The PagmoOptions fields that `kind` uses.
std::vector<std::string> pagmo_option_names(PagmoKind kind);

class PagmoSearcher final : public Searcher {
 public:
  explicit PagmoSearcher(PagmoKind kind, PagmoOptions options = {});
  std::string name() const override { return std::string(pagmo_kind_name(kind_)); }
  FitSummary fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) override;

 private:
  PagmoKind kind_;
  PagmoOptions options_;
};

}  // namespace synergy::search
