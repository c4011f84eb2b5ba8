// The task-parallel engine: one oneTBB arena (a --threads limit) in which every level with work
// runs as tasks — cells (independent fits), population members, training motions — nested inside
// that one arena, so levels never oversubscribe. Each thread evaluates through its own workspace
// (tbb::enumerable_thread_specific, used only by leaf evaluations), so the hot path takes no lock.
// Results never depend on the thread count: every reduction is written per index and summed in a
// fixed order, and random streams are keyed by (seed, cell, member, generation).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include <synergy/core/errors.hpp>
#include <synergy/search/fit_summary.hpp>
#include <synergy/search/objective.hpp>

namespace synergy::search {

/// A cooperative stop (Ctrl-C in Python, a time limit): set by another thread, it makes the next
/// evaluation throw Stopped, so a fit or sweep ends within one evaluation per worker. A stopped
/// sweep commits nothing partial; --resume finishes it.
using StopFlag = std::atomic<bool>;

/// Thrown by an evaluation once a stop was requested. Never recorded as a failed run.
class Stopped : public Failure {
 public:
  Stopped() : Failure("stopped: interrupted before the work was done") {}
  /// With what was done before the stop, e.g. "stopped: 12 of 40 runs committed; finish with --resume".
  explicit Stopped(const std::string& what) : Failure(what) {}
};

/// A thread-limited arena. Everything that runs in parallel must be called through execute().
class Engine {
 public:
  /// threads ≤ 0: all hardware threads. More threads than the hardware has are allowed (a
  /// tbb::global_control raises oneTBB's worker limit while this engine lives). Throws
  /// InputError for more than 1024.
  /// `stop`, when given, is the flag every evaluation in this engine watches (owned by the caller,
  /// who may set it from any thread); otherwise the engine's own flag (request_stop()).
  /// `callers`: how many threads of the caller's own may run work in the engine at once (its
  /// arena's slots reserved for them). 1 is the usual one caller; a runner that calls execute()
  /// from `threads` threads of its own at once (cluster/'s job slots) reserves them all, so each
  /// runs its job instead of queueing behind the others.
  explicit Engine(int threads = 0, const StopFlag* stop = nullptr, int callers = 1);
  int threads() const { return threads_; }
  /// The flag the evaluations of this engine watch.
  const StopFlag* stop_flag() const { return stop_; }
  bool stop_requested() const { return stop_->load(std::memory_order_relaxed); }
  /// Sets the engine's own flag (no effect on an external one).
  void request_stop() { own_stop_.store(true, std::memory_order_relaxed); }
  /// Evaluations (one motion synthesised and scored) begun by the Evaluators built with
  /// evaluation_counter(), for progress within a run; read from any thread.
  std::int64_t evaluations() const { return evaluations_.load(std::memory_order_relaxed); }
  std::atomic<std::int64_t>* evaluation_counter() { return &evaluations_; }
  template <class F>
  decltype(auto) execute(F&& f) {
    return arena_->execute(std::forward<F>(f));
  }

 private:
  int threads_;
  StopFlag own_stop_{false};
  const StopFlag* stop_;
  std::atomic<std::int64_t> evaluations_{0};
  std::unique_ptr<oneapi::tbb::global_control> limit_;
  std::unique_ptr<oneapi::tbb::task_arena> arena_;
};

/// Scores parameter vectors against one objective, one workspace per thread.
class Evaluator {
 public:
  /// With `stop` (Engine::stop_flag()), score() throws Stopped once the flag is set. With
  /// `counter` (Engine::evaluation_counter()), every evaluation begun is counted there (one
  /// relaxed atomic add per score() or score_batch() call).
  explicit Evaluator(const Objective& objective, const StopFlag* stop = nullptr,
                     std::atomic<std::int64_t>* counter = nullptr);
  const Objective& objective() const { return *objective_; }
  /// Σ_r d_r: the training motions run as parallel tasks, d_r goes to per_reference[r] (size
  /// num_references()) and the sum is taken in reference order, so it is bit-identical for any
  /// thread count. Call from inside Engine::execute. Throws Stopped once a stop was requested.
  double score(const Params& p, double* per_reference);
  /// Scores every column of `p` (dimension() rows): scores[i] = Σ_r d_r of column i, with d_r in
  /// per_reference[i·R + r] (R = num_references(), so count·R entries). The evaluations run as
  /// parallel tasks: batches of batch_lanes() vectors on one training motion when the objective is
  /// batched, single evaluations otherwise (then each score is bit-identical to score()'s). Sums
  /// are taken in reference order, so the result never depends on the thread count. Call from
  /// inside Engine::execute. Throws Stopped once a stop was requested.
  void score_batch(const Eigen::Ref<const Eigen::MatrixXd>& p, double* scores, double* per_reference);
  /// The calling thread's workspace.
  Objective::Workspace& local() { return workspaces_.local(); }

 private:
  const Objective* objective_;
  const StopFlag* stop_;
  std::atomic<std::int64_t>* counter_;
  oneapi::tbb::enumerable_thread_specific<Objective::Workspace> workspaces_;
};

/// One independent fit of a study: model × optimiser × training set (the FitProblem) × searcher ×
/// seed.
struct Cell {
  std::string label;
  std::shared_ptr<const FitProblem> problem;
  std::string searcher = "anneal";
  SearchSettings settings;
};

struct CellResult {
  std::string label;
  bool ok = false;
  std::string error;  ///< why the fit failed, when !ok
  FitSummary summary;
};

/// Runs every cell as a task in the engine's arena (cells, members and motions nest). A failing
/// cell is recorded with its message and the others carry on.
std::vector<CellResult> run_cells(Engine& engine, const std::vector<Cell>& cells);

}  // namespace synergy::search
