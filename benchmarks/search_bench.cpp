// Benchmarks of search/: one evaluation (a scoring-mode synthesis plus the distance) per core,
// one generation of the paper's meta-heuristic (population 32 on 14 training motions of 150
// frames), scalar and batched, and its scaling over threads. The 14 reaches are synthesised by the controller with
// known SC parameters (tests/search/search_fixtures.hpp), so no captured data is needed.
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include <synergy/search/annealer.hpp>
#include <synergy/search/searcher.hpp>
#include "tests/search/search_fixtures.hpp"

namespace {

using namespace synergy;

const search::FitProblem& problem(const std::string& model, int motions = 14) {
  static std::map<std::string, search::FitProblem> cache;
  const std::string key = model + "/" + std::to_string(motions);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, testing::synthetic_problem(motions, 150, model)).first;
  return it->second;
}

/// Evaluations per second on one core: each iteration synthesises and scores one 150-frame motion.
void BM_Evaluate(benchmark::State& state, const std::string& model, const std::string& ik) {
  search::FitProblem p = problem(model, 4);
  p.ik = ik;
  const search::Objective objective(p);
  search::Objective::Workspace ws(objective);
  const Params params = objective.clamp(model == "SC" ? testing::true_sc_parameters() * 0.9 : objective.model().neutral(7));
  int r = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(objective.evaluate(ws, params, r));
    r = (r + 1) % objective.num_references();
  }
  state.counters["evals_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["frames"] = 150;
}
BENCHMARK_CAPTURE(BM_Evaluate, SC_JT, std::string("SC"), std::string("JT"));
BENCHMARK_CAPTURE(BM_Evaluate, SB_JT, std::string("SB"), std::string("JT"));
BENCHMARK_CAPTURE(BM_Evaluate, SD_JT, std::string("SD"), std::string("JT"));
BENCHMARK_CAPTURE(BM_Evaluate, SC_DLS, std::string("SC"), std::string("DLS"));

/// Generation 0 plus `generations` generations of anneal, population 32, 14 motions.
search::FitSummary run_generations(search::Engine& engine, search::Evaluator& evaluator, int generations) {
  search::AnnealerOptions o;
  o.population = 32;
  o.max_evaluations = static_cast<std::int64_t>(32) * evaluator.objective().num_references() * (1 + generations);
  o.stable_window = 1000;
  return search::anneal(engine, evaluator, o, 1, 0);
}

/// `model`'s problem on 14 motions, evaluated by the scalar path or in SIMD batches.
search::FitProblem fit_problem(const std::string& model, search::Evaluation evaluation) {
  search::FitProblem p = problem(model);
  p.evaluation = evaluation;
  return p;
}

/// Seconds per generation (32 members × 14 motions = 448 evaluations) on every core, scalar or
/// batched (the annealer scores a generation in one Evaluator::score_batch either way).
void BM_FitGeneration(benchmark::State& state, const std::string& model, search::Evaluation evaluation) {
  const search::Objective objective(fit_problem(model, evaluation));
  search::Evaluator evaluator(objective);
  search::Engine engine(0);
  constexpr int kGenerations = 4;
  for (auto _ : state) benchmark::DoNotOptimize(run_generations(engine, evaluator, kGenerations).best_score);
  state.counters["generations"] = benchmark::Counter(static_cast<double>(state.iterations()) * (1 + kGenerations),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  const double evals = static_cast<double>(state.iterations()) * (1 + kGenerations) * 32 * 14;
  state.counters["evals_per_s"] = benchmark::Counter(evals, benchmark::Counter::kIsRate);
  state.counters["evals_per_s_per_core"] = benchmark::Counter(evals / engine.threads(), benchmark::Counter::kIsRate);
  state.counters["threads"] = engine.threads();
  state.counters["lanes"] = objective.batch_lanes();
}
constexpr auto kScalar = search::Evaluation::Scalar;
constexpr auto kBatched = search::Evaluation::Batched;
BENCHMARK_CAPTURE(BM_FitGeneration, SA/scalar, std::string("SA"), kScalar)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitGeneration, SA/batched, std::string("SA"), kBatched)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitGeneration, SB/scalar, std::string("SB"), kScalar)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitGeneration, SB/batched, std::string("SB"), kBatched)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitGeneration, SC/scalar, std::string("SC"), kScalar)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitGeneration, SC/batched, std::string("SC"), kBatched)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitGeneration, SD/scalar, std::string("SD"), kScalar)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FitGeneration, SD/batched, std::string("SD"), kBatched)->UseRealTime()->Unit(benchmark::kMillisecond);

/// The same SC fit at 1 and 2 threads; 2-thread efficiency = time(1) / (2 · time(2)). The second
/// argument: 0 scalar, 1 batched (then a task is a batch of lanes on one training motion).
void BM_FitScaling(benchmark::State& state) {
  const search::Objective objective(fit_problem("SC", state.range(1) ? kBatched : kScalar));
  search::Evaluator evaluator(objective);
  search::Engine engine(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(run_generations(engine, evaluator, 4).best_score);
  state.counters["evals_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 5 * 32 * 14, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FitScaling)
    ->ArgNames({"threads", "batched"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
