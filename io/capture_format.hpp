// Capture formats and their name registry: a format is its reader plus one registration that says
// how to recognise its files (extensions, a content sniff where several formats share one), how
// to load a file or a folder into motions, and which study selection keys it honours. Everything
// that reads captures (load_any_motion, `synergy inspect`/`convert`/`fit`, study sources
// `format = "NAME"`, Python's synergy.load) finds formats here. Built in (io/capture_format.cpp):
//   "bvh"  BVH        "amc"  Acclaim ASF/AMC    "csv"  synergy's motion CSV (io/motion_csv.hpp)
//   "hugmp"  HuG-MP joint angles (io/hugmp.hpp)  "synthetic"  the bundled synthetic set
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <synergy/core/motion.hpp>
#include <synergy/core/options.hpp>
#include <synergy/core/task.hpp>
#include <synergy/io/load_motion.hpp>

namespace synergy::io {

/// Which motions of a study source to keep; empty lists match everything. `subjects` and `limit`
/// apply to every format; the other keys only to formats that list them in selection_keys.
struct MotionSelection {
  std::vector<std::string> subjects;   ///< "S01", "P02", "bd", …
  std::vector<int> tasks;              ///< HuG-MP task numbers
  std::vector<int> repetitions;        ///< HuG-MP repetition rows (1-based)
  std::vector<int> motion_ids;         ///< HuG-MP motion ids (of the reach when pairing)
  std::vector<std::string> kinds;      ///< "reach", "return", …
  std::vector<std::string> targets;    ///< end posture / target codes ("1".."12", "R")
  bool pair_with_return = false;       ///< HuG-MP: each reach with the return after it, task [target, rest]
  std::string segment = "all";         ///< speed-segmented sources: "all", "reach" (first reach only)
  int limit = 0;                       ///< keep the first N after selection (0 = all)
};

/// The selection keys a format may list (MotionSelection's fields, as study files name them),
/// besides `subjects` and `limit`, which every format takes.
std::vector<std::string> selection_key_names();

/// What a study source asks of its format.
struct SourceRequest {
  std::string path;       ///< a file, or a folder where the format reads folders
  LoadOptions options;    ///< the arm's side, the AMC's skeleton
  MotionSelection select;
};

/// One motion a format loaded for a study source.
struct SourceMotion {
  Motion motion;
  /// The format's own segmentation (the synthetic set's reach and return); nullopt: the study
  /// finds the task from the motion's tags or its hand speed (prep/segmentation.hpp).
  std::optional<Task> task;
  std::string subject;  ///< what `subjects` and [fit] grouping = "subject" see
  std::string target;   ///< what grouping = "target" sees; empty: "all" ("reach" for segment = "reach")
  std::string file;     ///< the file it came from (segment = "reach" reads its skeleton capture again)
};

/// A format's registration.
struct CaptureFormat {
  std::string summary;                  ///< one line, for listings
  /// Lower-case extensions with their dot (".bvh"): how a file is recognised, and which files of
  /// a folder source are read.
  std::vector<std::string> extensions;
  /// For an extension several formats share (".csv"): true when the file's first 4096 characters
  /// are this format. Empty: the extension alone decides.
  std::function<bool(std::string_view head)> sniff;
  /// Every arm motion of one file (load_any_motion, `synergy inspect`/`convert`). Required.
  std::function<std::vector<Motion>(const std::string& path, const LoadOptions& options)> read;
  /// A study source's motions with their selection applied (the keys in selection_keys; the
  /// study applies `subjects` and `limit` after). Empty: every file of a folder with one of the
  /// extensions (sorted), or the one file, through `read`, with the subject from the "subject"
  /// tag or the file name (HDM_<actor>_…) and no task.
  std::function<std::vector<SourceMotion>(const SourceRequest& request)> load_source;
  /// A skeleton-based file (BVH, AMC with its ASF) and the arm found in it; empty for formats
  /// without a skeleton. load_capture and segment = "reach" use it.
  std::function<LoadedCapture(const std::string& path, const LoadOptions& options)> capture;
  /// The selection keys (selection_key_names()) a study source of this format may set; the study
  /// reader refuses the others (naming the file, line and key) when they select anything.
  std::vector<std::string> selection_keys;
  /// For motions without a task: true when a motion whose hand speed shows no reach is an error
  /// (a file made for fitting, like the motion CSV); false when it is skipped (a clip of a larger
  /// capture, like a BVH take).
  bool require_reach = false;
  /// The format's options (core/options.hpp, e.g. option_specs<HugmpOptions>()): what a study
  /// source's `options` table and `--format-option` may set; `read` and `load_source` find the
  /// values in LoadOptions::format_options, names already checked against these.
  std::vector<OptionSpec> options;
};

/// Registers (or replaces) the format `name` (the study file's `format = "NAME"`). Throws
/// InputError for an empty name, no `read`, an extension without its dot or an unknown
/// selection key.
void register_capture_format(const std::string& name, CaptureFormat format);
/// Removes a registered format; false when there was none.
bool unregister_capture_format(const std::string& name);
/// Every registered name, built-ins included, sorted.
std::vector<std::string> capture_format_names();
/// The registration of `name`; throws InputError listing the known names when unknown.
CaptureFormat capture_format(std::string_view name);

/// Throws InputError "NAME: KEY: unknown option (known: …)" for a value `format` does not describe.
void check_format_options(const std::string& name, const CaptureFormat& format, const OptionValues& values);

/// A study source's motions: the format's load_source, or the default one (see load_source).
/// Throws InputError for an unknown format, IoError from the reader.
std::vector<SourceMotion> load_source_motions(const std::string& format, const SourceRequest& request);

/// The subject of a motion read from `path`: its "subject" tag, else the actor of an HDM05 file
/// name (HDM_<actor>_<class>_…: the part between the stem's first two underscores), else the
/// file's stem.
std::string subject_from_file(const Motion& motion, const std::string& path);

}  // namespace synergy::io
