// The batched kernel against the scalar controller (Controller::run + score_against), which it
// must match to 1e-9 m, and against itself: a lane's bits may not depend on its companions, the
// batch size, the thread count or the instruction set.
#include <synergy/core/batch_scorer.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <synergy/core/controller.hpp>
#include <synergy/core/errors.hpp>
#include <synergy/core/tabulated_model.hpp>

namespace synergy {
namespace {

const std::vector<std::string> kModels = {"SA",       "SB",       "SC",          "SD",          "MA-phiB",
                                          "MA-phiC",  "MF-phiA",  "MF-phiB",     "MB-phiC",     "MB-phiMJ",
                                          "MA-phiMJ", "MB-phiBell", "MA-phiBell", "MB-phiBellC", "MF-phiBellC"};
const std::vector<std::string> kOptimisers = {"JT", "NJT", "SVD", "DLS"};

VectorQ start_posture() {
  VectorQ q(7);
  q << 0.05, 0.02, 0.2, 0.15, 0.1, 1.4, 0.05;
  return q;
}

/// A captured motion to score against: 150 frames of SC/JT from other parameters, 100 Hz.
Motion captured_motion(const Chain& chain, const Task& task) {
  auto jt = make_ik_optimiser("JT");
  const auto sc = make_synergy_model("SC");
  Params p(9);
  p << 1.1, 0.9, 1.4, 1.0, 0.7, 1.8, 0.5, 3.0, 7.0;
  return synthesize_frames(chain, start_posture(), task, *jt, *sc, p, {}, 150);
}

Eigen::MatrixXd uniform_vectors(const SynergyModel& model, int n, int count, unsigned seed) {
  Eigen::VectorXd lo, hi;
  model.bounds(n, lo, hi);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd m(lo.size(), count);
  for (int c = 0; c < count; ++c)
    for (Eigen::Index i = 0; i < lo.size(); ++i) m(i, c) = lo[i] + (hi[i] - lo[i]) * u(rng);
  return m;
}

/// Vectors within ±1% of `centre` (clamped into the bounds).
Eigen::MatrixXd nearby_vectors(const SynergyModel& model, int n, const Params& centre, int count, unsigned seed) {
  Eigen::VectorXd lo, hi;
  model.bounds(n, lo, hi);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  Eigen::MatrixXd m(centre.size(), count);
  for (int c = 0; c < count; ++c)
    for (Eigen::Index i = 0; i < centre.size(); ++i)
      m(i, c) = std::clamp(centre[i] * (1.0 + u(rng)), lo[i], hi[i]);
  return m;
}

double scalar_score(const Chain& chain, const Motion& captured, const VectorQ& theta0, const Task& task,
                    const std::string& ik, const SynergyModel& model, const Params& p, const ControllerOptions& o) {
  Controller controller(chain);
  auto optimiser = make_ik_optimiser(ik);
  return score_against(controller, captured, theta0, task, *optimiser, model, p, o);
}

std::vector<SimdIsa> available_isas() {
  std::vector<SimdIsa> out;
  for (const SimdIsa isa : {SimdIsa::Generic, SimdIsa::Avx2, SimdIsa::Avx512})
    if (simd_isa_available(isa)) out.push_back(isa);
  return out;
}

TEST(BatchScorer, EveryModelAndOptimiserMatchesTheScalarPathNearAGoodVector) {
  const Chain chain = default_arm_chain();
  const Task task{{SubMovement{Eigen::Vector3d(0.4, -0.15, 0.05), -1}}};
  const Motion captured = captured_motion(chain, task);
  ControllerOptions o;
  o.rate_hz = captured.rate_hz;
  for (const std::string& name : kModels)
    for (const std::string& ik : kOptimisers) {
      const auto model = make_synergy_model(name);
      auto optimiser = make_ik_optimiser(ik);
      BatchScorer scorer(chain, captured, start_posture(), task, *optimiser, *model, o);
      // Near the neutral vector (which every model has), as near a fitted one.
      const Eigen::MatrixXd p = nearby_vectors(*model, 7, model->neutral(7), 13, 5);
      std::vector<double> batched(static_cast<size_t>(p.cols()));
      scorer.score(p, batched.data());
      for (Eigen::Index c = 0; c < p.cols(); ++c) {
        const double scalar = scalar_score(chain, captured, start_posture(), task, ik, *model, p.col(c), o);
        EXPECT_NEAR(batched[static_cast<size_t>(c)], scalar, 1e-9) << name << "/" << ik << " vector " << c;
        EXPECT_TRUE(std::isfinite(batched[static_cast<size_t>(c)])) << name << "/" << ik;
      }
    }
}

TEST(BatchScorer, UniformVectorsMatchTheScalarPathAlmostEverywhere) {
  // Vectors drawn uniformly from the bounds bounce off joint limits and cross the reach test, where
  // rounding differences can grow; the test bounds the median and the share beyond 1e-9 m. JT and
  // NJT differ from the scalar path only by sin and cos (and e^x for the sigmoids), which stays
  // below 1e-12 m on every vector; the closed-form 3×3 solves of SVD and DLS round differently from
  // Eigen's, which a few chaotic vectors amplify (SD/DLS: 3 of 64, MB-phiBellC/DLS: 4).
  const Chain chain = default_arm_chain();
  const Task task{{SubMovement{Eigen::Vector3d(0.4, -0.15, 0.05), -1}}};
  const Motion captured = captured_motion(chain, task);
  ControllerOptions o;
  o.rate_hz = captured.rate_hz;
  for (const char* name : {"SC", "SD", "MB-phiBell", "MB-phiBellC"})
    for (const std::string& ik : kOptimisers) {
      const auto model = make_synergy_model(name);
      auto optimiser = make_ik_optimiser(ik);
      BatchScorer scorer(chain, captured, start_posture(), task, *optimiser, *model, o);
      const Eigen::MatrixXd p = uniform_vectors(*model, 7, 64, 11);
      std::vector<double> batched(64), diff;
      scorer.score(p, batched.data());
      int beyond = 0;
      for (int c = 0; c < 64; ++c) {
        const double scalar = scalar_score(chain, captured, start_posture(), task, ik, *model, p.col(c), o);
        ASSERT_EQ(std::isfinite(scalar), std::isfinite(batched[static_cast<size_t>(c)])) << name << "/" << ik;
        if (!std::isfinite(scalar)) continue;
        diff.push_back(std::abs(batched[static_cast<size_t>(c)] - scalar));
        beyond += diff.back() > 1e-9 ? 1 : 0;
      }
      std::sort(diff.begin(), diff.end());
      EXPECT_LT(diff[diff.size() / 2], 1e-12) << name << "/" << ik;
      if (ik == "JT" || ik == "NJT")
        EXPECT_LT(diff.back(), 1e-12) << name << "/" << ik;
      else
        EXPECT_LE(beyond, 4) << name << "/" << ik << ": largest difference " << diff.back() << " m";
    }
}

TEST(BatchScorer, BellsWithAnOnsetMatchTheScalarPath) {
  // The neutral bells start at t0 = 0, which ±1% leaves at 0: here onsets within the motion, so
  // frames before t0 (φ = 0), inside the bell and after t0 + T all occur, over two sub-movements.
  const Chain chain = default_arm_chain();
  const Task task{{SubMovement{Eigen::Vector3d(0.35, -0.2, -0.1), -1}, SubMovement{Eigen::Vector3d(0.3, -0.3, 0.05), 70}}};
  const Motion captured = captured_motion(chain, task);
  ControllerOptions o;
  o.rate_hz = captured.rate_hz;
  for (const char* name : {"MB-phiBell", "MB-phiBellC", "MA-phiBell"})
    for (const std::string& ik : kOptimisers) {
      const auto model = make_synergy_model(name);
      Params centre = model->neutral(7);
      const int durations = std::string(name).ends_with("C") ? 7 : 1;
      const Eigen::Index first_onset = centre.size() - 2 * durations;
      for (int i = 0; i < durations; ++i) {
        centre[first_onset + i] = 0.1 + 0.05 * i;          // t0: 0.1 .. 0.4 s
        centre[first_onset + durations + i] = 0.3 + 0.1 * i;  // T: 0.3 .. 0.9 s
      }
      auto optimiser = make_ik_optimiser(ik);
      BatchScorer scorer(chain, captured, start_posture(), task, *optimiser, *model, o);
      const Eigen::MatrixXd p = nearby_vectors(*model, 7, centre, 9, 17);
      std::vector<double> batched(static_cast<size_t>(p.cols()));
      scorer.score(p, batched.data());
      for (Eigen::Index c = 0; c < p.cols(); ++c) {
        const double scalar = scalar_score(chain, captured, start_posture(), task, ik, *model, p.col(c), o);
        EXPECT_TRUE(std::isfinite(scalar)) << name << "/" << ik;
        EXPECT_NEAR(batched[static_cast<size_t>(c)], scalar, 1e-9) << name << "/" << ik << " vector " << c;
      }
    }
}

TEST(BatchScorer, TaskSwitchesHoldsClampsAndSingularPosturesMatchTheScalarPath) {
  const Chain chain = default_arm_chain();
  // Two targets: the second by reach (begin −1), then a third at a fixed frame.
  const Task reach_task{{SubMovement{Eigen::Vector3d(0.35, -0.2, 0.0), -1},
                         SubMovement{Eigen::Vector3d(0.1, -0.25, -0.3), -1},
                         SubMovement{Eigen::Vector3d(0.3, -0.1, 0.1), 120}}};
  const Motion captured = captured_motion(chain, reach_task);
  // The arm hanging straight (Θ = 0) is singular for the pseudo-inverse.
  const VectorQ straight = VectorQ::Zero(7);
  for (const bool hold : {true, false})
    for (const bool clamp : {true, false})
      for (const VectorQ& theta0 : {start_posture(), straight})
        for (const std::string& ik : kOptimisers) {
          ControllerOptions o;
          o.rate_hz = captured.rate_hz;
          o.hold_on_reach = hold;
          o.clamp_limits = clamp;
          o.reach_tolerance = 0.02;
          const auto model = make_synergy_model("SD");
          auto optimiser = make_ik_optimiser(ik);
          BatchScorer scorer(chain, captured, theta0, reach_task, *optimiser, *model, o);
          const Eigen::MatrixXd p = nearby_vectors(*model, 7, model->neutral(7), 8, 9);
          std::vector<double> batched(8);
          scorer.score(p, batched.data());
          for (int c = 0; c < 8; ++c) {
            const double scalar = scalar_score(chain, captured, theta0, reach_task, ik, *model, p.col(c), o);
            EXPECT_NEAR(batched[static_cast<size_t>(c)], scalar, 1e-9)
                << ik << " hold " << hold << " clamp " << clamp << " theta0 " << theta0.transpose();
          }
        }
}

TEST(BatchScorer, ALaneIsBitIdenticalWhateverSharesItsBatchAndOnEveryInstructionSet) {
  const Chain chain = default_arm_chain();
  const Task task{{SubMovement{Eigen::Vector3d(0.4, -0.15, 0.05), -1}}};
  const Motion captured = captured_motion(chain, task);
  ControllerOptions o;
  o.rate_hz = captured.rate_hz;
  const auto model = make_synergy_model("SD");
  for (const std::string& ik : kOptimisers) {
    auto optimiser = make_ik_optimiser(ik);
    const Eigen::MatrixXd p = uniform_vectors(*model, 7, 40, 3);
    // Reference: every vector alone, generic instruction set.
    BatchScorer alone(chain, captured, start_posture(), task, *optimiser, *model, o, SimdIsa::Generic);
    std::vector<double> reference(40);
    for (int c = 0; c < 40; ++c) alone.score(p.col(c), &reference[static_cast<size_t>(c)]);
    for (const SimdIsa isa : available_isas()) {
      BatchScorer scorer(chain, captured, start_posture(), task, *optimiser, *model, o, isa);
      for (const int count : {1, 3, 8, 13, 40}) {
        // Batches of `count` vectors starting at different offsets: other companions each time.
        for (int first = 0; first + count <= 40; first += count) {
          std::vector<double> out(static_cast<size_t>(count));
          scorer.score(p.middleCols(first, count), out.data());
          for (int c = 0; c < count; ++c)
            ASSERT_EQ(std::bit_cast<std::uint64_t>(out[static_cast<size_t>(c)]),
                      std::bit_cast<std::uint64_t>(reference[static_cast<size_t>(first + c)]))
                << ik << " " << simd_isa_name(isa) << " batch of " << count << " at " << first;
        }
      }
      // Reversed order: every vector gets new companions.
      Eigen::MatrixXd reversed = p.rowwise().reverse();
      std::vector<double> out(40);
      scorer.score(reversed, out.data());
      for (int c = 0; c < 40; ++c)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(out[static_cast<size_t>(39 - c)]),
                  std::bit_cast<std::uint64_t>(reference[static_cast<size_t>(c)]))
            << ik << " " << simd_isa_name(isa);
    }
  }
}

TEST(BatchScorer, ThreadsScoringAtOnceGetTheSameBits) {
  const Chain chain = default_arm_chain();
  const Task task{{SubMovement{Eigen::Vector3d(0.4, -0.15, 0.05), -1}}};
  const Motion captured = captured_motion(chain, task);
  ControllerOptions o;
  o.rate_hz = captured.rate_hz;
  const auto model = make_synergy_model("SC");
  auto optimiser = make_ik_optimiser("SVD");
  const Eigen::MatrixXd p = uniform_vectors(*model, 7, 32, 21);
  std::vector<double> serial(32);
  BatchScorer(chain, captured, start_posture(), task, *optimiser, *model, o).score(p, serial.data());
  std::vector<std::vector<double>> results(4, std::vector<double>(32));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      BatchScorer scorer(chain, captured, start_posture(), task, *optimiser, *model, o);
      for (int r = 0; r < 5; ++r) scorer.score(p, results[static_cast<size_t>(t)].data());
    });
  for (std::thread& t : threads) t.join();
  for (const auto& r : results)
    for (int c = 0; c < 32; ++c)
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r[static_cast<size_t>(c)]),
                std::bit_cast<std::uint64_t>(serial[static_cast<size_t>(c)]));
}

TEST(BatchScorer, ANonFiniteVectorScoresInfinityAndLeavesItsCompanionsAlone) {
  const Chain chain = default_arm_chain();
  const Task task{{SubMovement{Eigen::Vector3d(0.4, -0.15, 0.05), -1}}};
  const Motion captured = captured_motion(chain, task);
  ControllerOptions o;
  o.rate_hz = captured.rate_hz;
  const auto model = make_synergy_model("SC");
  auto optimiser = make_ik_optimiser("JT");
  BatchScorer scorer(chain, captured, start_posture(), task, *optimiser, *model, o);
  Eigen::MatrixXd p = nearby_vectors(*model, 7, model->neutral(7), 4, 1);
  std::vector<double> clean(4), dirty(4);
  scorer.score(p, clean.data());
  p(3, 1) = std::numeric_limits<double>::quiet_NaN();
  p(7, 2) = std::numeric_limits<double>::infinity();
  scorer.score(p, dirty.data());
  EXPECT_EQ(dirty[1], std::numeric_limits<double>::infinity());
  EXPECT_EQ(dirty[2], std::numeric_limits<double>::infinity());
  EXPECT_EQ(dirty[0], clean[0]);
  EXPECT_EQ(dirty[3], clean[3]);
}

TEST(BatchScorer, ModelsAndOptimisersWithoutAKernelAndBadInputsAreRefused) {
  const Chain chain = default_arm_chain();
  const Task task{{SubMovement{Eigen::Vector3d(0.4, -0.15, 0.05), -1}}};
  const Motion captured = captured_motion(chain, task);
  ControllerOptions o;
  o.rate_hz = captured.rate_hz;
  auto jt = make_ik_optimiser("JT");
  const auto sc = make_synergy_model("SC");
  EXPECT_TRUE(BatchScorer::supports(*jt, *sc));
  // A user optimiser: no batch form.
  class Custom final : public IkOptimiser {
   public:
    std::string name() const override { return "custom"; }
    bool velocities(const Jacobian& j, const Eigen::Vector3d& dx, VectorQ& v) override {
      v = j.transpose() * dx;
      return true;
    }
  } custom;
  EXPECT_FALSE(BatchScorer::supports(custom, *sc));
  EXPECT_THROW(BatchScorer(chain, captured, start_posture(), task, custom, *sc, o), InputError);
  ControllerOptions wrong_rate = o;
  wrong_rate.rate_hz = 120.0;
  EXPECT_THROW(BatchScorer(chain, captured, start_posture(), task, *jt, *sc, wrong_rate), InputError);
  EXPECT_THROW(BatchScorer(chain, captured, VectorQ::Zero(6), task, *jt, *sc, o), InputError);
  BatchScorer scorer(chain, captured, start_posture(), task, *jt, *sc, o);
  double out = 0;
  EXPECT_THROW(scorer.score(Eigen::MatrixXd::Zero(8, 1), &out), InputError);
  EXPECT_EQ(scorer.lanes(), simd_lanes(scorer.isa()));
}

TEST(BatchScorer, TheInstructionSetCanBeForcedAndIsChecked) {
  EXPECT_TRUE(simd_isa_available(SimdIsa::Generic));
  ::setenv("SYNERGY_SIMD", "generic", 1);
  EXPECT_EQ(default_simd_isa(), SimdIsa::Generic);
  ::setenv("SYNERGY_SIMD", "sse9", 1);
  EXPECT_THROW((void)default_simd_isa(), InputError);
  ::unsetenv("SYNERGY_SIMD");
  EXPECT_TRUE(simd_isa_available(default_simd_isa()));
}

}  // namespace
}  // namespace synergy

namespace synergy {
namespace {

// Nested warm starts rest on this: a composed model's embedding of a smaller model's parameters
// gives the same update, so the same synthesis, bit for bit, on the scalar path and on the batched
// path of every instruction set.
/// Every ordered pair of `names`: model_contains agrees with `time_ok` (on the time kinds, after
/// "Mx-") and MA < MB < MF, and each embedding synthesises the smaller model's motion bit for bit,
/// scalar and batched. Returns the number of nesting pairs.
int check_nesting(const std::vector<std::string>& names,
                  const std::function<bool(const std::string&, const std::string&)>& time_ok) {
  const Chain chain = default_arm_chain();
  const int n = chain.num_dofs();
  Task task;
  task.targets.push_back({Eigen::Vector3d(0.35, -0.2, -0.1), -1});
  task.targets.push_back({Eigen::Vector3d(0.3, -0.3, 0.05), 70});
  const Motion captured = captured_motion(chain, task);
  int pairs = 0;
  for (const std::string& big : names)
    for (const std::string& small : names) {
      const auto larger = make_synergy_model(big);
      const auto smaller = make_synergy_model(small);
      const bool contains = model_contains(*larger, *smaller, n);
      const bool gain_ok = big.substr(0, 2) >= small.substr(0, 2);  // MA < MB < MF
      EXPECT_EQ(contains, big != small && gain_ok && time_ok(big.substr(3), small.substr(3))) << big << " ⊇ " << small;
      if (!contains) {
        EXPECT_FALSE(larger->embed(*smaller, smaller->neutral(n), n).has_value() && big != small) << big << small;
        continue;
      }
      ++pairs;
      const Eigen::MatrixXd ps = uniform_vectors(*smaller, n, 3, 7u + static_cast<unsigned>(pairs));
      Eigen::MatrixXd pl(larger->parameter_count(n), ps.cols());
      for (Eigen::Index c = 0; c < ps.cols(); ++c) {
        const std::optional<Params> e = larger->embed(*smaller, ps.col(c), n);
        EXPECT_TRUE(e.has_value()) << big << " ⊇ " << small;
        if (!e) return pairs;
        Eigen::VectorXd lo, hi;
        larger->bounds(n, lo, hi);
        EXPECT_TRUE((e->array() >= lo.array()).all() && (e->array() <= hi.array()).all()) << big << " ⊇ " << small;
        pl.col(c) = *e;
        for (const char* ik : {"JT", "SVD"}) {
          auto optimiser = make_ik_optimiser(ik);
          const Motion a = synthesize_frames(chain, start_posture(), task, *optimiser, *smaller, ps.col(c), {}, 150);
          const Motion b = synthesize_frames(chain, start_posture(), task, *optimiser, *larger, *e, {}, 150);
          EXPECT_EQ(a.frames(), b.frames());
          if (a.frames() != b.frames()) continue;
          EXPECT_TRUE(a.positions.cwiseEqual(b.positions).all()) << big << " ⊇ " << small << " with " << ik;
        }
      }
      for (const SimdIsa isa : available_isas()) {
        auto optimiser = make_ik_optimiser("JT");
        BatchScorer bs(chain, captured, start_posture(), task, *optimiser, *smaller, {}, isa);
        BatchScorer bl(chain, captured, start_posture(), task, *optimiser, *larger, {}, isa);
        std::vector<double> ds(static_cast<size_t>(ps.cols())), dl(ds.size());
        bs.score(ps, ds.data());
        bl.score(pl, dl.data());
        for (size_t c = 0; c < ds.size(); ++c)
          EXPECT_EQ(std::bit_cast<std::uint64_t>(ds[c]), std::bit_cast<std::uint64_t>(dl[c]))
              << big << " ⊇ " << small << " on " << simd_isa_name(isa) << ": " << ds[c] << " vs " << dl[c];
      }
    }
  return pairs;
}

TEST(ModelNesting, EmbeddedParametersSynthesiseTheSameMotionBitForBit) {
  const int n = default_arm_chain().num_dofs();
  const int pairs = check_nesting({"MA-phiA", "MB-phiA", "MF-phiA", "MA-phiB", "MB-phiB", "MF-phiB", "MA-phiC",
                                   "MB-phiC", "MF-phiC"},
                                  [](const std::string& bt, const std::string& st) {
                                    return bt == st || (st == "phiB" && bt == "phiC");
                                  });
  EXPECT_EQ(pairs, 15);  // 3 gain orders × (phiA, phiB, phiC chains) less the 12 equal or unordered pairs
  // The paper's pairs by name, and pairs that do not nest.
  EXPECT_TRUE(model_contains(*make_synergy_model("SB"), *make_synergy_model("SA"), n));
  EXPECT_TRUE(model_contains(*make_synergy_model("SD"), *make_synergy_model("SC"), n));
  EXPECT_FALSE(model_contains(*make_synergy_model("SC"), *make_synergy_model("SB"), n));  // φB < 1 at t = 0
  EXPECT_FALSE(model_contains(*make_synergy_model("SC"), *make_synergy_model("SC"), n));
  // Other bounds do not nest: the embedding would leave the larger model's box.
  const ComposedModel narrow("narrow-SB", GainKind::PerDof, TimeKind::Constant, ModelBounds{-1, 1, 0, 20, 1, 10});
  EXPECT_FALSE(model_contains(narrow, *make_synergy_model("SA"), n));
}

TEST(ModelNesting, BellsNestAsPhiMJInPhiBellInPhiBellCBitForBit) {
  const int n = default_arm_chain().num_dofs();
  const auto rank = [](const std::string& t) { return t == "phiMJ" ? 0 : t == "phiBell" ? 1 : t == "phiBellC" ? 2 : -1; };
  const int pairs = check_nesting({"MA-phiMJ", "MB-phiMJ", "MF-phiMJ", "MA-phiBell", "MB-phiBell", "MF-phiBell",
                                   "MA-phiBellC", "MB-phiBellC", "MF-phiBellC"},
                                  [&](const std::string& bt, const std::string& st) { return rank(bt) >= rank(st); });
  EXPECT_EQ(pairs, 27);  // 6 ordered gain pairs × 6 ordered time pairs, less the 9 equal models
  // Neither bells nor sigmoids contain the other, nor phiA (a bell is 0 at t0).
  for (const char* bell : {"MB-phiMJ", "MB-phiBell", "MB-phiBellC"})
    for (const char* other : {"SB", "SC", "SD"}) {
      EXPECT_FALSE(model_contains(*make_synergy_model(bell), *make_synergy_model(other), n)) << bell << " ⊇ " << other;
      EXPECT_FALSE(model_contains(*make_synergy_model(other), *make_synergy_model(bell), n)) << other << " ⊇ " << bell;
    }
  // Onset bounds without 0 cannot hold phiMJ (its bell starts at t = 0).
  ModelBounds late;
  late.onset_min = 0.2;
  const ComposedModel late_bell("late-MB-phiBell", GainKind::PerDof, TimeKind::Bell, late);
  const ComposedModel mj_same_bounds("late-MB-phiMJ", GainKind::PerDof, TimeKind::MinJerk, late);
  EXPECT_FALSE(model_contains(late_bell, mj_same_bounds, n));
}

}  // namespace
}  // namespace synergy
