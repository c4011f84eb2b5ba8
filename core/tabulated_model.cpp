#include <synergy/core/tabulated_model.hpp>

#include <synergy/core/arguments.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <synergy/core/errors.hpp>

namespace synergy {

namespace {

std::string shape(const Eigen::MatrixXd& m) { return std::to_string(m.rows()) + "×" + std::to_string(m.cols()); }

}  // namespace

std::string ModelTables::validate(int n) const {
  if (!(dt > 0.0) || !std::isfinite(dt)) return "dt: " + std::to_string(dt) + ": must be a positive number";
  const bool gains_ok = (gains.rows() == 1 && gains.cols() == 1) || (gains.rows() == n && gains.cols() == 1) ||
                        (gains.rows() == n && gains.cols() == n);
  if (!gains_ok)
    return "gains: shape " + shape(gains) + ": expected a scalar, " + std::to_string(n) + " values or a " +
           std::to_string(n) + "×" + std::to_string(n) + " matrix";
  if (phi.cols() < 1 || (phi.rows() != 1 && phi.rows() != n))
    return "phi: shape " + shape(phi) + ": expected one value per time (1×T) or per DoF and time (" +
           std::to_string(n) + "×T)";
  if (!gains.allFinite()) return "gains: not all finite";
  if (!phi.allFinite()) return "phi: not all finite";
  return {};
}

TabulatedModel::TabulatedModel(std::string name, int n, ModelTables tables, std::vector<std::string> names,
                               Eigen::VectorXd lower, Eigen::VectorXd upper)
    : name_(std::move(name)), n_(n), tables_(std::move(tables)), names_(std::move(names)),
      lower_(std::move(lower)), upper_(std::move(upper)) {
  if (const std::string e = tables_.validate(n); !e.empty()) throw InputError("model " + name_ + ": tables: " + e);
  if (lower_.size() != static_cast<Eigen::Index>(names_.size()) || upper_.size() != lower_.size())
    throw InputError("model " + name_ + ": " + std::to_string(names_.size()) + " parameter names but " +
                     std::to_string(lower_.size()) + " lower and " + std::to_string(upper_.size()) + " upper bounds");
}

int TabulatedModel::parameter_count(int /*n*/) const { return static_cast<int>(names_.size()); }

void TabulatedModel::bounds(int /*n*/, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  lower = lower_;
  upper = upper_;
}

std::vector<std::string> TabulatedModel::parameter_names(int /*n*/) const { return names_; }

Params TabulatedModel::neutral(int /*n*/) const { return (lower_ + upper_) / 2.0; }

void TabulatedModel::apply(double t, const VectorQ& /*theta*/, const VectorQ& dtheta, const Params& /*p*/,
                           VectorQ& out) const {
  const Eigen::Index n = dtheta.size();
  const Eigen::MatrixXd& g = tables_.gains;
  if (g.cols() == n && g.rows() == n && n > 1) {
    VectorQ tmp(n);
    for (Eigen::Index i = 0; i < n; ++i) tmp[i] = g.row(i).dot(dtheta);
    out = tmp;
  } else if (g.rows() == n && n > 1) {
    out = g.col(0).cwiseProduct(dtheta);
  } else {
    out = g(0, 0) * dtheta;
  }
  const Eigen::Index last = tables_.phi.cols() - 1;
  const double j = std::round(t / tables_.dt);
  const Eigen::Index col = j <= 0 ? 0 : (j >= static_cast<double>(last) ? last : static_cast<Eigen::Index>(j));
  if (tables_.phi.rows() == 1) {
    out *= tables_.phi(0, col);
  } else {
    for (Eigen::Index i = 0; i < n; ++i) out[i] *= tables_.phi(i, col);
  }
}

std::unique_ptr<const SynergyModel> TabulatedModel::bind(const Params& /*p*/, int n, double dt, int frames) const {
  if (n != n_)
    throw InputError("model " + name_ + ": its tables are for " + std::to_string(n_) + " DoFs, not " +
                     std::to_string(n));
  if (std::abs(dt - tables_.dt) > 1e-12 * tables_.dt)
    throw InputError("model " + name_ + ": its tables are at dt = " + std::to_string(tables_.dt) +
                     " s, the synthesis runs at dt = " + std::to_string(dt) + " s");
  if (frames > tables_.phi.cols())
    throw InputError("model " + name_ + ": its tables cover " + std::to_string(tables_.phi.cols()) +
                     " frames, the synthesis has " + std::to_string(frames));
  return nullptr;
}

std::string ParameterSpec::validate() const {
  const auto k = static_cast<Eigen::Index>(names.size());
  if (lower.size() != k || upper.size() != k || neutral.size() != k)
    return std::to_string(k) + " names but " + std::to_string(lower.size()) + " lower bounds, " +
           std::to_string(upper.size()) + " upper bounds and " + std::to_string(neutral.size()) + " neutral values";
  for (Eigen::Index i = 0; i < k; ++i) {
    const std::string& name = names[static_cast<size_t>(i)];
    if (name.empty()) return "parameter " + std::to_string(i) + ": empty name";
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i]) || !(lower[i] <= upper[i]))
      return name + ": bounds [" + std::to_string(lower[i]) + ", " + std::to_string(upper[i]) +
             "] must be finite with lower <= upper";
    if (!(neutral[i] >= lower[i] && neutral[i] <= upper[i]))
      return name + ": neutral value " + std::to_string(neutral[i]) + " is outside its bounds";
  }
  return {};
}

CallbackModel::CallbackModel(std::string name, ModelCallbacks callbacks)
    : name_(std::move(name)), callbacks_(std::move(callbacks)) {
  if (!callbacks_.parameters || !callbacks_.gains || !callbacks_.phi)
    throw InputError("model " + name_ + ": needs its parameters, gains and phi functions");
}

const ParameterSpec& CallbackModel::spec(int n) const {
  check_dof_count(n);  // before the callbacks size anything by n
  std::lock_guard lock(mutex_);
  auto it = specs_.find(n);
  if (it == specs_.end()) {
    ParameterSpec s = callbacks_.parameters(n);
    if (const std::string e = s.validate(); !e.empty())
      throw InputError("model " + name_ + ": parameters for " + std::to_string(n) + " DoFs: " + e);
    it = specs_.emplace(n, std::move(s)).first;
  }
  return it->second;
}

int CallbackModel::parameter_count(int n) const { return static_cast<int>(spec(n).names.size()); }

void CallbackModel::bounds(int n, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  const ParameterSpec& s = spec(n);
  lower = s.lower;
  upper = s.upper;
}

std::vector<std::string> CallbackModel::parameter_names(int n) const { return spec(n).names; }

Params CallbackModel::neutral(int n) const { return spec(n).neutral; }

ModelTables CallbackModel::tables(const Params& p, int n, double dt, int frames) const {
  ModelTables t;
  t.dt = dt;
  Eigen::VectorXd times(frames);
  for (int j = 0; j < frames; ++j) times[j] = j * dt;  // the controller's t = (k − begin)·dt
  t.gains = callbacks_.gains(p, n);
  t.phi = callbacks_.phi(p, times, n);
  if (t.phi.cols() != frames && !(t.phi.cols() == 0 && frames == 0))
    throw InputError("model " + name_ + ": phi(p, t) gave " + std::to_string(t.phi.cols()) + " times for " +
                     std::to_string(frames) + " (one value per element of t)");
  if (const std::string e = t.validate(n); !e.empty()) throw InputError("model " + name_ + ": " + e);
  return t;
}

void CallbackModel::apply(double t, const VectorQ& theta, const VectorQ& dtheta, const Params& p,
                          VectorQ& out) const {
  const int n = static_cast<int>(dtheta.size());
  ModelTables one = tables(p, n, t > 0 ? t : 1.0, t > 0 ? 2 : 1);  // φ at 0 and t
  TabulatedModel(name_, n, std::move(one), parameter_names(n), spec(n).lower, spec(n).upper)
      .apply(t, theta, dtheta, p, out);
}

std::unique_ptr<const SynergyModel> CallbackModel::bind(const Params& p, int n, double dt, int frames) const {
  const ParameterSpec& s = spec(n);
  return std::make_unique<TabulatedModel>(name_, n, tables(p, n, dt, frames), s.names, s.lower, s.upper);
}

std::optional<ModelTables> model_tables(const SynergyModel& model, const Params& p, int n, double dt, int frames) {
  const std::unique_ptr<const SynergyModel> bound = model.bind(p, n, dt, frames);
  if (const auto* t = dynamic_cast<const TabulatedModel*>(bound.get())) return t->tables();
  return std::nullopt;
}

}  // namespace synergy
