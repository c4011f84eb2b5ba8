#include <synergy/study/fit.hpp>

#include <filesystem>
#include <stdexcept>
#include <utility>

#include <synergy/core/errors.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/io/archive.hpp>
#include <synergy/io/load_motion.hpp>
#include <synergy/search/searcher.hpp>

namespace synergy::study {

namespace fs = std::filesystem;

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
  c.grouping = Grouping::All;
  c.all_group_id = "fit";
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
  std::vector<TrainingGroup> groups = resolve_training_groups(c);
  if (groups.empty()) throw InputError("motions: the files select no motion");
  const TrainingGroup& group = groups.front();
  if (c.fixed_theta0 && c.fixed_theta0->size() != group.chain->num_dofs())
    throw InputError("theta0: the chain has " + std::to_string(group.chain->num_dofs()) + " DoFs, got " +
                     std::to_string(c.fixed_theta0->size()) + " angles");
  StudyPlan plan = plan_study(c, groups);
  if (!c.output.empty()) {
    // An archive of independent fits: a cell it already holds gets the next free id.
    std::error_code ec;
    if (fs::exists(c.output, ec) || fs::exists(io::runs_folder(c.output), ec)) {
      const io::ArchiveReader reader(c.output);
      const std::string base = plan.cells.at(0).run_id;
      std::string id = base;
      for (int k = 2; reader.has_run(id); ++k) id = base + "." + std::to_string(k);
      if (id != base) rename_cell(plan, 0, id);
    }
  }
  options.write_archive = !c.output.empty();
  options.append = true;
  options.resume = false;
  std::optional<io::RunRecord> record;
  auto user = options.on_record;
  options.on_record = [&record, user](const io::RunRecord& r) {
    record = r;
    if (user) user(r);
  };
  run_study(c, plan, options);
  if (!record) throw std::logic_error("fit: the runner returned no record");
  if (record->status != io::RunStatus::Ok) throw Failure("fit " + record->run_id + " failed: " + record->message);
  FitOutcome out;
  out.record = std::move(*record);
  out.group = std::move(groups.front());
  out.archive = c.output;
  return out;
}

}  // namespace synergy::study
