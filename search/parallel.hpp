// The engine's one parallel primitive: run body(i) for i in [0, n) as oneTBB tasks, each result
// written to its own slot by the body (so reductions happen afterwards in index order). Under
// ThreadSanitizer it also tells TSan about the happens-before edges that oneTBB's uninstrumented
// library creates (spawn → task, task → join), so races in our own code stay visible while only
// oneTBB's internals need a suppression (tests/tsan.supp).
#pragma once

#include <atomic>

#include <oneapi/tbb/parallel_for.h>

#if defined(__SANITIZE_THREAD__)
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace synergy::search {

namespace detail {
/// The address TSan synchronises on: a global, so a task needs no captured pointer to reach it.
inline char tsan_token = 0;
#if defined(__SANITIZE_THREAD__)
inline void happens_before(void* token) { __tsan_release(token); }
inline void happens_after(void* token) {
  __tsan_acquire(token);
  std::atomic_signal_fence(std::memory_order_seq_cst);  // no load of the task's captures moves above
}
#else
inline void happens_before(void*) {}
inline void happens_after(void*) {}
#endif
/// Scope guards, so the edges hold when a body throws: oneTBB waits for every task of a
/// cancelled parallel_for before it rethrows, and the caller then frees what the tasks wrote.
struct PublishOnExit {
  PublishOnExit() = default;
  PublishOnExit(const PublishOnExit&) = delete;
  PublishOnExit& operator=(const PublishOnExit&) = delete;
  ~PublishOnExit() { happens_before(&tsan_token); }
};
struct AcquireOnExit {
  AcquireOnExit() = default;
  AcquireOnExit(const AcquireOnExit&) = delete;
  AcquireOnExit& operator=(const AcquireOnExit&) = delete;
  ~AcquireOnExit() { happens_after(&tsan_token); }
};
}  // namespace detail

/// body(i) for every i in [0, n), in parallel inside the current arena (nested calls share it).
template <class Index, class Body>
void parallel_indices(Index n, const Body& body) {
  const Body* b = &body;  // captured by value: a task touches nothing before its happens_after
  const auto task = [b](Index i) {
    detail::happens_after(&detail::tsan_token);
    const detail::PublishOnExit publish;  // also when the body throws (a stop, a failure)
    (*b)(i);
  };
  detail::happens_before(&detail::tsan_token);  // after everything the tasks will read is written
  const detail::AcquireOnExit join;  // the tasks' writes are visible here, also when one threw
  oneapi::tbb::parallel_for(Index{0}, n, task);
}

}  // namespace synergy::search
