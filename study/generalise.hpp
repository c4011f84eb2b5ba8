// Generalisation studies (the paper's open problem): do parameters learned on some motions work
// on motions they were not fitted on? A study with a [generalise] table runs, in two phases:
//   phase 0: a per-motion fit of every motion (the ceiling, and the parameter map's entries) and
//            one fit per fold of each leave-one-out scheme, on the fold's training motions;
//   phase 1: transfers: a source run's best parameters scored on a held-out motion, on that
//            motion's own chain, Θ0 and task (exactly as its per-motion fit is scored).
// Schemes: leave_one_target_out (per subject and target T, fit on the subject's other targets),
// leave_one_subject_out (per target T and subject s, fit on the other subjects' reaches to T) and
// nearest_target (the per-motion fit of the same subject's motion whose target is nearest, among
// the other targets) and interpolated_target (the inverse-distance-weighted mean, weights 1/d², of
// the same subject's per-motion fits at the other targets: a parameter map over target position). Every fit and every transfer is an archive run; transfers carry
// role = "transfer", scheme, fold and source_run, and their training_set is the held-out motion's
// group, so a report pairs them with the per-motion fits (study/report.hpp).
#pragma once

#include <string>
#include <vector>

#include <synergy/study/sweep.hpp>

namespace synergy::study {

/// One fold of a leave-one-out scheme: its training group (fitted together) and held-out motions.
struct TransferFold {
  std::string id;     ///< "loto.S01.t3"
  TransferScheme scheme;
  std::string label;  ///< "subject S01, target 3 held out"
  size_t train = 0;   ///< index into GeneralisationPlan::fold_groups
  std::vector<const TrainingGroup*> test;  ///< per-motion groups of the held-out motions
};

/// One transfer: the parameters of `sources` (their weighted mean when there are several) scored on
/// the single motion of `test`.
struct TransferJob {
  std::string run_id;
  TransferScheme scheme;
  std::string fold;        ///< fold id, or the (nearest) source motion's id for the target maps
  std::string source_run;  ///< run id of the fit whose parameters are used (the nearest, for maps)
  std::vector<std::string> sources;  ///< every source run (just source_run except for interpolation)
  std::vector<double> weights;       ///< one per source, summing to 1
  const TrainingGroup* test = nullptr;
  SweepPoint point;  ///< the axes' values, those of the source fits
  archive::CellCoordinates coordinates;
};

struct GeneralisationPlan {
  std::vector<SweepCell> motion_fits;  ///< one per motion × point of the axes
  std::vector<TransferFold> folds;
  std::vector<TrainingGroup> fold_groups;  ///< the folds' training groups (fold_fits point here)
  std::vector<SweepCell> fold_fits;    ///< one per fold × point of the axes
  std::vector<TransferJob> transfers;
};

/// Plans a generalisation study over per-motion `groups` (from resolve_training_groups with
/// grouping = "motion"); the plan points into `groups`. Throws InputError when the
/// study has no [generalise] table, a group holds more than one motion, or no fold can be formed.
GeneralisationPlan plan_generalisation(const StudyConfig& study, const std::vector<TrainingGroup>& groups);

/// Σ weights[i]·parameters of sources[i] from `finished`; empty with `error` set when a source is
/// missing or failed, or the sources disagree in length.
Eigen::VectorXd transfer_parameters(const TransferJob& job, const FinishedRuns& finished, std::string& error);

/// Scores `parameters` (the source run's best) on the transfer's held-out motion. Never throws:
/// a failure becomes a failed record.
archive::RunRecord run_transfer(const StudyConfig& study, const TransferJob& job, const Eigen::VectorXd& parameters);

/// The jobs of a planned generalisation study: its fits (phase 0), then its transfers (phase 1).
std::vector<SweepJob> generalisation_jobs(const StudyConfig& study, const GeneralisationPlan& plan);

/// Runs a planned study: its fits, then its transfers.
SweepResult run_generalisation(const StudyConfig& study, const std::vector<TrainingGroup>& groups,
                               const GeneralisationPlan& plan, const SweepOptions& options);

/// Plans and runs the study (run_sweep calls this for studies with a [generalise] table).
SweepResult run_generalisation(const StudyConfig& study, const std::vector<TrainingGroup>& groups,
                               const SweepOptions& options);

}  // namespace synergy::study
