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

TEST(SynergyModel, PhiBellIsTheMinimumJerkBellShiftedToItsOnset) {
  // φ = 16τ²(1 − τ)², τ = (t − t0)/T on [0, 1), 0 outside; here t0 = 0.2 s, T = 0.5 s.
  const int n = 3;
  const auto m = make_synergy_model("MB-phiBell");
  Params p(5);
  p << 1, 2, -1, /*t0=*/0.2, /*T=*/0.5;
  VectorQ v(n);
  v << 1, 1, 1;
  VectorQ out;
  const auto phi = [&](double t) {
    m->apply(t, VectorQ::Zero(n), v, p, out);
    EXPECT_EQ(out[1], 2.0 * out[0]);
    EXPECT_EQ(out[2], -out[0]);
    return out[0];
  };
  EXPECT_EQ(phi(0.0), 0.0);    // before the onset
  EXPECT_EQ(phi(0.19), 0.0);
  EXPECT_EQ(phi(0.2), 0.0);    // τ = 0
  EXPECT_NEAR(phi(0.325), 16.0 * 0.0625 * 0.5625, 1e-15);  // τ = ¼: 0.5625
  EXPECT_NEAR(phi(0.45), 1.0, 1e-15);                      // τ = ½: the peak
  EXPECT_NEAR(phi(0.575), 0.5625, 1e-15);                  // τ = ¾: symmetric
  EXPECT_NEAR(phi(0.7), 0.0, 1e-15);  // τ = 1 (0.7 − 0.2 rounds just below 0.5): the bell ends
  EXPECT_EQ(phi(0.75), 0.0);          // after the bell
  EXPECT_EQ(phi(2.0), 0.0);
  // phiBellC: one bell per DoF.
  const auto c = make_synergy_model("MA-phiBellC");
  Params q(7);
  q << 2.0, /*t0*/ 0.0, 0.1, 0.5, /*T*/ 1.0, 0.2, 0.5;
  c->apply(0.5, VectorQ::Zero(n), v, q, out);
  EXPECT_NEAR(out[0], 2.0, 1e-15);  // τ = ½ of a bell from 0 to 1 s
  EXPECT_EQ(out[1], 0.0);           // its bell ended at 0.3 s
  EXPECT_EQ(out[2], 0.0);           // its bell begins at 0.5 s
  c->apply(0.6, VectorQ::Zero(n), v, q, out);
  EXPECT_NEAR(out[0], 2.0 * 16.0 * 0.36 * 0.16, 1e-15);
  EXPECT_NEAR(out[2], 2.0 * 16.0 * 0.04 * 0.64, 1e-15);  // τ = 0.2
  // With t0 = 0 the shared bell is phiMJ's, bit for bit.
  const auto mj = make_synergy_model("MB-phiMJ");
  Params r(4);
  r << 1, 2, -1, 0.7;
  Params rb(5);
  rb << 1, 2, -1, 0.0, 0.7;
  VectorQ a, b;
  for (double t = 0.0; t < 1.0; t += 0.01) {
    mj->apply(t, VectorQ::Zero(n), v, r, a);
    m->apply(t, VectorQ::Zero(n), v, rb, b);
    EXPECT_EQ(a, b) << t;
  }
}

TEST(SynergyModel, BellModelsCountNameAndBoundTheirParameters) {
  const int n = 7;
  const auto bell = make_synergy_model("MB-phiBell");
  ASSERT_EQ(bell->parameter_count(n), 9);
  const auto names = bell->parameter_names(n);
  EXPECT_EQ(names[6], "g7");
  EXPECT_EQ(names[7], "t0");
  EXPECT_EQ(names[8], "T");
  Eigen::VectorXd lo, hi;
  bell->bounds(n, lo, hi);
  ASSERT_EQ(lo.size(), 9);
  EXPECT_EQ(lo[0], -5.0);
  EXPECT_EQ(hi[6], 5.0);
  EXPECT_EQ(lo[7], 0.0);  // t0 ∈ [0, 1] s
  EXPECT_EQ(hi[7], 1.0);
  EXPECT_EQ(lo[8], 0.1);  // T as phiMJ's, [0.1, 5] s
  EXPECT_EQ(hi[8], 5.0);
  EXPECT_TRUE(bell->neutral(n).tail(2) == Eigen::Vector2d(0.0, 1.0));

  const auto per_dof = make_synergy_model("MB-phiBellC");
  ASSERT_EQ(per_dof->parameter_count(n), 21);
  const auto cnames = per_dof->parameter_names(n);
  ASSERT_EQ(cnames.size(), 21u);
  EXPECT_EQ(cnames[7], "t0_1");
  EXPECT_EQ(cnames[13], "t0_7");
  EXPECT_EQ(cnames[14], "T1");
  EXPECT_EQ(cnames[20], "T7");
  per_dof->bounds(n, lo, hi);
  ASSERT_EQ(lo.size(), 21);
  EXPECT_TRUE((lo.segment(7, 7).array() == 0.0).all() && (hi.segment(7, 7).array() == 1.0).all());
  EXPECT_TRUE((lo.tail(7).array() == 0.1).all() && (hi.tail(7).array() == 5.0).all());
  const Params neutral = per_dof->neutral(n);
  EXPECT_TRUE((neutral.segment(7, 7).array() == 0.0).all() && (neutral.tail(7).array() == 1.0).all());
  EXPECT_EQ(make_synergy_model("MA-phiBell")->parameter_count(n), 3);
  EXPECT_EQ(make_synergy_model("MF-phiBellC")->parameter_count(n), 63);
  EXPECT_THROW(make_synergy_model("MB-phiBellD"), InputError);
  EXPECT_THROW(make_synergy_model("MB-phibell"), InputError);
  // Out-of-order onset bounds are refused at construction, naming the model.
  ModelBounds reversed;
  reversed.onset_min = 2.0;
  EXPECT_THROW(ComposedModel("R", GainKind::PerDof, TimeKind::Bell, reversed), InputError);
  try {
    ComposedModel("R", GainKind::PerDof, TimeKind::Bell, reversed);
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "model 'R': onset bounds [2, 1]: must be finite and ordered (min <= max)");
  }
  ModelBounds instant;
  instant.duration_min = 0.0;
  try {
    ComposedModel("Z", GainKind::PerDof, TimeKind::MinJerk, instant);
    ADD_FAILURE() << "a duration bound of 0 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model 'Z': duration bounds [0, 5]: the minimum must be > 0 s"),
              std::string::npos) << e.what();
  }
  ModelBounds endless;
  endless.gain_max = INFINITY;
  EXPECT_THROW(ComposedModel("G", GainKind::PerDof, TimeKind::Constant, endless), InputError);
}

TEST(SynergyModel, BellEmbeddingsPlaceTheSmallerBellsParameters) {
  const int n = 3;
  const auto mj = make_synergy_model("MB-phiMJ");
  const auto bell = make_synergy_model("MB-phiBell");
  const auto per_dof = make_synergy_model("MB-phiBellC");
  Params p(4);
  p << 1.5, -2, 0.5, /*T*/ 0.8;
  const auto e1 = bell->embed(*mj, p, n);
  ASSERT_TRUE(e1.has_value());
  EXPECT_EQ(*e1, (Params(5) << 1.5, -2, 0.5, 0.0, 0.8).finished());  // t0 = 0
  const auto e2 = per_dof->embed(*mj, p, n);
  ASSERT_TRUE(e2.has_value());
  EXPECT_EQ(*e2, (Params(9) << 1.5, -2, 0.5, 0, 0, 0, 0.8, 0.8, 0.8).finished());
  Params b(5);
  b << 1.5, -2, 0.5, 0.3, 0.6;
  const auto e3 = per_dof->embed(*bell, b, n);
  ASSERT_TRUE(e3.has_value());
  EXPECT_EQ(*e3, (Params(9) << 1.5, -2, 0.5, 0.3, 0.3, 0.3, 0.6, 0.6, 0.6).finished());
  EXPECT_FALSE(mj->embed(*bell, b, n).has_value());       // an onset phiMJ has not
  EXPECT_FALSE(bell->embed(*per_dof, *e3, n).has_value());  // one bell cannot be three
  EXPECT_TRUE(model_contains(*bell, *mj, 7));
  EXPECT_TRUE(model_contains(*per_dof, *bell, 7));
  EXPECT_TRUE(model_contains(*make_synergy_model("MF-phiBellC"), *make_synergy_model("MA-phiMJ"), 7));
  EXPECT_FALSE(model_contains(*mj, *bell, 7));
  EXPECT_FALSE(model_contains(*bell, *make_synergy_model("SC"), 7));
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
