// HelperThread (see the header).
#include "rtgs/common/helper_thread.hpp"

#include <stdexcept>

namespace rtgs {

HelperThread::HelperThread() : thread_([this] { loop(); }) {}

HelperThread::~HelperThread() {
  try {
    wait();
  } catch (...) {  // a job's error nobody waited for: dropped with the thread
  }
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void HelperThread::run(std::function<void()> job) {
  if (pending_) throw std::logic_error("HelperThread::run: the previous job was not waited for");
  {
    std::lock_guard<std::mutex> lk(m_);
    job_ = std::move(job);
    error_ = nullptr;
    done_ = false;
    has_job_ = true;
  }
  pending_ = true;
  cv_.notify_all();
}

void HelperThread::wait() {
  if (!pending_) return;
  std::exception_ptr e;
  {
    std::unique_lock<std::mutex> lk(m_);
    cv_.wait(lk, [this] { return done_; });
    e = error_;
    error_ = nullptr;
  }
  pending_ = false;
  if (e) std::rethrow_exception(e);
}

void HelperThread::loop() {
  std::unique_lock<std::mutex> lk(m_);
  for (;;) {
    cv_.wait(lk, [this] { return stop_ || has_job_; });
    if (has_job_) {
      has_job_ = false;
      std::function<void()> job = std::move(job_);
      lk.unlock();
      std::exception_ptr e;
      try {
        job();
      } catch (...) {
        e = std::current_exception();
      }
      lk.lock();
      error_ = e;
      done_ = true;
      cv_.notify_all();
      continue;
    }
    if (stop_) return;
  }
}

}  // namespace rtgs
