#include <synergy/core/synergy_model.hpp>

#include <synergy/core/errors.hpp>

#include <cmath>

#include <gtest/gtest.h>

namespace synergy {
namespace {

TEST(SynergyModel, PaperSigmoidRisesFromNearZeroAndCrossesHalfAtOOverS) {
  // φB(t) = sig(−s·t + o) = 1/(1 + e^(o − s·t)), sig(x) = 1/(1 + eˣ).
  EXPECT_DOUBLE_EQ(paper_sigmoid(0.0), 0.5);
  EXPECT_NEAR(paper_sigmoid(1.0), 1.0 / (1.0 + std::exp(1.0)), 1e-16);
  EXPECT_LT(paper_sigmoid(5.0), 0.01);   // large argument → 0
  EXPECT_GT(paper_sigmoid(-5.0), 0.99);  // small argument → 1
  EXPECT_EQ(paper_sigmoid(1000.0), 0.0);
  EXPECT_EQ(paper_sigmoid(-1000.0), 1.0);
  auto sc = make_synergy_model("SC");
  const int n = 3;
  Params p(5);
  p << 1, 1, 1, /*o=*/6.0, /*s=*/4.0;
  const VectorQ v = VectorQ::Ones(n);
  VectorQ out;
  const auto phi = [&](double t) {
    sc->apply(t, VectorQ::Zero(n), v, p, out);
    return out[0];
  };
  EXPECT_LT(phi(0.0), 0.01);                // near zero at the start of a sub-movement
  EXPECT_NEAR(phi(6.0 / 4.0), 0.5, 1e-15);  // ½ at t = o/s seconds
  EXPECT_GT(phi(3.0), 0.99);                // near one later
  for (double t = 0; t < 3; t += 0.1) EXPECT_LT(phi(t), phi(t + 0.1));  // rising
}

TEST(SynergyModel, ParameterCountsAndBoundsOfThePapersModels) {
  const int n = 7;
  struct Case {
    const char* name;
    int count;
  };
  for (const Case c : {Case{"SA", 1}, Case{"SB", 7}, Case{"SC", 9}, Case{"SD", 21}, Case{"MA-phiB", 3},
                       Case{"MA-phiC", 15}, Case{"MF-phiA", 49}, Case{"MF-phiB", 51}}) {
    const auto m = make_synergy_model(c.name);
    EXPECT_EQ(m->name(), c.name);
    EXPECT_EQ(m->parameter_count(n), c.count) << c.name;
    EXPECT_EQ(m->parameter_names(n).size(), static_cast<size_t>(c.count));
    Eigen::VectorXd lo, hi;
    m->bounds(n, lo, hi);
    ASSERT_EQ(lo.size(), c.count);
    EXPECT_TRUE((lo.array() <= hi.array()).all());
    const Params neutral = m->neutral(n);
    EXPECT_TRUE((neutral.array() >= lo.array()).all() && (neutral.array() <= hi.array()).all()) << c.name;
  }
  const auto sd = make_synergy_model("SD");
  Eigen::VectorXd lo, hi;
  sd->bounds(n, lo, hi);
  EXPECT_EQ(lo[0], -5.0);
  EXPECT_EQ(hi[6], 5.0);
  EXPECT_EQ(lo[7], 0.0);   // o1
  EXPECT_EQ(hi[13], 20.0); // o7
  EXPECT_EQ(lo[14], 1.0);  // s1
  EXPECT_EQ(hi[20], 10.0); // s7
  EXPECT_EQ(sd->parameter_names(n)[7], "o1");
  EXPECT_EQ(sd->parameter_names(n)[20], "s7");
}

TEST(SynergyModel, ApplyMatchesHandComputedUpdates) {
  const int n = 3;
  VectorQ dtheta(n);
  dtheta << 0.1, -0.2, 0.3;
  VectorQ out;
  const VectorQ theta = VectorQ::Zero(n);

  auto sa = make_synergy_model("SA");
  sa->apply(0.7, theta, dtheta, Params::Constant(1, 2.0), out);
  EXPECT_NEAR((out - 2.0 * dtheta).norm(), 0, 1e-16);

  auto sb = make_synergy_model("SB");
  Params g(3);
  g << 1, -2, 0.5;
  sb->apply(0.7, theta, dtheta, g, out);
  EXPECT_NEAR(out[0], 0.1, 1e-16);
  EXPECT_NEAR(out[1], 0.4, 1e-16);
  EXPECT_NEAR(out[2], 0.15, 1e-16);

  auto sd = make_synergy_model("SD");
  Params p(9);
  p << 1, -2, 0.5, /*o*/ 1, 2, 3, /*s*/ 2, 2, 2;
  const double t = 0.5;
  sd->apply(t, theta, dtheta, p, out);
  for (int i = 0; i < n; ++i) {
    const double phi = 1.0 / (1.0 + std::exp(p[3 + i] - p[6 + i] * t));
    EXPECT_NEAR(out[i], phi * g[i] * dtheta[i], 1e-16) << i;
  }

  auto mf = make_synergy_model("MF-phiA");
  Params m(9);
  m << 1, 2, 0, 0, 1, 0, -1, 0, 3;  // row-major
  mf->apply(0.0, theta, dtheta, m, out);
  EXPECT_NEAR(out[0], 0.1 - 0.4, 1e-16);
  EXPECT_NEAR(out[1], -0.2, 1e-16);
  EXPECT_NEAR(out[2], -0.1 + 0.9, 1e-15);

  // In-place application (out aliases dtheta) gives the same result.
  VectorQ inplace = dtheta;
  sd->apply(t, theta, inplace, p, inplace);
  sd->apply(t, theta, dtheta, p, out);
  EXPECT_EQ(inplace, out);
}

TEST(SynergyModel, UnknownNamesAndBadParametersAreRejected) {
  EXPECT_THROW(make_synergy_model("SE"), InputError);
  EXPECT_THROW(make_synergy_model("MX-phiA"), InputError);
  EXPECT_THROW(make_synergy_model("MA-phiZ"), InputError);
  auto sc = make_synergy_model("SC");
  EXPECT_THROW(check_parameters(*sc, 7, Params::Ones(8)), InputError);
  Params nan = Params::Ones(9);
  nan[3] = std::nan("");
  EXPECT_THROW(check_parameters(*sc, 7, nan), InputError);
  Params wild = Params::Constant(9, 50.0);
  clamp_parameters(*sc, 7, wild);
  EXPECT_EQ(wild[0], 5.0);
  EXPECT_EQ(wild[7], 20.0);
  EXPECT_EQ(wild[8], 10.0);
}

TEST(SynergyModel, UserModelsRegisterByName) {
  register_synergy_model("HALF", [] { return std::make_unique<ComposedModel>("HALF", GainKind::Shared, TimeKind::Constant,
                                                                             ModelBounds{0.0, 0.5, 0, 20, 1, 10}); });
  const auto m = make_synergy_model("HALF");
  Eigen::VectorXd lo, hi;
  m->bounds(7, lo, hi);
  EXPECT_EQ(hi[0], 0.5);
  const auto names = synergy_model_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "HALF"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "SD"), names.end());
}

}  // namespace
}  // namespace synergy
