#include <synergy/search/engine.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include <oneapi/tbb/info.h>
#include <synergy/search/parallel.hpp>

#include <synergy/search/searcher.hpp>

namespace synergy::search {

Engine::Engine(int threads, const StopFlag* stop, int callers) : stop_(stop ? stop : &own_stop_) {
  if (threads > 1024) throw InputError("threads: " + std::to_string(threads) + ": must be <= 1024");
  threads_ = threads > 0 ? threads : oneapi::tbb::info::default_concurrency();
  if (threads_ > oneapi::tbb::info::default_concurrency())
    limit_ = std::make_unique<oneapi::tbb::global_control>(oneapi::tbb::global_control::max_allowed_parallelism,
                                                           static_cast<size_t>(threads_));
  const int reserved = std::clamp(callers, 1, threads_);
  arena_ = std::make_unique<oneapi::tbb::task_arena>(threads_, static_cast<unsigned>(reserved));
}

Evaluator::Evaluator(const Objective& objective, const StopFlag* stop, std::atomic<std::int64_t>* counter)
    : objective_(&objective), stop_(stop), counter_(counter), workspaces_([&objective] { return Objective::Workspace(objective); }) {}

double Evaluator::score(const Params& p, double* per_reference) {
  if (stop_ && stop_->load(std::memory_order_relaxed)) throw Stopped();
  const int refs = objective_->num_references();
  if (counter_) counter_->fetch_add(refs, std::memory_order_relaxed);
  if (refs == 1) {
    per_reference[0] = objective_->evaluate(local(), p, 0);
  } else {
    parallel_indices(refs, [&](int r) { per_reference[r] = objective_->evaluate(local(), p, r); });
  }
  double total = 0.0;
  for (int r = 0; r < refs; ++r) total += per_reference[r];
  return total;
}

void Evaluator::score_batch(const Eigen::Ref<const Eigen::MatrixXd>& p, double* scores, double* per_reference) {
  if (stop_ && stop_->load(std::memory_order_relaxed)) throw Stopped();
  const int refs = objective_->num_references();
  const int count = static_cast<int>(p.cols());
  if (count == 0) return;
  if (counter_) counter_->fetch_add(static_cast<std::int64_t>(count) * refs, std::memory_order_relaxed);
  if (objective_->evaluation() == Evaluation::Batched) {
    const int lanes = objective_->batch_lanes();
    const int chunks = (count + lanes - 1) / lanes;
    parallel_indices(chunks * refs, [&](int task) {
      if (stop_ && stop_->load(std::memory_order_relaxed)) throw Stopped();  // within one batch per worker
      const int chunk = task / refs, r = task % refs;
      const int first = chunk * lanes, n = std::min(lanes, count - first);
      double out[kMaxBatchLanes];
      objective_->evaluate_batch(local(), p.middleCols(first, n), r, out);
      for (int l = 0; l < n; ++l) per_reference[static_cast<size_t>(first + l) * static_cast<size_t>(refs) + r] = out[l];
    });
  } else {
    parallel_indices(count * refs, [&](int task) {
      if (stop_ && stop_->load(std::memory_order_relaxed)) throw Stopped();  // within one evaluation per worker
      const int i = task / refs, r = task % refs;
      per_reference[static_cast<size_t>(task)] = objective_->evaluate(local(), p.col(i), r);
    });
  }
  for (int i = 0; i < count; ++i) {
    double total = 0.0;
    for (int r = 0; r < refs; ++r) total += per_reference[static_cast<size_t>(i) * static_cast<size_t>(refs) + r];
    scores[i] = total;
  }
}

std::vector<CellResult> run_cells(Engine& engine, const std::vector<Cell>& cells) {
  std::vector<CellResult> results(cells.size());
  engine.execute([&] {
    parallel_indices(cells.size(), [&](size_t i) {
      const Cell& cell = cells[i];
      CellResult& out = results[i];
      out.label = cell.label;
      try {
        if (!cell.problem) throw std::logic_error("cell '" + cell.label + "': no problem");
        SearchSettings settings = cell.settings;
        out.summary = fit(engine, *cell.problem, cell.searcher, settings);
        out.ok = true;
      } catch (const Stopped&) {
        throw;  // a stop is not a failed cell
      } catch (const std::exception& e) {
        out.ok = false;
        out.error = e.what();
      }
    });
  });
  return results;
}

}  // namespace synergy::search
