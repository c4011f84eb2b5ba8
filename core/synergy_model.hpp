// Synergy models S(t, Θ): reshape every IK update as ΔΘ'_i = φ_i(t) · (M · ΔΘ)_i (paper section 3).
// M is a gain matrix, φ a time function of t, the seconds since the current sub-movement began:
//   gain kinds  MA  one shared gain g            M = g·I
//               MB  one gain per DoF g_1..g_n    M = diag(g)
//               MF  a full n×n matrix (beyond the paper: couples DoFs), row-major
//   time kinds  phiA  φ = 1
//               phiB  one shared sigmoid φ_i = sig(−s·t + o)
//               phiC  a sigmoid per DoF      φ_i = sig(−s_i·t + o_i)
//               phiMJ the minimum-jerk speed bell, normalised to a peak of 1 (beyond the paper):
//                     φ = 16·τ²·(1 − τ)² for τ = t/T < 1 and φ = 0 after the bell ends (t ≥ T: the
//                     sub-movement is over and the posture stays until the next target begins),
//                     one duration T ∈ [0.1, 5] s
//               phiBell  the same bell with its own onset t0 ∈ [0, 1] s (beyond the paper):
//                     φ = 16·τ²·(1 − τ)² for τ = (t − t0)/T in [0, 1), 0 before t0 and from t0 + T on
//               phiBellC a bell per DoF, φ_i with τ_i = (t − t0_i)/T_i
// with the paper's sig(x) = 1/(1 + eˣ), so φ = 1/(1 + e^(o − s·t)) rises from near 0 to 1 and
// crosses ½ at t = o/s. The paper's models: SA = MA×phiA, SB = MB×phiA, SC = MB×phiB,
// SD = MB×phiC; any "GAIN-TIME" pair (e.g. "MA-phiB") is also a model. Bounds: g ∈ [−5, 5],
// o ∈ [0, 20], s ∈ [1, 10]. Parameters are ordered gains, then offsets o, then slopes s (phiMJ:
// gains, then T; phiBell: gains, t0, T; phiBellC: gains, t0_1..t0_n, T1..Tn).
//
// The minimum-jerk baseline "MJ" (MinJerkTarget, beyond the paper; Flash & Hogan 1985) shapes the
// target instead of the update: within each sub-movement the controller tracks
//   x*(t) = x0 + (xT − x0)·(10τ³ − 15τ⁴ + 6τ⁵),  τ = min(t/T, 1),
// from the hand's position x0 when the sub-movement began, with ΔΘ' = g·ΔΘ; parameters {g, T}.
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
  /// Nesting (nested warm starts, [fit] warm_start = "nested"): when every behaviour of `smaller`
  /// on n DoFs is also one of this model's, the parameters of this model that reproduce `smaller`
  /// with p exactly — the same update, bit for bit, in every frame — and std::nullopt otherwise
  /// (the default: a model declares what it contains). p is within smaller's bounds; the result
  /// must be within this model's. A study that fits both models starts this one from the
  /// embedding of the smaller one's best, so on the same training motions it is never worse.
  virtual std::optional<Params> embed(const SynergyModel& smaller, const Params& p, int n) const {
    (void)smaller, (void)p, (void)n;
    return std::nullopt;
  }
  /// A model that shapes the target (MinJerkTarget) returns true: the controller then steers
  /// towards shaped_target() instead of the sub-movement's target (the reach test still uses the
  /// target itself).
  virtual bool shapes_target() const { return false; }
  /// The point the controller steers to at t seconds into a sub-movement that began with the hand
  /// at `start` and aims at `goal`. Called once per frame when shapes_target(); must not allocate.
  virtual Eigen::Vector3d shaped_target(double t, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                        const Params& p) const {
    (void)t, (void)start, (void)p;
    return goal;
  }
};

/// The normalised minimum-jerk speed bell: 16·τ²·(1 − τ)² for 0 ≤ τ < 1, 0 otherwise (peak 1 at ½).
double min_jerk_bell(double tau);
/// The minimum-jerk position profile 10τ³ − 15τ⁴ + 6τ⁵ of τ clamped into [0, 1].
double min_jerk_position(double tau);

/// The minimum-jerk target-shaping baseline "MJ": parameters {g, T}, g ∈ [−5, 5], T ∈ [0.1, 5] s.
class MinJerkTarget final : public SynergyModel {
 public:
  std::string name() const override { return "MJ"; }
  int parameter_count(int) const override { return 2; }
  void bounds(int n, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override;
  std::vector<std::string> parameter_names(int) const override { return {"g", "T"}; }
  Params neutral(int n) const override;
  void apply(double t, const VectorQ& theta, const VectorQ& dtheta, const Params& p, VectorQ& out) const override;
  bool shapes_target() const override { return true; }
  Eigen::Vector3d shaped_target(double t, const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                const Params& p) const override;
};

enum class GainKind { Shared, PerDof, Full };  // MA, MB, MF
// phiA, phiB, phiC, phiMJ, phiBell, phiBellC
enum class TimeKind { Constant, SharedSigmoid, PerDofSigmoid, MinJerk, Bell, PerDofBell };

/// Bounds of the paper.
struct ModelBounds {
  double gain_min = -5.0, gain_max = 5.0;
  double offset_min = 0.0, offset_max = 20.0;
  double slope_min = 1.0, slope_max = 10.0;
  double duration_min = 0.1, duration_max = 5.0;  ///< phiMJ's and phiBell's T, seconds
  double onset_min = 0.0, onset_max = 1.0;        ///< phiBell's t0, seconds
  bool operator==(const ModelBounds&) const = default;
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
  /// Contains every composed model with the same bounds whose gain kind is no richer
  /// (MA ⊂ MB ⊂ MF: equal gains, a diagonal matrix) and whose time kind is no richer
  /// (phiB ⊂ phiC: the same sigmoid on every DoF; phiA only in phiA, since a sigmoid with o ≥ 0 is
  /// never 1 at t = 0; phiMJ ⊂ phiBell ⊂ phiBellC: onset 0, the same bell on every DoF). So
  /// SB ⊇ SA, SD ⊇ SC, MF-phiX ⊇ MB-phiX ⊇ MA-phiX, MB-phiC ⊇ MA-phiB, MB-phiBellC ⊇ MB-phiBell ⊇ MB-phiMJ.
  std::optional<Params> embed(const SynergyModel& smaller, const Params& p, int n) const override;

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
/// Throws InputError for unknown names.
std::unique_ptr<SynergyModel> make_synergy_model(std::string_view name);

/// True when `larger` declares that it contains `smaller` on n DoFs (SynergyModel::embed of
/// smaller's neutral parameters succeeds) and they are not the same model.
bool model_contains(const SynergyModel& larger, const SynergyModel& smaller, int n);

/// Checks p against the model's parameter count for n DoFs; throws InputError.
void check_parameters(const SynergyModel& model, int n, const Params& p);
/// Clamps p into the model's bounds (the fitting objective's rule for out-of-bounds parameters).
void clamp_parameters(const SynergyModel& model, int n, Params& p);

}  // namespace synergy
