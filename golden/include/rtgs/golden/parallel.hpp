// Minimal persistent std::thread pool and parallel_for used by the golden rasterizer (Steps 1-5)
// to run independent work items (tiles, Gaussians) on several host threads.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace rtgs::golden {

/// Runs fn(task, worker) for every task in [0, n) on up to `threads` workers (the calling thread
/// is worker 0; worker ids are < threads). Tasks are handed out dynamically, so callers must
/// make their results independent of which worker ran which task (the rasterizer does: every
/// task writes disjoint outputs and all reductions happen afterwards in a fixed order).
/// threads <= 1, n <= 1, or a call from inside a running parallel_for execute serially in task
/// order on the calling thread. Concurrent top-level calls are serialised. The first exception
/// thrown by fn is rethrown after all workers stopped.
void parallel_for(int threads, size_t n, const std::function<void(size_t task, int worker)>& fn);

/// Background job beside the calling thread's work: a pool worker takes `job` before any
/// parallel_for task and runs it to the end; while it does, parallel_for calls of other
/// threads go on without that worker (they do not wait for it), and it joins a call still open
/// once done. The job's own parallel_for calls run on its worker alone, and a thread waiting
/// in wait_background() joins them (so the caller can do serial work, e.g. the SystemC units,
/// while the job's parallel arithmetic proceeds, and help with it once done). One job at a
/// time (std::logic_error otherwise); wait_background() waits for it (runs it on the calling
/// thread if no worker took it yet) and rethrows what it threw.
void run_in_background(std::function<void()> job);
void wait_background();

/// One owner's background job: run() starts it, wait() waits and rethrows, the destructor
/// waits (dropping an error nobody asked for). Not copyable.
class BackgroundJob {
 public:
  BackgroundJob() = default;
  ~BackgroundJob();
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;
  void run(std::function<void()> job);
  void wait();
  bool pending() const { return pending_; }

 private:
  bool pending_ = false;
};

/// One contiguous copy of a parallel_copy() list.
struct CopySpan {
  void* dst;
  const void* src;
  size_t bytes;
};
/// memcpy of every span (spans must not overlap each other's destinations), split into pieces
/// over up to `threads` workers when the total is large enough to pay for it (a single host
/// thread moves about half of what two do here). Same bytes as the serial copies.
void parallel_copy(const std::vector<CopySpan>& spans, int threads);

/// Hardware concurrency (>= 1).
int hardware_threads();

}  // namespace rtgs::golden
