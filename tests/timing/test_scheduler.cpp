// Subtile scheduler: streaming vs static assignment, hand-traced.
#include <catch2/catch.hpp>

#include <random>

#include "rtgs/common/config.hpp"
#include "rtgs/timing/scheduler.hpp"

using namespace rtgs::timing;

namespace {
std::vector<SubtileTask> two_tiles() {
  // tile 0: costs 10 1 1 1; tile 1: costs 1 1 1 10
  std::vector<SubtileTask> t;
  const Cycles c0[] = {10, 1, 1, 1}, c1[] = {1, 1, 1, 10};
  for (std::uint32_t i = 0; i < 4; ++i) t.push_back({0, i, c0[i], 0});
  for (std::uint32_t i = 0; i < 4; ++i) t.push_back({1, i, c1[i], 0});
  return t;
}
}  // namespace

TEST_CASE("timing: scheduler parameters from the config", "[timing][scheduler]") {
  const SchedulerParams p = SchedulerParams::from_config(rtgs::Config{});
  CHECK(p.re_count == 16);
  CHECK(p.streaming);
  CHECK(p.start_time == 18);  // re.pipeline_fill_cycles, once per iteration
}

TEST_CASE("timing: streaming vs static on an imbalanced sequence", "[timing][scheduler]") {
  SchedulerParams p;
  p.re_count = 2;
  SECTION("static: RE s mod 2, per-tile barrier") {
    p.streaming = false;
    const ScheduleResult r = schedule_subtiles(p, two_tiles());
    // tile 0: RE0 runs 10 then 1 -> 11; RE1 runs 1, 1 -> 2; barrier at 11.
    // tile 1: RE0 runs 1, 1 -> 13; RE1 runs 1, 10 -> 22.
    CHECK(r.makespan == 22);
    CHECK(r.subtiles[0].re == 0);
    CHECK(r.subtiles[2].start == 10);
    CHECK(r.subtiles[4].start == 11);  // barrier
    CHECK(r.subtiles[7].re == 1);
    CHECK(r.subtiles[7].start == 12);
    CHECK(r.subtiles[7].end == 22);
    CHECK(r.re_busy == std::vector<Cycles>{13, 13});
    CHECK(r.load_spread == 0.0);
  }
  SECTION("streaming: earliest-free RE, lowest id on ties") {
    const ScheduleResult r = schedule_subtiles(p, two_tiles());
    // s0(10) -> RE0 [0,10]; s1 -> RE1 [0,1]; s2 -> RE1 [1,2]; s3 -> RE1 [2,3];
    // tile 1: RE1 [3,4], [4,5], [5,6], then the 10 on RE1 [6,16]. Makespan 16.
    CHECK(r.makespan == 16);
    CHECK(r.subtiles[0].re == 0);
    for (size_t k = 1; k < 8; ++k) CHECK(r.subtiles[k].re == 1);
    CHECK(r.subtiles[7].start == 6);
    CHECK(r.re_busy == std::vector<Cycles>{10, 16});
    CHECK(r.load_spread == Approx((16.0 - 13.0) / 16.0));
    CHECK(r.re_subtiles == std::vector<std::uint32_t>{1, 7});
  }
  SECTION("start time shifts everything") {
    p.start_time = 18;
    CHECK(schedule_subtiles(p, two_tiles()).makespan == 18 + 16);
    p.streaming = false;
    CHECK(schedule_subtiles(p, two_tiles()).makespan == 18 + 22);
  }
  SECTION("no tasks") {
    p.start_time = 5;
    const ScheduleResult r = schedule_subtiles(p, {});
    CHECK(r.makespan == 5);
    CHECK(r.load_spread == 0.0);
  }
}

TEST_CASE("timing: retire hook: called in time order, delays the RE", "[timing][scheduler]") {
  SchedulerParams p;
  p.re_count = 2;
  // three subtiles of cost 10 whose hooks fire 5 cycles in; task 0 cannot retire before 25.
  std::vector<SubtileTask> tasks = {{0, 0, 10, 5}, {0, 1, 10, 5}, {0, 2, 10, 5}};
  std::vector<size_t> calls;
  const Cycles expect_now[] = {5, 5, 15};
  const ScheduleResult r = schedule_subtiles(p, tasks, [&](size_t k, int, Cycles, Cycles now) {
    calls.push_back(k);
    CHECK(now == expect_now[k]);
    return k == 0 ? now + 20 : now;  // others retire at their end (clamped)
  });
  // t0 -> RE0 [0,10] retire 25; t1 -> RE1 [0,10] retire 10; t2 -> RE1 [10,20].
  CHECK(calls == std::vector<size_t>{0, 1, 2});
  CHECK(r.subtiles[0].retire == 25);
  CHECK(r.subtiles[1].retire == 10);
  CHECK(r.subtiles[2].re == 1);
  CHECK(r.subtiles[2].start == 10);
  CHECK(r.makespan == 25);
  CHECK(r.retire_stall_cycles == 15);
}

TEST_CASE("timing: streaming never loses to the static barrier when REs = subtiles per tile", "[timing][scheduler]") {
  std::mt19937 rng(7);
  SchedulerParams p;  // 16 REs, 16 subtiles per tile
  for (int c = 0; c < 100; ++c) {
    std::vector<SubtileTask> tasks;
    const int tiles = 1 + static_cast<int>(rng() % 6);
    for (int t = 0; t < tiles; ++t)
      for (std::uint32_t s = 0; s < 16; ++s) tasks.push_back({static_cast<std::uint32_t>(t), s, Cycles(rng() % 500), 0});
    p.streaming = true;
    const Cycles a = schedule_subtiles(p, tasks).makespan;
    p.streaming = false;
    const Cycles b = schedule_subtiles(p, tasks).makespan;
    CHECK(a <= b);
  }
}
