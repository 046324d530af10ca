// PE array batches (pipelining on/off) and the merging tree + pose unit.
#include <catch2/catch.hpp>

#include "rtgs/common/config.hpp"
#include "rtgs/timing/pe_model.hpp"
#include "rtgs/timing/pose_model.hpp"

using namespace rtgs::timing;

TEST_CASE("timing: PE parameters from the config", "[timing][pe]") {
  const PeParams p = PeParams::from_config(rtgs::Config{});
  CHECK(p.count == 16);
  CHECK(p.lanes == 16);
  CHECK(p.fill_cycles == 5 + 5 + 5 + 6 + 3 + 9 + 1 + 11 + 7 + 2);  // 52 stage cycles + 2 = 54
  CHECK(p.per_batch_cycles == 5);
  CHECK(p.adam_cycles == 6);
  CHECK(p.pipelining);
}

TEST_CASE("timing: PE batches, RE/PE pipelining on and off", "[timing][pe]") {
  PeParams p;
  p.count = 2;
  p.lanes = 2;
  p.fill_cycles = 54;
  p.per_batch_cycles = 5;
  p.adam_cycles = 6;
  const std::vector<Cycles> arrivals = {40, 0, 20, 10, 30};  // arrival order 0 10 20 30 40
  // round robin: PE0 <- 0, 20, 40; PE1 <- 10, 30.
  SECTION("pipelining on, tracking") {
    p.pipelining = true;
    const PeResult r = simulate_pe_array(p, arrivals, false, 100);
    // PE0: batch {0,20} ready 20 -> 20 + 54 + 5 = 79; batch {40} (last, partial) -> 79 + 5 = 84.
    // PE1: batch {10,30} ready 30 -> 30 + 59 = 89.
    CHECK(r.end == 89);
    CHECK(r.first_start == 20);
    CHECK(r.busy == std::vector<Cycles>{64, 59});
    CHECK(r.pe_batches == std::vector<std::uint32_t>{2, 1});
    CHECK(r.batches == 3);
    CHECK(r.gaussians == 5);
  }
  SECTION("pipelining off: everything arrives at the end of rendering") {
    p.pipelining = false;
    const PeResult r = simulate_pe_array(p, arrivals, false, 100);
    // PE0: 100 + 59 = 159, + 5 = 164; PE1: 100 + 59 = 159.
    CHECK(r.end == 164);
    CHECK(r.first_start == 100);
  }
  SECTION("mapping adds Adam per batch") {
    const PeResult r = simulate_pe_array(p, arrivals, true, 100);
    // batch = 5 + 6 = 11. PE0: 20 + 54 + 11 = 85, + 11 = 96; PE1: 30 + 65 = 95.
    CHECK(r.end == 96);
  }
  SECTION("no Gaussians") {
    const PeResult r = simulate_pe_array(p, {}, false, 100);
    CHECK(r.end == 0);
    CHECK(r.batches == 0);
  }
}

TEST_CASE("timing: merging tree and pose unit", "[timing][pose]") {
  const PoseParams p = PoseParams::from_config(rtgs::Config{});
  CHECK(p.tree_levels() == 8);  // ceil(log2(16 x 16))
  CHECK(pose_cycles(p) == 8 * 1 + 40);
  CHECK(pose_cycles(p, true) == 0);
  CHECK(pose_cycles(p, true, true) == 8 * 1);  // mapping view returning its pose gradient: the tree only
  PoseParams q = p;
  q.pe_count = 3;
  q.pe_lanes = 5;  // 15 -> 4 levels
  CHECK(q.tree_levels() == 4);
}
