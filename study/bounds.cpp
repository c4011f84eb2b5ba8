#include <synergy/study/bounds.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <tuple>

#include <synergy/core/errors.hpp>
#include <synergy/core/synergy_model.hpp>

namespace synergy::study {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

std::vector<std::string> bound_warnings(const std::vector<std::string>& names, const Eigen::VectorXd& x,
                                        const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                        double relative_tolerance) {
  const auto n = static_cast<Eigen::Index>(names.size());
  if (x.size() != n || lower.size() != n || upper.size() != n)
    throw std::invalid_argument("bound_warnings: " + std::to_string(names.size()) + " names, " +
                                std::to_string(x.size()) + " values, " + std::to_string(lower.size()) + " and " +
                                std::to_string(upper.size()) + " bounds");
  // (side, lower, upper) in order of first appearance, with the parameters on it.
  std::vector<std::tuple<bool, double, double, std::string>> hits;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double width = upper[i] - lower[i];
    if (!(width > 0) || !std::isfinite(x[i])) continue;
    const double tol = relative_tolerance * width;
    const bool at_lower = x[i] - lower[i] <= tol, at_upper = upper[i] - x[i] <= tol;
    if (!at_lower && !at_upper) continue;
    const bool up = at_upper;
    const std::string& name = names[static_cast<std::size_t>(i)];
    auto it = std::find_if(hits.begin(), hits.end(), [&](const auto& h) {
      return std::get<0>(h) == up && std::get<1>(h) == lower[i] && std::get<2>(h) == upper[i];
    });
    if (it == hits.end()) hits.emplace_back(up, lower[i], upper[i], name);
    else std::get<3>(*it) += " = " + name;
  }
  std::vector<std::string> out;
  for (const auto& [up, lo, hi, joined] : hits)
    out.push_back(joined + " = " + number(up ? hi : lo) + ": on the " + (up ? "upper" : "lower") + " bound of [" +
                  number(lo) + ", " + number(hi) + "]");
  return out;
}

std::vector<std::string> run_bound_warnings(const std::vector<archive::RunSummary>& runs, std::size_t max_lines) {
  std::vector<std::string> out;
  std::size_t more = 0;
  std::map<std::string, std::unique_ptr<SynergyModel>> models;
  for (const archive::RunSummary& r : runs) {
    if (r.status != archive::RunStatus::Ok || r.cell.role != archive::RunRole::Fit || r.best_parameters.size() == 0)
      continue;
    auto m = models.find(r.cell.model);
    if (m == models.end()) {
      std::unique_ptr<SynergyModel> model;
      try {
        model = make_synergy_model(r.cell.model);
      } catch (const InputError&) {
        // A model registered by another program (a plug-in, Python): its bounds are not known here.
      }
      m = models.emplace(r.cell.model, std::move(model)).first;
    }
    if (!m->second) continue;
    const SynergyModel& model = *m->second;
    int dofs = 0;  // the chain's DoF count, from the parameter count
    for (int n = 1; n <= 64 && !dofs; ++n)
      if (model.parameter_count(n) == r.best_parameters.size()) dofs = n;
    if (!dofs) continue;
    Eigen::VectorXd lower, upper;
    model.bounds(dofs, lower, upper);
    for (const std::string& w : bound_warnings(model.parameter_names(dofs), r.best_parameters, lower, upper)) {
      if (out.size() < max_lines) out.push_back("report: " + r.run_id + ": " + w);
      else ++more;
    }
  }
  if (more) out.push_back("report: " + std::to_string(more) + " more parameters on a bound (synergy report --json lists the runs)");
  return out;
}

}  // namespace synergy::study
