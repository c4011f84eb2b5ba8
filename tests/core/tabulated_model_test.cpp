// Models computed by callbacks (core/tabulated_model.hpp): the paper's SC written as callbacks
// synthesises bit-identically to the built-in SC, the callbacks run once per synthesis, and bad
// tables are refused with the model named.
#include <gtest/gtest.h>

#include <atomic>

#include <synergy/core/controller.hpp>
#include <synergy/core/errors.hpp>
#include <synergy/core/tabulated_model.hpp>

namespace synergy {
namespace {

ModelCallbacks sc_callbacks(std::atomic<int>* phi_calls) {
  ModelCallbacks cb;
  cb.parameters = [](int n) {
    ParameterSpec s;
    for (int i = 0; i < n; ++i) s.names.push_back("g" + std::to_string(i + 1));
    s.names.insert(s.names.end(), {"o", "s"});
    s.lower = Eigen::VectorXd::Constant(n + 2, -5.0);
    s.upper = Eigen::VectorXd::Constant(n + 2, 5.0);
    s.lower[n] = 0, s.upper[n] = 20, s.lower[n + 1] = 1, s.upper[n + 1] = 10;
    s.neutral = Eigen::VectorXd::Ones(n + 2);
    s.neutral[n] = 0;
    s.neutral[n + 1] = 10;
    return s;
  };
  cb.gains = [](const Params& p, int n) -> Eigen::MatrixXd { return p.head(n); };
  cb.phi = [phi_calls](const Params& p, const Eigen::VectorXd& t, int n) -> Eigen::MatrixXd {
    ++*phi_calls;
    Eigen::MatrixXd phi(1, t.size());
    for (Eigen::Index j = 0; j < t.size(); ++j) phi(0, j) = paper_sigmoid(-p[n + 1] * t[j] + p[n]);
    return phi;
  };
  return cb;
}

TEST(TabulatedModel, SCAsCallbacksSynthesisesBitIdenticallyToTheBuiltIn) {
  const Chain chain = default_arm_chain();
  std::atomic<int> calls{0};
  const CallbackModel mine("CallbackSC", sc_callbacks(&calls));
  const auto sc = make_synergy_model("SC");
  ASSERT_EQ(mine.parameter_count(7), sc->parameter_count(7));
  Params p(9);
  p << 1.5, -0.5, 2.0, 1.0, 0.7, 3.0, -1.0, 4.0, 6.0;
  VectorQ theta0(7);
  theta0 << 0, 0, 0.17, 0.17, 0, 1.4, 0;
  Task task;
  task.targets.push_back({Eigen::Vector3d(0.45, -0.15, 0.05), -1});
  task.targets.push_back({Eigen::Vector3d(0.3, -0.3, 0.1), 80});
  auto ik = make_ik_optimiser("JT");
  ControllerOptions o;
  o.rate_hz = 120;
  const Motion a = synthesize_frames(chain, theta0, task, *ik, *sc, p, o, 160);
  const Motion b = synthesize_frames(chain, theta0, task, *ik, mine, p, o, 160);
  EXPECT_EQ(calls.load(), 1) << "φ is tabulated once per synthesis, not per frame";
  ASSERT_EQ(a.positions.cols(), b.positions.cols());
  EXPECT_TRUE(a.positions == b.positions);
  EXPECT_TRUE(a.angles == b.angles);
  // The tables the run would store, applied alone, give the same motion again.
  const auto tables = model_tables(mine, p, 7, 1.0 / 120, 160);
  ASSERT_TRUE(tables.has_value());
  EXPECT_EQ(tables->phi.cols(), 160);
  const TabulatedModel replayed("CallbackSC", 7, *tables, mine.parameter_names(7), Eigen::VectorXd::Zero(9),
                                Eigen::VectorXd::Ones(9));
  const Motion c = synthesize_frames(chain, theta0, task, *ik, replayed, p, o, 160);
  EXPECT_TRUE(a.positions == c.positions);
  EXPECT_FALSE(model_tables(*sc, p, 7, 0.01, 10).has_value()) << "built-in models apply their formula";
}

TEST(TabulatedModel, TablesThatDoNotCoverTheSynthesisAreRefused) {
  std::atomic<int> calls{0};
  const CallbackModel mine("CallbackSC", sc_callbacks(&calls));
  Params p = mine.neutral(7);
  const auto tables = model_tables(mine, p, 7, 0.01, 50);
  const TabulatedModel t("T", 7, *tables, mine.parameter_names(7), Eigen::VectorXd::Zero(9), Eigen::VectorXd::Ones(9));
  EXPECT_THROW((void)t.bind(p, 7, 0.02, 50), InputError);  // another rate
  EXPECT_THROW((void)t.bind(p, 7, 0.01, 51), InputError);  // more frames
  EXPECT_EQ(t.bind(p, 7, 0.01, 50), nullptr);
  ModelTables bad = *tables;
  bad.gains = Eigen::MatrixXd::Ones(3, 1);
  EXPECT_NE(bad.validate(7).find("gains: shape 3×1"), std::string::npos) << bad.validate(7);
  bad = *tables;
  bad.phi(0, 3) = std::nan("");
  EXPECT_EQ(bad.validate(7), "phi: not all finite");
}

TEST(TabulatedModel, BadCallbacksNameTheModel) {
  std::atomic<int> calls{0};
  ModelCallbacks cb = sc_callbacks(&calls);
  cb.phi = [](const Params&, const Eigen::VectorXd& t, int) -> Eigen::MatrixXd {
    return Eigen::MatrixXd::Ones(1, t.size() - 1);
  };
  const CallbackModel short_phi("Short", cb);
  try {
    (void)short_phi.tables(short_phi.neutral(7), 7, 0.01, 20);
    ADD_FAILURE() << "a φ of the wrong length was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model Short: phi(p, t) gave 19 times for 20"), std::string::npos) << e.what();
  }
  ModelCallbacks bounds = sc_callbacks(&calls);
  bounds.parameters = [](int) {
    ParameterSpec s;
    s.names = {"g"};
    s.lower = Eigen::VectorXd::Constant(1, 1.0);
    s.upper = Eigen::VectorXd::Constant(1, -1.0);
    s.neutral = Eigen::VectorXd::Zero(1);
    return s;
  };
  EXPECT_THROW((void)CallbackModel("Bounds", bounds).parameter_count(7), InputError);
}

}  // namespace
}  // namespace synergy
