#include <synergy/study/recovery.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include <synergy/core/controller.hpp>
#include <synergy/core/errors.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/core/validation.hpp>
#include <synergy/search/random.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/sources.hpp>

namespace synergy::study {
namespace {

/// Salts the draw streams so that they share no key with a searcher's.
constexpr std::uint64_t kDrawSalt = 0x5EC0'7E57'D4A3'11CEull;

std::uint64_t name_hash(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a: stable across platforms, unlike std::hash
  for (const unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

double hand_path(const Motion& m) {
  double path = 0;
  for (int f = 1; f < m.frames(); ++f) path += (m.end_effector(f) - m.end_effector(f - 1)).norm();
  return path;
}

/// SA's mean distance over a problem's training motions as a function of its one gain g (the
/// scalar path, so the normaliser does not depend on the instruction set).
class SaDistance {
 public:
  explicit SaDistance(const search::FitProblem& problem) : objective_(as_sa(problem)), ws_(objective_), g_(1) {}
  double operator()(double gain) {
    g_ << gain;
    return objective_.score(ws_, g_) / objective_.num_references();
  }
  double lower() const { return objective_.lower()[0]; }
  double upper() const { return objective_.upper()[0]; }

 private:
  static search::FitProblem as_sa(search::FitProblem p) {
    p.model = "SA";
    p.evaluation = search::Evaluation::Scalar;
    return p;
  }
  search::Objective objective_;
  search::Objective::Workspace ws_;
  Params g_;
};

/// Active sigmoids: each sigmoid's midpoint o/s moved to a uniform time in [0, 0.8·duration], its
/// slope s kept (o = midpoint·s, within o's bounds). Sigmoids are the parameters named o, oK with
/// their s, sK.
void place_midpoints(Params& truth, const std::vector<std::string>& names, const Eigen::VectorXd& lo,
                     const Eigen::VectorXd& hi, double duration, search::Rng& rng) {
  for (size_t j = 0; j < names.size(); ++j) {
    if (names[j].empty() || names[j][0] != 'o') continue;
    const std::string slope = "s" + names[j].substr(1);
    const auto it = std::find(names.begin(), names.end(), slope);
    if (it == names.end()) continue;
    const auto k = static_cast<Eigen::Index>(it - names.begin());
    const auto i = static_cast<Eigen::Index>(j);
    truth[i] = std::clamp(rng.uniform(0.0, 0.8 * duration) * truth[k], lo[i], hi[i]);
  }
}

}  // namespace

RecoveryPool recovery_pool(const std::string& name, const std::string& study_file, const std::string& data_root) {
  StudyConfig study = read_study(study_file, data_root);
  RecoveryPool pool;
  pool.name = name;
  for (const TrainingGroup& g : resolve_training_groups(study))
    for (const TrainingMotion& m : g.motions) {
      if (m.task.targets.empty()) continue;
      // The first sub-movement only: a reach, up to the frame the next one begins at.
      const int frames = m.task.targets.size() > 1 && m.task.targets[1].begin_frame > 1 ? m.task.targets[1].begin_frame
                                                                                          : m.captured.frames();
      pool.entries.push_back({m.id, g.chain, m.theta0, m.task.targets.front().target, frames, m.captured.rate_hz});
    }
  return pool;
}

std::string RecoveryOptions::validate() const {
  if (cases_per_model < 1) return invalid_value("cases_per_model", cases_per_model, "must be >= 1");
  if (models.empty()) return "models: empty: name one model or more";
  if (ik.empty()) return "ik: empty: name one optimiser or more";
  if (!(target_jitter >= 0) || !std::isfinite(target_jitter))
    return invalid_value("target_jitter", target_jitter, "must be finite and >= 0");
  if (!(min_hand_path >= 0) || !std::isfinite(min_hand_path))
    return invalid_value("min_hand_path", min_hand_path, "must be finite and >= 0");
  if (!(min_normaliser >= 0) || !std::isfinite(min_normaliser))
    return invalid_value("min_normaliser", min_normaliser, "must be finite and >= 0");
  if (max_redraws < 0) return invalid_value("max_redraws", max_redraws, "must be >= 0");
  if (motions_per_case < 1) return invalid_value("motions_per_case", motions_per_case, "must be >= 1");
  if (!(max_final_fraction > 0) || !std::isfinite(max_final_fraction))
    return invalid_value("max_final_fraction", max_final_fraction, "must be finite and > 0");
  return {};
}

std::pair<double, double> sa_best_distance(const search::FitProblem& problem) {
  SaDistance f(problem);
  const double lo = f.lower(), hi = f.upper();
  constexpr int kScan = 401;
  double best = std::numeric_limits<double>::infinity();
  int best_i = 0;
  for (int i = 0; i < kScan; ++i) {
    const double v = f(lo + (hi - lo) * i / (kScan - 1));
    if (v < best) best = v, best_i = i;
  }
  double a = lo + (hi - lo) * std::max(0, best_i - 1) / (kScan - 1);
  double b = lo + (hi - lo) * std::min(kScan - 1, best_i + 1) / (kScan - 1);
  double best_x = lo + (hi - lo) * best_i / (kScan - 1);
  const double phi = (std::sqrt(5.0) - 1) / 2;
  double c = b - phi * (b - a), d = a + phi * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > 1e-7 * (hi - lo)) {
    if (fc < fd) {
      b = d, d = c, fd = fc;
      c = b - phi * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + phi * (b - a), fd = f(d);
    }
  }
  for (const auto& [x, v] : {std::pair{c, fc}, std::pair{d, fd}})
    if (v < best) best = v, best_x = x;
  return {best, best_x};
}

std::vector<RecoveryCase> draw_recovery_cases(const std::vector<RecoveryPool>& pools, const RecoveryOptions& options) {
  if (const std::string e = options.validate(); !e.empty()) throw InputError("recovery options: " + e);
  std::vector<const RecoveryPool*> usable;
  for (const RecoveryPool& p : pools)
    if (!p.entries.empty()) usable.push_back(&p);
  if (usable.empty()) throw InputError("recovery: no pool has a motion to draw start postures and targets from");
  std::vector<RecoveryCase> cases;
  for (const std::string& model_name : options.models) {
    const auto model = make_synergy_model(model_name);
    std::vector<std::string> names;
    for (int i = 0; i < options.cases_per_model; ++i) {
      const RecoveryPool& pool = *usable[static_cast<size_t>(i) % usable.size()];
      const std::string& ik_name = options.ik[static_cast<size_t>(i) % options.ik.size()];
      search::Rng rng(search::splitmix64(
          search::stream_key(options.draw_seed, name_hash(model_name), static_cast<std::uint64_t>(i), 0) ^ kDrawSalt));
      for (int redraw = 0;; ++redraw) {
        if (redraw > options.max_redraws)
          throw InputError("recovery: model " + model_name + ", case " + std::to_string(i) + ": no draw in " +
                           std::to_string(options.max_redraws) +
                           " redraws met min_hand_path, max_final_fraction and min_normaliser");
        RecoveryCase c;
        c.model = model_name;
        c.ik = ik_name;
        c.pool = pool.name;
        c.index = i;
        c.redraws = redraw;
        // The motions of a case share the first one's arm (a training group has one arm).
        const RecoveryPool::Entry& first =
            pool.entries[std::min(pool.entries.size() - 1, static_cast<size_t>(rng.uniform() * static_cast<double>(pool.entries.size())))];
        Eigen::VectorXd lo, hi;
        model->bounds(first.chain->num_dofs(), lo, hi);
        names = model->parameter_names(first.chain->num_dofs());
        c.truth.resize(lo.size());
        for (Eigen::Index j = 0; j < lo.size(); ++j) c.truth[j] = rng.uniform(lo[j], hi[j]);
        if (options.active_sigmoids) place_midpoints(c.truth, names, lo, hi, first.frames / first.rate_hz, rng);
        c.problem.chain = first.chain;
        c.problem.model = model_name;
        c.problem.ik = ik_name;
        c.problem.evaluation = search::Evaluation::Batched;
        auto ik = make_ik_optimiser(ik_name);
        bool usable_draw = true;
        for (int k = 0; k < options.motions_per_case && usable_draw; ++k) {
          const RecoveryPool::Entry& e =
              k == 0 ? first
                     : pool.entries[std::min(pool.entries.size() - 1,
                                             static_cast<size_t>(rng.uniform() * static_cast<double>(pool.entries.size())))];
          c.motion += (k ? "+" : "") + e.id;
          Eigen::Vector3d target = e.target;
          for (int a = 0; a < 3; ++a) target[a] += rng.uniform(-options.target_jitter, options.target_jitter);
          search::Reference ref;
          ref.theta0 = e.theta0;
          ref.task.targets.push_back({target, -1});
          ControllerOptions controller;
          controller.rate_hz = e.rate_hz;
          ref.captured = synthesize_frames(*first.chain, ref.theta0, ref.task, *ik, *model, c.truth, controller, e.frames);
          ref.captured.name = model_name + "_case" + std::to_string(i) + "_" + std::to_string(k);
          const Motion& m = ref.captured;
          const double start = (m.end_effector(0) - target).norm(), end = (m.end_effector(m.frames() - 1) - target).norm();
          usable_draw = hand_path(m) >= options.min_hand_path && end <= options.max_final_fraction * start;
          c.problem.references.push_back(std::move(ref));
        }
        if (!usable_draw) continue;
        if (model_name == "SA") {
          c.normaliser = SaDistance(c.problem)(1.0);
          c.sa_gain = 1.0;
        } else {
          std::tie(c.normaliser, c.sa_gain) = sa_best_distance(c.problem);
        }
        if (!(c.normaliser >= options.min_normaliser)) continue;
        cases.push_back(std::move(c));
        break;
      }
    }
  }
  return cases;
}

std::pair<std::string, OptionValues> parse_searcher_spec(const std::string& spec) {
  const size_t colon = spec.find(':');
  std::pair<std::string, OptionValues> out{spec.substr(0, colon), {}};
  if (colon == std::string::npos) return out;
  std::string rest = spec.substr(colon + 1);
  for (size_t start = 0; start <= rest.size();) {
    const size_t end = std::min(rest.find(';', start), rest.size());
    const std::string item = rest.substr(start, end - start);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw InputError("searcher '" + spec + "': '" + item + "': expected NAME=VALUE");
    out.second[item.substr(0, eq)] = option_value_from_text(item.substr(eq + 1));
    start = end + 1;
  }
  return out;
}

RecoveryResult run_recovery(const RecoveryCase& c, const std::string& searcher, std::int64_t budget,
                            std::uint64_t seed) {
  search::Engine engine(1);
  search::SearchSettings settings;
  settings.budget = budget * static_cast<std::int64_t>(c.problem.references.size());
  settings.seed = seed;
  settings.cell = static_cast<std::uint64_t>(c.index) + 1000003ull * name_hash(c.model);
  const auto [name, values] = parse_searcher_spec(searcher);
  const search::FitSummary s = search::fit(engine, c.problem, name, settings, values);
  RecoveryResult r;
  r.searcher = searcher;
  r.budget = budget;
  r.distance = s.best_distance;
  r.recovery = s.best_distance / c.normaliser;
  r.evaluations = s.evaluations;
  r.seconds = s.seconds;
  return r;
}

RecoverySummary summarise_recovery(std::vector<double> values) {
  RecoverySummary s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  s.median = stats::bootstrap_median(values);
  std::sort(values.begin(), values.end());
  const double pos = 0.9 * static_cast<double>(values.size() - 1);
  const size_t k = static_cast<size_t>(pos);
  const double frac = pos - static_cast<double>(k);
  s.p90 = k + 1 < values.size() ? values[k] + frac * (values[k + 1] - values[k]) : values[k];
  s.worst = values.back();
  return s;
}

std::vector<std::string> budget_warnings(const std::vector<archive::RunSummary>& runs, std::int64_t budget_per_motion,
                                         std::int64_t fold_budget_per_motion) {
  if (fold_budget_per_motion <= 0) fold_budget_per_motion = budget_per_motion;
  std::vector<std::string> out;
  const std::pair<archive::RunRole, std::int64_t> roles[] = {{archive::RunRole::Fit, budget_per_motion},
                                                             {archive::RunRole::Fold, fold_budget_per_motion}};
  for (const auto& [role, budget] : roles) {
    if (budget >= kDefaultSearcherSdBudget) continue;
    std::vector<std::string> models;
    for (const archive::RunSummary& r : runs)
      if (r.status == archive::RunStatus::Ok && r.cell.role == role && r.cell.searcher == search::kDefaultSearcher &&
          r.parameter_names.size() >= 21 && std::find(models.begin(), models.end(), r.cell.model) == models.end())
        models.push_back(r.cell.model);
    if (models.empty()) continue;
    std::string list;
    for (const std::string& m : models) list += (list.empty() ? "" : ", ") + m;
    const bool fold = role == archive::RunRole::Fold;
    out.push_back(std::string("report: ") + (fold ? "[generalise] fold budget " : "[fit] budget ") +
                  std::to_string(budget) + " evaluations per motion is below " +
                  std::to_string(kDefaultSearcherSdBudget) + ", where " + search::kDefaultSearcher +
                  "'s median SD recovery reaches 5% of SA's distance on the recovery benchmark (docs/results.md); its " +
                  list + (fold ? " fold fits" : " fits") + " (21 parameters or more) may be under-fitted");
  }
  return out;
}

std::vector<std::string> recorded_budget_warnings(const archive::ArchiveReader& reader,
                                                  const std::vector<archive::RunSummary>& runs) {
  if (!reader.has_provenance() || reader.provenance().resolved_config.empty()) return {};
  std::int64_t budget = 0, fold_budget = 0;
  try {
    const StudyConfig study = parse_recorded_study(reader.provenance().resolved_config, "the archive's recorded configuration");
    budget = study.budget;
    fold_budget = study.fold_budget_per_motion;
  } catch (const Error&) {
    return {};  // e.g. a model of a plug-in not loaded: the other tables still report
  }
  return budget_warnings(runs, budget, fold_budget);
}

}  // namespace synergy::study
