// std::call_once for work that runs TBB loops of its own: the lazy tables
// and certificates of the codecs.
#pragma once

#include <mutex>
#include <utility>

#include <tbb/task_arena.h>

namespace normpack {

// Runs f once per flag, as std::call_once, inside an isolated TBB region.
// Why: while a thread waits for f's parallel loop, TBB may hand it a task
// of the caller's own parallel loop (a batch of encodes on shared codecs);
// if that task needs the same flag, the thread waits on the call_once it is
// already inside, forever. Isolated, it takes only f's own tasks (oneTBB,
// "work isolation"). tests/kernels/test_simd_targets.cpp has the case that hung.
template <class F>
void call_once_isolated(std::once_flag& flag, F&& f) {
  std::call_once(flag, [&] { tbb::this_task_arena::isolate([&] { std::forward<F>(f)(); }); });
}

}  // namespace normpack
