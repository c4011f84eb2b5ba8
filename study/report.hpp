// The paper's tables from an archive: average, minimum and maximum distance per model and per
// optimiser, and reductions 1 − mean(B)/mean(A) in percent (raw SA against a chosen model per
// optimiser, and each model against the previous one). Means for a reduction are taken over the
// training sets both sides have, so unequal coverage never biases a comparison.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include <synergy/core/speed_profile.hpp>
#include <synergy/io/archive.hpp>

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
  std::string ik;
  int paired = 0;        ///< training sets in both
  double mean_from = 0, mean_to = 0;  ///< metres
  double percent = 0;    ///< 100·(1 − mean_to/mean_from)
};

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
};

struct Report {
  std::vector<DistanceStats> cells;       ///< per (model, ik, searcher)
  std::vector<Reduction> raw_vs_model;    ///< per optimiser: SA against `versus`
  std::vector<Reduction> model_sequence;  ///< per optimiser and searcher: each model against the previous
  std::vector<TransferStats> transfers;   ///< per (scheme, model, ik, searcher)
  int runs = 0, failed = 0;
  int fold_fits = 0;  ///< generalisation fold fits (not in the tables above)
};

/// Builds the report from every run of the archive (per-motion and group fits in the distance
/// tables; generalisation transfers in their own table; fold fits only counted); `versus` is the model raw SA is compared with.
/// Models are ordered SA, SB, SC, SD, then the others alphabetically.
Report build_report(const std::vector<io::RunSummary>& runs, const std::string& versus = "SC");

/// A warning when the runs were computed on more than one CPU model ("report: the runs were
/// computed on 2 CPU models: … (hosts …); results are bit-identical only on identical nodes"),
/// empty otherwise. Runs that do not record their CPU (format 1) are not counted.
std::string mixed_nodes_warning(const std::vector<io::RunSummary>& runs);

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
SpeedProfiles speed_profiles(const io::ArchiveReader& archive, const std::string& ik, const std::string& versus);

/// speed_profiles.csv: one row per training set and model (numbers exact, SI units).
void write_speed_table_csv(std::ostream& out, const SpeedProfiles& profiles);
/// speed_series.csv: the profiles themselves, one row per training set, curve and frame
/// (curve = captured or the model), for the figures.
void write_speed_series_csv(std::ostream& out, const SpeedProfiles& profiles);
/// The summary lines ("speed profiles: SC closer to the captured profile than SA in 13 of 14 motions").
void write_speed_summary(std::ostream& out, const SpeedProfiles& profiles);

void write_report_text(std::ostream& out, const Report& report);
void write_report_csv(std::ostream& out, const Report& report);
void write_report_json(std::ostream& out, const Report& report);

}  // namespace synergy::study
