// RunRecord: everything the archive stores about one run of a sweep, in plain structs that a
// search or sweep fills from its Summary: the cell it belongs to, status, why the search stopped,
// the best parameters and distance, the per-generation history, and, per captured motion it was
// fitted on, everything an independent implementation needs to recompute the synthesised motion
// (chain arrays, Θ0, task, optimiser and controller options, model, frames) plus that motion.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string_view>
#include <string>
#include <vector>

#include <synergy/core/chain.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/motion.hpp>
#include <synergy/core/tabulated_model.hpp>

namespace synergy::archive {

/// What a run is in its study: an ordinary fit, a generalisation study's fold fit, or a transfer
/// (another run's parameters scored on a held-out motion; study/generalise.hpp).
enum class RunRole { Fit, Fold, Transfer };
std::string_view run_role_name(RunRole role);  ///< "fit", "fold", "transfer"
std::optional<RunRole> parse_run_role(std::string_view name);

/// Where a generalisation run's parameters come from (empty for an ordinary fit).
struct TransferSource {
  std::string scheme;                ///< "leave_one_target_out", "nearest_target", …
  std::string fold;                  ///< the fold's id, or the nearest source motion for the target maps
  std::string source_run;            ///< transfers: the run whose parameters are used (the nearest)
  std::vector<std::string> sources;  ///< transfers: every source run when there are several
  std::vector<double> weights;       ///< one per source, summing to 1
};

/// Where a run sits in the sweep. `extra` holds any further coordinate as text ("group" →
/// "subject 3", "pagmo_seed", …); the role and the transfer source are typed.
struct CellCoordinates {
  std::string model;         ///< synergy model name ("SA", "MB-phiC", …)
  std::string ik;            ///< IK optimiser name ("JT", …)
  std::string searcher;      ///< searcher name ("anneal", "cmaes", …)
  std::string training_set;  ///< id of the motions the run was fitted on
  std::uint64_t seed = 0;    ///< the value on the seeds axis
  RunRole role = RunRole::Fit;
  TransferSource transfer;
  std::map<std::string, std::string> extra;
};

enum class RunStatus { Ok, Failed };
std::string_view run_status_name(RunStatus status);

/// One generation (iteration) of a searcher. Distances in metres; step_size in the searcher's
/// parameter units (NaN where the searcher has none); acceptance_rate in [0, 1] (NaN if n/a).
struct GenerationRecord {
  std::int64_t generation = 0;
  std::int64_t evaluations = 0;  ///< cumulative objective evaluations at the end of the generation
  double best = 0.0;             ///< best distance so far
  double mean = 0.0;             ///< mean distance of the generation's population or proposals
  double worst = 0.0;            ///< worst distance of the generation
  double acceptance_rate = 0.0;
  double step_size = 0.0;
};

/// A chain as plain arrays (what an independent implementation reads) plus core::format_chain's
/// text. Joint j has dofs with dof_joint[k] == j, in order.
struct ChainRecord {
  std::string name;
  std::vector<std::string> joint_names;
  std::vector<std::string> joint_roles;        ///< core role names ("shoulder", …)
  std::vector<Eigen::Vector3d> joint_offsets;  ///< metres, parent frame
  std::vector<std::int64_t> dof_joint;         ///< joint index of each DoF
  std::vector<std::string> dof_names;
  std::vector<Eigen::Vector3d> dof_axes;                 ///< unit axes in the joint frame
  std::vector<double> dof_lower, dof_upper;              ///< radians
  Eigen::Vector3d end_offset = Eigen::Vector3d::Zero();  ///< metres, last joint frame
  std::string text;                                      ///< core::format_chain(chain)
};

ChainRecord chain_record(const Chain& chain);
/// Rebuilds the chain from the arrays (not the text); throws ChainError / InputError.
Chain rebuild_chain(const ChainRecord& record);

/// One synthesis of a run: the run's best parameters applied to one captured motion's task.
struct SynthesisRecord {
  std::string motion_id;  ///< the captured motion, stored once under /motions/<id>
  ChainRecord chain;
  Eigen::VectorXd theta0;   ///< Θ0, radians
  Task task;                ///< targets (m) and begin frames
  int frames = 0;           ///< N: scoring-mode frame count (the captured motion's)
  double rate_hz = 100.0;   ///< the frame rate it was synthesised at (the captured motion's), Hz
  double distance = 0.0;    ///< d(synthesised, captured), metres
  std::string stop_reason;  ///< core stop_reason_name of the synthesis
  int held_from_frame = -1;
  double final_error = 0.0;  ///< metres
  /// The synthesised motion (positions per role and frame, Θ per frame) at rate_hz.
  Motion motion;
  /// For a model computed by callbacks (a Python model): the M and φ tables it applied, so the
  /// synthesis replays where that model is not registered (core/tabulated_model.hpp).
  std::optional<ModelTables> model_tables;
};

/// What a run was made from (docs/archive.md, "Fingerprints"): the SHA-256 of the study's resolved
/// run settings as its searcher sees them, and the SHA-256 of the captures its training group
/// read, each as 64 lowercase hex digits. Both empty for runs written before fingerprints and for
/// runs made outside a study. A resume takes a committed run only when its fingerprint is the one
/// the study gives it now.
struct Fingerprint {
  std::string settings, data;
  bool empty() const { return settings.empty() && data.empty(); }
  /// "SETTINGS DATA" (as the run file's integrity record holds it), empty when empty().
  std::string text() const { return empty() ? std::string() : settings + " " + data; }
  /// The inverse of text(); an empty or malformed text gives an empty fingerprint.
  static Fingerprint parse(const std::string& text);
  bool operator==(const Fingerprint&) const = default;
};

/// Everything one run stores.
struct RunRecord {
  std::string run_id;  ///< unique in the study; letters, digits and ". _ - +" only
  CellCoordinates cell;
  RunStatus status = RunStatus::Ok;
  std::string message;      ///< why it failed, or a searcher's note
  std::string stop_reason;  ///< why the search stopped ("budget", "converged", …)
  double wall_time_s = 0.0;
  std::int64_t evaluations = 0;

  std::string model;  ///< synergy model name, as make_synergy_model takes it
  Eigen::VectorXd best_parameters;
  std::vector<std::string> parameter_names;
  Eigen::VectorXd parameter_lower, parameter_upper;
  double best_distance = 0.0;  ///< metres (the objective; mean over syntheses for a group fit)

  std::vector<GenerationRecord> history;

  std::string ik;  ///< IK optimiser name, as make_ik_optimiser takes it
  IkOptions ik_options;
  /// The controller options every synthesis shares; each synthesis has its own rate (rate_hz).
  ControllerOptions controller;

  // Where and how the run was computed (archive format 2).
  std::string host;                   ///< host that computed it
  std::string cpu;                    ///< that host's CPU model (cpu_model()), empty when unknown
  int rank = -1;                      ///< MPI rank, −1 outside MPI
  std::string evaluation = "scalar";  ///< how the search evaluated: "scalar" or "batched"
  // A batched search (evaluation "batched"; written only then): the instruction set and lanes per
  // batch that evaluated it, and the best score as the batched path computed it (the mean over
  // training motions). best_distance is then the stored syntheses' mean, re-synthesised by the
  // scalar path, which replay reproduces exactly; the two differ by rounding.
  std::string simd_isa;                                               ///< "avx512", "avx2", "generic"
  int batch_lanes = 0;                                                ///< vectors per batch
  double search_distance = std::numeric_limits<double>::quiet_NaN();  ///< metres
  /// Run ids whose best parameters seeded the search (nested warm starts, comma-separated, the
  /// richest first), empty when it started cold.
  std::string warm_start;
  Fingerprint fingerprint;  ///< attributes fingerprint_settings and fingerprint_data, when not empty
  // The speed-aware objective (written only when speed_weight > 0): J = d + w·e was searched;
  // best_distance is then d, the stored syntheses' mean distance, and these keep the rest.
  double speed_weight = 0.0;                                          ///< w, seconds
  double objective = std::numeric_limits<double>::quiet_NaN();        ///< J at the best, mean over motions (m)
  double speed_error = std::numeric_limits<double>::quiet_NaN();      ///< e, mean over syntheses (m/s)

  std::vector<SynthesisRecord> syntheses;
};

/// The run ids of a comma-separated list (RunRecord::warm_start); empty for "".
std::vector<std::string> split_ids(const std::string& list);
/// Empty when `id` is a valid run or motion id, otherwise the reason.
std::string validate_id(const std::string& id);
/// `text` with every character an id does not accept replaced by '_'.
std::string sanitize_id(std::string text);

/// Empty when the record is self-consistent (valid id, sizes of parameters, history, syntheses).
std::string validate(const RunRecord& run);

/// A captured motion stored once under /motions/<id>.
struct ReferenceMotion {
  std::string id;
  Motion motion;
};

}  // namespace synergy::archive
