// Minimal persistent std::thread pool and parallel_for used by the golden rasterizer (Steps 1-5)
// to run independent work items (tiles, Gaussians) on several host threads.
#pragma once

#include <cstddef>
#include <functional>

namespace rtgs::golden {

/// Runs fn(task, worker) for every task in [0, n) on up to `threads` workers (the calling thread
/// is worker 0; worker ids are < threads). Tasks are handed out dynamically, so callers must
/// make their results independent of which worker ran which task (the rasterizer does: every
/// task writes disjoint outputs and all reductions happen afterwards in a fixed order).
/// threads <= 1, n <= 1, or a call from inside a running parallel_for execute serially in task
/// order on the calling thread. Concurrent top-level calls are serialised. The first exception
/// thrown by fn is rethrown after all workers stopped.
void parallel_for(int threads, size_t n, const std::function<void(size_t task, int worker)>& fn);

/// Hardware concurrency (>= 1).
int hardware_threads();

}  // namespace rtgs::golden
