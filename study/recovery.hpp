// The recovery benchmark (docs/results.md, "A default searcher that finds known parameters"): can
// a searcher find parameters that are known to exist? Each case draws a ground truth at random
// from a model's bounds, a start posture and target from a pool of real or synthetic reaches, and
// one of the optimisers; the controller synthesises the ground-truth motion, and a searcher fits
// the same model to it. Recovery is the fit's distance to the ground-truth motion as a fraction of
// the best distance SA (one gain) reaches on it, which a dense 1-D scan finds exactly; so 0 is a
// perfect fit and 1 is no better than the paper's weakest model. The draws are seeded and
// independent of everything a searcher was tuned on: a fresh draw seed gives fresh cases.
//
// A case, from the stream keyed by (draw seed, model, case index):
//   pool     the pools alternate by case index (the HuG-MP pool first when it is loaded);
//   motion   a uniform motion of the pool: its synthesis arm, its Θ0, its frame count and rate;
//   target   its first target (a reach; a return to rest is left out) moved by a uniform offset in a cube of
//            ±target_jitter metres per axis;
//   ik       the optimisers in turn (case index modulo their count);
//   truth    each parameter uniform in the model's bounds (active_sigmoids: each sigmoid's
//            midpoint o/s uniform in the first 80% of the motion instead).
// A case may have several training motions (motions_per_case): one truth and the first motion's
// arm, each further motion a uniform motion of the same pool with its own Θ0, target and length.
// A draw is refused and drawn again (up to max_redraws times per case, counted) when a
// ground-truth hand travels less than min_hand_path metres, or ends farther from its target than
// max_final_fraction of its start distance (a truth with a gain that drives the arm away is not a
// reach), or SA's best distance (for SA truths: the raw optimiser's distance, g = 1) is below
// min_normaliser metres: such motions cannot tell a good searcher from a bad one.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <synergy/archive/archive_layout.hpp>
#include <synergy/archive/archive_reader.hpp>
#include <synergy/core/chain.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/core/options.hpp>
#include <synergy/core/task.hpp>
#include <synergy/search/objective.hpp>
#include <synergy/study/stats.hpp>

namespace synergy::study {

/// Start postures and targets to draw from: motions retargeted onto their own synthesis arms.
struct RecoveryPool {
  std::string name;  ///< "hugmp", "synthetic"
  struct Entry {
    std::string id;
    std::shared_ptr<const Chain> chain;
    VectorQ theta0;
    Eigen::Vector3d target;  ///< chain frame: its first sub-movement's target
    int frames = 0;          ///< of its first sub-movement
    double rate_hz = 100.0;
  };
  std::vector<Entry> entries;
};

/// The pool of the motions a study file selects (every motion of its sources, each its own group).
/// Throws IoError when the study or its data cannot be read.
RecoveryPool recovery_pool(const std::string& name, const std::string& study_file, const std::string& data_root = "");

struct RecoveryOptions {
  std::uint64_t draw_seed = 20261222;
  int cases_per_model = 50;
  std::vector<std::string> models{"SA", "SB", "SC", "SD", "MF-phiB"};
  std::vector<std::string> ik{"JT", "NJT", "SVD"};
  double target_jitter = 0.03;   ///< m, half-width of the target's offset cube
  double min_hand_path = 0.10;   ///< m, the ground-truth hand's path length at least
  double min_normaliser = 0.005; ///< m, SA's best distance at least
  double max_final_fraction = 0.5;  ///< the ground-truth hand ends at most this share of its start distance from the target
  int max_redraws = 200;         ///< per case
  int motions_per_case = 1;      ///< training motions of a case (one truth, one arm, each its own target)
  /// Draw each sigmoid's midpoint o/s uniformly within the first 80% of the motion (o = midpoint·s)
  /// instead of o uniform in its bounds, where most midpoints fall after the motion has ended and
  /// the sigmoid's DoF barely moves (a harder draw: every DoF is active).
  bool active_sigmoids = false;

  /// Empty when valid, otherwise "field: value: reason".
  std::string validate() const;
};

struct RecoveryCase {
  std::string model, ik, pool, motion;  ///< motion: the pool entry's id
  int index = 0;                        ///< within its model
  int redraws = 0;                      ///< refused draws before this one
  Params truth;
  search::FitProblem problem;  ///< the model fitted to the ground-truth motion (one reference, batched)
  double normaliser = 0;       ///< m: SA's best distance (the raw optimiser's for SA truths)
  double sa_gain = 0;          ///< the gain of SA's best (1 for SA truths)
  // normaliser and the fit's distance: means over the case's motions
};

/// Every case of every model, in model order then case index. Deterministic in the options and
/// pools (not in the thread count). Throws InputError for invalid options or no pool entries.
std::vector<RecoveryCase> draw_recovery_cases(const std::vector<RecoveryPool>& pools, const RecoveryOptions& options);

/// SA's best distance on `reference`'s motion for `problem`'s arm and optimiser: a scan of g over
/// its bounds at 401 points, then golden-section refinement of the best point's bracket to
/// 1e-7 of the width. Returns {distance, g}.
std::pair<double, double> sa_best_distance(const search::FitProblem& problem);

struct RecoveryResult {
  std::string searcher;
  std::int64_t budget = 0;  ///< evaluations per training motion
  double distance = 0;      ///< m, the fit's best distance to the ground-truth motion
  double recovery = 0;      ///< distance / the case's normaliser
  std::int64_t evaluations = 0;
  double seconds = 0;
};

/// "NAME" or "NAME:KEY=VALUE;KEY=VALUE" (integers, numbers, true/false, else text) as a searcher
/// and its options. Throws InputError for an item without "=".
std::pair<std::string, OptionValues> parse_searcher_spec(const std::string& spec);

/// Fits `c` with `searcher` (a parse_searcher_spec spec; default options unless it sets some), `budget` evaluations per training motion (as a
/// study's [fit] budget) and the seed given (cell from the case's model and index, so searchers
/// see different streams on different cases).
RecoveryResult run_recovery(const RecoveryCase& c, const std::string& searcher, std::int64_t budget,
                            std::uint64_t seed = 1);

/// The summary of recoveries: median with its percentile bootstrap interval (10⁴ resamples,
/// seed 1), the 90th percentile (linear interpolation, numpy's default) and the worst.
struct RecoverySummary {
  int n = 0;
  stats::Interval median;
  double p90 = 0, worst = 0;
};
RecoverySummary summarise_recovery(std::vector<double> recoveries);

/// The budget per training motion (evaluations) from which the default searcher's median SD
/// recovery is within 5% of SA's distance on the recovery benchmark's documented fresh draw
/// (docs/results.md, "Budget curves"; measured with synergy_recovery --budgets).
inline constexpr std::int64_t kDefaultSearcherSdBudget = 4000;

/// Report warnings when a study's [fit] budget (per training motion) is below
/// kDefaultSearcherSdBudget and its archive holds fits of the default searcher on a model with as
/// many parameters as SD (21) or more; the same for its generalisation folds' budget per motion
/// (`fold_budget_per_motion`, 0: the [fit] budget) and fold fits. Empty when neither applies.
std::vector<std::string> budget_warnings(const std::vector<archive::RunSummary>& runs, std::int64_t budget_per_motion,
                                         std::int64_t fold_budget_per_motion = 0);
/// budget_warnings with the budgets of the study `reader`'s archive recorded (none when it recorded
/// no configuration, or one this program cannot read: a report never fails for this warning).
std::vector<std::string> recorded_budget_warnings(const archive::ArchiveReader& reader,
                                                  const std::vector<archive::RunSummary>& runs);

}  // namespace synergy::study
