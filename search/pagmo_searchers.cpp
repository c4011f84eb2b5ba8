#include <synergy/search/pagmo_searchers.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/de.hpp>
#include <pagmo/algorithms/gaco.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/simulated_annealing.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include <synergy/core/validation.hpp>
#include <synergy/search/random.hpp>

namespace synergy::search {
namespace {

/// What every copy of the pagmo problem shares: the evaluator, buffers and our bookkeeping.
struct Bookkeeping {
  Evaluator* evaluator = nullptr;
  std::vector<double> per_reference;
  Params x;
  std::int64_t calls = 0;
  std::int64_t max_calls = 0;  ///< guard: pagmo must never exceed the budget
  int generation_size = 1;     ///< calls grouped into one history record
  double best = std::numeric_limits<double>::infinity();
  Params best_x;
  // The generation being collected.
  int in_group = 0;
  double group_sum = 0.0, group_worst = -std::numeric_limits<double>::infinity();
  int group_improved = 0;
  std::vector<GenerationRecord> history;
  int references = 1;

  double evaluate(const pagmo::vector_double& v) {
    if (calls >= max_calls) throw std::logic_error("pagmo exceeded its evaluation budget");
    for (Eigen::Index j = 0; j < x.size(); ++j) x[j] = v[static_cast<size_t>(j)];
    const double s = evaluator->score(x, per_reference.data());
    ++calls;
    if (s < best) {
      best = s;
      best_x = evaluator->objective().clamp(x);
      ++group_improved;
    }
    return tally(s);
  }
  /// The bookkeeping of one scored candidate; what pagmo is given (a failure as the largest double).
  double tally(double s) {
    group_sum += s;
    group_worst = std::max(group_worst, s);
    if (++in_group == generation_size) flush();
    return std::isfinite(s) ? s : std::numeric_limits<double>::max();
  }
  /// pagmo's batch fitness: `dvs` holds the candidates one after the other; one score_batch call.
  pagmo::vector_double evaluate_batch(const pagmo::vector_double& dvs) {
    const Eigen::Index d = x.size();
    const auto n = static_cast<Eigen::Index>(dvs.size()) / d;
    if (calls + n > max_calls) throw std::logic_error("pagmo exceeded its evaluation budget");
    const Eigen::Map<const Eigen::MatrixXd> candidates(dvs.data(), d, n);
    batch_scores.resize(static_cast<size_t>(n));
    batch_per_reference.resize(static_cast<size_t>(n) * static_cast<size_t>(references));
    evaluator->score_batch(candidates, batch_scores.data(), batch_per_reference.data());
    pagmo::vector_double out(static_cast<size_t>(n));
    for (Eigen::Index c = 0; c < n; ++c) {
      const double s = batch_scores[static_cast<size_t>(c)];
      ++calls;
      if (s < best) {
        best = s;
        best_x = evaluator->objective().clamp(candidates.col(c));
        ++group_improved;
      }
      out[static_cast<size_t>(c)] = tally(s);
    }
    return out;
  }
  std::vector<double> batch_scores, batch_per_reference;
  void flush() {
    if (in_group == 0) return;
    GenerationRecord r;
    r.best = best;
    r.mean = group_sum / in_group;
    r.worst = group_worst;
    r.acceptance = static_cast<double>(group_improved) / in_group;
    r.step = 0.0;
    r.evaluations = calls * references;
    history.push_back(r);
    in_group = 0;
    group_sum = 0.0;
    group_worst = -std::numeric_limits<double>::infinity();
    group_improved = 0;
  }
};

/// The pagmo user-defined problem: minimise the objective's score within its bounds.
struct PagmoProblem {
  std::shared_ptr<Bookkeeping> book;
  pagmo::vector_double fitness(const pagmo::vector_double& v) const { return {book->evaluate(v)}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const Objective& o = book->evaluator->objective();
    return {pagmo::vector_double(o.lower().data(), o.lower().data() + o.lower().size()),
            pagmo::vector_double(o.upper().data(), o.upper().data() + o.upper().size())};
  }
  std::string get_name() const { return "synergy fit"; }
};

/// The batch fitness evaluator pso_gen and gaco are given: the problem's own bookkeeping, batched.
struct BatchFitness {
  pagmo::vector_double operator()(const pagmo::problem& p, const pagmo::vector_double& dvs) const {
    return p.extract<PagmoProblem>()->book->evaluate_batch(dvs);
  }
  std::string get_name() const { return "synergy batch fitness"; }
};

}  // namespace

std::string_view pagmo_kind_name(PagmoKind kind) {
  switch (kind) {
    case PagmoKind::Cmaes: return "cmaes";
    case PagmoKind::De: return "de";
    case PagmoKind::Xnes: return "xnes";
    case PagmoKind::SimulatedAnnealing: return "pagmo_sa";
    case PagmoKind::PsoGen: return "pso_gen";
    case PagmoKind::Gaco: return "gaco";
  }
  return "unknown";
}

std::string PagmoOptions::validate() const {
  if (std::string e = check_option_ranges(*this); !e.empty()) return e;
  if (sa_t_final > sa_t_start) return invalid_value("sa_t_final", sa_t_final, "must be in (0, sa_t_start]");
  return {};
}

std::vector<std::string> pagmo_option_names(PagmoKind kind) {
  switch (kind) {
    case PagmoKind::Cmaes:
    case PagmoKind::Xnes: return {"population", "sigma0", "restarts"};
    case PagmoKind::De: return {"population", "de_f", "de_cr"};
    case PagmoKind::SimulatedAnnealing: return {"sa_t_start", "sa_t_final", "sa_temperature_steps", "sa_start_range"};
    case PagmoKind::PsoGen:
    case PagmoKind::Gaco: return {"population"};
  }
  return {};
}

PagmoSearcher::PagmoSearcher(PagmoKind kind, PagmoOptions options) : kind_(kind), options_(options) {
  if (const std::string e = options_.validate(); !e.empty())
    throw InputError(std::string(pagmo_kind_name(kind_)) + " options: " + e);
}

FitSummary PagmoSearcher::fit(Engine& engine, Evaluator& evaluator, const SearchSettings& settings) {
  if (const std::string e = settings.validate(); !e.empty()) throw InputError("search settings: " + e);
  const auto start = std::chrono::steady_clock::now();
  const Objective& objective = evaluator.objective();
  const int R = objective.num_references();
  const std::int64_t calls = settings.budget / R;  // fitness calls the budget allows
  const bool sa = kind_ == PagmoKind::SimulatedAnnealing;
  const int pop = sa ? 1 : (settings.population > 0 ? settings.population : options_.population);
  if (!sa && pop < 5)
    throw InputError(name() + ": population: " + std::to_string(pop) + ": must be >= 5");
  const unsigned pagmo_seed = static_cast<unsigned>(stream_key(settings.seed, settings.cell, 0x7061676D6Full, 0) >> 32);

  auto book = std::make_shared<Bookkeeping>();
  book->evaluator = &evaluator;
  book->references = R;
  book->per_reference.assign(static_cast<size_t>(R), 0.0);
  book->x = Params::Zero(objective.dimension());
  book->max_calls = calls;

  const int d = objective.dimension();
  unsigned generations = 0;
  unsigned sa_bin = 1;
  if (sa) {
    // Corana's SA evaluates n_T_adj · n_range_adj · bin_size · dim points after the initial one.
    const std::int64_t per_bin = static_cast<std::int64_t>(options_.sa_temperature_steps) * d;
    if (calls < 1 + per_bin)
      throw InputError("pagmo_sa: budget: " + std::to_string(settings.budget) + ": below one sweep (" +
                                  std::to_string((1 + per_bin) * R) + " evaluations)");
    sa_bin = static_cast<unsigned>((calls - 1) / per_bin);
    book->generation_size = static_cast<int>(sa_bin) * d;  // one temperature level
  } else {
    if (calls < 2 * pop)
      throw InputError(name() + ": budget: " + std::to_string(settings.budget) +
                                  ": below two generations (" + std::to_string(2 * pop * R) + " evaluations)");
    // The initial population costs `pop` calls, every generation `pop` more.
    generations = static_cast<unsigned>((calls - pop) / pop);
    book->generation_size = pop;
  }

  const auto make_algorithm = [&](unsigned gens, unsigned seed) {
    const double tol = 1e-12;
    switch (kind_) {
      case PagmoKind::Cmaes:
        return pagmo::algorithm(pagmo::cmaes(gens, -1, -1, -1, -1, options_.sigma0, tol, tol, false, true, seed));
      case PagmoKind::De: return pagmo::algorithm(pagmo::de(gens, options_.de_f, options_.de_cr, 2u, tol, tol, seed));
      case PagmoKind::Xnes:
        return pagmo::algorithm(pagmo::xnes(gens, -1, -1, -1, options_.sigma0, tol, tol, false, true, seed));
      case PagmoKind::PsoGen: {
        pagmo::pso_gen pso(gens, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, seed);
        pso.set_bfe(pagmo::bfe(BatchFitness{}));
        return pagmo::algorithm(pso);
      }
      case PagmoKind::Gaco: {
        // The kernel (solutions kept) cannot exceed the population; the stopping rules on
        // generations without improvement are pushed past any budget, which decides instead.
        const unsigned ker = static_cast<unsigned>(std::min(pop, 63));
        pagmo::gaco aco(gens, ker, 1.0, 0.0, 0.01, 1u, 7u, std::numeric_limits<unsigned>::max(),
                        std::numeric_limits<unsigned>::max(), 0.0, false, seed);
        aco.set_bfe(pagmo::bfe(BatchFitness{}));
        return pagmo::algorithm(aco);
      }
      case PagmoKind::SimulatedAnnealing:
        break;
    }
    return pagmo::algorithm(pagmo::simulated_annealing(options_.sa_t_start, options_.sa_t_final,
                                                       static_cast<unsigned>(options_.sa_temperature_steps), 1u,
                                                       sa_bin, options_.sa_start_range, seed));
  };

  FitSummary summary;
  summary.searcher = name();
  summary.seed = settings.seed;
  summary.pagmo_seed = pagmo_seed;
  const bool restarting = options_.restarts && (kind_ == PagmoKind::Cmaes || kind_ == PagmoKind::Xnes);
  const bool batched = kind_ == PagmoKind::PsoGen || kind_ == PagmoKind::Gaco;  // a batch fitness
  int restarts = 0;
  bool converged = false;
  std::string algorithm_name;
  engine.execute([&] {
    unsigned gens = generations;
    int size = pop;
    for (int r = 0;; ++r) {
      const unsigned seed = pagmo_seed + static_cast<unsigned>(r);
      const pagmo::algorithm algo = make_algorithm(gens, seed);
      algorithm_name = algo.get_name();
      book->generation_size = sa ? book->generation_size : size;
      const std::int64_t before = book->calls;
      // The first round's population holds the warm starts (SearchSettings::initial) as evaluated
      // members in place of as many random ones; the bookkeeping keeps the best evaluation ever made.
      const int warm = r == 0 ? std::min(size, static_cast<int>(settings.initial.size())) : 0;
      const auto members = static_cast<pagmo::population::size_type>(size - warm);
      pagmo::population population = batched && members > 0
                                         ? pagmo::population(pagmo::problem(PagmoProblem{book}), pagmo::bfe(BatchFitness{}),
                                                             members, seed)
                                         : pagmo::population(pagmo::problem(PagmoProblem{book}), members, seed);
      for (int w = 0; w < warm; ++w) {
        const Params& p = settings.initial[static_cast<size_t>(w)];
        if (p.size() != d)
          throw InputError("warm start " + std::to_string(w) + ": " + std::to_string(p.size()) +
                           " parameters where the model has " + std::to_string(d));
        const Params c = objective.clamp(p);
        population.push_back(pagmo::vector_double(c.data(), c.data() + c.size()));
      }
      book->flush();  // the initial population is one generation of the history
      population = algo.evolve(population);
      book->flush();
      const std::int64_t planned = sa ? 1 + static_cast<std::int64_t>(sa_bin) * options_.sa_temperature_steps * d
                                      : static_cast<std::int64_t>(size) * (1 + gens);
      converged = book->calls - before < planned;
      if (!restarting || !converged) break;
      // IPOP: double the population while at least two generations of it fit in what is left.
      const std::int64_t left = calls - book->calls;
      if (left < 4 * static_cast<std::int64_t>(size)) break;
      size *= 2;
      gens = static_cast<unsigned>((left - size) / size);
      ++restarts;
    }
  });
  summary.history = book->history;
  summary.generations = std::max(0, static_cast<int>(summary.history.size()) - 1);
  summary.evaluations = book->calls * R;
  summary.best_params = book->best_x;
  summary.best_score = book->best;
  summary.best_distance = book->best / R;
  summary.stop = converged && !restarting ? FitStop::Converged : FitStop::Budget;
  summary.message = "pagmo " + algorithm_name + (restarting ? ", " + std::to_string(restarts) + " IPOP restarts" : "");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace synergy::search
