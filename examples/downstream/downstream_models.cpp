// The model and the searcher of examples/downstream: downstream_models.hpp.
#include "downstream_models.hpp"

#include <algorithm>
#include <chrono>
#include <concepts>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <synergy/core/options.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/search/random.hpp>
#include <synergy/search/searcher.hpp>

namespace downstream {
namespace {

/// ΔΘ'_i = g · min(1, t/T) · ΔΘ_i: one gain g and a linear onset over T seconds after each
/// sub-movement begins (instead of the paper's sigmoid). Parameters {g, T}.
class RampModel final : public synergy::SynergyModel {
 public:
  std::string name() const override { return "DownstreamRamp"; }
  int parameter_count(int) const override { return 2; }
  void bounds(int, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override {
    lower = Eigen::Vector2d(0.1, 0.001);
    upper = Eigen::Vector2d(5.0, 2.0);
  }
  std::vector<std::string> parameter_names(int) const override { return {"g", "T"}; }
  /// g = 1 with the shortest onset: raw IK but for the first millisecond.
  synergy::Params neutral(int) const override { return Eigen::Vector2d(1.0, 0.001); }
  void apply(double t, const synergy::VectorQ&, const synergy::VectorQ& dtheta, const synergy::Params& p,
             synergy::VectorQ& out) const override {
    out = (p[0] * std::min(1.0, t / p[1])) * dtheta;  // coefficient-wise: out may alias dtheta
  }
};

/// Options of the searcher below, described once for study files ([searcher.random_local]).
struct RandomLocalOptions {
  int per_generation = 6;     ///< candidates drawn around the best point per generation
  double initial_step = 0.3;  ///< first standard deviation, as a fraction of each bound's width
  double min_step = 1e-3;     ///< stop (converged) once the step falls below this
  std::string validate() const {
    if (std::string e = synergy::check_option_ranges(*this); !e.empty()) return e;
    if (min_step >= initial_step) return "min_step: " + std::to_string(min_step) + ": must be below initial_step";
    return {};
  }
};
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, RandomLocalOptions>
void describe_options(V& v, O& o) {
  using synergy::Range;
  v.integer(o.per_generation, {"per_generation", "", "candidates per generation", Range::closed(1, 1000)});
  v.real(o.initial_step, {"initial_step", "", "first step, fraction of the bound width", Range::open_closed(0, 1)});
  v.real(o.min_step, {"min_step", "", "step at which the search has converged", Range::open_closed(0, 1)});
}

/// A seeded random local search: from the model's neutral parameters, draw per_generation
/// candidates best + step·width·N(0, 1) (clamped into the bounds), move to the best of them when it
/// improves, halve the step when none does. Stops when the next score would exceed the budget or
/// the step is below min_step. The stream is keyed by (study seed, cell), so equal seeds give equal
/// results on any thread count.
class RandomLocalSearcher final : public synergy::search::Searcher {
 public:
  explicit RandomLocalSearcher(RandomLocalOptions options) : options_(options) {}
  std::string name() const override { return "random_local"; }

  synergy::search::FitSummary fit(synergy::search::Engine& engine, synergy::search::Evaluator& evaluator,
                                  const synergy::search::SearchSettings& settings) override {
    namespace search = synergy::search;
    const auto start = std::chrono::steady_clock::now();
    const search::Objective& objective = evaluator.objective();
    const std::int64_t refs = objective.num_references();  // evaluations per score
    if (settings.budget < refs)
      throw synergy::InputError("random_local: budget: " + std::to_string(settings.budget) +
                                ": below one score (" + std::to_string(refs) + " training motions)");
    const int lambda = settings.population > 0 ? settings.population : options_.per_generation;
    const Eigen::VectorXd& lower = objective.lower();
    const Eigen::VectorXd& upper = objective.upper();
    const Eigen::VectorXd width = upper - lower;
    search::Rng rng(search::stream_key(settings.seed, settings.cell, 0, 0));

    search::FitSummary s;
    s.searcher = name();
    s.seed = settings.seed;
    std::vector<double> per_reference(static_cast<std::size_t>(refs));
    const auto score = [&](const synergy::Params& p) {
      s.evaluations += refs;
      return engine.execute([&] { return evaluator.score(p, per_reference.data()); });
    };

    synergy::Params best = objective.clamp(objective.model().neutral(objective.chain().num_dofs()));
    double best_score = score(best);
    double step = options_.initial_step;
    s.history.push_back({best_score, best_score, best_score, 0.0, step, s.evaluations});
    synergy::Params candidate(best.size()), generation_best(best.size());
    for (;;) {
      if (s.evaluations + refs > settings.budget) {
        s.stop = search::FitStop::Budget;
        break;
      }
      if (step < options_.min_step) {
        s.stop = search::FitStop::Converged;
        break;
      }
      double sum = 0.0, worst = -std::numeric_limits<double>::infinity();
      double generation_score = std::numeric_limits<double>::infinity();
      int tried = 0, improving = 0;
      for (int k = 0; k < lambda && s.evaluations + refs <= settings.budget; ++k) {
        for (Eigen::Index i = 0; i < candidate.size(); ++i)
          candidate[i] = std::clamp(best[i] + step * width[i] * rng.normal(), lower[i], upper[i]);
        const double c = score(candidate);
        ++tried;
        sum += c;
        worst = std::max(worst, c);
        if (c < best_score) ++improving;
        if (c < generation_score) {
          generation_score = c;
          generation_best = candidate;
        }
      }
      const double used_step = step;
      if (generation_score < best_score) {
        best = generation_best;
        best_score = generation_score;
      } else {
        step *= 0.5;
      }
      ++s.generations;
      s.history.push_back({best_score, sum / tried, worst, static_cast<double>(improving) / tried, used_step,
                           s.evaluations});
    }
    s.best_params = best;
    s.best_score = best_score;
    s.best_distance = best_score / static_cast<double>(refs);
    s.message = "final step " + std::to_string(step);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return s;
  }

 private:
  RandomLocalOptions options_;
};

}  // namespace

void register_all() {
  synergy::register_synergy_model("DownstreamRamp", [] { return std::make_unique<RampModel>(); });
  synergy::search::register_searcher(
      "random_local", synergy::search::searcher_entry<RandomLocalOptions>(
                          "seeded random local search (examples/downstream)",
                          [](const RandomLocalOptions& o) { return std::make_unique<RandomLocalSearcher>(o); }));
}

}  // namespace downstream
