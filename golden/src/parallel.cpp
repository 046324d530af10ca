// Persistent thread pool behind parallel_for (host-side parallelism for Steps 1-5).
#include "rtgs/golden/parallel.hpp"

#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace rtgs::golden {

namespace {

thread_local bool tl_inside_pool = false;

class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lk(mu_);
      stop_ = true;
    }
    cv_start_.notify_all();
    for (auto& t : workers_) t.join();
  }

  void run(int threads, size_t n, const std::function<void(size_t, int)>& fn) {
    std::lock_guard<std::mutex> call(call_mu_);
    while (int(workers_.size()) < threads - 1) {
      const int id = int(workers_.size()) + 1;
      workers_.emplace_back([this, id] { worker_loop(id); });
    }
    {
      std::lock_guard<std::mutex> lk(mu_);
      job_ = &fn;
      n_ = n;
      next_.store(0, std::memory_order_relaxed);
      participants_ = threads - 1;
      pending_ = threads - 1;
      error_ = nullptr;
      ++generation_;
    }
    cv_start_.notify_all();
    work(0);
    std::unique_lock<std::mutex> lk(mu_);
    cv_done_.wait(lk, [this] { return pending_ == 0; });
    job_ = nullptr;
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

 private:
  void work(int id) {
    tl_inside_pool = true;
    try {
      for (;;) {
        const size_t t = next_.fetch_add(1, std::memory_order_relaxed);
        if (t >= n_) break;
        (*job_)(t, id);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lk(mu_);
      if (!error_) error_ = std::current_exception();
      next_.store(n_, std::memory_order_relaxed);  // stop handing out tasks
    }
    tl_inside_pool = false;
  }

  void worker_loop(int id) {
    unsigned long long seen = 0;
    std::unique_lock<std::mutex> lk(mu_);
    for (;;) {
      cv_start_.wait(lk, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (id > participants_) continue;
      lk.unlock();
      work(id);
      lk.lock();
      if (--pending_ == 0) cv_done_.notify_all();
    }
  }

  std::mutex call_mu_;
  std::mutex mu_;
  std::condition_variable cv_start_, cv_done_;
  std::vector<std::thread> workers_;
  const std::function<void(size_t, int)>* job_ = nullptr;
  size_t n_ = 0;
  std::atomic<size_t> next_{0};
  int participants_ = 0;
  int pending_ = 0;
  unsigned long long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

Pool& pool() {
  static Pool p;
  return p;
}

}  // namespace

void parallel_for(int threads, size_t n, const std::function<void(size_t, int)>& fn) {
  if (threads > 1 && size_t(threads) > n) threads = int(n);
  if (threads <= 1 || tl_inside_pool) {
    for (size_t t = 0; t < n; ++t) fn(t, 0);
    return;
  }
  pool().run(threads, n, fn);
}

int hardware_threads() {
  const unsigned h = std::thread::hardware_concurrency();
  return h == 0 ? 1 : int(h);
}

}  // namespace rtgs::golden
