// The paper's meta-heuristic (Algorithm 1): a random population within the bounds is scored
// (generation 0); in generation g ≥ 1 every member x is perturbed by a small random variation,
// x'_j = x_j + σ_g·w_j·z_j with z_j ~ N(0, 1) and w the bound widths, on each coordinate j with
// probability perturb_probability (at least one), x' is clamped into the bounds and re-scored, and
// x' replaces x only when its score is strictly lower (the paper's greedy rule; a Metropolis rule
// with temperature T_g = T_0·c^(g−1) is an option). σ_g anneals (StepSchedule below). The fit stops
// when the population's mean score is stable — |mean_{g−W} − mean_g| ≤ tol·mean_{g−W} over the last
// W = stable_window generations — or when the budget or the generation limit is reached; it returns
// the best member. The paper gives no values: ours are the documented defaults below.
#pragma once

#include <cstdint>
#include <string>

#include <synergy/search/engine.hpp>
#include <synergy/search/fit_summary.hpp>
#include <synergy/search/searcher.hpp>

namespace synergy::search {

enum class Acceptance { Greedy, Metropolis };
/// How σ anneals: Budget spreads a geometric decay from initial_step to final_step over the
/// generations the budget allows (G = budget / (population × motions) − 1), σ_g = σ_0·(σ_end/σ_0)^((g−1)/(G−1));
/// Geometric multiplies by step_decay every generation, σ_g = σ_0·γ^(g−1); OneFifth gives each
/// member its own σ, ×e^(1/3) after a kept variation and ×e^(−1/12) after a rejected one (Rechenberg's
/// 1/5 success rule, Kern et al. 2004), within [min_step, initial_step]. All floor at min_step.
enum class StepSchedule { Budget, Geometric, OneFifth };

struct AnnealerOptions {
  int population = 32;                   ///< members
  std::int64_t max_evaluations = 20000;  ///< budget in evaluations (members × training motions per generation)
  int max_generations = 100000;          ///< generation limit (after generation 0)
  double initial_step = 0.1;             ///< σ_0: perturbation s.d. as a fraction of each bound's width
  StepSchedule schedule = StepSchedule::Budget;
  double final_step = 0.002;             ///< σ_end of the Budget schedule (fraction of the widths)
  double step_decay = 0.97;              ///< γ of the Geometric schedule (1 = no annealing)
  double perturb_probability = 0.3;      ///< each coordinate is varied with this probability (at least one is)
  double min_step = 1e-4;                ///< σ_min: floor of the annealed step
  int stable_window = 20;                ///< W: generations over which the mean must be stable
  double stable_tolerance = 1e-6;        ///< |mean_{g−W} − mean_g| ≤ tol·mean_{g−W} stops the fit
  Acceptance acceptance = Acceptance::Greedy;
  double initial_temperature = 1e-3;     ///< Metropolis T_0, in score units (metres)
  double cooling = 0.95;                 ///< Metropolis c: T_g = T_0·c^(g−1)

  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

/// The annealer's options as a study's [searcher.anneal] sets them (core/options.hpp); the budget is
/// the fit's, and [fit] population, when not 0, overrides `population`.
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, AnnealerOptions>
void describe_options(V& v, O& o) {
  static constexpr const char* schedules[] = {"budget", "geometric", "one_fifth"};
  static constexpr const char* acceptances[] = {"greedy", "metropolis"};
  v.integer(o.population, {"population", "", "members", Range::closed(1, 100000)});
  v.real(o.initial_step, {"initial_step", "1", "σ_0: perturbation s.d. as a fraction of each bound's width",
                          Range::open_closed(0, 1)});
  v.choice(o.schedule, {"schedule", "", "how σ anneals: over the budget, geometrically, or by the 1/5 rule"},
           schedules);
  v.real(o.final_step, {"final_step", "1", "σ_end of the budget schedule (≤ initial_step)", Range::open_closed(0, 1)});
  v.real(o.step_decay, {"step_decay", "1", "γ of the geometric schedule", Range::open_closed(0, 1)});
  v.real(o.perturb_probability,
         {"perturb_probability", "1", "each coordinate is varied with this probability", Range::open_closed(0, 1)});
  v.real(o.min_step, {"min_step", "1", "σ_min: floor of the annealed step (≤ initial_step)", Range::closed(0, 1)});
  v.integer(o.stable_window, {"stable_window", "generations", "W: generations over which the mean must be stable",
                              Range::at_least(1)});
  v.real(o.stable_tolerance,
         {"stable_tolerance", "1", "|mean_{g−W} − mean_g| ≤ tol·mean_{g−W} stops the fit", Range::non_negative()});
  v.integer(o.max_generations, {"max_generations", "generations", "generation limit", Range::at_least(0)});
  v.choice(o.acceptance, {"acceptance", "", "keep a variation when it improves (greedy, the paper's) or by Metropolis"},
           acceptances);
  v.real(o.initial_temperature, {"initial_temperature", "m", "Metropolis T_0", Range::positive()});
  v.real(o.cooling, {"cooling", "1", "Metropolis c: T_g = T_0·c^(g−1)", Range::open_closed(0, 1)});
}

/// Runs the meta-heuristic; throws InputError for invalid options (the validate()
/// message) or a budget smaller than generation 0 (population × training motions). `initial`
/// (SearchSettings::initial) replaces the first members of generation 0, clamped into the bounds.
FitSummary anneal(Engine& engine, Evaluator& evaluator, const AnnealerOptions& options, std::uint64_t seed,
                  std::uint64_t cell, const std::vector<Eigen::VectorXd>& initial = {});

/// The stability rule of both annealers: the population's mean over the last `window` generations
/// moved by at most tolerance·|mean then| (history holds generation 0 first).
bool mean_is_stable(const std::vector<GenerationRecord>& history, int window, double tolerance);

/// Warm starts into a generation: column m of `members` becomes initial[m], clamped, for the
/// first min(columns, initial.size()) columns. Throws InputError for a vector of the wrong size.
void place_warm_starts(Eigen::MatrixXd& members, const std::vector<Eigen::VectorXd>& initial,
                       const Objective& objective);

/// The "anneal" searcher: AnnealerOptions with population and budget taken from SearchSettings.
class AnnealSearcher final : public Searcher {
 public:
  explicit AnnealSearcher(AnnealerOptions options = {}) : options_(options) {}
  std::string name() const override { return "anneal"; }
  FitSummary fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) override;
  const AnnealerOptions& options() const { return options_; }

 private:
  AnnealerOptions options_;
};

}  // namespace synergy::search
