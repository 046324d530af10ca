// A persistent helper thread for one job at a time: run() hands it a job and returns, wait()
// blocks until the job is done and rethrows what it threw. The thread (and its thread_local
// scratch) lives as long as the object, so work handed over every iteration pays neither a
// thread start nor the rebuilding of per-thread caches (std::async would pay both).
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace rtgs {

class HelperThread {
 public:
  HelperThread();
  ~HelperThread();  ///< waits for a running job, then stops the thread
  HelperThread(const HelperThread&) = delete;
  HelperThread& operator=(const HelperThread&) = delete;

  /// Start `job` on the helper thread. A previous job must have been waited for
  /// (std::logic_error otherwise).
  void run(std::function<void()> job);
  /// Wait for the job started last; rethrows its exception. No-op when none is pending.
  void wait();
  /// A job was started and not yet waited for.
  bool pending() const { return pending_; }

 private:
  void loop();
  std::mutex m_;
  std::condition_variable cv_;
  std::function<void()> job_;
  std::exception_ptr error_;
  bool has_job_ = false, done_ = false, stop_ = false, pending_ = false;
  std::thread thread_;  // last: starts after the state above is initialised
};

}  // namespace rtgs
