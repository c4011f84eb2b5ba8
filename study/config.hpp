// Study files: a TOML description of a sweep (motion sources and selections, grouping, sweep axes,
// searcher options and budget, seeds, output), and their resolution into training groups of
// captured motions retargeted onto the synthesis arm. Paths are relative to the study file; the
// data root can be overridden (--data-root). Every unknown key or bad value is an IoError naming
// the file, the line and the key. Format reference: docs/study.md.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <synergy/core/chain.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/core/options.hpp>
#include <synergy/io/data_root.hpp>
#include <synergy/io/capture_format.hpp>
#include <synergy/prep/retarget.hpp>
#include <synergy/search/objective.hpp>
#include <synergy/study/axes.hpp>

namespace synergy::study {

/// Which motions of a source to keep (io/capture_format.hpp: which keys each format takes).
using MotionSelection = io::MotionSelection;

/// One [[sources]] entry.
struct MotionSource {
  std::string format;    ///< a registered capture format (io/capture_format.hpp): "hugmp", "bvh", …
  std::string path;      ///< resolved path (file or folder)
  std::string skeleton;  ///< ASF for AMC files (empty: found beside them)
  bool right_arm = true;
  MotionSelection select;
  /// The `options` table: values of the format's options (io::CaptureFormat::options), checked
  /// against their descriptions when the study is read.
  OptionValues format_options;
  long line = 0;         ///< line of the entry in the study file
  /// Format "memory": motions handed over in memory (the Python package's fit of loaded
  /// motions), used instead of reading `path`, which then only names them in messages.
  std::shared_ptr<const std::vector<Motion>> motions;
};

enum class Grouping { Motion, Subject, Target, All };
std::string_view grouping_name(Grouping grouping);

/// [fit] warm_start: "none" (every fit starts cold) or "nested": a fit of a model that contains
/// another model of the study (SynergyModel::embed: SB ⊇ SA, SD ⊇ SC, MF ⊇ MB, …) starts with the
/// smaller fits' best parameters of the same training set, optimiser, searcher and seed in its first
/// generation, so it is never worse than they are; the smaller fits run first.
enum class WarmStart { None, Nested };
std::string_view warm_start_name(WarmStart warm_start);

/// Generalisation schemes of a [generalise] table (docs/study.md): how parameters fitted on some
/// motions are transferred to held-out ones.
enum class TransferScheme {
  LeaveOneTargetOut,   ///< per subject and target T: fit on the subject's other targets, score on T
  LeaveOneSubjectOut,  ///< per target T and subject s: fit on the other subjects' reaches to T, score s's
  NearestTarget,       ///< per motion: the per-motion fit of the same subject's nearest other target
  InterpolatedTarget,  ///< per motion: inverse-distance-weighted mean of the same subject's
                       ///< per-motion fits at the other targets (weights 1/d², d between targets)
};
std::string_view transfer_scheme_name(TransferScheme scheme);
std::vector<TransferScheme> transfer_schemes();

/// Searcher options from the [searcher.NAME] tables: searcher name → its option values, checked
/// against the searcher's registration (search/searcher.hpp) when the study is read.
using SearcherOptionMap = std::map<std::string, OptionValues>;

struct StudyConfig {
  std::string name;
  std::string file;      ///< the study file (as given)
  std::string text;      ///< the study file verbatim
  std::string base_dir;  ///< folder of the study file
  std::string data_root; ///< where source paths are resolved
  /// Which step of io/data_root.hpp's order chose data_root: "--data-root" (or the caller's name for
  /// it), "SYNERGY_DATA", "SYNERGY_MOCAP_DIR", "[data] root" or "study folder".
  std::string data_root_origin;
  std::uint64_t seed = 1;
  std::string output;    ///< resolved archive path
  std::vector<MotionSource> sources;
  Grouping grouping = Grouping::Motion;
  std::vector<std::string> models{"SA", "SC"};
  std::vector<std::string> iks{"JT"};
  std::vector<std::string> searchers{search::kDefaultSearcher};
  std::vector<std::uint64_t> seeds{1};
  std::int64_t budget = 3000;  ///< evaluations per fit
  int population = 0;          ///< 0 = the searcher's default
  /// How the fits evaluate: batched (SIMD lanes, where the model and optimiser allow) or scalar.
  search::Evaluation evaluation = search::Evaluation::Batched;
  WarmStart warm_start = WarmStart::None;  ///< nested warm starts between models that contain each other
  /// [fit] speed_weight: w (s) of the speed-aware objective J = d + w·mean_f |v_syn − v_cap|, a
  /// shorthand for [sweep] speed_weights = [w]; 0 = the paper's distance alone.
  double speed_weight = 0.0;
  /// [sweep] speed_weights: an axis; a cell's run id gets ".wW" unless W = 0.
  std::vector<double> speed_weights{0.0};
  /// [sweep] values of the axes registered with register_sweep_axis (study/axes.hpp), by key; an
  /// axis the study does not set is absent (its defaults). The built-in axes are the fields above.
  std::map<std::string, std::vector<AxisValue>> axis_values;
  SearcherOptionMap searcher_options;
  /// [generalise] schemes; empty = a plain sweep. A generalisation study fits per motion.
  std::vector<TransferScheme> generalise;
  /// Evaluations of a fold fit per training motion (0 = the [fit] budget): a fold fit on n
  /// motions gets n times this, so every candidate gets as many scores as in a per-motion fit.
  std::int64_t fold_budget_per_motion = 0;
  IkOptions ik;
  ControllerOptions controller;
  ArmDimensions arm_defaults;  ///< defaults for lengths a source cannot measure
  prep::RetargetOptions retarget;

  /// `synergy fit` only (not in study files): a fixed synthesis chain instead of one per group from
  /// its motions' median lengths, fixed targets instead of each motion's task, and a fixed initial
  /// posture instead of the fitted Θ0.
  std::shared_ptr<const Chain> fixed_chain;
  std::vector<Eigen::Vector3d> fixed_targets;
  std::optional<VectorQ> fixed_theta0;

  /// Command-line overrides and resume extensions, recorded as comments in resolved_toml()
  /// ("--budget 3000", "resumed 2026-12-15T04:50:00Z: added cells …").
  std::vector<std::string> overrides;

  /// The configuration after defaults and path resolution, as TOML (stored in archives), with the
  /// overrides as comment lines.
  std::string resolved_toml() const;

  /// Empty when the [fit] settings are within their ranges (describe_options below).
  std::string validate() const;

  /// Everything that decides how a run is made, as "table.key" → value: the master seed, the
  /// sources and their selections (paths relative to the data root), [fit], [generalise],
  /// [searcher.*], [ik], [controller] and [arm]. Not the study's name, output or data root, and not
  /// the [sweep] axes, whose values only add or remove cells.
  std::map<std::string, std::string> run_settings() const;
};

/// Empty when `current` makes every run as `recorded` did (equal run_settings), otherwise the
/// first difference: "fit.budget: 3000 in the archive, 4000 now".
std::string run_settings_change(const StudyConfig& recorded, const StudyConfig& current);

/// The run settings a run of `searcher` is made under, one "table.key = value" line each in key
/// order (run_settings without the options of the other searchers): what the settings half of a
/// run's fingerprint hashes (study/fingerprint.hpp).
std::string run_settings_text(const StudyConfig& study, const std::string& searcher);

/// A study's own options, its [fit] table (core/options.hpp): the fit settings every cell shares.
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, StudyConfig>
void describe_options(V& v, O& c) {
  static constexpr const char* groupings[] = {"motion", "subject", "target", "all"};
  v.choice(c.grouping, {"grouping", "", "which motions are fitted together: each alone, per subject, per target, or all"},
           groupings);
  v.integer(c.budget, {"budget", "evaluations", "evaluations per training motion: a fit on n motions gets n times this",
                       Range::closed(1, 1e9)});
  v.integer(c.population, {"population", "", "population size of every searcher (0: each searcher's own option)",
                           Range::closed(0, 100000)});
  static constexpr const char* evaluations[] = {"scalar", "batched"};
  v.choice(c.evaluation, {"evaluation", "",
                          "batched: several parameter vectors per SIMD batch where the model and optimiser allow "
                          "(same values up to rounding, several times faster); scalar: one at a time"},
           evaluations);
  v.real(c.speed_weight, {"speed_weight", "s",
                           "w of the speed-aware objective J = d + w·mean|v_syn − v_cap| (hand speed profiles); "
                           "0: the distance alone; [sweep] speed_weights for several",
                           Range::closed(0, 1000)});
  static constexpr const char* warm_starts[] = {"none", "nested"};
  v.choice(c.warm_start, {"warm_start", "",
                          "nested: a model that contains another of the study's models (SB ⊇ SA, SD ⊇ SC, MF ⊇ MB) "
                          "starts from that fit's best, so it is never worse on its training motions; none: cold starts"},
           warm_starts);
}

/// Parses a study. `file` names it in errors and anchors relative paths; `data_root` (if not
/// empty) replaces the file's [data] root. Throws IoError "file:line: key: problem".
StudyConfig parse_study(const std::string& text, const std::string& file, const std::string& data_root = "");
StudyConfig read_study(const std::string& path, const std::string& data_root = "");
/// The same with a data root chosen by io::data_root_override (empty path: the study's own), whose
/// origin is recorded in data_root_origin: what `synergy sweep` and the Python package read. A
/// root from the environment replaces only a [data] root whose folder does not exist.
StudyConfig parse_study(const std::string& text, const std::string& file, const io::DataRoot& root);
StudyConfig read_study(const std::string& path, const io::DataRoot& root);
/// A configuration an archive recorded (its resolved_toml()): parse_study, except that a key the
/// program that wrote it did not have yet takes the value that program used, not today's default
/// ([fit] evaluation: archives written before it existed were evaluated by the scalar path).
StudyConfig parse_recorded_study(const std::string& text, const std::string& file);

}  // namespace synergy::study
