// Core hot paths on the default 7-DoF arm: one IK iteration per optimiser, KDL's pseudo-inverse
// velocity solver as the reference, a 150-frame synthesis and a 150-frame distance.
#include <benchmark/benchmark.h>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include <synergy/core/batch_scorer.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/distance.hpp>
#include "tests/kdl_reference.hpp"

namespace synergy {
namespace {

VectorQ start_posture() {
  VectorQ q(7);
  q << 0.05, 0.02, 0.2, 0.15, 0.1, 1.4, 0.05;
  return q;
}

const Eigen::Vector3d kTarget(0.4, -0.15, 0.05);

Params sc_params() {
  Params p(9);
  p << 1.2, 0.8, 1.5, 1.0, 0.6, 2.0, 0.4, 2.0, 6.0;
  return p;
}

/// One controller iteration: FK + Jacobian, O(J, ΔX), model SC, integrate and clamp.
void BM_IkIteration(benchmark::State& state, const char* name) {
  const Chain chain = default_arm_chain();
  KinematicsWorkspace ws(chain);
  auto ik = make_ik_optimiser(name);
  const auto sc = make_synergy_model("SC");
  const Params p = sc_params();
  const VectorQ q0 = start_posture();
  VectorQ q = q0, v(7);
  int k = 0;
  for (auto _ : state) {
    forward_kinematics_and_jacobian(chain, ws, q);
    const Eigen::Vector3d dx = kTarget - ws.end_effector;
    ik->velocities(ws.jacobian, dx, v);
    sc->apply(k * 0.01, q, v, p, v);
    q.noalias() += 0.01 * v;
    chain.clamp(q);
    if (++k == 150) {  // restart the reach so every iteration does real work
      k = 0;
      q = q0;
    }
    benchmark::DoNotOptimize(q.data());
  }
}
BENCHMARK_CAPTURE(BM_IkIteration, JT, "JT");
BENCHMARK_CAPTURE(BM_IkIteration, NJT, "NJT");
BENCHMARK_CAPTURE(BM_IkIteration, SVD, "SVD");
BENCHMARK_CAPTURE(BM_IkIteration, DLS, "DLS");

/// The same iteration with Orocos KDL: FK for ΔX, then ChainIkSolverVel_pinv (its own Jacobian
/// and SVD), integrated the same way.
void BM_KdlPinvIteration(benchmark::State& state) {
  const Chain chain = default_arm_chain();
  const KDL::Chain kdl = testing::to_kdl(chain);
  KDL::ChainFkSolverPos_recursive fk(kdl);
  KDL::ChainIkSolverVel_pinv pinv(kdl);
  const VectorQ q0 = start_posture();
  KDL::JntArray q = testing::to_kdl(q0), qdot(7);
  int k = 0;
  for (auto _ : state) {
    KDL::Frame tip;
    fk.JntToCart(q, tip);
    const KDL::Twist twist(KDL::Vector(3.0 * (kTarget.x() - tip.p.x()), 3.0 * (kTarget.y() - tip.p.y()),
                                       3.0 * (kTarget.z() - tip.p.z())),
                           KDL::Vector::Zero());
    pinv.CartToJnt(q, twist, qdot);
    for (unsigned i = 0; i < 7; ++i) q(i) += 0.01 * qdot(i);
    if (++k == 150) {
      k = 0;
      q = testing::to_kdl(q0);
    }
    benchmark::DoNotOptimize(q.data.data());
  }
}
BENCHMARK(BM_KdlPinvIteration);

class NullSink final : public FrameSink {
 public:
  void frame(int, const VectorQ& theta, const KinematicsWorkspace&) override { benchmark::DoNotOptimize(theta.data()); }
};

/// Exactly 150 frames of MODEL/IK (scoring mode, hold rule off so no frame is skipped). The
/// ratios between optimisers are the cost model's per-frame factors (study/sweep.hpp job_cost).
void BM_Synthesize(benchmark::State& state, const char* model_name, const char* ik) {
  const Chain chain = default_arm_chain();
  Controller controller(chain);
  auto optimiser = make_ik_optimiser(ik);
  const auto model = make_synergy_model(model_name);
  const Params p = std::string(model_name) == "SC" ? sc_params() : model->neutral(7);
  ControllerOptions opt;
  opt.hold_on_reach = false;
  const Task task{{SubMovement{kTarget, -1}}};
  NullSink sink;
  for (auto _ : state) {
    const SynthesisSummary s = controller.run(start_posture(), task, *optimiser, *model, p, opt, 150, sink);
    benchmark::DoNotOptimize(s.final_error);
  }
  state.counters["frames"] = 150;
}
BENCHMARK_CAPTURE(BM_Synthesize, SC/JT, "SC", "JT")->Name("BM_Synthesize/SC/JT");
BENCHMARK_CAPTURE(BM_Synthesize, SC/NJT, "SC", "NJT")->Name("BM_Synthesize/SC/NJT");
BENCHMARK_CAPTURE(BM_Synthesize, SC/SVD, "SC", "SVD")->Name("BM_Synthesize/SC/SVD");
BENCHMARK_CAPTURE(BM_Synthesize, SC/DLS, "SC", "DLS")->Name("BM_Synthesize/SC/DLS");
BENCHMARK_CAPTURE(BM_Synthesize, SA/JT, "SA", "JT")->Name("BM_Synthesize/SA/JT");
BENCHMARK_CAPTURE(BM_Synthesize, SD/JT, "SD", "JT")->Name("BM_Synthesize/SD/JT");

/// The paper's distance between two 150-frame, 5-point motions.
void BM_Distance(benchmark::State& state) {
  const Chain chain = default_arm_chain();
  auto jt = make_ik_optimiser("JT");
  const auto sc = make_synergy_model("SC");
  const Task task{{SubMovement{kTarget, -1}}};
  const Motion a = synthesize_frames(chain, start_posture(), task, *jt, *sc, sc_params(), {}, 150);
  const Motion b = synthesize_frames(chain, start_posture(), task, *jt, *sc, sc->neutral(7), {}, 150);
  for (auto _ : state) benchmark::DoNotOptimize(distance(a, b));
}
BENCHMARK(BM_Distance);


/// The captured motion the evaluation benchmarks score against: 150 frames of SC/JT.
Motion bench_captured() {
  const Chain chain = default_arm_chain();
  auto jt = make_ik_optimiser("JT");
  const auto sc = make_synergy_model("SC");
  Params p = sc_params();
  p[7] = 1.0;
  return synthesize_frames(chain, start_posture(), Task{{SubMovement{kTarget, -1}}}, *jt, *sc, p, {}, 150);
}

/// `count` parameter vectors of MODEL within ±1% of SC's benchmark vector (or the model's neutral).
Eigen::MatrixXd bench_vectors(const SynergyModel& model, int count) {
  const Params centre = model.name() == "SC" ? sc_params() : model.neutral(7);
  Eigen::MatrixXd m(centre.size(), count);
  for (int c = 0; c < count; ++c)
    for (Eigen::Index i = 0; i < centre.size(); ++i)
      m(i, c) = centre[i] * (1.0 + 0.01 * std::sin(1.7 * static_cast<double>(c * 31 + i)));
  return m;
}

/// One scalar evaluation as the objective makes it: a 150-frame scoring synthesis with the
/// distance streamed (score_against), hold rule off so every frame is computed.
void BM_EvaluateScalar(benchmark::State& state, const char* model_name, const char* ik) {
  const Chain chain = default_arm_chain();
  Controller controller(chain);
  auto optimiser = make_ik_optimiser(ik);
  const auto model = make_synergy_model(model_name);
  const Motion captured = bench_captured();
  ControllerOptions opt;
  opt.hold_on_reach = false;
  const Task task{{SubMovement{kTarget, -1}}};
  const Eigen::MatrixXd p = bench_vectors(*model, 8);
  int c = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(score_against(controller, captured, start_posture(), task, *optimiser, *model,
                                           p.col(c), opt));
    c = (c + 1) % 8;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["frames"] = 150;
}
BENCHMARK_CAPTURE(BM_EvaluateScalar, SC/JT, "SC", "JT")->Name("BM_EvaluateScalar/SC/JT");
BENCHMARK_CAPTURE(BM_EvaluateScalar, SC/NJT, "SC", "NJT")->Name("BM_EvaluateScalar/SC/NJT");
BENCHMARK_CAPTURE(BM_EvaluateScalar, SC/SVD, "SC", "SVD")->Name("BM_EvaluateScalar/SC/SVD");
BENCHMARK_CAPTURE(BM_EvaluateScalar, SC/DLS, "SC", "DLS")->Name("BM_EvaluateScalar/SC/DLS");
BENCHMARK_CAPTURE(BM_EvaluateScalar, SD/JT, "SD", "JT")->Name("BM_EvaluateScalar/SD/JT");

/// K vectors in one batch (core/batch_scorer.hpp), same motion and options as BM_EvaluateScalar:
/// CPU time per batch; items_per_second counts vectors, so 1/items_per_second is the time per
/// evaluation, distance included.
void BM_EvaluateBatch(benchmark::State& state, std::string model_name, std::string ik, SimdIsa isa) {
  const Chain chain = default_arm_chain();
  auto optimiser = make_ik_optimiser(ik);
  const auto model = make_synergy_model(model_name);
  const Motion captured = bench_captured();
  ControllerOptions opt;
  opt.hold_on_reach = false;
  const Task task{{SubMovement{kTarget, -1}}};
  BatchScorer scorer(chain, captured, start_posture(), task, *optimiser, *model, opt, isa);
  const int k = scorer.lanes();
  const Eigen::MatrixXd p = bench_vectors(*model, k);
  std::vector<double> out(static_cast<size_t>(k));
  for (auto _ : state) {
    scorer.score(p, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * k);
  state.counters["vectors"] = k;
  state.counters["frames"] = 150;
}

const bool batch_benchmarks_registered = [] {
  const SimdIsa best = default_simd_isa();
  const std::string k = std::to_string(simd_lanes(best));
  for (const auto& [model, ik] : std::vector<std::pair<std::string, std::string>>{
           {"SC", "JT"}, {"SC", "NJT"}, {"SC", "SVD"}, {"SC", "DLS"}, {"SA", "JT"}, {"SD", "JT"}})
    benchmark::RegisterBenchmark(("BM_EvaluateBatch/" + k + "/" + model + "/" + ik).c_str(), BM_EvaluateBatch, model,
                                 ik, best);
  // The same kernel on the narrower instruction sets this machine also runs.
  for (const SimdIsa isa : {SimdIsa::Avx2, SimdIsa::Generic})
    if (isa != best && simd_isa_available(isa))
      benchmark::RegisterBenchmark(("BM_EvaluateBatch/" + std::to_string(simd_lanes(isa)) + "/" +
                                    std::string(simd_isa_name(isa)) + "/SC/JT").c_str(),
                                   BM_EvaluateBatch, "SC", "JT", isa);
  return true;
}();

}  // namespace
}  // namespace synergy
