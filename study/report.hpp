// The paper's tables from an archive: average, minimum and maximum distance per model and per
// optimiser, and reductions 1 − mean(B)/mean(A) in percent (raw SA against a chosen model per
// optimiser, and each model against the previous one). Means for a reduction are taken over the
// training sets both sides have, so unequal coverage never biases a comparison.
#pragma once

#include <ostream>
#include <string>
#include <cstdint>
#include <vector>

#include <synergy/core/speed_profile.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/study/axes.hpp>
#include <synergy/study/stats.hpp>

namespace synergy::study {

struct DistanceStats {
  std::string model, ik, searcher;
  int runs = 0;
  int failed = 0;
  double mean = 0, min = 0, max = 0;  ///< metres
};

struct Reduction {
  std::string label;     ///< "JT: SA -> SC", "SB vs SA (JT)"
  std::string from, to;  ///< model names
  std::string ik, searcher;
  std::string scheme;    ///< transfer_sequence only: the generalisation scheme
  int paired = 0;        ///< training sets in both (held-out motions in transfer_sequence)
  double mean_from = 0, mean_to = 0;  ///< metres
  double percent = 0;    ///< 100·(1 − mean_to/mean_from)
  /// Paired statistics over the training sets (each valued as the mean over its seeds; study/stats.hpp,
  /// docs/study.md "Statistics"): the Wilcoxon signed-rank test of to − from with its
  /// rank-biserial effect size, the BCa interval of the change mean(to)/mean(from) − 1
  /// (kBootstrapResamples resamples, seed kBootstrapSeed), and the p-value corrected with Holm's
  /// method over the comparisons of its table with the same optimiser and searcher.
  stats::Wilcoxon test;
  stats::Interval change;
  double p_holm = 0;  ///< NaN with too few pairs
};

/// The bootstrap every report draws: 10⁴ resamples of the pairs from mt19937_64(1), the same on
/// every machine and thread count.
inline constexpr int kBootstrapResamples = 10000;
inline constexpr std::uint64_t kBootstrapSeed = 1;
/// The level at which a report calls a corrected p-value significant, unless told otherwise
/// (`synergy report --alpha`).
inline constexpr double kSignificance = 0.05;

/// Generalisation (study/generalise.hpp): one scheme's transfers of one model, over the held-out
/// motions that also have per-motion fits of the model and of SA. The ceiling is each motion's own
/// fit of the model, the floor its own fit of SA (raw IK with a fitted gain).
struct TransferStats {
  std::string scheme, model, ik, searcher;
  int paired = 0;  ///< held-out motions with a transfer, a ceiling and a floor
  int failed = 0;  ///< failed transfers
  double transfer = 0, ceiling = 0, floor = 0;  ///< means, metres
  double vs_floor_percent = 0;  ///< 100·(1 − transfer/floor)
  double gain_kept_percent = 0; ///< 100·(floor − transfer)/(floor − ceiling); NaN when floor = ceiling
  /// Paired statistics over the held-out motions (each valued as the mean over its seeds), as for
  /// Reduction: the transfer against the floor and against the ceiling, Holm-corrected over the
  /// transfer table's comparisons with the same optimiser and searcher (both kinds in one family).
  stats::Wilcoxon vs_floor_test, vs_ceiling_test;
  stats::Interval vs_floor_change, vs_ceiling_change;  ///< mean(transfer)/mean(floor or ceiling) − 1
  double p_holm_floor = 0, p_holm_ceiling = 0;
};

/// Ranks of three or more models over the training sets that have all of them, per optimiser and
/// searcher (Demšar, JMLR 7, 2006): the Friedman test with the Iman–Davenport F, mean ranks (1 =
/// the smallest distance), Holm-corrected pairwise Wilcoxon tests as the post-hoc, and Nemenyi's
/// critical difference at the report's level. Training sets are valued as the mean over seeds.
struct Ranking {
  std::string ik, searcher;
  std::vector<std::string> models;  ///< in the report's order
  int blocks = 0;                   ///< training sets with every model
  bool too_few = true;              ///< fewer than stats::kMinPairs blocks: no test
  stats::Friedman test;             ///< mean ranks are in test.mean_ranks, one per model
  double critical_difference = 0;   ///< Nemenyi, in mean ranks
  struct Pair {
    std::string a, b;
    stats::Wilcoxon test;  ///< of b − a over the blocks
    double p_holm = 0;     ///< over the k(k − 1)/2 pairs
    double rank_gap = 0;   ///< mean rank of b − mean rank of a
  };
  std::vector<Pair> pairs;
};

/// Under-fitting diagnostics: a model that contains another (SynergyModel::embed: SB ⊇ SA,
/// SD ⊇ SC, …) is never worse at its optimum, so a larger fit that ends worse than the smaller fit
/// of the same training set, optimiser, searcher and seed did not find its optimum. Per (larger,
/// smaller, ik, searcher) over the pairs of fits both have; "worse" means by more than 1e-6 of the
/// smaller's distance (rounding between batched and scalar evaluation stays far below it).
struct NestingCheck {
  std::string larger, smaller, ik, searcher;
  int paired = 0;           ///< (training set, seed) pairs with both fits
  int cold = 0;             ///< of which the larger fit started cold
  int warm = 0;             ///< of which it started from the smaller fit's best ([fit] warm_start = "nested")
  int cold_violations = 0;  ///< cold pairs where the larger model ends worse
  int warm_violations = 0;  ///< warm pairs where it ends worse (a searcher that lost its warm start)
  double worst_violation = 0;          ///< metres, the largest (larger − smaller), 0 when none
  double worst_violation_percent = 0;  ///< of the smaller's distance
  double mean_violation = 0;           ///< metres, mean over the violating pairs
  int barely_improved = 0;  ///< warm pairs where the larger fit is less than 1% below its start
};

/// The spread over seeds of one (model, ik, searcher) cell: for every training set fitted with two
/// seeds or more, max − min of the seeds' distances.
struct SeedSpread {
  std::string model, ik, searcher;
  int seeds = 0;           ///< distinct seeds
  int sets = 0;            ///< training sets with two seeds or more
  double mean_range = 0;   ///< metres, mean over those sets of max − min
  double max_range = 0;    ///< metres
  double mean_range_percent = 0;  ///< mean over sets of (max − min)/mean of the set
};

struct Report {
  std::vector<DistanceStats> cells;       ///< per (model, ik, searcher)
  std::vector<Reduction> raw_vs_model;    ///< per optimiser: SA against `versus`
  std::vector<Reduction> model_sequence;  ///< per optimiser and searcher: each model against the previous
  /// Comparisons of the two tables above whose models both have runs but on no common training
  /// set ("JT (anneal_adaptive): SB -> SC"): nothing to pair, so no figure (text report only).
  std::vector<std::string> raw_vs_model_unpaired, model_sequence_unpaired;
  std::vector<TransferStats> transfers;   ///< per (scheme, model, ik, searcher)
  /// Per scheme, optimiser and searcher: each model's transfers against the previous model's, paired
  /// over the held-out motions both have ("SVD (anneal), leave_one_target_out: SC -> SD"); Holm over
  /// each (scheme, optimiser, searcher).
  std::vector<Reduction> transfer_sequence;
  std::vector<Ranking> rankings;          ///< per (ik, searcher) with three or more models
  double alpha = kSignificance;           ///< the level of "significant" and of the critical difference
  std::vector<NestingCheck> nesting;      ///< per (larger, smaller, ik, searcher) of nesting models
  std::vector<SeedSpread> spread;         ///< per cell, when a study has several seeds
  /// Conclusions that are not stable: a model step ("JT (anneal): SC -> SD") whose sign differs
  /// between seeds, between searchers on the same optimiser, or between subjects (the runs' `subject`
  /// coordinate).
  std::vector<std::string> warnings;
  int runs = 0, failed = 0;
  int fold_fits = 0;  ///< generalisation fold fits (not in the tables above)
};

/// Builds the report from every run of the archive (per-motion and group fits in the distance
/// tables; generalisation transfers in their own table; fold fits only counted); `versus` is the model raw SA is compared with.
/// Models are ordered SA, SB, SC, SD, then the others alphabetically.
/// `alpha` (in (0, 0.5]) is the level at which corrected p-values are called significant and of the
/// critical difference; intervals stay 95%.
Report build_report(const std::vector<archive::RunSummary>& runs, const std::string& versus = "SC",
                    double alpha = kSignificance);

/// A warning when the runs were computed on more than one CPU model ("report: the runs were
/// computed on 2 CPU models: … (hosts …); results are bit-identical only on identical nodes"),
/// empty otherwise. Runs that do not record their CPU (format 1) are not counted.
std::string mixed_nodes_warning(const std::vector<archive::RunSummary>& runs);

/// The hand speed profiles (core/speed_profile.hpp) of the paper's Fig. 5: per training set with
/// per-motion fits of SA and of `versus` under optimiser `ik` (single-synthesis runs), the
/// correlation of each model's profile with the captured one over the whole motion and the peak
/// of the first sub-movement (the reach: up to the frame the second target begins).
struct SpeedProfiles {
  struct Row {
    std::string training_set, model, motion_id, target;
    double correlation = 0;            ///< with the captured profile
    SpeedPeak peak, captured_peak;     ///< of the reach
    Eigen::VectorXd speed, captured;   ///< m/s per frame
    double rate_hz = 100.0;
  };
  std::string versus, ik;
  std::vector<Row> rows;  ///< SA then `versus` for each training set, sets sorted
  int motions = 0;        ///< training sets with both models
  int closer = 0;         ///< of which `versus` correlates better with the captured profile than SA
};
SpeedProfiles speed_profiles(const archive::ArchiveReader& archive, const std::string& ik, const std::string& versus);

/// speed_profiles.csv: one row per training set and model (numbers exact, SI units).
void write_speed_table_csv(std::ostream& out, const SpeedProfiles& profiles);
/// speed_series.csv: the profiles themselves, one row per training set, curve and frame
/// (curve = captured or the model), for the figures.
void write_speed_series_csv(std::ostream& out, const SpeedProfiles& profiles);
/// The summary lines ("speed profiles: SC closer to the captured profile than SA in 13 of 14 motions").
void write_speed_summary(std::ostream& out, const SpeedProfiles& profiles);

/// Speed-profile fidelity per model (core/speed_profile.hpp), over every successful fit's
/// syntheses: the reach's peak (the first sub-movement, as in SpeedProfiles) against the captured
/// one's, the correlation of the whole profiles, and the speed error mean_f |v_syn − v_cap|.
/// A fit with a speed weight w is its own row, model "MODEL+wW" (as in every report table).
struct SpeedFidelity {
  std::string model, ik, searcher;
  /// Whose syntheses: "fitted" (the fits' own motions) or a generalisation scheme
  /// ("leave_one_target_out": the transfers, i.e. held-out motions).
  std::string reaches = "fitted";
  int motions = 0;                  ///< syntheses measured
  double peak_time_error = 0;       ///< mean of (synthesised − captured) peak time, s
  double peak_time_abs_error = 0;   ///< mean |…|, s
  double peak_speed_abs_error = 0;  ///< mean |synthesised − captured| peak speed, m/s
  double correlation = 0;           ///< mean correlation with the captured profile (finite ones)
  double speed_error = 0;           ///< mean of mean_f |v_syn − v_cap|, m/s
  double distance = 0;              ///< mean distance of those syntheses, m
  /// Medians over the training sets (each set valued as the mean over its syntheses) with their
  /// 95% percentile-bootstrap intervals (stats::bootstrap_median, kBootstrapResamples, seed
  /// kBootstrapSeed): |peak time error| in s and |peak speed error| relative to the captured peak.
  int sets = 0;
  stats::Interval median_peak_time_abs_error, median_peak_speed_rel_error;
  /// On the Pareto front of (distance, median |peak time error|) among the rows of the same
  /// reaches, optimiser and searcher: no other row is at least as good in both and better in one.
  bool pareto = false;
};
/// Rows for the fits (reaches "fitted") and, in a generalisation study, for each scheme's transfers.
std::vector<SpeedFidelity> speed_fidelity(const archive::ArchiveReader& archive);
void write_speed_fidelity_text(std::ostream& out, const std::vector<SpeedFidelity>& rows);
void write_speed_fidelity_csv(std::ostream& out, const std::vector<SpeedFidelity>& rows);

// A run's model as the report tables name it: model_label (study/axes.hpp), "SC+w0.1".

void write_report_text(std::ostream& out, const Report& report);
void write_report_csv(std::ostream& out, const Report& report);
void write_report_json(std::ostream& out, const Report& report);

}  // namespace synergy::study
