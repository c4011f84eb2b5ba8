// One fit as a one-cell study: what `synergy fit` and the Python package's synergy.fit run. The
// request becomes an in-memory study (one source per motion file, every motion in one group, one
// cell) run through the sweep runner (study/sweep.hpp), so a fit retargets, names, seeds, budgets
// and archives exactly as a study does: the arm from the motions' median segment lengths (or a
// given chain), Θ0 fitted to each motion's first frame (or its stored angles, or a given one), the
// budget per training motion, run id fit.MODEL.IK.SEARCHER.sSEED.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/chain.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/io/run_record.hpp>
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
  std::string searcher = "anneal_adaptive";
  SearcherOptionMap searcher_options;  ///< [searcher.NAME] values
  std::uint64_t seed = 1;
  std::int64_t budget = 20000;  ///< evaluations per training motion
  int population = 0;           ///< 0 = the searcher's default
  search::Evaluation evaluation = search::Evaluation::Batched;  ///< as a study's [fit] evaluation
  std::string archive;          ///< also store the run here (created or extended); empty = none
  std::string command;          ///< how the fit was asked for, for provenance
};

/// The in-memory study of a fit. Throws InputError naming the field for a bad request.
StudyConfig fit_study(const FitRequest& request);

struct FitOutcome {
  io::RunRecord record;           ///< the run, as the archive stores it (syntheses included)
  TrainingGroup group;            ///< the motions it was fitted on, retargeted, and their chain
  std::string archive;            ///< absolute archive path, empty when none
};

/// Runs the fit. `options` supplies threads, progress and stop (its archive fields are set
/// here). Throws InputError for bad input, Failure when the fit itself failed.
FitOutcome run_fit(const FitRequest& request, SweepOptions options = {});

}  // namespace synergy::study
