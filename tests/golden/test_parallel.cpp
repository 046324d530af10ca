// Host thread pool: parallel_for runs every task once and rethrows; the background job runs on
// a pool worker while parallel_for calls go on without waiting for it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "rtgs/golden/parallel.hpp"

using namespace rtgs::golden;

TEST_CASE("parallel_for runs every task exactly once and rethrows the first error", "[parallel]") {
  for (int threads : {1, 2, 4}) {
    std::vector<std::atomic<int>> hits(1000);
    parallel_for(threads, hits.size(), [&](size_t t, int worker) {
      CHECK(worker >= 0);
      CHECK(worker < std::max(threads, 1));
      hits[t].fetch_add(1);
    });
    for (auto& h : hits) CHECK(h.load() == 1);
  }
  CHECK_THROWS_AS(parallel_for(2, 100, [](size_t t, int) {
                    if (t == 37) throw std::runtime_error("task 37");
                  }),
                  std::runtime_error);
  // still usable afterwards
  std::atomic<int> n{0};
  parallel_for(2, 50, [&](size_t, int) { ++n; });
  CHECK(n.load() == 50);
}

TEST_CASE("Background job runs beside parallel_for, which does not wait for it", "[parallel]") {
  // The job blocks until the calling thread has finished a parallel_for of its own: if that
  // call waited for the busy worker, the job would only be released by its timeout.
  std::mutex m;
  std::condition_variable cv;
  bool started = false, released = false, timed_out = false;
  std::thread::id job_thread;
  BackgroundJob job;
  job.run([&] {
    std::unique_lock<std::mutex> lk(m);
    job_thread = std::this_thread::get_id();
    started = true;
    cv.notify_all();
    timed_out = !cv.wait_for(lk, std::chrono::seconds(20), [&] { return released; });
  });
  CHECK(job.pending());
  {
    std::unique_lock<std::mutex> lk(m);  // a worker has taken the job
    REQUIRE(cv.wait_for(lk, std::chrono::seconds(20), [&] { return started; }));
  }
  std::vector<std::atomic<int>> hits(200);
  parallel_for(2, hits.size(), [&](size_t t, int) { hits[t].fetch_add(1); });
  for (auto& h : hits) CHECK(h.load() == 1);
  {
    std::lock_guard<std::mutex> lk(m);
    released = true;
  }
  cv.notify_all();
  job.wait();
  CHECK_FALSE(job.pending());
  CHECK_FALSE(timed_out);
  CHECK(job_thread != std::this_thread::get_id());
  // a second job may start once the first was waited for; its error comes back from wait()
  job.run([] { throw std::runtime_error("model failed"); });
  CHECK_THROWS_WITH(job.wait(), "model failed");
  // a parallel_for inside the job runs (serially on the job's thread)
  std::atomic<int> inner{0};
  job.run([&] { parallel_for(2, 10, [&](size_t, int w) { inner += (w == 0 ? 1 : 100); }); });
  job.wait();
  CHECK(inner.load() == 10);
}

TEST_CASE("Only one background job at a time", "[parallel]") {
  BackgroundJob a, b;
  std::atomic<bool> go{false};
  a.run([&] {
    while (!go.load()) std::this_thread::yield();
  });
  CHECK_THROWS_AS(b.run([] {}), std::logic_error);
  go = true;
  a.wait();
  b.run([] {});
  b.wait();
}

TEST_CASE("parallel_copy copies every span exactly, small and large, on any thread count", "[parallel]") {
  // Sizes around the piece (256 KiB) and the parallel threshold (1 MiB), an empty span, odd
  // lengths; destinations poisoned first, and a guard byte after each must survive.
  const size_t sizes[] = {0, 1, 4093, (size_t(256) << 10) - 3, (size_t(256) << 10) + 5, (size_t(3) << 20) + 7};
  for (int threads : {1, 2, 3}) {
    std::vector<std::vector<uint8_t>> src, dst;
    std::vector<CopySpan> spans;
    uint32_t x = 12345u + uint32_t(threads);
    for (size_t n : sizes) {
      src.emplace_back(n);
      for (auto& b : src.back()) b = uint8_t((x = x * 1664525u + 1013904223u) >> 24);
      dst.emplace_back(n + 1, uint8_t(0xA5));
    }
    for (size_t i = 0; i < src.size(); ++i) spans.push_back({dst[i].data(), src[i].data(), src[i].size()});
    parallel_copy(spans, threads);
    for (size_t i = 0; i < src.size(); ++i) {
      INFO("threads " << threads << ", span " << i);
      CHECK(std::equal(src[i].begin(), src[i].end(), dst[i].begin()));
      CHECK(dst[i].back() == 0xA5);
    }
  }
}
