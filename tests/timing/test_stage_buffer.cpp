// Stage Buffer: Belady spills on a deliberately small buffer, hand-traced.
#include <catch2/catch.hpp>

#include "rtgs/common/config.hpp"
#include "rtgs/timing/stage_buffer.hpp"

using namespace rtgs::timing;

namespace {
constexpr std::uint32_t A = 1, B = 2, C = 3, D = 4;
std::vector<TileContribution> trace() {
  // t0 {A,B} done at 10, t1 {C} at 20, t2 {A,D} at 30, t3 {B,C} at 40
  return {{{A, B}, 10}, {{C}, 20}, {{A, D}, 30}, {{B, C}, 40}};
}
}  // namespace

TEST_CASE("timing: stage buffer capacity from the config", "[timing][stage]") {
  const StageParams p = StageParams::from_config(rtgs::Config{});
  CHECK(p.capacity == 16 * 1024 / 40);  // 409
  CHECK(p.entry_bytes == 40);
  CHECK_FALSE(p.unlimited);
  rtgs::Config c;
  c.tech.gmu = false;
  CHECK(StageParams::from_config(c).unlimited);
}

TEST_CASE("timing: stage buffer with 2 entries spills the farthest next use", "[timing][stage]") {
  StageParams p;
  p.capacity = 2;
  p.entry_bytes = 40;
  const StageBufferResult r = simulate_stage_buffer(p, trace());
  // Access stream (position: Gaussian, next use): 0:A->3 1:B->5 | 2:C->6 | 3:A->never 4:D->never |
  // 5:B->never 6:C->never.
  // t0: A, B miss -> {A, B}.                                      after t0: 2
  // t1: C miss, full: farthest next use B (5) vs A (3) -> SPILL B. {A, C}.   after t1: 2
  // t2: A hit (complete). D miss, full: A has no next use -> evicted as a completion (to the
  //     PEs, time max(10, 30) = 30). {C, D}; D completes at the end of t2 (30).   after t2: 2
  // t3: B miss -> REFILL (occupancy 1 -> 2); C hit. B, C complete at 40.         after t3: 2
  CHECK(r.accesses == 7);
  CHECK(r.hits == 2);
  CHECK(r.misses == 5);
  CHECK(r.spills == 1);
  CHECK(r.refills == 1);
  CHECK(r.spill_bytes == 40);
  CHECK(r.refill_bytes == 40);
  CHECK(r.completions == 4);
  REQUIRE(r.evictions.size() == 4);
  CHECK(r.evictions[0].gaussian == A);
  CHECK(r.evictions[0].time == 30);
  CHECK(r.evictions[0].tile == 2);
  CHECK(r.evictions[1].gaussian == D);
  CHECK(r.evictions[1].time == 30);
  CHECK(r.evictions[2].gaussian == B);
  CHECK(r.evictions[2].time == 40);
  CHECK(r.evictions[3].gaussian == C);
  CHECK(r.evictions[3].time == 40);
  CHECK(r.peak_occupancy == 2);
  CHECK(r.occupancy_after_tile == std::vector<std::uint32_t>{2, 2, 2, 2});
  CHECK(r.mean_occupancy == 2.0);
}

TEST_CASE("timing: stage buffer without capacity pressure never spills", "[timing][stage]") {
  StageParams p;
  p.unlimited = true;
  const StageBufferResult r = simulate_stage_buffer(p, trace());
  // t0 {A,B}: 2; t1 +C: 3; t2 +D: 4 (then A, D leave -> 2); t3: B, C: 2 (then leave).
  CHECK(r.spills == 0);
  CHECK(r.refills == 0);
  CHECK(r.peak_occupancy == 4);
  CHECK(r.occupancy_after_tile == std::vector<std::uint32_t>{2, 3, 4, 2});
  CHECK(r.mean_occupancy == Approx(11.0 / 4.0));
  REQUIRE(r.evictions.size() == 4);
  CHECK(r.evictions[0].gaussian == A);
  CHECK(r.evictions[1].gaussian == D);
}

TEST_CASE("timing: eviction time is the latest completion of the Gaussian's tiles", "[timing][stage]") {
  StageParams p;
  // tile 0 finishes AFTER tile 1 (out of order): A's sum is final at 50, not at 20.
  const StageBufferResult r = simulate_stage_buffer(p, {{{A}, 50}, {{A}, 20}});
  REQUIRE(r.evictions.size() == 1);
  CHECK(r.evictions[0].time == 50);
  CHECK(r.evictions[0].tile == 1);
}
