// pagmo2's single-objective algorithms behind the Searcher interface: CMA-ES ("cmaes"),
// differential evolution ("de"), exponential natural evolution strategies ("xnes") and Corana's
// simulated annealing ("pagmo_sa"). pagmo evaluates one candidate at a time, so each fitness call
// spreads its training motions over the engine (Evaluator::score). pagmo draws its own random
// numbers from a seed derived from (seed, cell); the summary records it (pagmo_seed). The
// generation count is chosen so that the evaluations never exceed the budget; the history is our
// own bookkeeping of each generation's candidates. CMA-ES and xNES converge early on this
// multimodal objective, so by default they restart while budget remains, doubling the population
// each time (IPOP, Auger & Hansen 2005); restart r uses the seed pagmo_seed + r.
#pragma once

#include <string>
#include <string_view>

#include <synergy/search/searcher.hpp>

namespace synergy::search {

enum class PagmoKind { Cmaes, De, Xnes, SimulatedAnnealing };
std::string_view pagmo_kind_name(PagmoKind kind);

struct PagmoOptions {
  int population = 16;         ///< candidates per generation (CMA-ES λ, DE NP, xNES λ); SA uses 1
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
