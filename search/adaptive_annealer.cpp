#include <synergy/search/adaptive_annealer.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>

#include <synergy/core/errors.hpp>
#include <synergy/core/validation.hpp>
#include <synergy/search/annealer.hpp>
#include <synergy/search/random.hpp>

namespace synergy::search {
namespace {

/// Salts the stream keys so that anneal_adaptive never draws anneal's numbers for the same key.
constexpr std::uint64_t kStreamSalt = 0xADA9'71FE'A77E'5A17ull;

Rng member_stream(std::uint64_t seed, std::uint64_t cell, int member, int generation) {
  return Rng(splitmix64(stream_key(seed, cell, static_cast<std::uint64_t>(member), static_cast<std::uint64_t>(generation)) ^
                        kStreamSalt));
}

/// Salts the polish's streams apart from the annealing's.
constexpr std::uint64_t kPolishSalt = 0x9071'5B0C'3A1E'5EEDull;

}  // namespace

std::string AdaptiveAnnealerOptions::validate() const {
  if (std::string e = check_option_ranges(*this); !e.empty()) return e;
  if (max_evaluations < 1) return invalid_value("max_evaluations", static_cast<double>(max_evaluations), "must be >= 1");
  if (min_step > initial_step) return invalid_value("min_step", min_step, "must be in [0, initial_step]");
  if (max_step < initial_step) return invalid_value("max_step", max_step, "must be in [initial_step, 1]");
  return {};
}

namespace {

/// The local polish (AdaptiveAnnealerOptions::polish_fraction): CMA-ES (Hansen's tutorial,
/// arXiv:1604.00772, its default parameters) in coordinates scaled to the bound widths, started at
/// the best point with step polish_step, for the evaluations the annealing left. Candidates are
/// clamped into the bounds and the clamped points enter the update (repair); each generation's λ
/// candidates are one score_batch. Stops on the budget, the generation limit, or a step below
/// 1e-12 of the widths (Converged). Every array is allocated before the first generation.
void polish(Engine& engine, Evaluator& evaluator, const AdaptiveAnnealerOptions& options, std::uint64_t seed,
            std::uint64_t cell, Params& best, double& best_score, FitSummary& summary) {
  const Objective& objective = evaluator.objective();
  const int n = objective.dimension();
  const int R = objective.num_references();
  const Eigen::VectorXd& lo = objective.lower();
  const Eigen::VectorXd width = objective.upper() - lo;
  const int lambda = 4 + static_cast<int>(std::floor(3.0 * std::log(static_cast<double>(n))));
  const int mu = lambda / 2;
  Eigen::VectorXd w(mu);
  for (int i = 0; i < mu; ++i) w[i] = std::log(mu + 0.5) - std::log(i + 1.0);
  w /= w.sum();
  const double mueff = 1.0 / w.squaredNorm();
  const double dn = n;
  const double cc = (4 + mueff / dn) / (dn + 4 + 2 * mueff / dn);
  const double cs = (mueff + 2) / (dn + mueff + 5);
  const double c1 = 2 / ((dn + 1.3) * (dn + 1.3) + mueff);
  const double cmu = std::min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((dn + 2) * (dn + 2) + mueff));
  const double damps = 1 + 2 * std::max(0.0, std::sqrt((mueff - 1) / (dn + 1)) - 1) + cs;
  const double chin = std::sqrt(dn) * (1 - 1 / (4 * dn) + 1 / (21 * dn * dn));
  const std::int64_t per_generation = static_cast<std::int64_t>(lambda) * R;

  Eigen::VectorXd mean = (best - lo).cwiseQuotient(width), ps = Eigen::VectorXd::Zero(n), pc = ps, ymean(n), tmp(n);
  Eigen::MatrixXd C = Eigen::MatrixXd::Identity(n, n), B = C, y(n, lambda), z(n, lambda), x(n, lambda);
  Eigen::VectorXd D = Eigen::VectorXd::Ones(n);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(n);
  std::vector<double> score(static_cast<size_t>(lambda)), per_ref(static_cast<size_t>(lambda) * static_cast<size_t>(R));
  std::vector<int> order(static_cast<size_t>(lambda));
  double sigma = options.polish_step;
  for (int g = 1;; ++g) {
    if (summary.generations >= options.max_generations) {
      summary.stop = FitStop::MaxGenerations;
      return;
    }
    if (summary.evaluations + per_generation > options.max_evaluations) {
      summary.stop = FitStop::Budget;
      return;
    }
    if (sigma * D.maxCoeff() < 1e-12) {
      summary.stop = FitStop::Converged;
      return;
    }
    for (int k = 0; k < lambda; ++k) {
      Rng rng(splitmix64(stream_key(seed, cell, static_cast<std::uint64_t>(k), static_cast<std::uint64_t>(g)) ^
                         kPolishSalt));
      for (int j = 0; j < n; ++j) z(j, k) = rng.normal();
      tmp.noalias() = B * D.cwiseProduct(z.col(k));
      for (int j = 0; j < n; ++j) {
        const double u = std::clamp(mean[j] + sigma * tmp[j], 0.0, 1.0);
        y(j, k) = (u - mean[j]) / sigma;
        x(j, k) = lo[j] + width[j] * u;
      }
    }
    engine.execute([&] { evaluator.score_batch(x, score.data(), per_ref.data()); });
    summary.evaluations += per_generation;
    ++summary.generations;
    for (int k = 0; k < lambda; ++k) order[static_cast<size_t>(k)] = k;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const double sa = score[static_cast<size_t>(a)], sb = score[static_cast<size_t>(b)];
      return sa < sb || (sa == sb && a < b);
    });
    GenerationRecord rec;
    rec.worst = -std::numeric_limits<double>::infinity();
    double sum = 0;
    int improved = 0;
    for (int k = 0; k < lambda; ++k) {
      const double s = score[static_cast<size_t>(k)];
      sum += s;
      rec.worst = std::max(rec.worst, s);
      if (s < best_score) {
        best_score = s;
        best = x.col(k);
        ++improved;
      }
    }
    ymean.setZero();
    for (int i = 0; i < mu; ++i) ymean += w[i] * y.col(order[static_cast<size_t>(i)]);
    mean += sigma * ymean;
    // C^(−1/2)·ȳ = B·D⁻¹·Bᵀ·ȳ
    tmp.noalias() = B.transpose() * ymean;
    tmp = tmp.cwiseQuotient(D);
    ps = (1 - cs) * ps + std::sqrt(cs * (2 - cs) * mueff) * (B * tmp);
    const double hsig_norm = ps.norm() / std::sqrt(1 - std::pow(1 - cs, 2.0 * g)) / chin;
    const double hsig = hsig_norm < 1.4 + 2 / (dn + 1) ? 1.0 : 0.0;
    pc = (1 - cc) * pc + hsig * std::sqrt(cc * (2 - cc) * mueff) * ymean;
    C *= 1 - c1 - cmu + c1 * (1 - hsig) * cc * (2 - cc);
    C.noalias() += c1 * (pc * pc.transpose());
    for (int i = 0; i < mu; ++i) {
      const auto yi = y.col(order[static_cast<size_t>(i)]);
      C.noalias() += cmu * w[i] * (yi * yi.transpose());
    }
    sigma *= std::exp((cs / damps) * (ps.norm() / chin - 1));
    sigma = std::min(sigma, 1.0);
    eigen.compute(C);
    if (eigen.info() != Eigen::Success || !(eigen.eigenvalues().minCoeff() > 0)) {  // a broken C: start it again
      C.setIdentity();
      B.setIdentity();
      D.setOnes();
      ps.setZero();
      pc.setZero();
    } else {
      B = eigen.eigenvectors();
      D = eigen.eigenvalues().cwiseSqrt();
    }
    rec.best = best_score;
    rec.mean = sum / lambda;
    rec.acceptance = static_cast<double>(improved) / lambda;
    rec.step = sigma * D.mean();
    rec.evaluations = summary.evaluations;
    summary.history.push_back(rec);
  }
}

}  // namespace

FitSummary anneal_adaptive(Engine& engine, Evaluator& evaluator, const AdaptiveAnnealerOptions& options,
                           std::uint64_t seed, std::uint64_t cell, const std::vector<Eigen::VectorXd>& initial) {
  if (const std::string e = options.validate(); !e.empty()) throw InputError("anneal_adaptive options: " + e);
  const auto start = std::chrono::steady_clock::now();
  const Objective& objective = evaluator.objective();
  const int P = options.population;
  const int R = objective.num_references();
  const int d = objective.dimension();
  const std::int64_t per_generation = static_cast<std::int64_t>(P) * R;
  if (options.max_evaluations < per_generation)
    throw InputError("anneal_adaptive: max_evaluations: " + std::to_string(options.max_evaluations) +
                     ": below one generation (population " + std::to_string(P) + " x " + std::to_string(R) +
                     " training motions = " + std::to_string(per_generation) + ")");
  const Eigen::VectorXd& lo = objective.lower();
  const Eigen::VectorXd& hi = objective.upper();
  const Eigen::VectorXd width = hi - lo;

  // Everything a generation touches is allocated here, once: members, trials, steps σ and kept
  // displacements δ are columns; `perturbed` marks the coordinates in S of each trial.
  Eigen::MatrixXd x(d, P), trial(d, P), delta = Eigen::MatrixXd::Zero(d, P);
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Constant(d, P, options.initial_step);
  std::vector<char> perturbed(static_cast<size_t>(d) * static_cast<size_t>(P), 0);
  std::vector<double> score(static_cast<size_t>(P)), trial_score(static_cast<size_t>(P));
  std::vector<double> per_ref(static_cast<size_t>(P) * static_cast<size_t>(R));
  std::vector<int> order(static_cast<size_t>(P));
  const int restarted = options.restart_interval > 0
                            ? std::min(P - 1, static_cast<int>(std::ceil(options.restart_fraction * P)))
                            : 0;

  FitSummary summary;
  summary.searcher = "anneal_adaptive";
  summary.seed = seed;
  // The annealing gets the budget less the polish's share; the polish gets whatever is left.
  const std::int64_t anneal_budget = std::max<std::int64_t>(
      per_generation, options.max_evaluations -
                          static_cast<std::int64_t>(std::floor(options.polish_fraction *
                                                               static_cast<double>(options.max_evaluations))));
  const std::int64_t planned = std::min<std::int64_t>(options.max_generations,
                                                      options.max_evaluations / per_generation - 1);
  summary.history.reserve(static_cast<size_t>(planned + 1));
  Params best(d);
  double best_score = std::numeric_limits<double>::infinity();

  auto record = [&](double acceptance) {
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
    rec.step = sigma.mean();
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
    Rng rng = member_stream(seed, cell, m, 0);
    for (int j = 0; j < d; ++j) x(j, m) = rng.uniform(lo[j], hi[j]);
  }
  place_warm_starts(x, initial, objective);
  best = x.col(0);
  engine.execute([&] { evaluator.score_batch(x, score.data(), per_ref.data()); });
  summary.evaluations = per_generation;
  for (int m = 0; m < P; ++m) update_best(x.col(m), score[static_cast<size_t>(m)]);
  record(0.0);

  summary.stop = FitStop::MaxGenerations;
  for (int g = 1;; ++g) {
    if (g > options.max_generations) {
      summary.stop = FitStop::MaxGenerations;
      break;
    }
    if (summary.evaluations + per_generation > anneal_budget) {
      summary.stop = FitStop::Budget;
      break;
    }
    for (int m = 0; m < P; ++m) {
      Rng rng = member_stream(seed, cell, m, g);
      char* in_s = perturbed.data() + static_cast<size_t>(m) * static_cast<size_t>(d);
      bool any = false;
      for (int j = 0; j < d; ++j) {
        in_s[j] = rng.uniform() < options.perturb_probability ? 1 : 0;
        any = any || in_s[j];
      }
      if (!any) in_s[std::min(d - 1, static_cast<int>(rng.uniform() * d))] = 1;
      const bool diff = P >= 3 && rng.uniform() < options.difference_probability;
      int a = 0, b = 0;
      if (diff) {  // a uniform among the P − 1 others, b among the P − 2 left
        a = std::min(P - 2, static_cast<int>(rng.uniform() * (P - 1)));
        a += a >= m ? 1 : 0;
        b = std::min(P - 3, static_cast<int>(rng.uniform() * (P - 2)));
        for (const int taken : {std::min(a, m), std::max(a, m)}) b += b >= taken ? 1 : 0;
      }
      for (int j = 0; j < d; ++j) {
        double t = x(j, m) + options.line_step * delta(j, m);
        if (in_s[j]) t += sigma(j, m) * width[j] * rng.normal();
        if (diff) t += options.difference_step * (x(j, a) - x(j, b));
        trial(j, m) = std::clamp(t, lo[j], hi[j]);
      }
      if (rng.uniform() < options.jump_probability) {
        const int j = std::min(d - 1, static_cast<int>(rng.uniform() * d));
        trial(j, m) = rng.uniform(lo[j], hi[j]);
      }
    }
    engine.execute([&] { evaluator.score_batch(trial, trial_score.data(), per_ref.data()); });
    summary.evaluations += per_generation;
    int kept = 0;
    for (int m = 0; m < P; ++m) {
      const size_t i = static_cast<size_t>(m);
      const bool keep = trial_score[i] < score[i];
      const char* in_s = perturbed.data() + i * static_cast<size_t>(d);
      const double factor = keep ? options.step_grow : options.step_shrink;
      for (int j = 0; j < d; ++j)
        if (in_s[j]) sigma(j, m) = std::clamp(sigma(j, m) * factor, options.min_step, options.max_step);
      update_best(trial.col(m), trial_score[i]);
      if (keep) {
        delta.col(m) = trial.col(m) - x.col(m);
        x.col(m) = trial.col(m);
        score[i] = trial_score[i];
        ++kept;
      } else {
        delta.col(m).setZero();
      }
    }
    if (restarted > 0 && g % options.restart_interval == 0) {
      for (int m = 0; m < P; ++m) order[static_cast<size_t>(m)] = m;
      std::sort(order.begin(), order.end(), [&](int a, int b) {
        const double sa = score[static_cast<size_t>(a)], sb = score[static_cast<size_t>(b)];
        return sa < sb || (sa == sb && a < b);  // NaN-free: failures score +inf
      });
      const int b = order.front();
      for (int k = P - restarted; k < P; ++k) {
        const int m = order[static_cast<size_t>(k)];
        x.col(m) = x.col(b);
        sigma.col(m) = sigma.col(b);
        delta.col(m).setZero();
        score[static_cast<size_t>(m)] = score[static_cast<size_t>(b)];
      }
    }
    summary.generations = g;
    record(static_cast<double>(kept) / P);
    if (mean_is_stable(summary.history, options.stable_window, options.stable_tolerance)) {
      summary.stop = FitStop::Stable;
      break;
    }
  }
  if (options.polish_fraction > 0 && summary.stop != FitStop::MaxGenerations)
    polish(engine, evaluator, options, seed, cell, best, best_score, summary);
  summary.best_params = best;
  summary.best_score = best_score;
  summary.best_distance = best_score / R;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

FitSummary AdaptiveAnnealSearcher::fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) {
  AdaptiveAnnealerOptions o = options_;
  o.max_evaluations = settings.budget;
  if (settings.population > 0) o.population = settings.population;
  return anneal_adaptive(engine, evaluator, o, settings.seed, settings.cell, settings.initial);
}

}  // namespace synergy::search
