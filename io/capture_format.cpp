#include <synergy/io/capture_format.hpp>

#include <algorithm>
#include <filesystem>

#include <synergy/core/errors.hpp>
#include <synergy/core/registry.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::io {
namespace {

namespace fs = std::filesystem;

bool in(const std::vector<std::string>& list, const std::string& v) {
  return list.empty() || std::find(list.begin(), list.end(), v) != list.end();
}
bool in(const std::vector<int>& list, int v) { return list.empty() || std::find(list.begin(), list.end(), v) != list.end(); }

std::string tag(const Motion& m, const std::string& key) {
  const auto it = m.tags.find(key);
  return it == m.tags.end() ? std::string() : it->second;
}

/// A skeleton capture's frame check and arm, shared by BVH and AMC.
LoadedCapture with_arm(LoadedCapture c, const std::string& path, const LoadOptions& o) {
  if (c.capture.motion.frames() < 1) throw IoError(where(path, 0, "no frames"));
  c.arm = find_arm(c.capture.skeleton, o.arm);
  return c;
}

LoadedCapture bvh_capture(const std::string& path, const LoadOptions& o) {
  LoadedCapture c;
  c.format = "BVH";
  c.skeleton_path = path;
  c.capture = read_bvh(path, o.bvh);
  return with_arm(std::move(c), path, o);
}

LoadedCapture amc_capture(const std::string& path, const LoadOptions& o) {
  LoadedCapture c;
  c.format = "ASF/AMC";
  c.skeleton_path = o.skeleton.empty() ? find_skeleton_for_amc(path) : o.skeleton;
  const AsfSkeleton asf = read_asf(c.skeleton_path, o.asf);
  c.capture = read_amc(path, asf, o.amc);
  return with_arm(std::move(c), path, o);
}

/// The arm of a skeleton capture as the one motion of its file.
std::vector<Motion> arm_motion(const LoadedCapture& c) {
  Motion m = extract_arm(c.capture, c.arm);
  m.tags["format"] = c.format;
  if (c.format == "ASF/AMC") m.tags["asf"] = c.skeleton_path;
  return {std::move(m)};
}

/// The HuG-MP options with the format's option values assigned (names, types, ranges) and validated.
HugmpOptions hugmp_options(const LoadOptions& o) {
  HugmpOptions h = o.hugmp;
  if (const std::string e = assign_options(h, o.format_options); !e.empty()) throw InputError("hugmp: " + e);
  if (const std::string e = h.validate(); !e.empty()) throw InputError("hugmp: " + e);
  return h;
}

/// HuG-MP: a folder (csv/S*_trajs.csv with motions.csv) or one subject's file; the selection by
/// its tags; each reach paired with its return where asked.
std::vector<SourceMotion> hugmp_source(const SourceRequest& r) {
  const MotionSelection& sel = r.select;
  const std::vector<Motion> all =
      fs::is_directory(r.path) ? read_hugmp_dir(r.path, hugmp_options(r.options)) : read_hugmp_csv(r.path, hugmp_options(r.options));
  std::vector<SourceMotion> out;
  for (const Motion& m : all) {
    const std::string subject = tag(m, "subject"), kind = tag(m, "kind"), to = tag(m, "to");
    const int task = hugmp_int_tag(m, "task"), rep = hugmp_int_tag(m, "repetition"), id = hugmp_int_tag(m, "motion_id");
    if (!in(sel.subjects, subject) || !in(sel.tasks, task) || !in(sel.repetitions, rep) || !in(sel.motion_ids, id) ||
        !in(sel.kinds, kind) || !in(sel.targets, to))
      continue;
    if (sel.pair_with_return) {
      if (kind != "reach") continue;
      try {
        SegmentedMotion pair = hugmp_reach_and_return(all, subject, task, rep, id);
        out.push_back({std::move(pair.motion), std::move(pair.task), subject, to, r.path});
      } catch (const InputError&) {
        continue;  // a reach whose return was not kept (e.g. a partial repetition)
      }
    } else {
      // One segmented movement each (tagged "segmented"): its task is the one its tags record.
      out.push_back({m, task_from_tags(m), subject, to, r.path});
    }
  }
  return out;
}

std::vector<SourceMotion> synthetic_source(const SourceRequest& r) {
  std::vector<SourceMotion> out;
  for (SegmentedMotion& sm : read_synthetic_reaching_csv(r.path)) {
    std::string subject = tag(sm.motion, "subject"), target = tag(sm.motion, "target");
    if (!in(r.select.targets, target)) continue;
    out.push_back({std::move(sm.motion), std::move(sm.task), std::move(subject), std::move(target), r.path});
  }
  return out;
}

CaptureFormat bvh_format() {
  CaptureFormat f;
  f.summary = "BVH motion capture (io/bvh.hpp): the arm found in its skeleton";
  f.extensions = {".bvh"};
  f.read = [](const std::string& p, const LoadOptions& o) { return arm_motion(bvh_capture(p, o)); };
  f.capture = bvh_capture;
  f.selection_keys = {"segment"};
  return f;
}

CaptureFormat amc_format() {
  CaptureFormat f;
  f.summary = "Acclaim ASF/AMC (io/asf_amc.hpp): the ASF given or found beside the AMC or in ../asf/";
  f.extensions = {".amc"};
  f.read = [](const std::string& p, const LoadOptions& o) { return arm_motion(amc_capture(p, o)); };
  f.capture = amc_capture;
  f.selection_keys = {"segment"};
  return f;
}

CaptureFormat motion_csv_format() {
  CaptureFormat f;
  f.summary = "synergy's motion CSV (io/motion_csv.hpp): header frame,time_s,…";
  f.extensions = {".csv"};
  f.sniff = [](std::string_view head) { return head.rfind("frame,time_s", 0) == 0; };
  f.read = [](const std::string& p, const LoadOptions&) {
    Motion m = read_motion_csv(p);
    if (m.name.empty()) m.name = fs::path(p).stem().string();
    return std::vector<Motion>{std::move(m)};
  };
  f.selection_keys = {"segment"};
  f.require_reach = true;
  return f;
}

CaptureFormat hugmp_format() {
  CaptureFormat f;
  f.summary = "HuG-MP joint angles (io/hugmp.hpp): a subject's S0i_trajs.csv or the dataset's folder";
  f.extensions = {".csv"};
  f.sniff = looks_like_hugmp_csv;
  f.read = [](const std::string& p, const LoadOptions& o) { return read_hugmp_file(p, hugmp_options(o)); };
  f.load_source = hugmp_source;
  f.options = option_specs<HugmpOptions>();
  f.selection_keys = {"tasks", "repetitions", "motion_ids", "kinds", "targets", "pair_with_return"};
  return f;
}

CaptureFormat synthetic_format() {
  CaptureFormat f;
  f.summary = "the bundled synthetic reaching set (io/synthetic_csv.hpp), each trial with its task";
  f.extensions = {".csv"};
  f.sniff = looks_like_synthetic_reaching;
  f.read = [](const std::string& p, const LoadOptions&) {
    std::vector<Motion> out;
    for (SegmentedMotion& t : read_synthetic_reaching_csv(p)) out.push_back(std::move(t.motion));
    return out;
  };
  f.load_source = synthetic_source;
  f.selection_keys = {"targets"};
  return f;
}

FactoryRegistry<CaptureFormat>& registry() {
  static FactoryRegistry<CaptureFormat> r;
  // The built-in formats: one registration each.
  static const bool built_in = [] {
    r.add_builtin("bvh", bvh_format());
    r.add_builtin("amc", amc_format());
    r.add_builtin("csv", motion_csv_format());
    r.add_builtin("hugmp", hugmp_format());
    r.add_builtin("synthetic", synthetic_format());
    return true;
  }();
  (void)built_in;
  return r;
}

}  // namespace

std::vector<std::string> selection_key_names() {
  return {"tasks", "repetitions", "motion_ids", "kinds", "targets", "pair_with_return", "segment"};
}

void register_capture_format(const std::string& name, CaptureFormat format) {
  const std::string what = "register_capture_format: '" + name + "': ";
  if (!format.read) throw InputError(what + "no read function");
  if (format.extensions.empty()) throw InputError(what + "no file extension");
  for (const std::string& e : format.extensions)
    if (e.size() < 2 || e[0] != '.' || e != file_extension("x" + e))
      throw InputError(what + "extension '" + e + "': expected a lower-case extension with its dot (\".pts\")");
  const std::vector<std::string> keys = selection_key_names();
  for (const std::string& k : format.selection_keys)
    if (std::find(keys.begin(), keys.end(), k) == keys.end())
      throw InputError(what + "selection key '" + k + "': unknown (known: " + [&] {
        std::string list;
        for (const std::string& n : keys) list += (list.empty() ? "" : ", ") + n;
        return list;
      }() + ")");
  registry().add(name, std::move(format), "register_capture_format");
}

bool unregister_capture_format(const std::string& name) { return registry().remove(name); }

std::vector<std::string> capture_format_names() { return registry().names(); }

CaptureFormat capture_format(std::string_view name) {
  CaptureFormat f = registry().find(name);
  if (!f.read)
    throw InputError("capture format: '" + std::string(name) + "': unknown (known: " + registry().known() + ")");
  return f;
}

std::string subject_from_file(const Motion& motion, const std::string& path) {
  if (std::string subject = tag(motion, "subject"); !subject.empty()) return subject;
  // HDM05 names: HDM_<actor>_<class>_<nnn>_<rate>.amc
  const std::string stem = fs::path(path).stem().string();
  const size_t a = stem.find('_'), b = a == std::string::npos ? a : stem.find('_', a + 1);
  return (a != std::string::npos && b != std::string::npos) ? stem.substr(a + 1, b - a - 1) : stem;
}

void check_format_options(const std::string& name, const CaptureFormat& format, const OptionValues& values) {
  for (const auto& entry : values) {
    const std::string& key = entry.first;  // a named reference: clang 14 cannot capture a structured binding
    if (std::any_of(format.options.begin(), format.options.end(), [&](const OptionSpec& s) { return s.name == key; }))
      continue;
    std::string known;
    for (const OptionSpec& s : format.options) known += (known.empty() ? "" : ", ") + s.name;
    throw InputError(name + ": " + key + ": unknown option (known: " + (known.empty() ? "none" : known) + ")");
  }
}

std::vector<SourceMotion> load_source_motions(const std::string& name, const SourceRequest& request) {
  const CaptureFormat format = capture_format(name);
  check_format_options(name, format, request.options.format_options);
  if (format.load_source) return format.load_source(request);
  std::vector<std::string> files;
  if (fs::is_directory(request.path)) {
    for (const auto& e : fs::directory_iterator(request.path)) {
      const std::string ext = file_extension(e.path().string());
      if (e.is_regular_file() && std::find(format.extensions.begin(), format.extensions.end(), ext) != format.extensions.end())
        files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
  } else {
    files.push_back(request.path);
  }
  std::vector<SourceMotion> out;
  for (const std::string& f : files)
    for (Motion& m : format.read(f, request.options)) {
      std::string subject = subject_from_file(m, f);
      if (m.name.empty()) m.name = fs::path(f).stem().string();
      out.push_back({std::move(m), std::nullopt, std::move(subject), "", f});
    }
  return out;
}

}  // namespace synergy::io
