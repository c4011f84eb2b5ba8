#include <synergy/study/sources.hpp>

#include <synergy/io/empty_selection.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>

#include <synergy/archive/run_record.hpp>
#include <synergy/io/capture_format.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/prep/segmentation.hpp>

namespace fs = std::filesystem;

namespace synergy::study {

namespace {

bool in(const std::vector<std::string>& list, const std::string& v) {
  return list.empty() || std::find(list.begin(), list.end(), v) != list.end();
}

std::string tag(const Motion& m, const std::string& key) {
  const auto it = m.tags.find(key);
  return it == m.tags.end() ? std::string() : it->second;
}


struct Loaded {
  SegmentedMotion sm;
  std::string subject, target;
  std::vector<io::FileDigest> files;  ///< TrainingMotion::files
  std::string own_file;               ///< the file it came from (load_format), empty in memory
};

[[noreturn]] void source_fail(const StudyConfig& study, const MotionSource& s, const std::string& what) {
  throw io::IoError(io::where(study.file, s.line, "source '" + s.path + "': " + what));
}

/// What a source asks of its format.
io::SourceRequest source_request(const MotionSource& s) {
  io::SourceRequest request;
  request.path = s.path;
  request.options.skeleton = s.skeleton;
  request.options.arm.side = s.right_arm ? io::Side::Right : io::Side::Left;
  request.options.format_options = s.format_options;
  request.select = s.select;
  return request;
}

/// A source in a registered format (io/capture_format.hpp): its motions, selected, each with
/// the task its format records or, failing that, the one its tags or hand speed give.
std::vector<Loaded> load_format(const StudyConfig& study, const MotionSource& s) {
  const io::SourceRequest request = source_request(s);
  const io::CaptureFormat format = io::capture_format(s.format);
  std::vector<io::SourceMotion> motions;
  const io::FileDigestLog log;  // every file the format reads for this source, for the fingerprints
  try {
    motions = io::load_source_motions(s.format, request);
  } catch (const InputError& e) {
    source_fail(study, s, e.what());  // a malformed tag, say; a reader's IoError names its file
  }
  std::vector<Loaded> out;
  for (io::SourceMotion& sm : motions) {
    if (!in(s.select.subjects, sm.subject)) continue;
    if (sm.task) {
      out.push_back({SegmentedMotion{std::move(sm.motion), std::move(*sm.task)}, sm.subject,
                     sm.target.empty() ? "all" : sm.target, {}, sm.file});
      continue;
    }
    Motion& m = sm.motion;
    if (s.select.segment == "reach") {
      // Segment on the hand in the capture's world frame (as SOURCES.md's ranges were found):
      // the trunk-frame arm hides the hand's travel when the subject steps toward the shelf.
      const std::optional<io::LoadedCapture> capture =
          format.capture ? std::optional(format.capture(sm.file, request.options)) : std::nullopt;
      const auto segments = capture ? prep::segment_by_speed(prep::world_hand_motion(capture->capture, capture->arm))
                                    : prep::segment_by_speed(m);
      const auto it = std::find_if(segments.begin(), segments.end(),
                                   [](const prep::HandSegment& h) { return h.kind == prep::SegmentKind::Reach; });
      if (it == segments.end()) continue;  // no reach in this clip
      Motion reach = m.slice(it->first, it->last);
      reach.name = m.name + "_reach";
      Task task = task_of_single_segment(reach);
      out.push_back({SegmentedMotion{std::move(reach), std::move(task)}, sm.subject,
                     sm.target.empty() ? "reach" : sm.target, {}, sm.file});
    } else {
      Task task;
      if (study.fixed_targets.empty()) {
        task = prep::extract_task(m);
        if (task.targets.empty()) {
          if (format.require_reach) source_fail(study, s, "motion '" + m.name + "': no reach found in its hand speed");
          continue;
        }
      }
      out.push_back({SegmentedMotion{std::move(m), std::move(task)}, sm.subject, sm.target.empty() ? "all" : sm.target,
                     {}, sm.file});
    }
  }
  // Each motion's files: its own, then every file of the source that is no motion's own.
  std::set<std::string> own;
  for (const io::SourceMotion& sm : motions) own.insert(sm.file);
  for (Loaded& l : out) {
    for (const io::FileDigest& f : log.files())
      if (f.path == l.own_file) l.files.push_back(f);
    for (const io::FileDigest& f : log.files())
      if (!own.count(f.path)) l.files.push_back(f);
  }
  return out;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

/// One chain per group: median segment lengths over its motions.
ArmDimensions group_dimensions(const StudyConfig& study, const std::vector<const Motion*>& motions) {
  std::vector<double> clav, upper, fore, hand, elbow_ee;
  for (const Motion* m : motions) {
    const prep::SegmentLengths l = prep::measure_segment_lengths(*m);
    clav.push_back(l.clavicle);
    upper.push_back(l.upper_arm);
    fore.push_back(l.forearm);
    hand.push_back(l.hand);
    elbow_ee.push_back(l.elbow_to_end_effector);
  }
  prep::SegmentLengths med;
  med.clavicle = median(clav);
  med.upper_arm = median(upper);
  med.forearm = median(fore);
  med.hand = median(hand);
  med.elbow_to_end_effector = median(elbow_ee);
  ArmDimensions defaults = study.arm_defaults;
  defaults.right = study.sources.empty() || study.sources.front().right_arm;
  return prep::arm_dimensions_from(med, defaults);
}

/// True when the motion stores the angles of exactly this chain's DoFs (one synthesised on it).
bool has_chain_angles(const Chain& chain, const Motion& m) {
  if (m.angles.rows() != chain.num_dofs() || m.angles.cols() < 1) return false;
  for (int k = 0; k < chain.num_dofs(); ++k)
    if (static_cast<size_t>(k) >= m.dof_names.size() || m.dof_names[static_cast<size_t>(k)] != chain.dof_label(k))
      return false;
  return true;
}

/// `motion` (capture frame, or a previous chain frame) retargeted onto `chain`: Θ0 fitted to its
/// first frame, positions and targets moved into the chain's frame; a motion that stores the
/// chain's own angles, or a study with a fixed Θ0, keeps its frame.
TrainingMotion retarget_motion(const StudyConfig& study, const Chain& chain, const ArmDimensions& dimensions,
                               const Motion& motion, const Task& task, std::string id, std::string subject,
                               std::string target) {
  TrainingMotion t;
  t.subject = std::move(subject);
  t.target = std::move(target);
  t.id = std::move(id);
  if (study.fixed_theta0 || has_chain_angles(chain, motion)) {
    // The motion is in the chain's frame already (synthesised on it, or a posture was given).
    t.fit.dimensions = dimensions;
    t.fit.theta0 = study.fixed_theta0 ? *study.fixed_theta0 : VectorQ(motion.angles.col(0));
    t.fit.message = study.fixed_theta0 ? "initial posture given" : "initial posture from the motion's angles";
  } else {
    t.fit = fit_initial_posture(chain, motion, dimensions, study.retarget);
  }
  t.theta0 = t.fit.theta0;
  t.captured = prep::to_chain_frame(motion, t.fit.root);
  t.captured.name = t.id;
  t.task = task;
  if (!study.fixed_targets.empty()) {  // given in the chain's frame
    t.task.targets.clear();
    for (const Eigen::Vector3d& x : study.fixed_targets) t.task.targets.push_back({x, -1});
    return t;
  }
  for (SubMovement& sub : t.task.targets) sub.target -= t.fit.root;
  return t;
}

}  // namespace

namespace {

std::vector<Loaded> load_memory(const StudyConfig& study, const MotionSource& s) {
  std::vector<Loaded> out;
  for (const Motion& m : *s.motions) {
    const std::string subject = tag(m, "subject");
    if (!in(s.select.subjects, subject)) continue;
    if (const std::string e = m.validate(); !e.empty()) source_fail(study, s, "motion '" + m.name + "': " + e);
    Task task;
    if (study.fixed_targets.empty()) {
      task = prep::extract_task(m);
      if (task.targets.empty()) source_fail(study, s, "motion '" + m.name + "': no reach found in its hand speed");
    }
    out.push_back({SegmentedMotion{m, task}, subject, "all", {}, {}});
  }
  return out;
}

std::vector<Loaded> load_selected(const StudyConfig& study, const MotionSource& s) {
  std::vector<Loaded> got;
  if (s.motions) {
    got = load_memory(study, s);
  } else {
    if (!fs::exists(s.path)) {
      // scripts/check_reports.sh skips on the parenthesis's words: keep them.
      source_fail(study, s, "not found (set [data] root or --data-root), or set SYNERGY_DATA=DIR; data root " +
                                study.data_root + (study.data_root_origin.empty() ? "" : " (" + study.data_root_origin + ")") +
                                "; datasets/README.md says how to download the datasets");
    }
    got = load_format(study, s);
  }
  if (s.select.limit > 0 && static_cast<int>(got.size()) > s.select.limit) got.resize(static_cast<size_t>(s.select.limit));
  if (got.empty()) {
    std::optional<io::EmptySelection> why;
    if (!s.motions) why = io::explain_empty_selection(s.format, source_request(s));
    source_fail(study, s, "the selection matches no motion" +
                              (why ? "; " + io::empty_selection_message(*why, io::study_spelling(*why)) : std::string()));
  }
  return got;
}

}  // namespace

std::vector<SegmentedMotion> load_source(const StudyConfig& study, const MotionSource& source) {
  std::vector<SegmentedMotion> out;
  for (Loaded& l : load_selected(study, source)) out.push_back(std::move(l.sm));
  return out;
}

std::vector<TrainingGroup> resolve_training_groups(const StudyConfig& study) {
  std::vector<Loaded> loaded;
  for (const MotionSource& s : study.sources)
    for (Loaded& l : load_selected(study, s)) loaded.push_back(std::move(l));
  // Group keys in first-appearance order.
  std::vector<std::string> keys;
  std::vector<std::vector<size_t>> members;
  for (size_t i = 0; i < loaded.size(); ++i) {
    std::string key;
    switch (study.grouping) {
      case Grouping::Motion: key = "motion " + loaded[i].sm.motion.name; break;
      case Grouping::Subject: key = "subject " + loaded[i].subject; break;
      case Grouping::Target: key = "target " + loaded[i].target; break;
      case Grouping::All: key = "all"; break;
    }
    const auto it = std::find(keys.begin(), keys.end(), key);
    if (it == keys.end()) {
      keys.push_back(key);
      members.push_back({i});
    } else {
      members[static_cast<size_t>(it - keys.begin())].push_back(i);
    }
  }
  std::set<std::string> used_ids;
  std::vector<TrainingGroup> groups;
  for (size_t g = 0; g < keys.size(); ++g) {
    TrainingGroup group;
    group.label = keys[g];
    group.id = archive::sanitize_id(keys[g].substr(keys[g].find(' ') == std::string::npos ? 0 : keys[g].find(' ') + 1));
    if (group.id.empty()) group.id = "group" + std::to_string(g);
    std::vector<const Motion*> captured;
    for (const size_t i : members[g]) captured.push_back(&loaded[i].sm.motion);
    std::shared_ptr<const Chain> chain;
    if (study.fixed_chain) {
      chain = study.fixed_chain;
      group.dimensions = study.arm_defaults;
    } else {
      group.dimensions = group_dimensions(study, captured);
      chain = std::make_shared<const Chain>(default_arm_chain(group.dimensions));
    }
    group.chain = chain;
    for (const size_t i : members[g]) {
      Loaded& l = loaded[i];
      std::string id = archive::sanitize_id(l.sm.motion.name);
      for (int k = 2; !used_ids.insert(id).second; ++k) id = archive::sanitize_id(l.sm.motion.name) + "." + std::to_string(k);
      group.motions.push_back(retarget_motion(study, *chain, group.dimensions, l.sm.motion, l.sm.task, id, l.subject, l.target));
      group.motions.back().files = l.files;
    }
    groups.push_back(std::move(group));
  }
  return groups;
}

TrainingGroup regroup(const StudyConfig& study, std::string id, std::string label,
                      const std::vector<const TrainingMotion*>& motions) {
  if (motions.empty()) throw std::logic_error("regroup: group '" + label + "' has no motion");
  TrainingGroup group;
  group.id = std::move(id);
  group.label = std::move(label);
  std::vector<const Motion*> captured;
  for (const TrainingMotion* m : motions) captured.push_back(&m->captured);
  group.dimensions = group_dimensions(study, captured);
  auto chain = std::make_shared<const Chain>(default_arm_chain(group.dimensions));
  group.chain = chain;
  for (const TrainingMotion* m : motions) {
    TrainingMotion t = retarget_motion(study, *chain, group.dimensions, m->captured, m->task, m->id, m->subject, m->target);
    // A motion that moved in the new chain frame is a different captured motion: its own id.
    if (t.fit.root.norm() > 1e-12) t.captured.name = t.id = archive::sanitize_id(m->id + "." + group.id);
    t.files = m->files;
    group.motions.push_back(std::move(t));
  }
  return group;
}

}  // namespace synergy::study
