#include <synergy/study/generalise.hpp>
#include <synergy/study/fingerprint.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>

#include <synergy/search/objective.hpp>

namespace synergy::study {
namespace {

std::string short_name(TransferScheme scheme) {
  switch (scheme) {
    case TransferScheme::LeaveOneTargetOut: return "loto";
    case TransferScheme::LeaveOneSubjectOut: return "loso";
    case TransferScheme::NearestTarget: return "nn";
    case TransferScheme::InterpolatedTarget: return "idw";
  }
  return "x";
}

/// Distinct values in first-appearance order.
template <typename F>
std::vector<std::string> distinct(const std::vector<TrainingGroup>& groups, F value) {
  std::vector<std::string> out;
  for (const TrainingGroup& g : groups)
    if (std::find(out.begin(), out.end(), value(g)) == out.end()) out.push_back(value(g));
  return out;
}

const TrainingMotion& only(const TrainingGroup& g) { return g.motions.front(); }

/// A fit's key for pairing: its training group and its point on every axis.
std::string cell_key(const std::string& group, const SweepPoint& point) { return group + "|" + point.id(); }

}  // namespace

GeneralisationPlan plan_generalisation(const StudyConfig& study, const std::vector<TrainingGroup>& groups) {
  if (study.generalise.empty()) throw std::logic_error("generalise: the study has no [generalise] table");
  for (const TrainingGroup& g : groups)
    if (g.motions.size() != 1)
      throw std::logic_error("generalise: group '" + g.label + "' holds " + std::to_string(g.motions.size()) +
                                  " motions; a generalisation study fits one motion per group");
  GeneralisationPlan plan;
  plan.motion_fits = plan_sweep(study, groups);
  std::map<std::string, std::string> run_of;  // cell_key -> run id
  for (const SweepCell& c : plan.motion_fits)
    run_of[cell_key(c.group->id, c.point)] = c.run_id;

  const auto subjects = distinct(groups, [](const TrainingGroup& g) { return only(g).subject; });
  const auto targets = distinct(groups, [](const TrainingGroup& g) { return only(g).target; });
  const auto add_fold = [&](TransferScheme scheme, const std::string& subject, const std::string& target,
                            bool train_on_subject) {
    // train_on_subject: the subject's other targets (LOTO); otherwise the other subjects' reaches
    // to the target (LOSO).
    std::vector<const TrainingMotion*> train;
    std::vector<const TrainingGroup*> test;
    for (const TrainingGroup& g : groups) {
      const TrainingMotion& m = only(g);
      if (m.subject == subject && m.target == target) test.push_back(&g);
      else if (train_on_subject ? m.subject == subject : m.target == target) train.push_back(&m);
    }
    if (train.empty() || test.empty()) return;
    TransferFold f;
    f.scheme = scheme;
    f.id = archive::sanitize_id(short_name(scheme) + "." + subject + ".t" + target);
    f.label = "subject " + subject + ", target " + target + " held out";
    f.train = plan.fold_groups.size();
    f.test = std::move(test);
    plan.fold_groups.push_back(regroup(study, f.id, "fold " + f.id, train));
    plan.folds.push_back(std::move(f));
  };
  for (const TransferScheme scheme : study.generalise) {
    const size_t before = plan.folds.size();
    if (scheme == TransferScheme::LeaveOneTargetOut) {
      for (const std::string& s : subjects)
        for (const std::string& t : targets) add_fold(scheme, s, t, true);
      if (plan.folds.size() == before)
        throw InputError("generalise: leave_one_target_out needs a subject with reaches to two targets or more");
    } else if (scheme == TransferScheme::LeaveOneSubjectOut) {
      for (const std::string& t : targets)
        for (const std::string& s : subjects) add_fold(scheme, s, t, false);
      if (plan.folds.size() == before)
        throw InputError("generalise: leave_one_subject_out needs two subjects or more reaching the same target");
    }
  }

  // Fold fits: a fold on n motions gets n times the per-motion budget, so that every candidate
  // gets as many scores as in a per-motion fit.
  plan.fold_fits = plan_sweep(study, plan.fold_groups);
  const std::int64_t per_motion = study.fold_budget_per_motion > 0 ? study.fold_budget_per_motion : study.budget;
  std::map<std::string, const TransferFold*> fold_of;
  for (const TransferFold& f : plan.folds) fold_of[f.id] = &f;
  for (SweepCell& c : plan.fold_fits) {
    const TransferFold& f = *fold_of.at(c.group->id);
    c.settings.budget = per_motion * static_cast<std::int64_t>(c.group->motions.size());
    c.coordinates.role = archive::RunRole::Fold;
    c.coordinates.transfer.scheme = std::string(transfer_scheme_name(f.scheme));
    c.coordinates.transfer.fold = f.id;
    c.coordinates.extra["held_out"] = f.label;
    c.coordinates.extra["grouping"] = "fold";
    c.coordinates.extra["target"] = only(*f.test.front()).target;
    c.coordinates.extra["subject"] = only(*f.test.front()).subject;
    run_of[cell_key(c.group->id, c.point)] = c.run_id;
  }

  // `sources`: (group id, weight) of the fits whose parameters are used.
  using Sources = std::vector<std::pair<std::string, double>>;
  const auto add_transfer = [&](TransferScheme scheme, const std::string& fold, const Sources& sources,
                                const TrainingGroup& test) {
    for_each_point(study, [&](const SweepPoint& point) {
            TransferJob j;
            j.scheme = scheme;
            j.fold = fold;
            for (const auto& [group, weight] : sources) {
              j.sources.push_back(run_of.at(cell_key(group, point)));
              j.weights.push_back(weight);
            }
            j.source_run = j.sources.front();
            j.test = &test;
            j.point = point;
            j.run_id = archive::sanitize_id("xfer." + short_name(scheme) + "." + test.id + "." + point.id());
            archive::CellCoordinates& c = j.coordinates;
            c.training_set = test.id;  // pairs with the held-out motion's own per-motion fit
            record_point(point, c);
            c.role = archive::RunRole::Transfer;
            c.transfer.scheme = std::string(transfer_scheme_name(scheme));
            c.transfer.fold = fold;
            c.transfer.source_run = j.source_run;
            c.transfer.sources = j.sources;
            c.transfer.weights = j.weights;
            c.extra["grouping"] = "motion";
            c.extra["group"] = test.label;
            c.extra["subject"] = only(test).subject;
            c.extra["target"] = only(test).target;
            plan.transfers.push_back(std::move(j));
          });
  };
  for (const TransferFold& f : plan.folds)
    for (const TrainingGroup* t : f.test) add_transfer(f.scheme, f.id, {{plan.fold_groups[f.train].id, 1.0}}, *t);
  const auto wants = [&](TransferScheme k) {
    return std::find(study.generalise.begin(), study.generalise.end(), k) != study.generalise.end();
  };
  for (const TransferScheme scheme : {TransferScheme::NearestTarget, TransferScheme::InterpolatedTarget}) {
    if (!wants(scheme)) continue;
    const size_t before = plan.transfers.size();
    for (const TrainingGroup& g : groups) {
      const TrainingMotion& m = only(g);
      if (m.task.targets.empty()) continue;
      // The same subject's motions at other targets, nearest first (ties: first in study order).
      std::vector<std::pair<double, const TrainingGroup*>> others;
      for (const TrainingGroup& h : groups) {
        const TrainingMotion& c = only(h);
        if (c.subject != m.subject || c.target == m.target || c.task.targets.empty()) continue;
        others.push_back({(c.task.targets.front().target - m.task.targets.front().target).norm(), &h});
      }
      if (others.empty()) continue;
      std::stable_sort(others.begin(), others.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      Sources sources;
      if (scheme == TransferScheme::NearestTarget) {
        sources.push_back({others.front().second->id, 1.0});
      } else {
        // Shepard's inverse-distance weighting, power 2 (targets closer than 1 mm count as 1 mm).
        double total = 0;
        for (const auto& [d, h] : others) total += 1.0 / std::max(d * d, 1e-6);
        for (const auto& [d, h] : others) sources.push_back({h->id, 1.0 / std::max(d * d, 1e-6) / total});
      }
      add_transfer(scheme, others.front().second->id, sources, g);
    }
    if (plan.transfers.size() == before)
      throw InputError("generalise: " + std::string(transfer_scheme_name(scheme)) +
                                  " needs a subject with reaches to two targets or more");
  }
  return plan;
}

Eigen::VectorXd transfer_parameters(const TransferJob& job, const FinishedRuns& finished, std::string& error) {
  Eigen::VectorXd p;
  for (size_t i = 0; i < job.sources.size(); ++i) {
    const auto it = finished.find(job.sources[i]);
    if (it == finished.end() || !it->second.ok) {
      error = "source run " + job.sources[i] + (it == finished.end() ? " is missing" : " failed");
      return {};
    }
    if (i == 0) p = Eigen::VectorXd::Zero(it->second.parameters.size());
    if (it->second.parameters.size() != p.size()) {
      error = "source runs " + job.sources.front() + " and " + job.sources[i] + " differ in their number of parameters";
      return {};
    }
    p += job.weights[i] * it->second.parameters;
  }
  if (job.sources.empty()) error = "transfer " + job.run_id + " has no source run";
  return p;
}

archive::RunRecord run_transfer(const StudyConfig& study, const TransferJob& job, const Eigen::VectorXd& parameters) {
  const auto start = std::chrono::steady_clock::now();
  archive::RunRecord r;
  try {
    const TrainingGroup& g = *job.test;
    search::FitProblem problem = study_fit_problem(study, g, job.point);
    problem.evaluation = search::Evaluation::Scalar;  // nothing is searched: the syntheses score it
    const search::Objective objective(problem);       // validates the problem
    if (parameters.size() != objective.dimension())
      throw InputError("run '" + job.source_run + "' has " + std::to_string(parameters.size()) +
                                  " parameters, model " + job.point.model + " on this chain needs " +
                                  std::to_string(objective.dimension()));
    search::FitSummary s;
    s.searcher = job.point.searcher;
    s.best_params = parameters;
    s.evaluations = static_cast<std::int64_t>(problem.references.size());
    r = make_run_record(job.run_id, job.coordinates, problem, s, {g.motions.front().id});
    r.best_distance = syntheses_mean_distance(r);
    // A speed-weighted fit's parameters: J = d + w·e on the held-out motion (nothing was searched).
    if (r.speed_weight > 0) r.objective = r.best_distance + r.speed_weight * r.speed_error;
    r.stop_reason = "transfer";
    r.message = job.sources.size() > 1
                    ? "weighted mean of the parameters of " + std::to_string(job.sources.size()) + " runs (nearest " +
                          job.source_run + ")"
                    : "parameters of run " + job.source_run;
  } catch (const search::Stopped&) {
    throw;
  } catch (const std::exception& e) {
    r = failed_run(study, job.run_id, job.coordinates, job.point.model, job.point.ik, e.what());
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

SweepResult run_generalisation(const StudyConfig& study, const std::vector<TrainingGroup>& groups,
                               const SweepOptions& options) {
  return run_generalisation(study, groups, plan_generalisation(study, groups), options);
}

std::vector<SweepJob> generalisation_jobs(const StudyConfig& study, const GeneralisationPlan& plan) {
  std::vector<SweepJob> jobs = sweep_jobs(study, plan.motion_fits);
  for (SweepJob& j : sweep_jobs(study, plan.fold_fits)) jobs.push_back(std::move(j));
  int transfer_phase = 1;  // after every fit (nested warm starts put fits in several phases)
  for (const SweepJob& j : jobs) transfer_phase = std::max(transfer_phase, j.phase + 1);
  std::map<std::string, std::string> settings;
  for (const TransferJob& t : plan.transfers) {
    auto s = settings.find(t.point.searcher);
    if (s == settings.end()) s = settings.emplace(t.point.searcher, settings_fingerprint(study, t.point.searcher)).first;
    const archive::Fingerprint fingerprint{s->second, t.test ? data_fingerprint({t.test}) : data_fingerprint({})};
    jobs.push_back({t.run_id, transfer_phase, job_cost(1.0, t.test ? mean_frames(*t.test) : 1.0, t.point.ik), 1.0, t.sources,
                    [&study, &t](search::Engine&, const FinishedRuns& finished) {
                      std::string error;
                      const Eigen::VectorXd p = transfer_parameters(t, finished, error);
                      return error.empty() ? run_transfer(study, t, p)
                                           : failed_run(study, t.run_id, t.coordinates, t.point.model, t.point.ik, error);
                    },
                    fingerprint});
  }
  return jobs;
}

SweepResult run_generalisation(const StudyConfig& study, const std::vector<TrainingGroup>& groups,
                               const GeneralisationPlan& plan, const SweepOptions& options) {
  std::vector<const TrainingGroup*> stored;
  for (const TrainingGroup& g : groups) stored.push_back(&g);
  for (const TrainingGroup& g : plan.fold_groups) stored.push_back(&g);
  return run_jobs(study, stored, generalisation_jobs(study, plan), options);
}

}  // namespace synergy::study
