// Synergy models S(t, Θ): reshape every IK update as ΔΘ'_i = φ_i(t) · (M · ΔΘ)_i (paper section 3).
// M is a gain matrix, φ a time function of t, the seconds since the current sub-movement began:
//   gain kinds  MA  one shared gain g            M = g·I
//               MB  one gain per DoF g_1..g_n    M = diag(g)
//               MF  a full n×n matrix (beyond the paper: couples DoFs), row-major
//   time kinds  phiA  φ = 1
//               phiB  one shared sigmoid φ_i = sig(−s·t + o)
//               phiC  a sigmoid per DoF      φ_i = sig(−s_i·t + o_i)
// with the paper's sig(x) = 1/(1 + eˣ), so φ = 1/(1 + e^(o − s·t)) rises from near 0 to 1 and
// crosses ½ at t = o/s. The paper's models: SA = MA×phiA, SB = MB×phiA, SC = MB×phiB,
// SD = MB×phiC; any "GAIN-TIME" pair (e.g. "MA-phiB") is also a model. Bounds: g ∈ [−5, 5],
// o ∈ [0, 20], s ∈ [1, 10]. Parameters are ordered gains, then offsets o, then slopes s.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/types.hpp>

namespace synergy {

/// The paper's sigmoid sig(x) = 1 / (1 + eˣ), evaluated without overflow.
double paper_sigmoid(double x);

/// Interface of a synergy model. apply() must not allocate: it runs once per synthesised frame.
class SynergyModel {
 public:
  virtual ~SynergyModel() = default;
  virtual std::string name() const = 0;
  /// Number of parameters for a chain of n DoFs.
  virtual int parameter_count(int n) const = 0;
  /// Lower and upper bounds (size parameter_count(n)).
  virtual void bounds(int n, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const = 0;
  /// Human-readable parameter names ("g1", "o", "s3", …), size parameter_count(n).
  virtual std::vector<std::string> parameter_names(int n) const = 0;
  /// Parameters of the identity model (ΔΘ' = ΔΘ, or as close as the model allows); used as the
  /// raw IK baseline and as a starting point.
  virtual Params neutral(int n) const = 0;
  /// ΔΘ' = S(t, Θ, ΔΘ; p). `out` may alias `dtheta`.
  virtual void apply(double t, const VectorQ& theta, const VectorQ& dtheta, const Params& p,
                     VectorQ& out) const = 0;
  /// Once per synthesis, before its first frame: a model whose M and φ are computed elsewhere
  /// (a Python model, core/tabulated_model.hpp) returns them as tables over t_j = j·dt,
  /// j = 0 … frames − 1, and the controller applies those instead. The default, for models that
  /// apply() directly, returns nullptr and costs one virtual call.
  virtual std::unique_ptr<const SynergyModel> bind(const Params& p, int n, double dt, int frames) const {
    (void)p, (void)n, (void)dt, (void)frames;
    return nullptr;
  }
};

enum class GainKind { Shared, PerDof, Full };  // MA, MB, MF
enum class TimeKind { Constant, SharedSigmoid, PerDofSigmoid };  // phiA, phiB, phiC

/// Bounds of the paper.
struct ModelBounds {
  double gain_min = -5.0, gain_max = 5.0;
  double offset_min = 0.0, offset_max = 20.0;
  double slope_min = 1.0, slope_max = 10.0;
};

/// The composable "gain kind × time kind" model; covers SA–SD and every other combination.
class ComposedModel final : public SynergyModel {
 public:
  ComposedModel(std::string name, GainKind gain, TimeKind time, ModelBounds bounds = {});
  std::string name() const override { return name_; }
  int parameter_count(int n) const override;
  void bounds(int n, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override;
  std::vector<std::string> parameter_names(int n) const override;
  Params neutral(int n) const override;
  void apply(double t, const VectorQ& theta, const VectorQ& dtheta, const Params& p,
             VectorQ& out) const override;

  GainKind gain_kind() const { return gain_; }
  TimeKind time_kind() const { return time_; }

 private:
  int gain_count(int n) const;
  int time_count(int n) const;
  std::string name_;
  GainKind gain_;
  TimeKind time_;
  ModelBounds bounds_;
};

using ModelFactory = std::function<std::unique_ptr<SynergyModel>()>;

/// Registers a C++ model under `name`; a study or archive then names it as a string.
void register_synergy_model(const std::string& name, ModelFactory factory);
/// Removes a registered model (a Python model when its interpreter ends); false when absent.
bool unregister_synergy_model(const std::string& name);
/// True when make_synergy_model(name) would succeed.
bool model_registered(std::string_view name);
/// Registered names plus the paper's SA–SD, sorted ("GAIN-TIME" combinations are always accepted).
std::vector<std::string> synergy_model_names();
/// Creates "SA".."SD", any "GAIN-TIME" combination ("MB-phiC"), or a registered model.
/// Throws std::invalid_argument for unknown names.
std::unique_ptr<SynergyModel> make_synergy_model(std::string_view name);

/// Checks p against the model's parameter count for n DoFs; throws std::invalid_argument.
void check_parameters(const SynergyModel& model, int n, const Params& p);
/// Clamps p into the model's bounds (the fitting objective's rule for out-of-bounds parameters).
void clamp_parameters(const SynergyModel& model, int n, Params& p);

}  // namespace synergy
