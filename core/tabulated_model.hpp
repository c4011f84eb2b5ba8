// Synergy models given as tables rather than formulas. A CallbackModel asks two functions for its
// gain matrix M(p) and its time functions φ(p, t) once per synthesis, over the whole time vector
// t_j = j·dt, and the controller then applies those tables frame by frame (SynergyModel::bind).
// That is how a model written in Python runs in fits and sweeps without calling Python per frame
// (python/, docs/python.md). The tables it produced are stored with every synthesis in the
// archive, so a run of such a model replays as a TabulatedModel where the functions are gone
// (docs/archive.md).
#pragma once

#include <functional>
#include <memory>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <synergy/core/synergy_model.hpp>

namespace synergy {

/// M and φ of one synthesis. `gains` is 1×1 (a shared gain), n×1 (one per DoF) or n×n (a full
/// matrix); `phi` is 1×T (one time function) or n×T (one per DoF), column j at t_j = j·dt.
struct ModelTables {
  Eigen::MatrixXd gains;
  Eigen::MatrixXd phi;
  double dt = 0.01;
  /// Empty when the shapes fit n DoFs and every value is finite, otherwise the problem.
  std::string validate(int n) const;
};

/// A model applied from tables: ΔΘ'_i = φ_i(t_j)·(M·ΔΘ)_i with j = round(t/dt) (beyond the last
/// column, the last one). The parameters only describe the run; apply() reads the tables.
class TabulatedModel final : public SynergyModel {
 public:
  /// `names`, `lower`, `upper` describe the parameters of the model the tables came from. Throws
  /// InputError when the tables do not fit n DoFs.
  TabulatedModel(std::string name, int n, ModelTables tables, std::vector<std::string> names,
                 Eigen::VectorXd lower, Eigen::VectorXd upper);
  std::string name() const override { return name_; }
  int parameter_count(int n) const override;
  void bounds(int n, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override;
  std::vector<std::string> parameter_names(int n) const override;
  Params neutral(int n) const override;
  void apply(double t, const VectorQ& theta, const VectorQ& dtheta, const Params& p, VectorQ& out) const override;
  /// Refuses a synthesis the tables do not cover (another dt, more frames); returns nullptr.
  std::unique_ptr<const SynergyModel> bind(const Params& p, int n, double dt, int frames) const override;
  const ModelTables& tables() const { return tables_; }

 private:
  std::string name_;
  int n_;
  ModelTables tables_;
  std::vector<std::string> names_;
  Eigen::VectorXd lower_, upper_;
};

/// The parameters of a model for n DoFs.
struct ParameterSpec {
  std::vector<std::string> names;
  Eigen::VectorXd lower, upper;
  Eigen::VectorXd neutral;  ///< the identity model's parameters, or as close as the model allows
  /// Empty when the sizes agree, lower ≤ neutral ≤ upper and the bounds are finite.
  std::string validate() const;
};

/// The functions behind a CallbackModel. Each may be called from any thread, but never
/// concurrently for the same model unless it says so (a Python model serialises on the GIL).
struct ModelCallbacks {
  std::function<ParameterSpec(int n)> parameters;
  /// M(p): 1×1, n×1 or n×n.
  std::function<Eigen::MatrixXd(const Params& p, int n)> gains;
  /// φ(p, t) for the whole time vector t (size T): 1×T or n×T.
  std::function<Eigen::MatrixXd(const Params& p, const Eigen::VectorXd& t, int n)> phi;
};

/// A model computed by callbacks once per synthesis (bind), then applied from its tables.
class CallbackModel final : public SynergyModel {
 public:
  CallbackModel(std::string name, ModelCallbacks callbacks);
  std::string name() const override { return name_; }
  int parameter_count(int n) const override;
  void bounds(int n, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override;
  std::vector<std::string> parameter_names(int n) const override;
  Params neutral(int n) const override;
  /// Unbound use (a caller that does not bind): computes the tables for this one frame. Slow.
  void apply(double t, const VectorQ& theta, const VectorQ& dtheta, const Params& p, VectorQ& out) const override;
  std::unique_ptr<const SynergyModel> bind(const Params& p, int n, double dt, int frames) const override;
  /// The tables of one synthesis (what bind applies); throws InputError naming the model when a
  /// callback returns the wrong shape or non-finite values.
  ModelTables tables(const Params& p, int n, double dt, int frames) const;

 private:
  const ParameterSpec& spec(int n) const;
  std::string name_;
  ModelCallbacks callbacks_;
  mutable std::mutex mutex_;
  mutable std::map<int, ParameterSpec> specs_;  ///< per DoF count, asked once
};

/// The tables `model` applies to a synthesis of `frames` frames at dt with parameters p, or
/// nullopt for a model that applies its formula directly (every built-in model).
std::optional<ModelTables> model_tables(const SynergyModel& model, const Params& p, int n, double dt, int frames);

}  // namespace synergy
