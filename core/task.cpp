#include <synergy/core/task.hpp>

#include <synergy/core/errors.hpp>

#include <charconv>
#include <stdexcept>

namespace synergy {

std::string Task::validate() const {
  if (targets.empty()) return "task has no targets";
  int last = 0;
  for (size_t i = 0; i < targets.size(); ++i) {
    if (!targets[i].target.allFinite()) return "target " + std::to_string(i + 1) + " is not finite";
    const int b = targets[i].begin_frame;
    if (i == 0) continue;
    if (b >= 0) {
      if (b <= last) return "target " + std::to_string(i + 1) + ": begin frame " + std::to_string(b) +
                            " must be after the previous one (" + std::to_string(last) + ")";
      last = b;
    }
  }
  return {};
}

Task task_of_single_segment(const Motion& motion) {
  if (motion.frames() < 1) throw InputError("motion '" + motion.name + "' has no frames");
  Task task;
  task.targets.push_back({motion.end_effector(motion.frames() - 1), 0});
  return task;
}

std::optional<Task> task_from_tags(const Motion& motion) {
  if (const auto it = motion.tags.find("switch_frames"); it != motion.tags.end()) {
    std::vector<int> switches;
    const std::string& s = it->second;
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t comma = std::min(s.find(',', start), s.size());
      int v = 0;
      const auto [p, ec] = std::from_chars(s.data() + start, s.data() + comma, v);
      if (ec != std::errc() || p != s.data() + comma || v <= 0 || v >= motion.frames() ||
          (!switches.empty() && v <= switches.back()))
        throw InputError("motion '" + motion.name + "': bad switch_frames tag '" + s + "'");
      switches.push_back(v);
      start = comma + 1;
    }
    Task task;
    int begin = 0;
    for (const int sw : switches) {
      task.targets.push_back({motion.end_effector(sw - 1), begin});
      begin = sw;
    }
    task.targets.push_back({motion.end_effector(motion.frames() - 1), begin});
    return task;
  }
  if (const auto it = motion.tags.find("segmented"); it != motion.tags.end() && it->second == "true")
    return task_of_single_segment(motion);
  return std::nullopt;
}

SegmentedMotion concatenate_segments(const Motion& a, const Motion& b) {
  if (a.roles != b.roles)
    throw InputError("concatenate: '" + a.name + "' and '" + b.name + "' have different points");
  if (a.rate_hz != b.rate_hz)
    throw InputError("concatenate: '" + a.name + "' and '" + b.name + "' have different frame rates");
  if (a.frames() < 1 || b.frames() < 1)
    throw InputError("concatenate: '" + a.name + "' or '" + b.name + "' has no frames");
  if (!a.has_role(Role::EndEffector)) throw InputError("concatenate: '" + a.name + "' has no end effector");
  SegmentedMotion out;
  Motion& m = out.motion;
  m.name = a.name + "+" + b.name;
  m.rate_hz = a.rate_hz;
  m.roles = a.roles;
  m.positions.resize(3, a.positions.cols() + b.positions.cols());
  m.positions << a.positions, b.positions;
  const bool angles = a.angles.size() != 0 && b.angles.size() != 0 && a.angles.rows() == b.angles.rows();
  if (angles) {
    m.angles.resize(a.angles.rows(), a.angles.cols() + b.angles.cols());
    m.angles << a.angles, b.angles;
    m.dof_names = a.dof_names;
  }
  m.tags = a.tags;
  m.tags.erase("segmented");
  m.tags["switch_frames"] = std::to_string(a.frames());
  m.tags["parts"] = a.name + "," + b.name;
  out.task.targets.push_back({a.end_effector(a.frames() - 1), 0});
  out.task.targets.push_back({b.end_effector(b.frames() - 1), a.frames()});
  return out;
}

}  // namespace synergy
