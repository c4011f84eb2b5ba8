// An adaptive variant of the paper's meta-heuristic (Algorithm 1, search/annealer.hpp), within the
// freedom the paper leaves (it does not fix the perturbation law). Generation 0 is random uniform
// within the bounds (warm starts replace its first members); in generation g ≥ 1 every member m is
// perturbed once and the trial replaces it only when its score is strictly lower (the paper's
// greedy rule). The law, with w the bound widths, σ_{m,j} member m's own step on coordinate j (a
// fraction of w_j, σ_0 = initial_step) and δ_m its last kept displacement (0 at first):
//   S   = each coordinate with probability perturb_probability (at least one, uniform)
//   D   = with probability difference_probability (P ≥ 3): F·(x_a − x_b), a ≠ b ≠ m uniform
//         members, F = difference_step (a differential recombination); otherwise 0
//   t_j = clamp(x_j + line_step·δ_j + [j ∈ S]·σ_{m,j}·w_j·z_j + D_j),   z_j ~ N(0, 1)
//   then with probability jump_probability one uniform coordinate of t is redrawn uniformly
//   kept:     σ_{m,j} ← σ_{m,j}·step_grow  for j ∈ S,  δ_m ← t − x_m,  x_m ← t
//   rejected: σ_{m,j} ← σ_{m,j}·step_shrink for j ∈ S, δ_m ← 0
// with σ clamped into [min_step, max_step] (a 1/5 success rule per coordinate when
// step_shrink = step_grow^(−1/4)); so a success keeps moving along its direction. Every
// restart_interval generations the min(P − 1, ⌈restart_fraction·P⌉) worst members (by score, ties
// by index) become copies of the best member (its x, score and steps; δ = 0), which their own
// streams then perturb differently. The fit stops on the budget, the generation limit or a stable
// mean (the stability rule of search/annealer.hpp), and returns the best evaluation it made. A
// generation's trials are scored in one Evaluator::score_batch; streams are keyed by (seed, cell,
// member, generation) with a salt of their own, so results never depend on the thread count.
// Opt-in polish (polish_fraction > 0): the annealing stops that share of the budget early, and a
// local CMA-ES (search/adaptive_annealer.cpp, polish()) starts at its best point with step
// polish_step and spends the rest. On the recovery benchmark's tuning draws it halves SC's median
// but does not help SD (docs/results.md), so it is off by default.
// Defaults were tuned on 4 synthetic SC and SD reaches at 6,000 evaluations per motion
// (tests/search/adaptive_annealer_test.cpp) and on the 14 model-selection motions at 12,000
// (datasets/studies/hugmp_searchers.toml, docs/results.md): a population of 4 recovers synthetic SD
// better (mean 7.6% of SA's distance against 10.5%), 16 fits the real SC and SD better.
// On cases nobody tuned on (the recovery benchmark, study/recovery.hpp; docs/results.md) its
// median recovery at 6,000 evaluations is 0.25% of SA's distance for SC and 1.3% for SD (6.0% when
// every sigmoid is active during the reach).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <synergy/search/engine.hpp>
#include <synergy/search/fit_summary.hpp>
#include <synergy/search/searcher.hpp>

namespace synergy::search {

struct AdaptiveAnnealerOptions {
  int population = 16;                   ///< members
  std::int64_t max_evaluations = 20000;  ///< budget in evaluations (members × training motions per generation)
  int max_generations = 100000;          ///< generation limit (after generation 0)
  double initial_step = 0.05;            ///< σ_0: every member's initial step, a fraction of each bound's width
  double min_step = 1e-6;                ///< floor of a member's step (fraction of the width)
  double max_step = 0.5;                 ///< ceiling of a member's step (fraction of the width)
  double step_grow = 1.5;                ///< a perturbed coordinate's step after a kept trial: ×step_grow
  double step_shrink = 0.9036;           ///< … after a rejected one: ×step_shrink (1.5^(−1/4): the 1/5 rule)
  double perturb_probability = 0.3;      ///< each coordinate is varied with this probability (at least one is)
  double line_step = 1.0;                ///< how far a trial continues its member's last kept displacement (0 = never)
  double difference_step = 0.6;          ///< F of the recombination term F·(x_a − x_b)
  double difference_probability = 0.8;   ///< a trial adds the recombination term with this probability
  double jump_probability = 0.3;         ///< a trial redraws one random coordinate uniformly with this probability
  int restart_interval = 20;             ///< generations between restarts of the worst members (0 = never)
  double restart_fraction = 0.25;        ///< share of the population restarted from the best member
  int stable_window = 50;                ///< W: generations over which the mean must be stable
  double stable_tolerance = 1e-9;        ///< |mean_{g−W} − mean_g| ≤ tol·mean_{g−W} stops the fit
  double polish_fraction = 0.0;          ///< share of the budget kept for a local CMA-ES polish at the end (0 = none; opt-in)
  double polish_step = 0.02;             ///< the polish's initial step, a fraction of each bound's width

  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

/// The adaptive annealer's options as a study's [searcher.anneal_adaptive] sets them
/// (core/options.hpp); the budget is the fit's, and [fit] population, when not 0, overrides
/// `population`.
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, AdaptiveAnnealerOptions>
void describe_options(V& v, O& o) {
  v.integer(o.population, {"population", "", "members", Range::closed(1, 100000)});
  v.real(o.initial_step, {"initial_step", "1", "σ_0: every member's initial step as a fraction of each bound's width",
                          Range::open_closed(0, 1)});
  v.real(o.min_step, {"min_step", "1", "floor of a member's step (≤ initial_step)", Range::closed(0, 1)});
  v.real(o.max_step, {"max_step", "1", "ceiling of a member's step (≥ initial_step)", Range::open_closed(0, 1)});
  v.real(o.step_grow, {"step_grow", "1", "a perturbed coordinate's step is multiplied by this after a kept trial",
                       Range::at_least(1)});
  v.real(o.step_shrink, {"step_shrink", "1", "… and by this after a rejected one (1/5 rule: step_grow^(−1/4))",
                         Range::open_closed(0, 1)});
  v.real(o.perturb_probability,
         {"perturb_probability", "1", "each coordinate is varied with this probability", Range::open_closed(0, 1)});
  v.real(o.line_step, {"line_step", "1", "how far a trial continues its member's last kept displacement (0 = never)",
                       Range::closed(0, 4)});
  v.real(o.difference_step, {"difference_step", "1", "F of the recombination term F·(x_a − x_b) of two other members",
                             Range::closed(0, 2)});
  v.real(o.difference_probability, {"difference_probability", "1",
                                    "a trial adds the recombination term with this probability", Range::closed(0, 1)});
  v.real(o.jump_probability, {"jump_probability", "1",
                              "a trial redraws one random coordinate uniformly with this probability",
                              Range::closed(0, 1)});
  v.integer(o.restart_interval, {"restart_interval", "generations",
                                 "generations between restarts of the worst members from the best (0 = never)",
                                 Range::at_least(0)});
  v.real(o.restart_fraction,
         {"restart_fraction", "1", "share of the population restarted from the best member", Range::closed(0, 1)});
  v.integer(o.stable_window, {"stable_window", "generations", "W: generations over which the mean must be stable",
                              Range::at_least(1)});
  v.real(o.stable_tolerance,
         {"stable_tolerance", "1", "|mean_{g−W} − mean_g| ≤ tol·mean_{g−W} stops the fit", Range::non_negative()});
  v.integer(o.max_generations, {"max_generations", "generations", "generation limit", Range::at_least(0)});
  v.real(o.polish_fraction, {"polish_fraction", "1",
                             "share of the budget kept for a local CMA-ES polish from the best point (0 = none)",
                             Range::closed(0, 0.9)});
  v.real(o.polish_step, {"polish_step", "1", "the polish's initial step as a fraction of each bound's width",
                         Range::open_closed(0, 1)});
}

/// Runs the adaptive annealer; throws InputError for invalid options (the validate()
/// message) or a budget smaller than generation 0 (population × training motions). `initial`
/// (SearchSettings::initial) replaces the first members of generation 0, clamped into the bounds.
FitSummary anneal_adaptive(Engine& engine, Evaluator& evaluator, const AdaptiveAnnealerOptions& options,
                           std::uint64_t seed, std::uint64_t cell, const std::vector<Eigen::VectorXd>& initial = {});

/// The "anneal_adaptive" searcher: AdaptiveAnnealerOptions with population and budget taken from
/// SearchSettings.
class AdaptiveAnnealSearcher final : public Searcher {
 public:
  explicit AdaptiveAnnealSearcher(AdaptiveAnnealerOptions options = {}) : options_(options) {}
  std::string name() const override { return "anneal_adaptive"; }
  FitSummary fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) override;
  const AdaptiveAnnealerOptions& options() const { return options_; }

 private:
  AdaptiveAnnealerOptions options_;
};

}  // namespace synergy::search
