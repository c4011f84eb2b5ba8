#include <synergy/search/annealer.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <vector>

#include <synergy/core/validation.hpp>
#include <synergy/search/random.hpp>

namespace synergy::search {
std::string AnnealerOptions::validate() const {
  if (std::string e = check_option_ranges(*this); !e.empty()) return e;
  if (max_evaluations < 1) return invalid_value("max_evaluations", static_cast<double>(max_evaluations), "must be >= 1");
  if (final_step > initial_step) return invalid_value("final_step", final_step, "must be in (0, initial_step]");
  if (min_step > initial_step) return invalid_value("min_step", min_step, "must be in [0, initial_step]");
  return {};
}

bool mean_is_stable(const std::vector<GenerationRecord>& history, int window, double tolerance) {
  if (window < 1 || history.size() < static_cast<size_t>(window) + 1) return false;
  const double before = history[history.size() - 1 - static_cast<size_t>(window)].mean;
  const double now = history.back().mean;
  return std::isfinite(before) && std::abs(before - now) <= tolerance * std::abs(before);
}

void place_warm_starts(Eigen::MatrixXd& members, const std::vector<Eigen::VectorXd>& initial,
                       const Objective& objective) {
  const auto count = std::min<Eigen::Index>(members.cols(), static_cast<Eigen::Index>(initial.size()));
  for (Eigen::Index m = 0; m < count; ++m) {
    const Eigen::VectorXd& p = initial[static_cast<size_t>(m)];
    if (p.size() != objective.dimension())
      throw InputError("warm start " + std::to_string(m) + ": " + std::to_string(p.size()) + " parameters where the model has " +
                       std::to_string(objective.dimension()));
    members.col(m) = objective.clamp(p);
  }
}

FitSummary anneal(Engine& engine, Evaluator& evaluator, const AnnealerOptions& options, std::uint64_t seed,
                  std::uint64_t cell, const std::vector<Eigen::VectorXd>& initial) {
  if (const std::string e = options.validate(); !e.empty()) throw InputError("anneal options: " + e);
  const auto start = std::chrono::steady_clock::now();
  const Objective& objective = evaluator.objective();
  const int P = options.population;
  const int R = objective.num_references();
  const int d = objective.dimension();
  const std::int64_t per_generation = static_cast<std::int64_t>(P) * R;
  if (options.max_evaluations < per_generation)
    throw InputError("anneal: max_evaluations: " + std::to_string(options.max_evaluations) +
                                ": below one generation (population " + std::to_string(P) + " x " +
                                std::to_string(R) + " training motions = " + std::to_string(per_generation) + ")");
  const Eigen::VectorXd& lo = objective.lower();
  const Eigen::VectorXd& hi = objective.upper();
  const Eigen::VectorXd width = hi - lo;

  // Everything a generation touches is allocated here, once. Members are the columns of x; a
  // generation draws every trial first (each member from its own stream), scores them all in one
  // Evaluator::score_batch (batched or not, spread over the engine), then decides.
  Eigen::MatrixXd x(d, P), trial(d, P);
  std::vector<double> score(static_cast<size_t>(P)), trial_score(static_cast<size_t>(P));
  std::vector<char> accepted(static_cast<size_t>(P), 0);
  std::vector<double> member_step(static_cast<size_t>(P), options.initial_step);
  std::vector<Rng> rngs(static_cast<size_t>(P), Rng(0));
  const bool one_fifth = options.schedule == StepSchedule::OneFifth;
  const double grow = std::exp(1.0 / 3.0), shrink = std::exp(-1.0 / 12.0);
  std::vector<double> per_ref(static_cast<size_t>(P) * static_cast<size_t>(R));

  FitSummary summary;
  summary.searcher = "anneal";
  summary.seed = seed;
  Params best(d);
  double best_score = std::numeric_limits<double>::infinity();

  auto record = [&](double step, double acceptance) {
    GenerationRecord rec;
    rec.best = best_score;
    rec.worst = -std::numeric_limits<double>::infinity();
    double sum = 0.0;
    for (const double s : score) {
      sum += s;
      rec.worst = std::max(rec.worst, s);
    }
    rec.mean = sum / P;
    rec.acceptance = acceptance;
    rec.step = step;
    rec.evaluations = summary.evaluations;
    summary.history.push_back(rec);
  };
  auto update_best = [&](const auto& p, double s) {
    if (s < best_score) {
      best_score = s;
      best = p;
    }
  };

  for (int m = 0; m < P; ++m) {
    Rng rng(stream_key(seed, cell, static_cast<std::uint64_t>(m), 0));
    for (int j = 0; j < d; ++j) x(j, m) = rng.uniform(lo[j], hi[j]);
  }
  place_warm_starts(x, initial, objective);
  engine.execute([&] { evaluator.score_batch(x, score.data(), per_ref.data()); });
  summary.evaluations = per_generation;
  for (int m = 0; m < P; ++m) update_best(x.col(m), score[static_cast<size_t>(m)]);
  record(0.0, 0.0);

  summary.stop = FitStop::MaxGenerations;
  const bool metropolis = options.acceptance == Acceptance::Metropolis;
  for (int g = 1;; ++g) {
    if (g > options.max_generations) {
      summary.stop = FitStop::MaxGenerations;
      break;
    }
    if (summary.evaluations + per_generation > options.max_evaluations) {
      summary.stop = FitStop::Budget;
      break;
    }
    const double planned = static_cast<double>(options.max_evaluations / per_generation - 1);
    const double decay = options.schedule == StepSchedule::Geometric
                             ? std::pow(options.step_decay, g - 1)
                             : std::pow(options.final_step / options.initial_step,
                                        planned > 1.0 ? std::min(1.0, (g - 1) / (planned - 1.0)) : 1.0);
    const double step = std::max(options.min_step, options.initial_step * decay);  // unless one_fifth
    const double temperature = options.initial_temperature * std::pow(options.cooling, g - 1);
    for (int m = 0; m < P; ++m) {
      const size_t i = static_cast<size_t>(m);
      Rng& rng = rngs[i] = Rng(stream_key(seed, cell, i, static_cast<std::uint64_t>(g)));
      const double sigma = one_fifth ? member_step[i] : step;
      auto t = trial.col(m);
      const auto xm = x.col(m);
      if (options.perturb_probability >= 1.0) {
        for (int j = 0; j < d; ++j) t[j] = std::clamp(xm[j] + sigma * width[j] * rng.normal(), lo[j], hi[j]);
      } else {
        t = xm;
        bool any = false;
        for (int j = 0; j < d; ++j)
          if (rng.uniform() < options.perturb_probability) {
            t[j] = std::clamp(xm[j] + sigma * width[j] * rng.normal(), lo[j], hi[j]);
            any = true;
          }
        if (!any) {
          const int j = std::min(d - 1, static_cast<int>(rng.uniform() * d));
          t[j] = std::clamp(xm[j] + sigma * width[j] * rng.normal(), lo[j], hi[j]);
        }
      }
    }
    engine.execute([&] { evaluator.score_batch(trial, trial_score.data(), per_ref.data()); });
    for (int m = 0; m < P; ++m) {
      const size_t i = static_cast<size_t>(m);
      const double s = trial_score[i];
      bool keep = s < score[i];
      if (!keep && metropolis && std::isfinite(s)) keep = rngs[i].uniform() < std::exp(-(s - score[i]) / temperature);
      accepted[i] = keep ? 1 : 0;
    }
    summary.evaluations += per_generation;
    int kept = 0;
    double step_sum = 0.0;
    for (int m = 0; m < P; ++m) {
      const size_t i = static_cast<size_t>(m);
      step_sum += member_step[i];
      if (one_fifth)
        member_step[i] = std::clamp(member_step[i] * (accepted[i] ? grow : shrink), options.min_step, options.initial_step);
      update_best(trial.col(m), trial_score[i]);
      if (accepted[i]) {
        x.col(m) = trial.col(m);
        score[i] = trial_score[i];
        ++kept;
      }
    }
    summary.generations = g;
    record(one_fifth ? step_sum / P : step, static_cast<double>(kept) / P);
    if (mean_is_stable(summary.history, options.stable_window, options.stable_tolerance)) {
      summary.stop = FitStop::Stable;
      break;
    }
  }
  summary.best_params = best;
  summary.best_score = best_score;
  summary.best_distance = best_score / R;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

FitSummary AnnealSearcher::fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) {
  AnnealerOptions o = options_;
  o.max_evaluations = settings.budget;
  if (settings.population > 0) o.population = settings.population;
  return anneal(engine, evaluator, o, settings.seed, settings.cell, settings.initial);
}

}  // namespace synergy::search
