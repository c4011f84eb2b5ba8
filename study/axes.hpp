// The sweep's axes, listed once: each is a registration (its [sweep] key, the kind and check of
// its values, its default, its run-id fragment, whether it splits warm-start groups, what it
// changes in a fit and where the archive keeps it), and everything that needs a cell's
// coordinates loops over that list: the study reader and its resolved TOML, the cells and their
// run ids, the archive's cell/ group, the nesting groups of warm starts, generalisation's pairing
// of fits, resume's record of added cells, the report's keys and the Python tables.
//
// The built-in axes, in their order (models outermost, seeds innermost): models, ik, searchers,
// speed_weights, seeds. An axis registered with register_sweep_axis goes before seeds; at its
// default value it is left out of run ids, so studies that do not use it keep their run ids and
// random streams (docs/extending.md, "A sweep axis").
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <synergy/core/controller.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/archive/archive_layout.hpp>

namespace synergy::study {

struct StudyConfig;

/// One value on an axis: its text (as run ids, the archive and the resolved TOML write it) and,
/// on a numeric axis, its number.
struct AxisValue {
  std::string text;
  double real = 0.0;         ///< AxisKind::Reals
  std::int64_t integer = 0;  ///< AxisKind::Integers
  bool operator==(const AxisValue& o) const { return text == o.text; }
};

/// What a cell fits besides its training group: one value per axis (in sweep_axes() order) and
/// what those values set, filled in by the axes' `apply` over the study's own settings.
struct SweepPoint {
  std::vector<AxisValue> values;
  std::string model, ik, searcher;
  std::uint64_t seed = 0;        ///< the value on the seeds axis
  double speed_weight = 0.0;     ///< w (s) of the speed-aware objective; 0: the distance alone
  IkOptions ik_options;          ///< the study's [ik], as the axes leave it
  ControllerOptions controller;  ///< the study's [controller], as the axes leave it

  /// The run-id part: the axes' fragments joined by '.' ("SC.JT.anneal_adaptive.w0.1.s1"); an
  /// axis at its default (SweepAxis::id_default) adds nothing.
  std::string id() const;
  /// The values of the axes that split warm-start groups, joined: two cells of one training group
  /// nest only when their keys are equal (same optimiser, searcher, speed weight, seed, …).
  std::string nesting_key() const;
};

enum class AxisKind { Names, Integers, Reals };

struct SweepAxis {
  std::string key;        ///< the [sweep] key: "models", "speed_weights"
  std::string attribute;  ///< one value's name: the archive's cell attribute, a Python column ("model")
  std::string help;       ///< one line for docs and errors
  AxisKind kind = AxisKind::Names;
  double lo = 0.0, hi = 0.0;  ///< AxisKind::Reals: the closed range of its values
  std::int64_t integer_lo = 0, integer_hi = 0;  ///< AxisKind::Integers: the closed range
  std::string unit;           ///< a numeric axis's unit, in messages ("seconds")
  /// Names: "" when the value is valid, else why not (a registry's message).
  std::function<std::string(const std::string&)> check;
  std::vector<std::string> defaults;  ///< the values when the study leaves the key out (texts)
  /// The value at which the axis is left out of run ids (and of the resolved TOML when it is the
  /// axis's only value); empty: always in the id.
  std::string id_default;
  std::string id_prefix;  ///< before the value in the run id: "w" for weights ("w0.1"), "s" for seeds
  /// false only for the axis that warm starts run across (models): cells that differ in it nest.
  bool splits_warm_start = true;
  /// Whether a value other than id_default joins the report's model label ("SC+w0.1"): true for
  /// every axis but the report's own columns (model, ik, searcher) and the seeds it aggregates.
  bool labels_model = true;
  /// What a value changes in a cell's fit.
  std::function<void(const AxisValue&, SweepPoint&)> apply;
  /// Writes a value into the archive's coordinates of a cell; unset: `extra[attribute]`.
  std::function<void(const AxisValue&, archive::CellCoordinates&)> record;
  /// The value a stored run has on the axis; unset: `extra[attribute]`, id_default when absent
  /// (a run from before the axis existed).
  std::function<std::string(const archive::RunSummary&)> archived;
  /// Where the study keeps the axis's values; unset: StudyConfig::axis_values[key].
  std::function<std::vector<AxisValue>(const StudyConfig&)> get;
  std::function<void(StudyConfig&, const std::vector<AxisValue>&)> set;
};

/// Registers an axis (before seeds, after the axes registered earlier). Throws InputError for an
/// empty or taken key or attribute, no `apply`, no default, or a default its own check refuses.
void register_sweep_axis(SweepAxis axis);
/// Removes a registered axis (tests, plug-ins that unload); false when none has that key. The
/// built-in axes cannot be removed (InputError).
bool unregister_sweep_axis(const std::string& key);
/// Every axis, in sweep order.
const std::vector<SweepAxis>& sweep_axes();
/// The axis of [sweep] key `key`; nullptr when none.
const SweepAxis* find_sweep_axis(const std::string& key);

/// The value of `text` on `axis` (numbers parsed; the text canonical: "0.10" → "0.1"). Throws
/// InputError naming the key when the text is not a value of the axis (kind, range, check).
AxisValue axis_value(const SweepAxis& axis, const std::string& text);
/// The study's values on `axis` (its defaults when the study does not set it).
std::vector<AxisValue> axis_values(const StudyConfig& study, const SweepAxis& axis);

/// The axes' points in the study's order (the first axis outermost): the one enumeration that
/// planning, generalisation and resume use.
std::vector<SweepPoint> sweep_points(const StudyConfig& study);
template <class F>
void for_each_point(const StudyConfig& study, F&& f) {
  for (const SweepPoint& p : sweep_points(study)) f(p);
}

/// The archive coordinates of a point: every axis's value written by its `record`.
void record_point(const SweepPoint& point, archive::CellCoordinates& cell);

/// The value a stored run has on `axis` (its `archived`, else `extra[attribute]`, else id_default).
std::string archived_value(const SweepAxis& axis, const archive::RunSummary& run);

/// The report's name for a run's model: the model, then "+FRAGMENT" for each axis that labels
/// models and is not at its default ("SC+w0.1").
std::string model_label(const archive::RunSummary& run);

}  // namespace synergy::study
