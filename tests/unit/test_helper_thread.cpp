// HelperThread: jobs run on one persistent thread, wait() joins the job and rethrows.
#include <catch2/catch.hpp>

#include <atomic>
#include <stdexcept>
#include <thread>

#include "rtgs/common/helper_thread.hpp"

TEST_CASE("HelperThread runs each job on the same other thread and wait() returns after it", "[helper]") {
  rtgs::HelperThread h;
  std::thread::id first{};
  int sum = 0;
  for (int i = 1; i <= 100; ++i) {
    std::thread::id id{};
    h.run([&, i] {
      id = std::this_thread::get_id();
      sum += i;  // no race: the owner touches it only after wait()
    });
    CHECK(h.pending());
    h.wait();
    CHECK_FALSE(h.pending());
    CHECK(id != std::this_thread::get_id());
    if (i == 1) first = id;
    CHECK(id == first);  // persistent: thread_local state survives between jobs
  }
  CHECK(sum == 5050);
  h.wait();  // nothing pending: returns
}

TEST_CASE("HelperThread rethrows a job's exception and stays usable", "[helper]") {
  rtgs::HelperThread h;
  h.run([] { throw std::runtime_error("model failed"); });
  CHECK_THROWS_WITH(h.wait(), "model failed");
  std::atomic<int> v{0};
  h.run([&] { v = 7; });
  h.wait();
  CHECK(v == 7);
}

TEST_CASE("HelperThread refuses a second job before wait() and its destructor waits", "[helper]") {
  std::atomic<bool> done{false};
  {
    rtgs::HelperThread h;
    h.run([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      done = true;
    });
    CHECK_THROWS_AS(h.run([] {}), std::logic_error);
  }
  CHECK(done);
}
