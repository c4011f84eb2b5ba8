#include <synergy/study/sweep.hpp>
#include <synergy/study/fingerprint.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <tuple>

#include <synergy/core/controller.hpp>
#include <synergy/core/distance.hpp>
#include <synergy/core/errors.hpp>
#include <synergy/core/speed_profile.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/core/tabulated_model.hpp>
#include <synergy/search/objective.hpp>
#include <synergy/study/generalise.hpp>

namespace synergy::study {
namespace {

/// FNV-1a: a run's random streams are keyed by its id, so they do not depend on the plan's order.
std::uint64_t hash_id(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

std::unique_ptr<search::Searcher> make_study_searcher(const std::string& name, const SearcherOptionMap& options) {
  const auto it = options.find(name);
  return search::make_searcher(name, it == options.end() ? OptionValues{} : it->second);
}

std::vector<SweepCell> plan_sweep(const StudyConfig& study, const std::vector<TrainingGroup>& groups) {
  for (const std::string& s : study.searchers) make_study_searcher(s, study.searcher_options);  // validate early
  std::vector<SweepCell> cells;
  std::set<std::string> ids;
  for (const TrainingGroup& g : groups)
    for_each_point(study, [&](const SweepPoint& point) {
            SweepCell c;
            c.group = &g;
            c.point = point;
            c.run_id = archive::sanitize_id(g.id + "." + point.id());
            if (!ids.insert(c.run_id).second) throw InputError("two cells share the run id '" + c.run_id + "'");
            c.coordinates.training_set = g.id;
            record_point(point, c.coordinates);
            c.coordinates.extra["grouping"] = std::string(grouping_name(study.grouping));
            c.coordinates.extra["group"] = g.label;
            c.coordinates.extra["motions"] = std::to_string(g.motions.size());
            if (!g.motions.empty()) {
              c.coordinates.extra["subject"] = g.motions.front().subject;
              c.coordinates.extra["target"] = g.motions.front().target;
            }
            // [fit] budget is per training motion: a fit on n motions gets n times it, so every
            // candidate is scored as often whatever the group's size (fold fits likewise).
            c.settings.budget = study.budget * static_cast<std::int64_t>(std::max<size_t>(1, g.motions.size()));
            c.settings.seed = study.seed ^ (point.seed * 0x9E3779B97F4A7C15ull);
            c.settings.cell = hash_id(c.run_id);
            c.settings.population = study.population;
            cells.push_back(std::move(c));
          });
  return cells;
}

archive::RunRecord make_run_record(const std::string& run_id, const archive::CellCoordinates& cell,
                              const search::FitProblem& problem, const search::FitSummary& s,
                              const std::vector<std::string>& motion_ids, const search::Objective* searched) {
  if (motion_ids.size() != problem.references.size())
    throw std::logic_error("make_run_record: one motion id per training motion is needed");
  archive::RunRecord r;
  r.run_id = run_id;
  r.cell = cell;
  r.model = problem.model;
  r.ik = problem.ik;
  r.ik_options = problem.ik_options;
  r.controller = problem.controller;
  r.host = archive::host_name();
  r.cpu = archive::cpu_model();
  r.status = archive::RunStatus::Ok;
  r.message = s.message;
  r.stop_reason = std::string(search::fit_stop_name(s.stop));
  r.evaluations = s.evaluations;
  r.wall_time_s = s.seconds;
  r.best_parameters = s.best_params;
  const auto model = make_synergy_model(problem.model);
  const int n = problem.chain->num_dofs();
  r.parameter_names = model->parameter_names(n);
  model->bounds(n, r.parameter_lower, r.parameter_upper);
  r.best_distance = s.best_distance;
  r.cell.extra["pagmo_seed"] = std::to_string(s.pagmo_seed);
  for (size_t i = 0; i < s.history.size(); ++i) {
    const search::GenerationRecord& h = s.history[i];
    r.history.push_back({static_cast<std::int64_t>(i), h.evaluations, h.best, h.mean, h.worst, h.acceptance, h.step});
  }
  auto ik = make_ik_optimiser(problem.ik, problem.ik_options);
  for (size_t i = 0; i < problem.references.size(); ++i) {
    const search::Reference& ref = problem.references[i];
    archive::SynthesisRecord sr;
    sr.motion_id = motion_ids[i];
    sr.chain = archive::chain_record(*problem.chain);
    sr.theta0 = Eigen::VectorXd(ref.theta0);
    sr.task = ref.task;
    sr.frames = ref.captured.frames();
    const ControllerOptions opt = scoring_options(problem.controller, ref.captured);
    sr.rate_hz = opt.rate_hz;
    SynthesisSummary ss;
    sr.motion = synthesize_frames(*problem.chain, ref.theta0, ref.task, *ik, *model, s.best_params, opt, sr.frames, &ss);
    sr.motion.name = motion_ids[i] + "@" + run_id;
    sr.distance = ss.stop == StopReason::NumericalFailure ? std::numeric_limits<double>::infinity()
                                                          : distance(ref.captured, sr.motion);
    sr.stop_reason = std::string(stop_reason_name(ss.stop));
    // A model computed by callbacks stores the tables it applied, so the run replays without it.
    sr.model_tables = model_tables(*model, s.best_params, n, 1.0 / opt.rate_hz, sr.frames);
    sr.held_from_frame = ss.held_from_frame;
    sr.final_error = ss.final_error;
    r.syntheses.push_back(std::move(sr));
  }
  if (problem.speed_weight > 0) {
    // The search minimised J = d + w·e; the archive keeps J, the speed error e and the distance d
    // (best_distance, the syntheses' mean) apart.
    r.speed_weight = problem.speed_weight;
    r.objective = s.best_distance;
    double e = 0.0;
    for (size_t i = 0; i < r.syntheses.size(); ++i)
      e += speed_error(hand_speed_profile(r.syntheses[i].motion), hand_speed_profile(problem.references[i].captured));
    r.speed_error = e / static_cast<double>(r.syntheses.size());
    r.best_distance = syntheses_mean_distance(r);
  }
  if (searched && searched->evaluation() == search::Evaluation::Batched) {
    // The search saw batched values; what the archive calls the run's distance is what replay
    // recomputes, the scalar syntheses' mean (equal up to rounding, core/batch_scorer.hpp).
    r.evaluation = std::string(search::evaluation_name(search::Evaluation::Batched));
    r.simd_isa = std::string(simd_isa_name(searched->batch_isa()));
    r.batch_lanes = searched->batch_lanes();
    r.search_distance = s.best_distance;
    r.best_distance = syntheses_mean_distance(r);
  }
  return r;
}

double syntheses_mean_distance(const archive::RunRecord& record) {
  double total = 0.0;
  for (const archive::SynthesisRecord& sr : record.syntheses) total += sr.distance;
  return total / static_cast<double>(record.syntheses.size());
}

search::FitProblem study_fit_problem(const StudyConfig& study, const TrainingGroup& group, const SweepPoint& point) {
  search::FitProblem problem;
  problem.chain = group.chain;
  problem.model = point.model;
  problem.ik = point.ik;
  problem.ik_options = point.ik_options;
  problem.controller = point.controller;
  problem.evaluation = study.evaluation;
  problem.speed_weight = point.speed_weight;
  for (const TrainingMotion& m : group.motions) problem.references.push_back({m.captured, m.theta0, m.task});
  return problem;
}

search::FitProblem study_fit_problem(const StudyConfig& study, const TrainingGroup& group,
                                     const std::string& model, const std::string& ik, double speed_weight) {
  SweepPoint point;
  point.model = model;
  point.ik = ik;
  point.speed_weight = speed_weight;
  point.ik_options = study.ik;
  point.controller = study.controller;
  return study_fit_problem(study, group, point);
}

archive::RunRecord failed_run(const StudyConfig& study, const std::string& run_id, const archive::CellCoordinates& cell,
                         const std::string& model, const std::string& ik, const std::string& message) {
  archive::RunRecord r;
  r.run_id = run_id;
  r.cell = cell;
  r.model = model;
  r.ik = ik;
  r.ik_options = study.ik;
  r.controller = study.controller;
  r.status = archive::RunStatus::Failed;
  r.message = message;
  r.stop_reason = "failed";
  r.best_distance = std::numeric_limits<double>::quiet_NaN();
  return r;
}

archive::RunRecord run_cell(search::Engine& engine, const StudyConfig& study, const SweepCell& cell,
                       const std::vector<WarmStartPoint>& warm) {
  const auto start = std::chrono::steady_clock::now();
  archive::RunRecord r;
  try {
    const search::FitProblem problem = study_fit_problem(study, *cell.group, cell.point);
    std::vector<std::string> ids;
    for (const TrainingMotion& m : cell.group->motions) ids.push_back(m.id);
    const search::Objective objective(problem);
    search::Evaluator evaluator(objective, engine.stop_flag(), engine.evaluation_counter());
    auto searcher = make_study_searcher(cell.point.searcher, study.searcher_options);
    search::SearchSettings settings = cell.settings;
    std::string sources;
    for (const WarmStartPoint& w : warm) {
      settings.initial.push_back(w.parameters);
      sources += (sources.empty() ? "" : ",") + w.run_id;
    }
    const search::FitSummary s = searcher->fit(engine, evaluator, settings);
    r = make_run_record(cell.run_id, cell.coordinates, problem, s, ids, &objective);
    r.warm_start = sources;
  } catch (const search::Stopped&) {
    throw;  // a stop is not a failed run: nothing is recorded, --resume redoes the cell
  } catch (const std::exception& e) {
    r = failed_run(study, cell.run_id, cell.coordinates, cell.point.model, cell.point.ik, e.what());
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

NestedSources nested_sources(const StudyConfig& study, const std::vector<SweepCell>& cells) {
  NestedSources out{std::vector<std::vector<std::size_t>>(cells.size()), std::vector<int>(cells.size(), 0)};
  if (study.warm_start != WarmStart::Nested) return out;
  auto& sources = out.sources;
  auto& depth = out.depth;
  // Only cells of the same training group and the same values on the axes that split warm-start
  // groups can nest: bucket them first, so planning stays linear in the cells for a fixed number
  // of models.
  using Bucket = std::pair<const TrainingGroup*, std::string>;
  std::map<Bucket, std::vector<std::size_t>> buckets;
  for (std::size_t i = 0; i < cells.size(); ++i) buckets[{cells[i].group, cells[i].point.nesting_key()}].push_back(i);
  std::map<std::string, std::unique_ptr<SynergyModel>> models;
  const auto model = [&](const std::string& name) -> const SynergyModel& {
    auto& m = models[name];
    if (!m) m = make_synergy_model(name);
    return *m;
  };
  std::map<std::pair<std::string, std::string>, bool> contains;  // (larger, smaller) on this chain size
  for (const auto& [key, members] : buckets) {
    const int n = key.first->chain->num_dofs();
    for (const std::size_t i : members)
      for (const std::size_t j : members) {
        if (i == j) continue;
        const std::string& larger = cells[i].point.model;
        const std::string& smaller = cells[j].point.model;
        const auto pair = std::make_pair(larger + "@" + std::to_string(n), smaller);
        auto it = contains.find(pair);
        if (it == contains.end())
          it = contains.emplace(pair, model_contains(model(larger), model(smaller), n)).first;
        if (it->second) sources[i].push_back(j);
      }
    // Depth in the nesting: a cell runs after its sources. More rounds than cells means a cycle.
    for (std::size_t round = 0;; ++round) {
      bool changed = false;
      for (const std::size_t i : members)
        for (const std::size_t j : sources[i])
          if (depth[i] < depth[j] + 1) {
            depth[i] = depth[j] + 1;
            changed = true;
          }
      if (!changed) break;
      if (round > members.size())
        for (const std::size_t i : members)
          if (!sources[i].empty())
            throw InputError("warm_start = \"nested\": models " + cells[i].point.model + " and " + cells[sources[i][0]].point.model +
                             " declare that each contains the other (SynergyModel::embed)");
    }
  }
  for (auto& list : sources)
    std::stable_sort(list.begin(), list.end(), [&](std::size_t a, std::size_t b) { return depth[a] > depth[b]; });
  return out;
}

double ik_cost_factor(const std::string& ik) {
  // BM_Synthesize/SC/<IK> of synergy_bench against JT's, medians of 5 in one run on the 2-core
  // development VM: JT 25.0 µs, NJT 23.3, SVD 44.5, DLS 33.7 per 150 frames (SA/JT 23.3, SD/JT 26.3:
  // models share a factor).
  if (ik == "SVD") return 1.8;
  if (ik == "DLS") return 1.35;
  return 1.0;  // JT and user optimisers
}

double job_cost(double evaluations, double mean_frames, const std::string& ik) {
  return evaluations * std::max(mean_frames, 1.0) * ik_cost_factor(ik);
}

double mean_frames(const TrainingGroup& g) {
  double total = 0;
  for (const TrainingMotion& m : g.motions) total += m.captured.frames();
  return g.motions.empty() ? 1.0 : total / static_cast<double>(g.motions.size());
}

std::vector<SweepJob> sweep_jobs(const StudyConfig& study, const std::vector<SweepCell>& cells) {
  const auto [sources, phase] = nested_sources(study, cells);
  std::vector<SweepJob> jobs;
  jobs.reserve(cells.size());
  // One settings digest per searcher and one data digest per group, whatever the cell count.
  std::map<std::string, std::string> settings;
  std::map<const TrainingGroup*, std::string> data;
  const auto fingerprint = [&](const SweepCell& cell) {
    auto s = settings.find(cell.point.searcher);
    if (s == settings.end()) s = settings.emplace(cell.point.searcher, settings_fingerprint(study, cell.point.searcher)).first;
    auto d = data.find(cell.group);
    if (d == data.end()) d = data.emplace(cell.group, data_fingerprint({cell.group})).first;
    return archive::Fingerprint{s->second, d->second};
  };
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const SweepCell& cell = cells[i];
    std::vector<std::string> needs, source_models;
    for (const std::size_t j : sources[i]) {
      needs.push_back(cells[j].run_id);
      source_models.push_back(cells[j].point.model);
    }
    auto run = [&study, &cell, needs, source_models](search::Engine& engine, const FinishedRuns& finished) {
      std::vector<WarmStartPoint> warm;
      if (!needs.empty()) {
        const auto larger = make_synergy_model(cell.point.model);
        const int n = cell.group->chain->num_dofs();
        for (std::size_t k = 0; k < needs.size(); ++k) {
          const auto it = finished.find(needs[k]);
          if (it == finished.end() || !it->second.ok) continue;  // a failed smaller fit: no warm start from it
          std::optional<Params> p = larger->embed(*make_synergy_model(source_models[k]), it->second.parameters, n);
          if (p) warm.push_back({needs[k], std::move(*p)});
        }
      }
      return run_cell(engine, study, cell, warm);
    };
    jobs.push_back({cell.run_id, phase[i], job_cost(static_cast<double>(cell.settings.budget), mean_frames(*cell.group), cell.point.ik),
                    static_cast<double>(cell.settings.budget), std::move(needs), std::move(run),
                    fingerprint(cell)});
  }
  return jobs;
}

StudyPlan plan_study(const StudyConfig& study, const std::vector<TrainingGroup>& groups) {
  // A bad SYNERGY_SIMD ends the study here, in one line, not as one failed run per cell.
  if (study.evaluation == search::Evaluation::Batched) (void)default_simd_isa();
  StudyPlan plan;
  for (const TrainingGroup& g : groups) plan.stored.push_back(&g);
  if (study.generalise.empty()) {
    plan.cells = plan_sweep(study, groups);
    plan.jobs = sweep_jobs(study, plan.cells);
    return plan;
  }
  auto generalisation = std::make_shared<GeneralisationPlan>(plan_generalisation(study, groups));
  for (const TrainingGroup& g : generalisation->fold_groups) plan.stored.push_back(&g);
  plan.jobs = generalisation_jobs(study, *generalisation);
  plan.generalisation = std::move(generalisation);
  return plan;
}

void rename_cell(StudyPlan& plan, std::size_t index, std::string run_id) {
  if (plan.generalisation || index >= plan.cells.size() || plan.jobs.size() != plan.cells.size())
    throw std::logic_error("rename_cell: no cell " + std::to_string(index) + " in a plain sweep's plan");
  if (const std::string e = archive::validate_id(run_id); !e.empty()) throw InputError("run id: " + e);
  SweepCell& c = plan.cells[index];
  c.run_id = run_id;
  c.settings.cell = hash_id(run_id);
  plan.jobs[index].run_id = std::move(run_id);
}

double StudyPlan::work() const {
  double total = 0;
  for (const SweepJob& j : jobs) total += j.cost;
  return total;
}

SweepResult run_study(const StudyConfig& study, const StudyPlan& plan, const SweepOptions& options,
                      JobExecutor* executor) {
  return run_jobs(study, plan.stored, plan.jobs, options, executor);
}

SweepResult run_sweep(const StudyConfig& study, const std::vector<TrainingGroup>& groups,
                      const SweepOptions& options) {
  return run_study(study, plan_study(study, groups), options);
}

}  // namespace synergy::study
