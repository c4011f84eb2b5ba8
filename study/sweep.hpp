// A study's sweep: plans it (training groups × models × optimisers × searchers × speed weights ×
// seeds, one independent cell each) into jobs for the runner (study/runner.hpp), and turns each
// finished cell into an archive RunRecord (with the best synthesised motion of every training
// motion beside its captured one), which the runner hands to the archive's single writer.
// Cells are independent and keyed by their run id (seeds derive from it), so a resumed or split
// sweep gives the same results as one uninterrupted run.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/archive/archive.hpp>
#include <synergy/archive/run_record.hpp>
#include <synergy/study/runner.hpp>
#include <synergy/study/sources.hpp>
#include <synergy/search/engine.hpp>
#include <synergy/search/objective.hpp>
#include <synergy/search/searcher.hpp>

namespace synergy::study {

/// One cell of the sweep: a training group and a point of the axes (study/axes.hpp).
struct SweepCell {
  std::string run_id;  ///< "GROUP." + point.id()
  archive::CellCoordinates coordinates;
  const TrainingGroup* group = nullptr;
  SweepPoint point;
  search::SearchSettings settings;
};

/// Every cell of the study, in a fixed order (groups, then the axes' points, sweep_points).
std::vector<SweepCell> plan_sweep(const StudyConfig& study, const std::vector<TrainingGroup>& groups);

/// A searcher configured from the study's [searcher] options (unknown option names are errors).
std::unique_ptr<search::Searcher> make_study_searcher(const std::string& name, const SearcherOptionMap& options);

/// The archive record of a finished fit: its summary, and the best parameters replayed on every
/// training motion (stored beside the captured motion, whose id is `motion_ids[r]`). `searched`
/// is the objective the search used: when it was batched, the record says so (instruction set,
/// lanes, the search's own best value) and its best_distance is the scalar syntheses' mean.
archive::RunRecord make_run_record(const std::string& run_id, const archive::CellCoordinates& cell,
                              const search::FitProblem& problem, const search::FitSummary& summary,
                              const std::vector<std::string>& motion_ids, const search::Objective* searched = nullptr);

/// The mean of a record's synthesis distances (metres): what replay recomputes for the run.
double syntheses_mean_distance(const archive::RunRecord& record);

/// The fitting problem of `group` at `point`: its model, optimiser, speed weight and the [ik] and
/// [controller] options as the point's axes leave them.
search::FitProblem study_fit_problem(const StudyConfig& study, const TrainingGroup& group, const SweepPoint& point);
/// The same at the study's own [ik] and [controller] options.
search::FitProblem study_fit_problem(const StudyConfig& study, const TrainingGroup& group,
                                     const std::string& model, const std::string& ik, double speed_weight = 0.0);

/// The record of a run that failed with `message` (status Failed, distance NaN).
archive::RunRecord failed_run(const StudyConfig& study, const std::string& run_id, const archive::CellCoordinates& cell,
                         const std::string& model, const std::string& ik, const std::string& message);

/// A warm start of a nested fit: the run it comes from and its best parameters, embedded in the
/// larger model's space (SynergyModel::embed).
struct WarmStartPoint {
  std::string run_id;
  Eigen::VectorXd parameters;
};

/// Runs one cell: the fit and the best syntheses, the search started from `warm` (recorded as the
/// cell attribute warm_start, the source run ids). Never throws: a failure becomes a failed record.
archive::RunRecord run_cell(search::Engine& engine, const StudyConfig& study, const SweepCell& cell,
                       const std::vector<WarmStartPoint>& warm = {});

/// Nested warm starts: for cell i, `sources[i]` the indices of the cells whose models its model contains
/// (model_contains) on the same training group and the same values on every axis that splits
/// warm-start groups (SweepPoint::nesting_key: optimiser, searcher, speed weight, seed, …), the richest first
/// (deepest in the nesting), and `depth[i]` its depth in the nesting (0: no source; its job's
/// phase). Empty lists when the study's warm_start is none. Throws InputError when models declare a cycle.
struct NestedSources {
  std::vector<std::vector<std::size_t>> sources;
  std::vector<int> depth;
};
NestedSources nested_sources(const StudyConfig& study, const std::vector<SweepCell>& cells);

/// The cost model (docs/cluster.md): a job's work is the frames it synthesises,
///   cost = evaluations × mean frames of its training motions × ik_cost_factor(ik),
/// where one evaluation synthesises one training motion. A fit of n motions at budget b per
/// motion costs b·n·mean frames; a transfer synthesises each held-out motion once. Models differ
/// by a few percent per frame (the update is cheap next to FK and the Jacobian), so they share a
/// factor; optimisers differ more (SVD and DLS decompose J every frame).
double job_cost(double evaluations, double mean_frames, const std::string& ik);
/// Mean frame count of a group's training motions (1 for an empty group).
double mean_frames(const TrainingGroup& group);
/// Per-frame cost of an IK optimiser relative to JT (measured with synergy_bench, docs/cluster.md).
double ik_cost_factor(const std::string& ik);

/// The jobs of a plain sweep: every cell of plan_sweep, in one phase, or with nested warm starts
/// in as many phases as the nesting is deep (a cell's phase is one more than its sources'), each
/// job needing its sources (SweepJob::needs), so resume and the distributed runner keep the order.
std::vector<SweepJob> sweep_jobs(const StudyConfig& study, const std::vector<SweepCell>& cells);

struct GeneralisationPlan;  // study/generalise.hpp

/// Everything a study runs: its jobs in order (a plain sweep: one per cell; a generalisation
/// study: its fits, then its transfers) and the training groups whose captured motions the archive
/// stores. Jobs point into the plan and into the groups it was planned from, so a plan is moved,
/// never copied, and outlives neither.
struct StudyPlan {
  std::vector<SweepCell> cells;                              ///< a plain sweep's cells
  std::shared_ptr<const GeneralisationPlan> generalisation;  ///< a generalisation study's plan
  std::vector<SweepJob> jobs;
  std::vector<const TrainingGroup*> stored;

  StudyPlan() = default;
  StudyPlan(StudyPlan&&) = default;
  StudyPlan& operator=(StudyPlan&&) = default;
  StudyPlan(const StudyPlan&) = delete;
  StudyPlan& operator=(const StudyPlan&) = delete;
  /// The estimated work of every job, in evaluations budgeted (progress and ETA go by it).
  double work() const;
};

/// Plans the study: the cells of a plain sweep, or the folds, fits and transfers of a
/// generalisation study (study/generalise.hpp). Throws InputError for a study that
/// cannot be planned.
StudyPlan plan_study(const StudyConfig& study, const std::vector<TrainingGroup>& groups);

/// Gives cell `index` of a plain sweep's plan another run id (its random streams follow the id).
/// synergy fit uses it to add a fit to an archive that already holds one with the same cell.
void rename_cell(StudyPlan& plan, std::size_t index, std::string run_id);

/// Runs a planned study (run_jobs on its jobs and stored groups), on `executor` when given.
SweepResult run_study(const StudyConfig& study, const StudyPlan& plan, const SweepOptions& options,
                      JobExecutor* executor = nullptr);

/// Runs the study: a plain sweep, or a generalisation study when it has a [generalise] table
/// (study/generalise.hpp). Throws IoError for archive problems (an existing archive without
/// --resume, …).
SweepResult run_sweep(const StudyConfig& study, const std::vector<TrainingGroup>& groups,
                      const SweepOptions& options);

}  // namespace synergy::study
