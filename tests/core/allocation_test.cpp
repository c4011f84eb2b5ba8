// Proves that the hot loop allocates nothing: this binary replaces the global operator new with a
// counting one (Eigen's malloc guard cannot see code compiled into the library).
// The replacements below pair operator new with malloc and delete with free, which is correct;
// GCC's -Wmismatched-new-delete misreads them once gtest's new/delete calls are inlined (-O1+).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include <atomic>
#include <cstdlib>
#include <new>
#include <numbers>

#include <gtest/gtest.h>

#include <synergy/core/batch_scorer.hpp>
#include <synergy/core/controller.hpp>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace synergy {
namespace {

/// Counts operator-new calls made while it is alive.
class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

TEST(Allocation, TheCounterSeesAllocations) {
  AllocationCounter counter;
  auto* p = new std::vector<int>(100);
  const long seen = counter.count();
  delete p;
  EXPECT_GE(seen, 2);  // the vector object and its buffer: the test can fail
}

TEST(Allocation, OneControllerIterationAllocatesNothing) {
  const Chain chain = default_arm_chain();
  KinematicsWorkspace ws(chain);
  VectorQ q(7);
  q << 0.1, 0.05, 0.3, 0.2, 0.1, 1.2, 0.0;
  const Eigen::Vector3d target(0.35, -0.1, 0.05);
  const auto sc = make_synergy_model("SC");
  Params p(9);
  p << 1.2, 0.8, 1.5, 1.0, 0.6, 2.0, 0.4, 2.0, 6.0;
  for (const char* name : {"JT", "NJT", "SVD", "DLS"}) {
    auto ik = make_ik_optimiser(name);
    VectorQ v(7);
    AllocationCounter counter;
    for (int k = 0; k < 100; ++k) {
      forward_kinematics_and_jacobian(chain, ws, q);
      const Eigen::Vector3d dx = target - ws.end_effector;
      ASSERT_TRUE(ik->velocities(ws.jacobian, dx, v));
      sc->apply(k * 0.01, q, v, p, v);
      q.noalias() += 0.01 * v;
      chain.clamp(q);
    }
    EXPECT_EQ(counter.count(), 0) << name;
  }
  // Near a singularity (arm straight) the SVD takes its truncating route: still no allocation.
  auto svd = make_ik_optimiser("SVD");
  VectorQ straight = VectorQ::Zero(7);
  VectorQ v(7);
  AllocationCounter counter;
  forward_kinematics_and_jacobian(chain, ws, straight);
  ASSERT_TRUE(svd->velocities(ws.jacobian, Eigen::Vector3d(0, 0, -0.1), v));
  EXPECT_EQ(counter.count(), 0);
}

TEST(Allocation, ScoringAgainstACapturedMotionAllocatesNothing) {
  const Chain chain = default_arm_chain();
  VectorQ q0(7);
  q0 << 0, 0, 10 * std::numbers::pi / 180, 0.2, 0, 1.4, 0;
  const Task task{{SubMovement{Eigen::Vector3d(0.35, -0.1, 0.05), -1}, SubMovement{Eigen::Vector3d(0.3, -0.2, -0.3), 90}}};
  auto jt = make_ik_optimiser("JT");
  for (const char* model_name : {"SA", "SC", "SD", "MF-phiB"}) {
    const auto model = make_synergy_model(model_name);
    const Params p = model->neutral(7);
    const Motion captured = synthesize_frames(chain, q0, task, *jt, *model, p, {}, 150);
    Controller controller(chain);
    SynthesisSummary summary;
    score_against(controller, captured, q0, task, *jt, *model, p, {}, &summary);
    AllocationCounter counter;
    const double d = score_against(controller, captured, q0, task, *jt, *model, p, {}, &summary);
    EXPECT_EQ(counter.count(), 0) << model_name;
    EXPECT_EQ(d, 0.0);
  }
}


TEST(Allocation, BatchedScoringAllocatesNothing) {
  const Chain chain = default_arm_chain();
  VectorQ q0(7);
  q0 << 0, 0, 10 * std::numbers::pi / 180, 0.2, 0, 1.4, 0;
  const Task task{{SubMovement{Eigen::Vector3d(0.35, -0.1, 0.05), -1}, SubMovement{Eigen::Vector3d(0.3, -0.2, -0.3), 90}}};
  auto jt = make_ik_optimiser("JT");
  for (const char* ik : {"JT", "NJT", "SVD", "DLS"})
    for (const char* model_name : {"SA", "SD", "MF-phiB"}) {
      const auto model = make_synergy_model(model_name);
      auto optimiser = make_ik_optimiser(ik);
      const Motion captured = synthesize_frames(chain, q0, task, *jt, *model, model->neutral(7), {}, 150);
      BatchScorer scorer(chain, captured, q0, task, *optimiser, *model, {});
      Eigen::MatrixXd p(model->parameter_count(7), 11);
      for (int c = 0; c < 11; ++c) p.col(c) = model->neutral(7) * (1.0 - 0.01 * c);
      double out[11];
      scorer.score(p, out);
      AllocationCounter counter;
      scorer.score(p, out);
      EXPECT_EQ(counter.count(), 0) << ik << "/" << model_name;
      EXPECT_TRUE(std::isfinite(out[10])) << ik << "/" << model_name;
    }
}

}  // namespace
}  // namespace synergy
