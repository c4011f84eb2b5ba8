#include <synergy/study/fit.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include <synergy/core/errors.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/io/load_motion.hpp>
#include <synergy/search/searcher.hpp>

namespace synergy::study {

namespace fs = std::filesystem;

namespace {

/// 12 hex digits of FNV-1a 64: part of archived ids, so pinned here rather than shared with the
/// sweep's stream hash (which may change without renaming anybody's runs).
std::string digest12(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return std::string(buf, 12);
}

/// The training set of every fit made before fits were named by their motions.
constexpr const char* kOldFitGroup = "fit";

/// An archive of fits named by the old scheme (every fit's training set "fit", whatever it was
/// fitted on) cannot take new fits: report would pair its runs with nothing, or with each other
/// across different motions. A study with grouping "all" names its group "all", one with another
/// grouping records it, and fit_group_id never gives "fit", so such a run is an old fit.
void refuse_old_fits(const archive::ArchiveReader& reader, const std::string& archive) {
  for (const std::string& id : reader.run_ids()) {
    const archive::RunSummary s = reader.summary(id);
    const auto grouping = s.cell.extra.find("grouping");
    if (s.cell.role != archive::RunRole::Fit || s.cell.training_set != kOldFitGroup ||
        (grouping != s.cell.extra.end() && grouping->second != "all"))
      continue;
    throw InputError(archive + ": run '" + id +
                     "' is a fit of the old naming scheme (training set \"fit\" for any motions), so report could "
                     "not tell which motions its runs share; write this fit to a new archive (the old one still "
                     "reads and reports)");
  }
}

}  // namespace

std::string fit_group_id(const std::vector<std::string>& motion_ids, const std::string& point) {
  std::vector<std::string> sorted = motion_ids;
  std::sort(sorted.begin(), sorted.end());
  std::string joined;
  for (std::size_t i = 0; i < sorted.size(); ++i) joined += (i ? "\n" : "") + sorted[i];
  std::string id = sorted.size() == 1 ? archive::sanitize_id(sorted.front()) : std::string();
  if (id.empty() || id == kOldFitGroup)
    id = "fit-" + std::to_string(sorted.size()) + (sorted.size() == 1 ? "motion-" : "motions-") + digest12(joined);
  const std::size_t room = kMaxFitRunId > point.size() + 1 ? kMaxFitRunId - point.size() - 1 : 0;
  if (id.size() > room) {
    // Cut the motion part, keep a digest of all of it: distinct long ids stay distinct.
    const std::string tail = "-" + digest12(id);
    id = room > tail.size() ? id.substr(0, room - tail.size()) + tail : tail.substr(1);
  }
  return id;
}

void name_fit_group(const StudyConfig& fit, TrainingGroup& group) {
  std::vector<std::string> ids;
  for (const TrainingMotion& m : group.motions) ids.push_back(m.id);
  group.id = fit_group_id(ids, sweep_points(fit).at(0).id());
}

StudyConfig fit_study(const FitRequest& a) {
  if (a.motions.empty() && (!a.loaded || a.loaded->empty()))
    throw InputError("motions: give at least one motion file or loaded motion");
  if (a.budget < 1) throw InputError("budget: " + std::to_string(a.budget) + ": must be >= 1 evaluation");
  if (a.population < 0) throw InputError("population: " + std::to_string(a.population) + ": must be >= 0");
  (void)make_synergy_model(a.model);
  (void)make_ik_optimiser(a.ik, a.ik_options);
  (void)search::searcher_registration(a.searcher);
  for (const auto& [name, values] : a.searcher_options) {
    try {
      (void)search::make_searcher(name, values);  // checks the names and values of the options
    } catch (const InputError& e) {
      throw InputError("searcher options: " + std::string(e.what()));
    }
  }
  StudyConfig c;
  c.name = "fit";
  c.file = "synergy fit";
  c.text = a.command;
  c.base_dir = c.data_root = fs::current_path().string();
  c.output = a.archive.empty() ? std::string() : fs::absolute(a.archive).lexically_normal().string();
  c.seed = 1;
  c.seeds = {a.seed};
  for (const std::string& path : a.motions) {
    MotionSource s;
    s.format = io::motion_file_format(path);
    s.path = fs::absolute(path).lexically_normal().string();
    s.right_arm = !a.left_arm;
    s.select = a.select;
    c.sources.push_back(std::move(s));
  }
  if (a.loaded && !a.loaded->empty()) {
    MotionSource s;
    s.format = "memory";
    s.path = "<" + std::to_string(a.loaded->size()) + " motions in memory>";
    s.right_arm = !a.left_arm;
    s.select = a.select;
    s.motions = a.loaded;
    c.sources.push_back(std::move(s));
  }
  c.grouping = Grouping::All;  // one group, named by name_fit_group once its motions are known
  c.models = {a.model};
  c.iks = {a.ik};
  c.searchers = {a.searcher};
  c.searcher_options = a.searcher_options;
  c.budget = a.budget;
  c.population = a.population;
  c.evaluation = a.evaluation;
  c.ik = a.ik_options;
  c.arm_defaults.right = !a.left_arm;
  c.fixed_chain = a.chain;
  c.fixed_targets = a.targets;
  c.fixed_theta0 = a.theta0;
  return c;
}

FitOutcome run_fit(const FitRequest& request, SweepOptions options) {
  StudyConfig c = fit_study(request);
  std::error_code ec;
  const bool extend = !c.output.empty() && (fs::exists(c.output, ec) || fs::exists(archive::runs_folder(c.output), ec));
  if (extend) refuse_old_fits(archive::ArchiveReader(c.output), c.output);  // before the motions are loaded
  std::vector<TrainingGroup> groups = resolve_training_groups(c);
  if (groups.empty()) throw InputError("motions: the files select no motion");
  TrainingGroup& group = groups.front();
  name_fit_group(c, group);
  if (c.fixed_theta0 && c.fixed_theta0->size() != group.chain->num_dofs())
    throw InputError("theta0: the chain has " + std::to_string(group.chain->num_dofs()) + " DoFs, got " +
                     std::to_string(c.fixed_theta0->size()) + " angles");
  StudyPlan plan = plan_study(c, groups);
  if (extend) {
    // An archive of independent fits: a cell it already holds gets the next free id.
    const archive::ArchiveReader reader(c.output);
    const std::string base = plan.cells.at(0).run_id;
    std::string id = base;
    for (int k = 2; reader.has_run(id); ++k) id = base + "." + std::to_string(k);
    if (id != base) rename_cell(plan, 0, id);
  }
  options.write_archive = !c.output.empty();
  options.append = true;
  options.resume = false;
  std::optional<archive::RunRecord> record;
  auto user = options.on_record;
  options.on_record = [&record, user](const archive::RunRecord& r) {
    record = r;
    if (user) user(r);
  };
  run_study(c, plan, options);
  if (!record) throw std::logic_error("fit: the runner returned no record");
  if (record->status != archive::RunStatus::Ok) throw Failure("fit " + record->run_id + " failed: " + record->message);
  FitOutcome out;
  out.record = std::move(*record);
  out.group = std::move(groups.front());
  out.archive = c.output;
  return out;
}

}  // namespace synergy::study
