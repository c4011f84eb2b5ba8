#include <synergy/core/synergy_model.hpp>

#include <synergy/core/errors.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <synergy/core/arguments.hpp>
#include <synergy/core/registry.hpp>
#include <synergy/core/validation.hpp>

namespace synergy {
namespace {

FactoryRegistry<ModelFactory>& registry() {
  static FactoryRegistry<ModelFactory> r;
  return r;
}

std::optional<GainKind> parse_gain(std::string_view s) {
  if (s == "MA") return GainKind::Shared;
  if (s == "MB") return GainKind::PerDof;
  if (s == "MF") return GainKind::Full;
  return std::nullopt;
}

std::optional<TimeKind> parse_time(std::string_view s) {
  if (s == "phiA") return TimeKind::Constant;
  if (s == "phiB") return TimeKind::SharedSigmoid;
  if (s == "phiC") return TimeKind::PerDofSigmoid;
  if (s == "phiMJ") return TimeKind::MinJerk;
  if (s == "phiBell") return TimeKind::Bell;
  if (s == "phiBellC") return TimeKind::PerDofBell;
  return std::nullopt;
}

}  // namespace

double paper_sigmoid(double x) {
  // 1/(1+eˣ); for large x use e^(−x)/(1+e^(−x)) so nothing overflows.
  if (x > 0.0) {
    const double e = std::exp(-x);
    return e / (1.0 + e);
  }
  return 1.0 / (1.0 + std::exp(x));
}

ComposedModel::ComposedModel(std::string name, GainKind gain, TimeKind time, ModelBounds bounds)
    : name_(std::move(name)), gain_(gain), time_(time), bounds_(bounds) {
  const struct {
    const char* name;
    double lo, hi;
  } ranges[] = {{"gain", bounds_.gain_min, bounds_.gain_max},
                {"offset", bounds_.offset_min, bounds_.offset_max},
                {"slope", bounds_.slope_min, bounds_.slope_max},
                {"duration", bounds_.duration_min, bounds_.duration_max},
                {"onset", bounds_.onset_min, bounds_.onset_max}};
  for (const auto& r : ranges)
    if (!(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo <= r.hi))
      throw InputError("model '" + name_ + "': " + r.name + " bounds [" + exact_number(r.lo) + ", " +
                       exact_number(r.hi) + "]: must be finite and ordered (min <= max)");
  if (!(bounds_.duration_min > 0))
    throw InputError("model '" + name_ + "': duration bounds [" + exact_number(bounds_.duration_min) + ", " +
                     exact_number(bounds_.duration_max) + "]: the minimum must be > 0 s (a bell of duration 0)");
}

int ComposedModel::gain_count(int n) const {
  switch (gain_) {
    case GainKind::Shared: return 1;
    case GainKind::PerDof: return n;
    case GainKind::Full: return n * n;
  }
  return 0;
}

int ComposedModel::time_count(int n) const {
  switch (time_) {
    case TimeKind::Constant: return 0;
    case TimeKind::SharedSigmoid: return 2;
    case TimeKind::PerDofSigmoid: return 2 * n;
    case TimeKind::MinJerk: return 1;
    case TimeKind::Bell: return 2;
    case TimeKind::PerDofBell: return 2 * n;
  }
  return 0;
}

int ComposedModel::parameter_count(int n) const {
  check_dof_count(n);
  return gain_count(n) + time_count(n);
}

void ComposedModel::bounds(int n, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  check_dof_count(n);
  if (time_ == TimeKind::MinJerk) {
    const int g = gain_count(n);
    lower.resize(g + 1);
    upper.resize(g + 1);
    lower.head(g).setConstant(bounds_.gain_min);
    upper.head(g).setConstant(bounds_.gain_max);
    lower[g] = bounds_.duration_min;
    upper[g] = bounds_.duration_max;
    return;
  }
  // Sigmoids: offsets o, then slopes s; bells: onsets t0, then durations T.
  const bool bell = time_ == TimeKind::Bell || time_ == TimeKind::PerDofBell;
  const int g = gain_count(n), h = time_count(n) / 2;
  lower.resize(g + 2 * h);
  upper.resize(g + 2 * h);
  lower.head(g).setConstant(bounds_.gain_min);
  upper.head(g).setConstant(bounds_.gain_max);
  lower.segment(g, h).setConstant(bell ? bounds_.onset_min : bounds_.offset_min);
  upper.segment(g, h).setConstant(bell ? bounds_.onset_max : bounds_.offset_max);
  lower.tail(h).setConstant(bell ? bounds_.duration_min : bounds_.slope_min);
  upper.tail(h).setConstant(bell ? bounds_.duration_max : bounds_.slope_max);
}

std::vector<std::string> ComposedModel::parameter_names(int n) const {
  check_dof_count(n);
  std::vector<std::string> names;
  switch (gain_) {
    case GainKind::Shared: names.push_back("g"); break;
    case GainKind::PerDof:
      for (int i = 1; i <= n; ++i) names.push_back("g" + std::to_string(i));
      break;
    case GainKind::Full:
      for (int i = 1; i <= n; ++i)
        for (int j = 1; j <= n; ++j) names.push_back("m" + std::to_string(i) + "_" + std::to_string(j));
      break;
  }
  if (time_ == TimeKind::MinJerk) {
    names.push_back("T");
  } else if (time_ == TimeKind::SharedSigmoid) {
    names.push_back("o");
    names.push_back("s");
  } else if (time_ == TimeKind::PerDofSigmoid) {
    for (int i = 1; i <= n; ++i) names.push_back("o" + std::to_string(i));
    for (int i = 1; i <= n; ++i) names.push_back("s" + std::to_string(i));
  } else if (time_ == TimeKind::Bell) {
    names.push_back("t0");
    names.push_back("T");
  } else if (time_ == TimeKind::PerDofBell) {
    for (int i = 1; i <= n; ++i) names.push_back("t0_" + std::to_string(i));
    for (int i = 1; i <= n; ++i) names.push_back("T" + std::to_string(i));
  }
  return names;
}

Params ComposedModel::neutral(int n) const {
  check_dof_count(n);
  const int g = gain_count(n), h = time_count(n) / 2;
  Params p(g + 2 * h);
  if (gain_ == GainKind::Full) {
    p.head(g).setZero();
    for (int i = 0; i < n; ++i) p[i * n + i] = 1.0;
  } else {
    p.head(g).setOnes();
  }
  if (time_ == TimeKind::MinJerk) {
    p.conservativeResize(g + 1);
    p[g] = std::clamp(1.0, bounds_.duration_min, bounds_.duration_max);  // a one-second bell
    return p;
  }
  if (time_ == TimeKind::Bell || time_ == TimeKind::PerDofBell) {
    // phiMJ's neutral bell: from the sub-movement's start, one second long.
    p.segment(g, h).setConstant(std::clamp(0.0, bounds_.onset_min, bounds_.onset_max));
    p.tail(h).setConstant(std::clamp(1.0, bounds_.duration_min, bounds_.duration_max));
    return p;
  }
  // The sigmoid closest to φ = 1: smallest offset, steepest slope (φ(0) = ½, φ(0.5 s) ≈ 0.99).
  p.segment(g, h).setConstant(bounds_.offset_min);
  p.tail(h).setConstant(bounds_.slope_max);
  return p;
}

void ComposedModel::apply(double t, const VectorQ& /*theta*/, const VectorQ& dtheta, const Params& p,
                          VectorQ& out) const {
  const Eigen::Index n = dtheta.size();
  const int ni = static_cast<int>(n);
  const int g = gain_count(ni);
  switch (gain_) {
    case GainKind::Shared: out = p[0] * dtheta; break;
    case GainKind::PerDof: out = p.head(n).cwiseProduct(dtheta); break;
    case GainKind::Full: {
      VectorQ tmp(n);
      for (Eigen::Index i = 0; i < n; ++i) tmp[i] = p.segment(i * n, n).dot(dtheta);
      out = tmp;
      break;
    }
  }
  switch (time_) {
    case TimeKind::Constant: break;
    case TimeKind::SharedSigmoid: out *= paper_sigmoid(-p[g + 1] * t + p[g]); break;
    case TimeKind::PerDofSigmoid:
      for (Eigen::Index i = 0; i < n; ++i) out[i] *= paper_sigmoid(-p[g + n + i] * t + p[g + i]);
      break;
    case TimeKind::MinJerk: out *= min_jerk_bell(t / p[g]); break;
    // With t0 = 0, (t − 0)/T is t/T exactly, so phiBell reproduces phiMJ bit for bit.
    case TimeKind::Bell: out *= min_jerk_bell((t - p[g]) / p[g + 1]); break;
    case TimeKind::PerDofBell:
      for (Eigen::Index i = 0; i < n; ++i) out[i] *= min_jerk_bell((t - p[g + i]) / p[g + n + i]);
      break;
  }
}

double min_jerk_bell(double tau) {
  if (!(tau >= 0.0 && tau < 1.0)) return 0.0;
  const double u = 1.0 - tau;
  return 16.0 * (tau * tau) * (u * u);  // the batched kernel computes it in this order
}

double min_jerk_position(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  const double t3 = tau * tau * tau;
  return t3 * (10.0 + tau * (-15.0 + 6.0 * tau));
}

void MinJerkTarget::bounds(int, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  const ModelBounds b;
  lower.resize(2);
  upper.resize(2);
  lower << b.gain_min, b.duration_min;
  upper << b.gain_max, b.duration_max;
}

Params MinJerkTarget::neutral(int) const {
  Params p(2);
  p << 1.0, 1.0;
  return p;
}

void MinJerkTarget::apply(double, const VectorQ&, const VectorQ& dtheta, const Params& p, VectorQ& out) const {
  out = p[0] * dtheta;
}

Eigen::Vector3d MinJerkTarget::shaped_target(double t, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                             const Params& p) const {
  return start + (goal - start) * min_jerk_position(t / p[1]);
}

std::optional<Params> ComposedModel::embed(const SynergyModel& smaller, const Params& p, int n) const {
  check_dof_count(n);
  const auto* other = dynamic_cast<const ComposedModel*>(&smaller);
  if (!other || n < 1) return std::nullopt;
  const auto& a = bounds_;
  const auto& b = other->bounds_;
  if (!(a == b)) return std::nullopt;
  if (static_cast<int>(other->gain_) > static_cast<int>(gain_)) return std::nullopt;
  const bool onset_zero = a.onset_min <= 0.0 && 0.0 <= a.onset_max;  // phiMJ is a bell with t0 = 0
  const bool time_ok =
      other->time_ == time_ || (other->time_ == TimeKind::SharedSigmoid && time_ == TimeKind::PerDofSigmoid) ||
      (other->time_ == TimeKind::Bell && time_ == TimeKind::PerDofBell) ||
      (other->time_ == TimeKind::MinJerk && (time_ == TimeKind::Bell || time_ == TimeKind::PerDofBell) && onset_zero);
  if (!time_ok) return std::nullopt;
  if (p.size() != other->parameter_count(n)) return std::nullopt;
  Params out = Params::Zero(parameter_count(n));
  const int g_in = other->gain_count(n);
  // Gains: one shared gain g becomes g on every DoF (MB) or on the diagonal (MF); per-DoF gains
  // become the diagonal; a full matrix stays.
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double v = 0.0;
      switch (other->gain_) {
        case GainKind::Shared: v = i == j ? p[0] : 0.0; break;
        case GainKind::PerDof: v = i == j ? p[i] : 0.0; break;
        case GainKind::Full: v = p[i * n + j]; break;
      }
      if (gain_ == GainKind::Full) out[i * n + j] = v;
      else if (i == j) out[gain_ == GainKind::Shared ? 0 : i] = v;
    }
  // Time: the shared sigmoid (o, s) becomes (o, …, o, s, …, s), the shared bell (t0, T) likewise,
  // phiMJ's T the bell (0, T) on every DoF; equal kinds copy.
  const int g_out = gain_count(n), h_in = other->time_count(n) / 2, h_out = time_count(n) / 2;
  if (time_ == TimeKind::MinJerk) out[g_out] = p[g_in];
  if (other->time_ == TimeKind::MinJerk && time_ != TimeKind::MinJerk) {
    out.segment(g_out, h_out).setZero();
    out.tail(h_out).setConstant(p[g_in]);
    return out;
  }
  for (int i = 0; i < h_out; ++i) {
    out[g_out + i] = p[g_in + (h_in == 1 ? 0 : i)];
    out[g_out + h_out + i] = p[g_in + h_in + (h_in == 1 ? 0 : i)];
  }
  return out;
}

bool model_contains(const SynergyModel& larger, const SynergyModel& smaller, int n) {
  if (larger.name() == smaller.name()) return false;
  return larger.embed(smaller, smaller.neutral(n), n).has_value();
}

namespace {

/// The names make_synergy_model knows without a registration: SA–SD, MJ and every GAIN-TIME.
bool builtin_model_name(std::string_view name) {
  if (name == "SA" || name == "SB" || name == "SC" || name == "SD" || name == "MJ") return true;
  const size_t dash = name.find('-');
  return dash != std::string_view::npos && parse_gain(name.substr(0, dash)) && parse_time(name.substr(dash + 1));
}

}  // namespace

void register_synergy_model(const std::string& name, ModelFactory factory) {
  check_registered_name("register_synergy_model", name, builtin_model_name(name));
  registry().add(name, std::move(factory), "register_synergy_model");
}

bool unregister_synergy_model(const std::string& name) { return registry().remove(name); }

bool model_registered(std::string_view name) {
  try {
    (void)make_synergy_model(name);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

std::vector<std::string> synergy_model_names() {
  std::vector<std::string> names{"MJ", "SA", "SB", "SC", "SD"};
  for (const std::string& name : registry().names())
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  std::sort(names.begin(), names.end());
  return names;
}

std::unique_ptr<SynergyModel> make_synergy_model(std::string_view name) {
  if (const ModelFactory factory = registry().find(name)) return factory();
  const std::string s(name);
  if (s == "SA") return std::make_unique<ComposedModel>("SA", GainKind::Shared, TimeKind::Constant);
  if (s == "SB") return std::make_unique<ComposedModel>("SB", GainKind::PerDof, TimeKind::Constant);
  if (s == "SC") return std::make_unique<ComposedModel>("SC", GainKind::PerDof, TimeKind::SharedSigmoid);
  if (s == "SD") return std::make_unique<ComposedModel>("SD", GainKind::PerDof, TimeKind::PerDofSigmoid);
  if (s == "MJ") return std::make_unique<MinJerkTarget>();
  if (const size_t dash = s.find('-'); dash != std::string::npos) {
    const auto gain = parse_gain(std::string_view(s).substr(0, dash));
    const auto time = parse_time(std::string_view(s).substr(dash + 1));
    if (gain && time) return std::make_unique<ComposedModel>(s, *gain, *time);
  }
  throw InputError("unknown synergy model '" + s +
                              "' (SA, SB, SC, SD, MJ, a registered model, or GAIN-TIME with GAIN in "
                              "MA|MB|MF and TIME in phiA|phiB|phiC|phiMJ|phiBell|phiBellC, e.g. MA-phiB)");
}

void check_parameters(const SynergyModel& model, int n, const Params& p) {
  const int want = model.parameter_count(n);
  if (p.size() != want)
    throw InputError("model " + model.name() + " takes " + std::to_string(want) +
                                " parameters for " + std::to_string(n) + " DoFs, got " +
                                std::to_string(p.size()));
  if (!p.allFinite()) throw InputError("model " + model.name() + ": parameters must be finite");
}

void clamp_parameters(const SynergyModel& model, int n, Params& p) {
  Eigen::VectorXd lo, hi;
  model.bounds(n, lo, hi);
  p = p.cwiseMax(lo).cwiseMin(hi);
}

}  // namespace synergy
