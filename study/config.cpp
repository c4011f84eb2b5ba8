#include <synergy/study/config.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include <synergy/core/errors.hpp>
#include <synergy/core/validation.hpp>
#include <synergy/io/capture_format.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/search/searcher.hpp>

namespace fs = std::filesystem;

namespace synergy::study {
namespace {

/// Reads one TOML table, remembering which keys were used so unknown ones become errors.
class Table {
 public:
  Table(const toml::table& table, std::string file, std::string prefix)
      : table_(table), file_(std::move(file)), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const toml::node& node, const std::string& key, const std::string& what) const {
    throw io::IoError(io::where(file_, static_cast<long>(node.source().begin.line), qualified(key) + ": " + what));
  }
  [[noreturn]] void fail_here(const std::string& what) const {
    throw io::IoError(io::where(file_, static_cast<long>(table_.source().begin.line), what));
  }
  std::string qualified(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

  const toml::node* get(const std::string& key) {
    used_.insert(key);
    return table_.get(key);
  }

  std::optional<std::string> string(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(*n, key, "expected a string");
    return std::string(*n->value<std::string>());
  }
  std::optional<double> number(const std::string& key, double lo, double hi) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    double v = 0.0;
    if (n->is_integer()) v = static_cast<double>(*n->value<std::int64_t>());
    else if (n->is_floating_point()) v = *n->value<double>();
    else fail(*n, key, "expected a number");
    if (!std::isfinite(v) || v < lo || v > hi) {
      std::ostringstream msg;
      msg << v << " is outside [" << lo << ", " << hi << "]";
      fail(*n, key, msg.str());
    }
    return v;
  }
  std::optional<std::int64_t> integer(const std::string& key, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(*n, key, "expected an integer");
    const std::int64_t v = *n->value<std::int64_t>();
    if (v < lo || v > hi) fail(*n, key, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  std::optional<bool> boolean(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) fail(*n, key, "expected true or false");
    return *n->value<bool>();
  }
  /// A string or an array of strings.
  std::optional<std::vector<std::string>> strings(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    std::vector<std::string> out;
    if (n->is_string()) return std::vector<std::string>{std::string(*n->value<std::string>())};
    const toml::array* a = n->as_array();
    if (!a) fail(*n, key, "expected a string or an array of strings");
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(e, key, "expected an array of strings");
      out.emplace_back(*e.value<std::string>());
    }
    return out;
  }
  /// An integer or an array of integers in [lo, hi].
  std::optional<std::vector<std::int64_t>> integers(const std::string& key, std::int64_t lo, std::int64_t hi) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    std::vector<std::int64_t> out;
    const auto take = [&](const toml::node& e) {
      if (!e.is_integer()) fail(e, key, "expected an integer or an array of integers");
      const std::int64_t v = *e.value<std::int64_t>();
      if (v < lo || v > hi) fail(e, key, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      out.push_back(v);
    };
    if (const toml::array* a = n->as_array()) {
      for (const toml::node& e : *a) take(e);
    } else {
      take(*n);
    }
    return out;
  }
  /// Integers or strings, as strings ("targets = [1, 3]" or ["R"]).
  std::optional<std::vector<std::string>> codes(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    std::vector<std::string> out;
    const auto take = [&](const toml::node& e) {
      if (e.is_integer()) out.push_back(std::to_string(*e.value<std::int64_t>()));
      else if (e.is_string()) out.emplace_back(*e.value<std::string>());
      else fail(e, key, "expected integers or strings");
    };
    if (const toml::array* a = n->as_array()) {
      for (const toml::node& e : *a) take(e);
    } else {
      take(*n);
    }
    return out;
  }
  const toml::table* table(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(*n, key, "expected a table");
    return n->as_table();
  }
  /// Every key not read is an error.
  void finish() const {
    for (auto&& [k, v] : table_) {
      const std::string key(k.str());
      if (!used_.count(key)) fail(v, key, "unknown key");
    }
  }
  const toml::table& raw() const { return table_; }
  const std::string& file() const { return file_; }

 private:
  const toml::table& table_;
  std::string file_, prefix_;
  std::set<std::string> used_;
};

std::string resolve_path(const std::string& base, const std::string& p) {
  if (p.empty()) return p;
  const fs::path path(p);
  return (path.is_absolute() ? path : fs::path(base) / path).lexically_normal().string();
}

void check_names(Table& t, const toml::node* node, const std::string& key, const std::vector<std::string>& values,
                 const std::vector<std::string>& known, const char* what) {
  for (const std::string& v : values)
    if (std::find(known.begin(), known.end(), v) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      t.fail(*node, key, std::string("unknown ") + what + " '" + v + "' (known: " + list + ")");
    }
}

/// The values of the fields `specs` describes that table `t` sets, each checked against its type
/// and range (errors name the file, the line and the key). Keys of fields a study may not set are
/// errors; keys of no field are left for Table::finish().
OptionValues read_option_values(Table& t, const std::vector<OptionSpec>& specs) {
  OptionValues values;
  for (const OptionSpec& spec : specs) {
    const toml::node* n = t.get(spec.name);
    if (!n) continue;
    if (!spec.in_study) t.fail(*n, spec.name, "cannot be set in a study file");
    switch (spec.type) {
      case OptionType::Real: {
        double v = 0.0;
        if (n->is_integer()) v = static_cast<double>(*n->value<std::int64_t>());
        else if (n->is_floating_point()) v = *n->value<double>();
        else t.fail(*n, spec.name, "expected a number");
        if (!spec.range.contains(v)) t.fail(*n, spec.name, exact_number(v) + ": must be " + spec.range.text());
        values[spec.name] = v;
        break;
      }
      case OptionType::Integer: {
        if (!n->is_integer()) t.fail(*n, spec.name, "expected an integer");
        const std::int64_t v = *n->value<std::int64_t>();
        if (!spec.range.contains(static_cast<double>(v)))
          t.fail(*n, spec.name, std::to_string(v) + ": must be " + spec.range.text());
        values[spec.name] = v;
        break;
      }
      case OptionType::Boolean:
        if (!n->is_boolean()) t.fail(*n, spec.name, "expected true or false");
        values[spec.name] = *n->value<bool>();
        break;
      case OptionType::Choice: {
        std::string list;
        for (const std::string& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
        if (!n->is_string()) t.fail(*n, spec.name, "expected one of " + list);
        const std::string v(*n->value<std::string>());
        if (std::find(spec.choices.begin(), spec.choices.end(), v) == spec.choices.end())
          t.fail(*n, spec.name, "'" + v + "' is not one of " + list);
        values[spec.name] = v;
        break;
      }
    }
  }
  return values;
}

/// Reads the described fields of T from table `t` (every other key is an error) and validates.
template <class T>
void parse_options(Table t, T& o) {
  const OptionValues values = read_option_values(t, option_specs<T>());
  t.finish();
  if (const std::string e = assign_options(o, values); !e.empty()) t.fail_here(t.qualified(e));
  if (const std::string e = o.validate(); !e.empty()) t.fail_here(t.qualified(e));
}

/// Refuses a selection key the source's format does not take (io::CaptureFormat::selection_keys)
/// when it selects anything: a recorded study (resolved_toml) writes every key at its default.
void check_selection_keys(Table& t, const MotionSource& s, const std::vector<std::string>& formats) {
  struct Key {
    const char* name;
    bool set;
    const char* does;
  };
  const Key keys[] = {{"tasks", !s.select.tasks.empty(), "select by task"},
                      {"repetitions", !s.select.repetitions.empty(), "select by repetition"},
                      {"motion_ids", !s.select.motion_ids.empty(), "select by motion id"},
                      {"kinds", !s.select.kinds.empty(), "select by kind"},
                      {"targets", !s.select.targets.empty(), "select by target"},
                      {"pair_with_return", s.select.pair_with_return, "pair reaches with returns"},
                      {"segment", s.select.segment != "all", "segment by hand speed"}};
  const auto takes = [](const io::CaptureFormat& f, const std::string& key) {
    return std::find(f.selection_keys.begin(), f.selection_keys.end(), key) != f.selection_keys.end();
  };
  const io::CaptureFormat format = io::capture_format(s.format);
  for (const Key& k : keys) {
    if (!k.set || takes(format, k.name)) continue;
    std::string takers, own = "subjects";
    for (const std::string& f : formats)
      if (takes(io::capture_format(f), k.name)) takers += (takers.empty() ? "" : ", ") + f;
    for (const std::string& key : format.selection_keys) own += ", " + key;
    t.fail(*t.get(k.name), k.name,
           (takers.empty() ? std::string("no format's sources ") : "only " + takers + " sources ") + k.does + " (format " +
               s.format + " selects by " + own + ", limit)");
  }
}

MotionSource parse_source(Table t, const std::string& data_root) {
  MotionSource s;
  s.line = static_cast<long>(t.raw().source().begin.line);
  const auto format = t.string("format");
  const std::vector<std::string> formats = io::capture_format_names();
  std::string known;
  for (const std::string& f : formats) known += (known.empty() ? "" : ", ") + f;
  if (!format) t.fail_here(t.qualified("format") + ": missing (" + known + ")");
  s.format = *format;
  if (std::find(formats.begin(), formats.end(), s.format) == formats.end())
    t.fail(*t.get("format"), "format", "unknown format '" + s.format + "' (" + known + ")");
  const auto path = t.string("path");
  if (!path) t.fail_here(t.qualified("path") + ": missing");
  s.path = resolve_path(data_root, *path);
  if (auto v = t.string("skeleton")) s.skeleton = resolve_path(data_root, *v);
  if (auto v = t.string("arm")) {
    if (*v != "right" && *v != "left") t.fail(*t.get("arm"), "arm", "expected \"right\" or \"left\"");
    s.right_arm = *v == "right";
  }
  if (auto v = t.strings("subjects")) s.select.subjects = *v;
  if (auto v = t.integers("tasks", 1, 1000)) s.select.tasks.assign(v->begin(), v->end());
  if (auto v = t.integers("repetitions", 1, 100000)) s.select.repetitions.assign(v->begin(), v->end());
  if (auto v = t.integers("motion_ids", 1, 100000)) s.select.motion_ids.assign(v->begin(), v->end());
  if (auto v = t.strings("kinds")) s.select.kinds = *v;
  if (auto v = t.codes("targets")) s.select.targets = *v;
  if (auto v = t.boolean("pair_with_return")) s.select.pair_with_return = *v;
  if (auto v = t.string("segment")) {
    if (*v != "all" && *v != "reach") t.fail(*t.get("segment"), "segment", "expected \"all\" or \"reach\"");
    s.select.segment = *v;
  }
  if (auto v = t.integer("limit", 0, 1'000'000)) s.select.limit = static_cast<int>(*v);
  check_selection_keys(t, s, formats);
  if (const toml::table* o = t.table("options")) {
    Table options(*o, t.file(), t.qualified("options"));
    s.format_options = read_option_values(options, io::capture_format(s.format).options);
    options.finish();
  }
  t.finish();
  return s;
}

}  // namespace

std::string_view warm_start_name(WarmStart warm_start) {
  return warm_start == WarmStart::Nested ? "nested" : "none";
}

std::string_view grouping_name(Grouping grouping) {
  switch (grouping) {
    case Grouping::Motion: return "motion";
    case Grouping::Subject: return "subject";
    case Grouping::Target: return "target";
    case Grouping::All: return "all";
  }
  return "unknown";
}

std::string_view transfer_scheme_name(TransferScheme scheme) {
  switch (scheme) {
    case TransferScheme::LeaveOneTargetOut: return "leave_one_target_out";
    case TransferScheme::LeaveOneSubjectOut: return "leave_one_subject_out";
    case TransferScheme::NearestTarget: return "nearest_target";
    case TransferScheme::InterpolatedTarget: return "interpolated_target";
  }
  return "unknown";
}

std::vector<TransferScheme> transfer_schemes() {
  return {TransferScheme::LeaveOneTargetOut, TransferScheme::LeaveOneSubjectOut, TransferScheme::NearestTarget,
          TransferScheme::InterpolatedTarget};
}

// The steps of parse_study, in the order it takes them: each reads its tables into the StudyConfig
// being built, through `top` so that top.finish() counts them as read. The order is the order of the
// checks, so it decides which error a bad file reports first.
namespace {

toml::table parse_toml(const std::string& text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw io::IoError(io::where(file, static_cast<long>(e.source().begin.line), std::string(e.description())));
  }
}

/// [study]: name, seed and output; the archive defaults to NAME.h5 beside the study file.
void read_study_table(Table& top, StudyConfig& c) {
  const std::string& file = c.file;
  if (const toml::table* t = top.table("study")) {
    Table s(*t, file, "study");
    if (auto v = s.string("name")) {
      c.name = *v;
      // The name is the default archive's file name (NAME.h5 beside the study file): one plain word
      // of a file name, never a path that leaves the study's folder.
      if (c.name.empty() || c.name == "." || c.name == ".." || c.name.find_first_of(std::string("/\\\0", 3)) != std::string::npos)
        s.fail(*s.get("name"), "name", "'" + c.name + "' must be a file name without '/' (set output for a path)");
    }
    if (auto v = s.integer("seed", 0, std::numeric_limits<std::int64_t>::max())) c.seed = static_cast<std::uint64_t>(*v);
    if (auto v = s.string("output")) c.output = *v;
    s.finish();
  } else {
    throw io::IoError(io::where(file, 0, "missing [study] table"));
  }
  if (c.name.empty()) c.name = fs::path(file).stem().string();
  c.output = resolve_path(c.base_dir, c.output.empty() ? c.name + ".h5" : c.output);
}

/// [data] root, which source paths are relative to, unless the caller gives one (steps 1–3 of
/// io/data_root.hpp's order; this is steps 4 and 5).
void read_data_root(Table& top, StudyConfig& c, const io::DataRoot& given) {
  std::string root_dir = c.base_dir;
  c.data_root_origin = "study folder";
  if (const toml::table* t = top.table("data")) {
    Table d(*t, c.file, "data");
    if (auto v = d.string("root")) {
      root_dir = resolve_path(c.base_dir, *v);
      c.data_root_origin = "[data] root";
    }
    d.finish();
  }
  c.data_root = root_dir;
  // A variable stands in only for a [data] root that is not there (io/data_root.hpp).
  std::error_code ec;
  const bool stand_in = given.from_environment && c.data_root_origin == "[data] root" && !fs::is_directory(root_dir, ec);
  if (!given.path.empty() && (!given.from_environment || stand_in)) {
    c.data_root = fs::absolute(given.path).lexically_normal().string();
    c.data_root_origin = given.origin.empty() ? "--data-root" : given.origin;
  }
}

void read_sources(Table& top, StudyConfig& c) {
  const std::string& file = c.file;
  const toml::node* sources = top.get("sources");
  if (!sources) throw io::IoError(io::where(file, 0, "missing [[sources]]: a study needs at least one motion source"));
  const toml::array* arr = sources->as_array();
  if (!arr || arr->empty()) top.fail(*sources, "sources", "expected one or more [[sources]] tables");
  for (const toml::node& n : *arr) {
    if (!n.is_table()) top.fail(n, "sources", "expected [[sources]] tables");
    c.sources.push_back(parse_source(Table(*n.as_table(), file, "sources"), c.data_root));
  }
}

/// [fit]; its speed_weight is the one-value default of the [sweep] axis.
void read_fit(Table& top, StudyConfig& c) {
  if (const toml::table* t = top.table("fit")) parse_options(Table(*t, c.file, "fit"), c);
  c.speed_weights = {c.speed_weight};
}

/// One [sweep] axis: a value or an array of distinct values, each of the axis's kind, in its range
/// and accepted by its check (study/axes.hpp).
std::vector<AxisValue> read_axis(Table& s, const SweepAxis& axis, const toml::node& n) {
  const std::string& key = axis.key;
  const std::string unit = axis.unit.empty() ? "" : " (" + axis.unit + ")";
  std::vector<AxisValue> out;
  const auto take = [&](const toml::node& e, bool in_array) {
    std::string text;
    switch (axis.kind) {
      case AxisKind::Names:
        if (!e.is_string())
          s.fail(e, key, in_array ? "expected an array of strings" : "expected a string or an array of strings");
        text = std::string(*e.value<std::string>());
        break;
      case AxisKind::Integers:
        if (!e.is_integer()) s.fail(e, key, "expected an integer or an array of integers");
        text = std::to_string(*e.value<std::int64_t>());
        break;
      case AxisKind::Reals:
        if (!e.is_number()) s.fail(e, key, "expected a number or an array of numbers" + unit);
        text = exact_number(e.is_integer() ? static_cast<double>(*e.value<std::int64_t>()) : *e.value<double>());
        break;
    }
    AxisValue v;
    try {
      v = axis_value(axis, text);
    } catch (const InputError& err) {
      const std::string what = err.what(), prefix = "sweep." + key + ": ";
      s.fail(e, key, what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
    }
    if (std::find(out.begin(), out.end(), v) != out.end()) s.fail(e, key, v.text + " is listed twice");
    out.push_back(std::move(v));
  };
  if (const toml::array* a = n.as_array()) {
    for (const toml::node& e : *a) take(e, true);
  } else {
    take(n, false);
  }
  if (out.empty()) s.fail(n, key, "empty");
  return out;
}

/// [sweep]: every axis of sweep_axes(), by its key; [fit] speed_weight is the one-weight shorthand.
void read_sweep(Table& top, StudyConfig& c) {
  const toml::table* t = top.table("sweep");
  if (!t) return;
  Table s(*t, c.file, "sweep");
  for (const SweepAxis& axis : sweep_axes())
    if (const toml::node* n = s.get(axis.key)) {
      std::vector<AxisValue> values = read_axis(s, axis, *n);
      if (axis.set) axis.set(c, values);
      else c.axis_values[axis.key] = std::move(values);
    }
  if (const toml::node* n = s.get("speed_weights"); n && c.speed_weight != 0)
    s.fail(*n, "speed_weights", "[fit] speed_weight is set too: give the weights in one place");
  s.finish();
}

/// One [searcher.NAME] table: the options its registration describes, checked by the searcher too.
OptionValues read_searcher_options(const std::string& file, const std::string& searcher, const toml::node& sub) {
  const toml::table* options = sub.as_table();
  if (!options)
    throw io::IoError(io::where(file, static_cast<long>(sub.source().begin.line),
                                "searcher." + searcher + ": expected a table [searcher." + searcher + "] of options"));
  Table o(*options, file, "searcher." + searcher);
  search::SearcherEntry entry;
  try {
    entry = search::searcher_registration(searcher);
  } catch (const InputError& e) {
    o.fail_here("searcher." + searcher + ": " + e.what());
  }
  for (auto&& [k, v] : *options) {
    const std::string key(k.str());
    if (std::none_of(entry.options.begin(), entry.options.end(), [&](const OptionSpec& s) { return s.name == key; })) {
      std::string known;
      for (const OptionSpec& s : entry.options) known += (known.empty() ? "" : ", ") + s.name;
      o.fail(v, key, "unknown option of searcher '" + searcher + "' (known: " + (known.empty() ? "none" : known) + ")");
    }
  }
  OptionValues values = read_option_values(o, entry.options);
  o.finish();
  try {
    entry.make(values);  // the searcher's own checks (e.g. final_step <= initial_step)
  } catch (const InputError& e) {
    o.fail_here("searcher." + searcher + "." + e.what());
  }
  return values;
}

/// [searcher.NAME] for each searcher that has one.
void read_searchers(Table& top, StudyConfig& c) {
  if (const toml::table* t = top.table("searcher")) {
    for (auto&& [name, sub] : *t) {
      const std::string searcher(name.str());
      c.searcher_options[searcher] = read_searcher_options(c.file, searcher, sub);
    }
  }
}

/// [generalise]: the transfer schemes; needs the per-motion fits and the distance alone.
void read_generalise(Table& top, StudyConfig& c) {
  const std::string& file = c.file;
  const toml::table* t = top.table("generalise");
  if (!t) return;
  Table g(*t, file, "generalise");
  if (auto v = g.strings("schemes")) {
    std::vector<std::string> known;
    for (const TransferScheme k : transfer_schemes()) known.emplace_back(transfer_scheme_name(k));
    check_names(g, g.get("schemes"), "schemes", *v, known, "scheme");
    for (const std::string& name : *v)
      for (const TransferScheme k : transfer_schemes())
        if (name == transfer_scheme_name(k) && std::find(c.generalise.begin(), c.generalise.end(), k) == c.generalise.end())
          c.generalise.push_back(k);
    if (c.generalise.empty()) g.fail(*g.get("schemes"), "schemes", "empty (name at least one scheme)");
  } else {
    g.fail_here("generalise.schemes: missing (leave_one_target_out, leave_one_subject_out, nearest_target, "
                "interpolated_target)");
  }
  if (auto v = g.integer("fold_budget_per_motion", 1, 1'000'000'000)) c.fold_budget_per_motion = *v;
  g.finish();
  if (c.grouping != Grouping::Motion)
    throw io::IoError(io::where(file, static_cast<long>(t->source().begin.line),
                        "generalise: needs [fit] grouping = \"motion\" (the per-motion fits are the ceiling)"));
}

/// [ik], [controller] and [arm]: option tables as core/options.hpp describes them.
void read_synthesis_options(Table& top, StudyConfig& c) {
  if (const toml::table* t = top.table("ik")) parse_options(Table(*t, c.file, "ik"), c.ik);
  if (const toml::table* t = top.table("controller")) parse_options(Table(*t, c.file, "controller"), c.controller);
  if (const toml::table* t = top.table("arm")) parse_options(Table(*t, c.file, "arm"), c.arm_defaults);
}

/// Unknown top-level keys are errors; then the IK options are checked once more as a whole.
void finish_study(Table& top, const StudyConfig& c) {
  top.finish();
  if (const std::string e = c.ik.validate(); !e.empty()) throw io::IoError(io::where(c.file, 0, "ik." + e));
}

}  // namespace

StudyConfig parse_study(const std::string& text, const std::string& file, const std::string& data_root) {
  return parse_study(text, file, io::DataRoot{data_root, "--data-root", {}, false});
}

StudyConfig parse_study(const std::string& text, const std::string& file, const io::DataRoot& data_root) {
  StudyConfig c;
  c.file = file;
  c.text = text;
  c.base_dir = fs::absolute(fs::path(file)).parent_path().lexically_normal().string();
  const toml::table root = parse_toml(text, file);
  Table top(root, file, "");
  read_study_table(top, c);
  read_data_root(top, c, data_root);
  read_sources(top, c);
  read_fit(top, c);
  read_sweep(top, c);
  read_searchers(top, c);
  read_generalise(top, c);
  read_synthesis_options(top, c);
  finish_study(top, c);
  return c;
}

StudyConfig read_study(const std::string& path, const std::string& data_root) {
  return parse_study(io::read_text_file(path, 1u << 20), path, data_root);
}

StudyConfig read_study(const std::string& path, const io::DataRoot& root) {
  return parse_study(io::read_text_file(path, 1u << 20), path, root);
}

StudyConfig parse_recorded_study(const std::string& text, const std::string& file) {
  StudyConfig c = parse_study(text, file);
  if (!toml::parse(text, file)["fit"]["evaluation"]) c.evaluation = search::Evaluation::Scalar;
  return c;
}

std::string StudyConfig::resolved_toml() const {
  std::ostringstream o;
  const auto list = [](const auto& v) {
    std::ostringstream s;
    s << "[";
    for (size_t i = 0; i < v.size(); ++i) {
      if (i) s << ", ";
      if constexpr (std::is_same_v<std::decay_t<decltype(v[0])>, std::string>) s << toml::value<std::string>(v[i]);
      else s << v[i];
    }
    s << "]";
    return s.str();
  };
  o.precision(17);
  for (const std::string& line : overrides) o << "# " << line << "\n";
  o << "[study]\nname = " << toml::value<std::string>(name) << "\nseed = " << seed
    << "\noutput = " << toml::value<std::string>(output) << "\n\n[data]\nroot = " << toml::value<std::string>(data_root)
    << "\n\n";
  for (const MotionSource& s : sources) {
    o << "[[sources]]\nformat = " << toml::value<std::string>(s.format) << "\npath = " << toml::value<std::string>(s.path)
      << "\n";
    if (!s.skeleton.empty()) o << "skeleton = " << toml::value<std::string>(s.skeleton) << "\n";
    o << "arm = \"" << (s.right_arm ? "right" : "left") << "\"\nsubjects = " << list(s.select.subjects)
      << "\ntasks = " << list(s.select.tasks) << "\nrepetitions = " << list(s.select.repetitions)
      << "\nmotion_ids = " << list(s.select.motion_ids) << "\nkinds = " << list(s.select.kinds)
      << "\ntargets = " << list(s.select.targets) << "\npair_with_return = " << (s.select.pair_with_return ? "true" : "false")
      << "\nsegment = " << toml::value<std::string>(s.select.segment) << "\nlimit = " << s.select.limit << "\n";
    if (!s.format_options.empty()) {
      o << "options = {";
      const char* sep = " ";
      for (const auto& [key, value] : s.format_options) {
        o << sep << key << " = " << option_value_text(value);
        sep = ", ";
      }
      o << " }\n";
    }
    o << "\n";
  }
  o << "[fit]\ngrouping = \"" << grouping_name(grouping) << "\"\nbudget = " << budget << "\npopulation = " << population
    << "\nevaluation = \"" << search::evaluation_name(evaluation) << "\"\nwarm_start = \"" << warm_start_name(warm_start)
    << "\"\n\n[sweep]\n";
  // Every axis in sweep order; one at its only, id_default value (an axis the study does not use)
  // is left out, so a study reads the same as before that axis existed.
  for (const SweepAxis& axis : sweep_axes()) {
    const std::vector<AxisValue> values = study::axis_values(*this, axis);
    if (values.size() == 1 && !axis.id_default.empty() && values.front().text == axis.id_default) continue;
    o << axis.key << " = [";
    for (size_t i = 0; i < values.size(); ++i) {
      o << (i ? ", " : "");
      if (axis.kind == AxisKind::Names) o << toml::value<std::string>(values[i].text);
      else o << values[i].text;
    }
    o << "]\n";
  }
  if (!generalise.empty()) {
    o << "\n[generalise]\nschemes = [";
    for (size_t i = 0; i < generalise.size(); ++i) o << (i ? ", \"" : "\"") << transfer_scheme_name(generalise[i]) << "\"";
    o << "]\nfold_budget_per_motion = " << (fold_budget_per_motion > 0 ? fold_budget_per_motion : budget) << "\n";
  }
  const auto table = [&o](const char* title, const OptionValues& values, const std::vector<OptionSpec>& specs) {
    o << "\n[" << title << "]\n";
    for (const OptionSpec& spec : specs)
      if (spec.in_study)
        if (const auto it = values.find(spec.name); it != values.end())
          o << spec.name << " = " << option_value_text(it->second) << "\n";
  };
  for (const auto& [searcher, values] : searcher_options) {
    o << "\n[searcher." << searcher << "]\n";
    for (const auto& [key, value] : values) o << key << " = " << option_value_text(value) << "\n";
  }
  table("ik", option_values(ik), option_specs<IkOptions>());
  table("controller", option_values(controller), option_specs<ControllerOptions>());
  table("arm", option_values(arm_defaults), option_specs<ArmDimensions>());
  return o.str();
}

std::map<std::string, std::string> StudyConfig::run_settings() const {
  std::map<std::string, std::string> out;
  std::istringstream in(resolved_toml());
  std::string table;
  int source = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (line == "[[sources]]") {
      table = "sources[" + std::to_string(++source) + "]";
      continue;
    }
    if (line.front() == '[') {
      table = line.substr(1, line.size() - 2);
      continue;
    }
    const size_t eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq);
    std::string value = line.substr(eq + 3);
    if (table == "study" && (key == "name" || key == "output")) continue;
    if (table == "data" || table == "sweep") continue;
    if (table.rfind("sources[", 0) == 0 && (key == "path" || key == "skeleton")) {
      const std::string path = toml::parse("v = " + value)["v"].value_or(std::string());
      value = fs::path(path).lexically_relative(data_root).generic_string();
    }
    if (table.rfind("searcher.", 0) == 0) continue;  // resolved below
    if (table.rfind("sources[", 0) == 0 && key == "options") continue;
    out[table + "." + key] = value;
  }
  // Options as a run sees them: every option of each searcher the sweep uses and of each source's
  // format, the default where the study sets none, so writing a default out is not a change, nor
  // is an option of a searcher no run uses.
  const auto resolved = [&out](const std::string& prefix, const std::vector<OptionSpec>& specs, const OptionValues* set) {
    for (const OptionSpec& spec : specs) {
      const auto it = set ? set->find(spec.name) : OptionValues::const_iterator{};
      out[prefix + spec.name] = set && it != set->end() ? option_value_text(it->second) : spec.default_text;
    }
  };
  for (const std::string& searcher : searchers) {
    const auto it = searcher_options.find(searcher);
    resolved("searcher." + searcher + ".", search::searcher_registration(searcher).options,
             it == searcher_options.end() ? nullptr : &it->second);
  }
  const std::vector<std::string> formats = io::capture_format_names();
  for (std::size_t i = 0; i < sources.size(); ++i)
    if (std::find(formats.begin(), formats.end(), sources[i].format) != formats.end())
      resolved("sources[" + std::to_string(i + 1) + "].options.", io::capture_format(sources[i].format).options,
               &sources[i].format_options);
  return out;
}

std::string run_settings_text(const StudyConfig& study, const std::string& searcher) {
  std::string text;
  for (const auto& [key, value] : study.run_settings())
    if (key.rfind("searcher.", 0) != 0 || key.rfind("searcher." + searcher + ".", 0) == 0)
      text += key + " = " + value + "\n";
  return text;
}

std::string run_settings_change(const StudyConfig& recorded, const StudyConfig& current) {
  auto a = recorded.run_settings(), b = current.run_settings();
  // A searcher only one side's sweep uses has no runs on the other side to mix with.
  const auto searcher_of = [](const std::string& key) {
    return key.rfind("searcher.", 0) == 0 ? key.substr(9, key.find('.', 9) - 9) : std::string();
  };
  const auto uses = [](const StudyConfig& s, const std::string& name) {
    return std::find(s.searchers.begin(), s.searchers.end(), name) != s.searchers.end();
  };
  std::erase_if(a, [&](const auto& kv) { const std::string s = searcher_of(kv.first); return !s.empty() && !uses(current, s); });
  std::erase_if(b, [&](const auto& kv) { const std::string s = searcher_of(kv.first); return !s.empty() && !uses(recorded, s); });
  for (const auto& [key, value] : a) {
    const auto it = b.find(key);
    if (it == b.end()) return key + ": " + value + " in the archive, not set now";
    if (it->second != value) return key + ": " + value + " in the archive, " + it->second + " now";
  }
  for (const auto& [key, value] : b)
    if (!a.count(key)) return key + ": not set in the archive, " + value + " now";
  return {};
}

std::string StudyConfig::validate() const { return check_option_ranges(*this); }

}  // namespace synergy::study
