// One fit as a one-cell study: what `synergy fit` and the Python package's synergy.fit run. The
// request becomes an in-memory study (one source per motion file, every motion in one group, one
// cell) run through the sweep runner (study/sweep.hpp), so a fit retargets, names, seeds, budgets
// and archives exactly as a study does: the arm from the motions' median segment lengths (or a
// given chain), Θ0 fitted to each motion's first frame (or its stored angles, or a given one), the
// budget per training motion, run id GROUP.MODEL.IK.SEARCHER.sSEED, where the group (the run's
// training set) names the motions it was fitted on (fit_group_id), so that `synergy report` pairs
// fits of different models only on the same motions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/archive/run_record.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/sources.hpp>
#include <synergy/study/sweep.hpp>

namespace synergy::study {

struct FitRequest {
  std::vector<std::string> motions;  ///< motion files, fitted together (any format load_any_motion reads)
  /// Motions already loaded (the Python package's Motion objects), fitted with the files.
  std::shared_ptr<const std::vector<Motion>> loaded;
  MotionSelection select;            ///< applied to every file (HuG-MP: subject, task, …)
  bool left_arm = false;
  std::shared_ptr<const Chain> chain;         ///< null: from the motions' median segment lengths
  std::vector<Eigen::Vector3d> targets;       ///< empty: each motion's own task; else this sequence (m)
  std::optional<VectorQ> theta0;              ///< null: fitted to each motion's first frame
  std::string model = "SC";
  std::string ik = "JT";
  IkOptions ik_options;
  std::string searcher = search::kDefaultSearcher;
  SearcherOptionMap searcher_options;  ///< [searcher.NAME] values
  std::uint64_t seed = 1;
  std::int64_t budget = 20000;  ///< evaluations per training motion
  int population = 0;           ///< 0 = the searcher's default
  search::Evaluation evaluation = search::Evaluation::Batched;  ///< as a study's [fit] evaluation
  std::string archive;          ///< also store the run here (created or extended); empty = none
  std::string command;          ///< how the fit was asked for, for provenance
};

/// The in-memory study of a fit. Throws InputError naming the field for a bad request. Its one
/// group is named by name_fit_group once the sources are resolved.
StudyConfig fit_study(const FitRequest& request);

/// Longest run id a fit plans (bytes): an id is at most 200 (archive::validate_id, so run-ID.h5 is a
/// legal file name), and a repeated fit of the same cell appends ".2", ".3", … (up to 7 bytes).
inline constexpr std::size_t kMaxFitRunId = 192;

/// The training group id of a fit on the motions `motion_ids` (TrainingMotion::id), whose cell's
/// sweep point id is `point` ("SC.JT.anneal_adaptive.s1"):
///  - one motion: its id, as a study with grouping "motion" names its group;
///  - several: "fit-<n>motions-<digest>", digest = the first 12 hex digits of FNV-1a 64 over the
///    sorted ids joined by '\n' (so the same motions give the same id in any order).
/// Never "fit", the one group id of the old scheme (a motion called "fit" gets
/// "fit-1motion-<digest>"), so such runs mark an archive of old-scheme fits (run_fit refuses to
/// extend one). When GROUP.POINT would exceed kMaxFitRunId bytes, the group is cut and
/// "-<digest of the whole group id>" appended, so that it fits and stays distinct.
std::string fit_group_id(const std::vector<std::string>& motion_ids, const std::string& point);

/// Gives the resolved group of fit_study(request) its id (fit_group_id of its motions).
void name_fit_group(const StudyConfig& fit, TrainingGroup& group);

struct FitOutcome {
  archive::RunRecord record;           ///< the run, as the archive stores it (syntheses included)
  TrainingGroup group;            ///< the motions it was fitted on, retargeted, and their chain
  std::string archive;            ///< absolute archive path, empty when none
};

/// Runs the fit. `options` supplies threads, progress and stop (its archive fields are set
/// here). Throws InputError for bad input (an archive that holds fits of the old scheme, whose
/// training set is "fit", included), Failure when the fit itself failed.
FitOutcome run_fit(const FitRequest& request, SweepOptions options = {});

}  // namespace synergy::study
