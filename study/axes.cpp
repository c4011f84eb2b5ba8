#include <synergy/study/axes.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>

#include <synergy/core/errors.hpp>
#include <synergy/core/registry.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/core/validation.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/config.hpp>

namespace synergy::study {
namespace {

std::string unknown_name(const std::string& name, const std::vector<std::string>& known, const char* what) {
  if (std::find(known.begin(), known.end(), name) != known.end()) return {};
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  return std::string("unknown ") + what + " '" + name + "' (known: " + list + ")";
}

AxisValue name_value(const std::string& s) { return {s, 0.0, 0}; }
AxisValue real_value(double w) { return {exact_number(w == 0 ? 0.0 : w), w == 0 ? 0.0 : w, 0}; }
AxisValue seed_value(std::uint64_t s) { return {std::to_string(s), 0.0, static_cast<std::int64_t>(s)}; }

template <class T, class F>
std::vector<AxisValue> values_of(const std::vector<T>& v, F make) {
  std::vector<AxisValue> out;
  for (const T& x : v) out.push_back(make(x));
  return out;
}

std::vector<std::string> texts(const std::vector<AxisValue>& v) {
  std::vector<std::string> out;
  for (const AxisValue& x : v) out.push_back(x.text);
  return out;
}

/// [sweep] models: synergy models, the axis nested warm starts run across.
SweepAxis models_axis() {
  SweepAxis a;
  a.key = "models";
  a.attribute = "model";
  a.help = "synergy models (core/synergy_model.hpp: SA..SD, any GAIN-TIME pair, registered ones)";
  a.check = [](const std::string& name) -> std::string {
    try {
      make_synergy_model(name);
    } catch (const InputError& e) {
      return e.what();
    }
    return {};
  };
  a.defaults = {"SA", "SC"};
  a.splits_warm_start = false;  // nested warm starts run from one model to a larger one
  a.labels_model = false;
  a.apply = [](const AxisValue& v, SweepPoint& p) { p.model = v.text; };
  a.record = [](const AxisValue& v, archive::CellCoordinates& c) { c.model = v.text; };
  a.archived = [](const archive::RunSummary& r) { return r.cell.model; };
  a.get = [](const StudyConfig& s) { return values_of(s.models, name_value); };
  a.set = [](StudyConfig& s, const std::vector<AxisValue>& v) { s.models = texts(v); };
  return a;
}

/// [sweep] ik: IK optimisers.
SweepAxis ik_axis() {
  SweepAxis a;
  a.key = "ik";
  a.attribute = "ik";
  a.help = "IK optimisers (core/ik_optimiser.hpp: JT, NJT, SVD, DLS, registered ones)";
  a.check = [](const std::string& name) { return unknown_name(name, ik_optimiser_names(), "IK optimiser"); };
  a.defaults = {"JT"};
  a.labels_model = false;
  a.apply = [](const AxisValue& v, SweepPoint& p) { p.ik = v.text; };
  a.record = [](const AxisValue& v, archive::CellCoordinates& c) { c.ik = v.text; };
  a.archived = [](const archive::RunSummary& r) { return r.cell.ik; };
  a.get = [](const StudyConfig& s) { return values_of(s.iks, name_value); };
  a.set = [](StudyConfig& s, const std::vector<AxisValue>& v) { s.iks = texts(v); };
  return a;
}

/// [sweep] searchers.
SweepAxis searchers_axis() {
  SweepAxis a;
  a.key = "searchers";
  a.attribute = "searcher";
  a.help = "searchers (search/searcher.hpp), each with its [searcher.NAME] options";
  a.check = [](const std::string& name) { return unknown_name(name, search::searcher_names(), "searcher"); };
  a.defaults = {search::kDefaultSearcher};
  a.labels_model = false;
  a.apply = [](const AxisValue& v, SweepPoint& p) { p.searcher = v.text; };
  a.record = [](const AxisValue& v, archive::CellCoordinates& c) { c.searcher = v.text; };
  a.archived = [](const archive::RunSummary& r) { return r.cell.searcher; };
  a.get = [](const StudyConfig& s) { return values_of(s.searchers, name_value); };
  a.set = [](StudyConfig& s, const std::vector<AxisValue>& v) { s.searchers = texts(v); };
  return a;
}

/// [sweep] speed_weights: w of the speed-aware objective; kept in the run's speed_weight, not its cell.
SweepAxis speed_weights_axis() {
  SweepAxis a;
  a.key = "speed_weights";
  a.attribute = "speed_weight";
  a.help = "w of the speed-aware objective J = d + w·mean|v_syn − v_cap|; 0: the distance alone";
  a.kind = AxisKind::Reals;
  a.lo = 0;
  a.hi = 1000;
  a.unit = "seconds";
  a.defaults = {"0"};
  a.id_default = "0";
  a.id_prefix = "w";
  a.apply = [](const AxisValue& v, SweepPoint& p) { p.speed_weight = v.real; };
  a.record = [](const AxisValue&, archive::CellCoordinates&) {};  // the run's speed_weight (archive/run_record.hpp)
  a.archived = [](const archive::RunSummary& r) { return real_value(r.speed_weight).text; };
  a.get = [](const StudyConfig& s) { return values_of(s.speed_weights, real_value); };
  a.set = [](StudyConfig& s, const std::vector<AxisValue>& v) {
    s.speed_weights.clear();
    for (const AxisValue& x : v) s.speed_weights.push_back(x.real);
  };
  return a;
}

/// [sweep] seeds: the innermost axis, aggregated by the report.
SweepAxis seeds_axis() {
  SweepAxis a;
  a.key = "seeds";
  a.attribute = "seed";
  a.help = "values of the seeds axis: each gives the fits other random streams";
  a.kind = AxisKind::Integers;
  a.integer_lo = 0;
  a.integer_hi = std::numeric_limits<std::int64_t>::max();
  a.defaults = {"1"};
  a.id_prefix = "s";
  a.labels_model = false;  // the report aggregates over seeds
  a.apply = [](const AxisValue& v, SweepPoint& p) { p.seed = static_cast<std::uint64_t>(v.integer); };
  a.record = [](const AxisValue& v, archive::CellCoordinates& c) { c.seed = static_cast<std::uint64_t>(v.integer); };
  a.archived = [](const archive::RunSummary& r) { return std::to_string(r.cell.seed); };
  a.get = [](const StudyConfig& s) { return values_of(s.seeds, seed_value); };
  a.set = [](StudyConfig& s, const std::vector<AxisValue>& v) {
    s.seeds.clear();
    for (const AxisValue& x : v) s.seeds.push_back(static_cast<std::uint64_t>(x.integer));
  };
  return a;
}

/// The axes every study has, in sweep order.
std::vector<SweepAxis> builtin_axes() {
  return {models_axis(), ik_axis(), searchers_axis(), speed_weights_axis(), seeds_axis()};
}

std::vector<SweepAxis>& registry() {
  static std::vector<SweepAxis> axes = builtin_axes();
  return axes;
}

/// Cell attributes and coordinates the archive already uses (archive/run_record.hpp, the study's extras).
bool reserved_attribute(const std::string& name) {
  static const std::set<std::string> reserved{
      "model",  "ik",     "searcher", "training_set", "seed",    "role",       "scheme",   "fold",
      "source_run", "sources", "weights", "grouping", "group", "motions", "subject", "target",
      "pagmo_seed", "held_out", "speed_weight"};
  return reserved.count(name) > 0;
}

}  // namespace

std::string SweepPoint::id() const {
  const auto& axes = sweep_axes();
  std::string out;
  for (size_t i = 0; i < axes.size() && i < values.size(); ++i) {
    if (!axes[i].id_default.empty() && values[i].text == axes[i].id_default) continue;
    out += (out.empty() ? "" : ".") + axes[i].id_prefix + values[i].text;
  }
  return out;
}

std::string SweepPoint::nesting_key() const {
  const auto& axes = sweep_axes();
  std::string out;
  for (size_t i = 0; i < axes.size() && i < values.size(); ++i)
    if (axes[i].splits_warm_start) out += axes[i].key + "=" + values[i].text + "\n";
  return out;
}

void register_sweep_axis(SweepAxis axis) {
  const auto refuse = [&](const std::string& why) {
    throw InputError("register_sweep_axis '" + axis.key + "': " + why);
  };
  if (axis.key.empty() || axis.attribute.empty()) refuse("needs a key and an attribute");
  bool builtin_key = false;
  for (const SweepAxis& b : builtin_axes()) builtin_key = builtin_key || b.key == axis.key;
  check_registered_name("register_sweep_axis", axis.key, builtin_key);
  if (!axis.id_prefix.empty()) check_registered_name("register_sweep_axis: id_prefix", axis.id_prefix, false);
  if (find_sweep_axis(axis.key)) refuse("the [sweep] key is taken");
  for (const SweepAxis& a : sweep_axes())
    if (a.attribute == axis.attribute) refuse("the attribute '" + axis.attribute + "' is taken by axis " + a.key);
  if (reserved_attribute(axis.attribute)) refuse("'" + axis.attribute + "' is a cell attribute the archive uses");
  if (!axis.apply) refuse("needs an apply function (what a value changes in a fit)");
  if (axis.defaults.empty()) refuse("needs a default value");
  if (axis.kind == AxisKind::Reals && !(axis.lo <= axis.hi)) refuse("its range is empty");
  if (axis.kind == AxisKind::Integers && !(axis.integer_lo <= axis.integer_hi)) refuse("its range is empty");
  for (const std::string& d : axis.defaults) (void)axis_value(axis, d);
  if (axis.id_default.empty()) axis.id_default = axis.defaults.size() == 1 ? axis.defaults.front() : std::string();
  if (axis.id_default.empty()) refuse("needs id_default: the value that leaves run ids as they were");
  axis.id_default = axis_value(axis, axis.id_default).text;
  auto& axes = registry();
  axes.insert(axes.end() - 1, std::move(axis));  // before seeds, the innermost axis
}

bool unregister_sweep_axis(const std::string& key) {
  for (const SweepAxis& b : builtin_axes())
    if (b.key == key) throw InputError("unregister_sweep_axis '" + key + "': a built-in axis");
  auto& axes = registry();
  const auto it = std::find_if(axes.begin(), axes.end(), [&](const SweepAxis& a) { return a.key == key; });
  if (it == axes.end()) return false;
  axes.erase(it);
  return true;
}

const std::vector<SweepAxis>& sweep_axes() { return registry(); }

const SweepAxis* find_sweep_axis(const std::string& key) {
  for (const SweepAxis& a : sweep_axes())
    if (a.key == key) return &a;
  return nullptr;
}

AxisValue axis_value(const SweepAxis& axis, const std::string& text) {
  const auto bad = [&](const std::string& why) -> AxisValue { throw InputError("sweep." + axis.key + ": " + why); };
  const std::string unit = axis.unit.empty() ? "" : " (" + axis.unit + ")";
  switch (axis.kind) {
    case AxisKind::Names:
      if (text.empty()) return bad("an empty name");
      if (axis.check)
        if (std::string e = axis.check(text); !e.empty()) return bad(e);
      return name_value(text);
    case AxisKind::Integers: {
      std::int64_t v = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (ec != std::errc() || end != text.data() + text.size()) return bad("'" + text + "' is not an integer");
      if (v < axis.integer_lo || v > axis.integer_hi)
        return bad(text + " is outside [" + std::to_string(axis.integer_lo) + ", " + std::to_string(axis.integer_hi) +
                   "]" + unit);
      return {std::to_string(v), 0.0, v};
    }
    case AxisKind::Reals: {
      double v = 0.0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (ec != std::errc() || end != text.data() + text.size()) return bad("'" + text + "' is not a number" + unit);
      if (!(v >= axis.lo && v <= axis.hi))
        return bad(exact_number(v) + " is outside [" + exact_number(axis.lo) + ", " + exact_number(axis.hi) + "]" + unit);
      return real_value(v);
    }
  }
  return bad("unknown kind");
}

std::vector<AxisValue> axis_values(const StudyConfig& study, const SweepAxis& axis) {
  if (axis.get) return axis.get(study);
  const auto it = study.axis_values.find(axis.key);
  if (it != study.axis_values.end()) return it->second;
  std::vector<AxisValue> out;
  for (const std::string& d : axis.defaults) out.push_back(axis_value(axis, d));
  return out;
}

std::vector<SweepPoint> sweep_points(const StudyConfig& study) {
  const auto& axes = sweep_axes();
  std::vector<std::vector<AxisValue>> values;
  for (const SweepAxis& a : axes) values.push_back(axis_values(study, a));
  std::vector<SweepPoint> points;
  for (const auto& v : values)
    if (v.empty()) return points;
  // An odometer over the axes, the last one fastest.
  std::vector<size_t> at(axes.size(), 0);
  for (;;) {
    SweepPoint p;
    p.ik_options = study.ik;
    p.controller = study.controller;
    for (size_t i = 0; i < axes.size(); ++i) {
      p.values.push_back(values[i][at[i]]);
      axes[i].apply(values[i][at[i]], p);
    }
    points.push_back(std::move(p));
    size_t i = axes.size();
    while (i > 0 && ++at[i - 1] == values[i - 1].size()) at[--i] = 0;
    if (i == 0) return points;
  }
}

void record_point(const SweepPoint& point, archive::CellCoordinates& cell) {
  const auto& axes = sweep_axes();
  for (size_t i = 0; i < axes.size() && i < point.values.size(); ++i) {
    if (axes[i].record) axes[i].record(point.values[i], cell);
    else cell.extra[axes[i].attribute] = point.values[i].text;
  }
}

std::string archived_value(const SweepAxis& axis, const archive::RunSummary& run) {
  if (axis.archived) return axis.archived(run);
  const auto it = run.cell.extra.find(axis.attribute);
  return it == run.cell.extra.end() ? axis.id_default : it->second;
}

std::string model_label(const archive::RunSummary& run) {
  std::string label = run.cell.model;
  for (const SweepAxis& a : sweep_axes()) {
    if (!a.labels_model) continue;
    const std::string v = archived_value(a, run);
    if (v != a.id_default) label += "+" + a.id_prefix + v;
  }
  return label;
}

}  // namespace synergy::study
