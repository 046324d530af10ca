// Host wall-clock time per part of the simulator (where the simulator's own run time goes):
// named buckets, accumulated by scoped timers around whole calls (never per fragment).
// Wall-clock figures: they differ between identical runs and are reported apart from results.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace rtgs {

class HostProfile {
 public:
  static HostProfile& global();
  /// Index of the bucket `name` (registered on first use; thread-safe). A concurrent bucket
  /// times work on a helper thread, overlapping the other buckets' time.
  std::size_t bucket(const char* name, bool concurrent = false);
  void add(std::size_t bucket, double seconds);
  /// (name, seconds, calls) of every bucket, in registration order.
  struct Entry {
    std::string name;
    double seconds = 0;
    unsigned long long calls = 0;
    bool concurrent = false;
  };
  std::vector<Entry> snapshot() const;
  void reset();

 private:
  HostProfile() = default;
  struct Impl;
  Impl& impl() const;
};

/// Adds the wall-clock time from its construction to stop() (or its destruction) to a bucket.
class HostTimer {
 public:
  explicit HostTimer(std::size_t bucket) : bucket_(bucket), t0_(std::chrono::steady_clock::now()) {}
  explicit HostTimer(const char* name) : HostTimer(HostProfile::global().bucket(name)) {}
  ~HostTimer() { stop(); }
  void stop() {
    if (!running_) return;
    running_ = false;
    HostProfile::global().add(bucket_, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count());
  }
  /// Start timing again after stop() (no-op while running).
  void start() {
    if (running_) return;
    running_ = true;
    t0_ = std::chrono::steady_clock::now();
  }
  HostTimer(const HostTimer&) = delete;
  HostTimer& operator=(const HostTimer&) = delete;

 private:
  std::size_t bucket_;
  std::chrono::steady_clock::time_point t0_;
  bool running_ = true;
};

}  // namespace rtgs

#define RTGS_HOST_CONCAT2(a, b) a##b
#define RTGS_HOST_CONCAT(a, b) RTGS_HOST_CONCAT2(a, b)
/// RTGS_HOST_SCOPE("re.functional"); times the rest of the enclosing scope.
#define RTGS_HOST_SCOPE(name) RTGS_HOST_SCOPE_IMPL(name, false)
/// The same for work on a helper thread (a concurrent bucket).
#define RTGS_HOST_SCOPE_CONCURRENT(name) RTGS_HOST_SCOPE_IMPL(name, true)
#define RTGS_HOST_SCOPE_IMPL(name, concurrent)                                                       \
  static const std::size_t RTGS_HOST_CONCAT(rtgs_host_bucket_, __LINE__) =                           \
      ::rtgs::HostProfile::global().bucket(name, concurrent);                                        \
  ::rtgs::HostTimer RTGS_HOST_CONCAT(rtgs_host_timer_, __LINE__)(RTGS_HOST_CONCAT(rtgs_host_bucket_, __LINE__))
