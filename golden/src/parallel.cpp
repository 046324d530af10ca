// Persistent thread pool behind parallel_for (host-side parallelism for Steps 1-5).
#include "rtgs/golden/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace rtgs::golden {

namespace {

thread_local bool tl_inside_pool = false;
thread_local bool tl_running_bg = false;  // this thread runs the background job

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
    ensure_workers(threads - 1);
    {
      std::lock_guard<std::mutex> lk(mu_);
      bg_caller_inside_ = tl_running_bg;
      job_ = &fn;
      n_ = n;
      next_.store(0, std::memory_order_relaxed);
      max_id_ = threads - 1;
      error_ = nullptr;
      open_ = true;
      ++generation_;
    }
    cv_start_.notify_all();
    cv_bg_.notify_all();  // a thread waiting for the background job may join (wait_background)
    work(0);
    // Every task is handed out: wait for the workers still running one. A worker busy with
    // the background job and not inside this call is not waited for.
    std::unique_lock<std::mutex> lk(mu_);
    open_ = false;
    cv_done_.wait(lk, [this] { return inside_ == 0; });
    job_ = nullptr;
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

  void background(std::function<void()> job) {
    std::lock_guard<std::mutex> call(call_mu_);
    if (bg_pending_) throw std::logic_error("run_in_background: the previous job was not waited for");
    ensure_workers(1);
    {
      std::lock_guard<std::mutex> lk(mu_);
      bg_job_ = std::move(job);
      bg_ready_ = true;
      bg_done_ = false;
      bg_error_ = nullptr;
      bg_pending_ = true;
    }
    cv_start_.notify_all();
  }

  void background_wait() {
    std::unique_lock<std::mutex> lk(mu_);
    if (!bg_pending_) return;
    std::exception_ptr e;
    if (bg_ready_) {  // no worker took it yet: run it here
      bg_ready_ = false;
      std::function<void()> job = std::move(bg_job_);
      lk.unlock();
      try {
        job();
      } catch (...) {
        e = std::current_exception();
      }
      lk.lock();
    } else {
      // The job's own parallel_for calls are open to this thread: it joins them under the id
      // of the worker running the job (that worker is the call's worker 0, so the id is free).
      unsigned long long joined = 0;
      while (!bg_done_) {
        if (open_ && generation_ != joined && bg_worker_id_ <= max_id_ && bg_caller_inside_) {
          joined = generation_;
          ++inside_;
          lk.unlock();
          work(bg_worker_id_);
          lk.lock();
          if (--inside_ == 0) cv_done_.notify_all();
          continue;
        }
        cv_bg_.wait(lk);
      }
      e = bg_error_;
      bg_error_ = nullptr;
    }
    bg_pending_ = false;
    if (e) std::rethrow_exception(e);
  }

 private:
  void ensure_workers(int count) {  // under call_mu_
    while (int(workers_.size()) < count) {
      const int id = int(workers_.size()) + 1;
      workers_.emplace_back([this, id] { worker_loop(id); });
    }
  }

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
      cv_start_.wait(lk, [&] { return stop_ || bg_ready_ || (open_ && generation_ != seen); });
      if (stop_) return;
      if (bg_ready_) {  // the background job first; afterwards join a call still open
        bg_ready_ = false;
        bg_worker_id_ = id;
        std::function<void()> job = std::move(bg_job_);
        lk.unlock();
        std::exception_ptr e;
        tl_running_bg = true;  // its parallel_for calls are top-level calls the waiter may join
        try {
          job();
        } catch (...) {
          e = std::current_exception();
        }
        tl_running_bg = false;
        lk.lock();
        bg_error_ = e;
        bg_done_ = true;
        cv_bg_.notify_all();
        continue;
      }
      seen = generation_;
      if (id > max_id_) continue;
      ++inside_;
      lk.unlock();
      work(id);
      lk.lock();
      if (--inside_ == 0) cv_done_.notify_all();
    }
  }

  std::mutex call_mu_;
  std::mutex mu_;
  std::condition_variable cv_start_, cv_done_, cv_bg_;
  std::vector<std::thread> workers_;
  // the current parallel_for call
  const std::function<void(size_t, int)>* job_ = nullptr;
  size_t n_ = 0;
  std::atomic<size_t> next_{0};
  int max_id_ = 0;
  int inside_ = 0;  // workers inside the current call
  bool open_ = false;
  unsigned long long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  // the background job
  int bg_worker_id_ = 0;
  bool bg_caller_inside_ = false;  // the open call was made by the background job
  std::function<void()> bg_job_;
  bool bg_ready_ = false, bg_done_ = false, bg_pending_ = false;
  std::exception_ptr bg_error_;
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

void run_in_background(std::function<void()> job) { pool().background(std::move(job)); }

void wait_background() { pool().background_wait(); }

BackgroundJob::~BackgroundJob() {
  try {
    wait();
  } catch (...) {
  }
}

void BackgroundJob::run(std::function<void()> job) {
  run_in_background(std::move(job));
  pending_ = true;
}

void BackgroundJob::wait() {
  if (!pending_) return;
  pending_ = false;
  wait_background();
}

void parallel_copy(const std::vector<CopySpan>& spans, int threads) {
  constexpr size_t kPiece = size_t(256) << 10, kMinParallel = size_t(1) << 20;
  size_t total = 0;
  for (const auto& s : spans) total += s.bytes;
  if (threads <= 1 || total < kMinParallel) {
    for (const auto& s : spans)
      if (s.bytes) std::memcpy(s.dst, s.src, s.bytes);
    return;
  }
  struct Piece {
    size_t span, offset, bytes;
  };
  thread_local std::vector<Piece> pieces;
  pieces.clear();
  for (size_t i = 0; i < spans.size(); ++i)
    for (size_t off = 0; off < spans[i].bytes; off += kPiece)
      pieces.push_back({i, off, std::min(kPiece, spans[i].bytes - off)});
  const std::vector<Piece>& work = pieces;  // the caller's list (a thread_local named in the lambda would be the worker's)
  parallel_for(threads, work.size(), [&](size_t k, int) {
    const Piece& p = work[k];
    std::memcpy(static_cast<char*>(spans[p.span].dst) + p.offset, static_cast<const char*>(spans[p.span].src) + p.offset,
                p.bytes);
  });
}

int hardware_threads() {
  const unsigned h = std::thread::hardware_concurrency();
  return h == 0 ? 1 : int(h);
}

}  // namespace rtgs::golden
