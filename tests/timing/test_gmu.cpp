// Gradient merging: GMU vs atomics, hand-derived.
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>

#include "rtgs/common/config.hpp"
#include "rtgs/timing/gmu.hpp"

using namespace rtgs::timing;

namespace {
MergeRequest req(int re, Cycles bp_start, Cycles bp_end, const GradientStats& g) {
  MergeRequest r;
  r.re = re;
  r.bp_start = bp_start;
  r.bp_end = bp_end;
  r.gradients = g.gradients;
  r.unique = g.unique;
  r.max_same = g.max_same;
  return r;
}
/// n_pixels pixels, each with `per_pixel` gradients of Gaussian `id`.
GradientStats same_gaussian(int n_pixels, int per_pixel, std::uint32_t id) {
  return summarize_gradients(std::vector<std::vector<std::uint32_t>>(
      static_cast<size_t>(n_pixels), std::vector<std::uint32_t>(static_cast<size_t>(per_pixel), id)));
}
}  // namespace

TEST_CASE("timing: gradient statistics", "[timing][gmu]") {
  const GradientStats s = summarize_gradients({{7, 7, 3}, {3}, {9}, {}});
  CHECK(s.gradients == 5);
  CHECK(s.unique == 3);
  CHECK(s.max_same == 2);
  CHECK(s.unique_ids == std::vector<std::uint32_t>{3, 7, 9});
  CHECK(summarize_gradients({}).gradients == 0);
}

TEST_CASE("timing: gradient statistics from per-pixel list ranges equal the expanded lists", "[timing][gmu]") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 400; ++trial) {
    const size_t len = 1 + rng() % 200, pixels = 1 + rng() % 64;
    std::vector<std::uint32_t> list(len);
    std::iota(list.begin(), list.end(), 0u);
    std::shuffle(list.begin(), list.end(), rng);  // a tile list: each id once, depth order
    std::vector<std::uint32_t> lo(pixels), hi(pixels);
    std::vector<std::vector<std::uint32_t>> expanded(pixels);
    for (size_t p = 0; p < pixels; ++p) {
      hi[p] = std::uint32_t(rng() % (len + 1));
      lo[p] = hi[p] == 0 ? 0 : std::uint32_t(rng() % (hi[p] + 1));
      for (std::uint32_t k = hi[p]; k-- > lo[p];) expanded[p].push_back(list[k]);  // BP order: back to front
    }
    const GradientStats a = summarize_gradients(expanded);
    const GradientStats b = summarize_gradient_ranges(list.data(), lo.data(), hi.data(), pixels);
    INFO("trial " << trial);
    CHECK(a.gradients == b.gradients);
    CHECK(a.unique == b.unique);
    CHECK(a.max_same == b.max_same);
    CHECK(a.unique_ids == b.unique_ids);
    const GradientStats c = summarize_gradient_ranges(list.data(), lo.data(), hi.data(), pixels, /*want_ids=*/false);
    CHECK(c.gradients == a.gradients);
    CHECK(c.unique == a.unique);
    CHECK(c.max_same == a.max_same);
    CHECK(c.unique_ids.empty());
  }
}

TEST_CASE("timing: merge parameters from the config", "[timing][gmu]") {
  const MergeParams p = MergeParams::from_config(rtgs::Config{});
  CHECK(p.lanes == 16);
  CHECK(p.benes_stages() == 7);  // 2 log2(16) - 1
  CHECK(p.tree_levels() == 4);
  CHECK(p.gmu_depth() == 11);    // 7 x 1 + 4 x 1
  CHECK(p.batches(64) == 4);
  CHECK(p.batches(65) == 5);
  CHECK(p.gmu_of(5) == 1);       // RE 5 -> GMU 5 / 4
  CHECK(p.atomic_units == 16);
  CHECK(p.atomic_latency_cycles == 20);  // l2.hit_cycles
}

TEST_CASE("timing: every pixel hits the same Gaussian: GMU vs fully serialised atomics", "[timing][gmu]") {
  MergeParams p = MergeParams::from_config(rtgs::Config{});
  const GradientStats a = same_gaussian(16, 4, 42);  // G = 64, U = 1, S = 64
  const GradientStats b = same_gaussian(16, 1, 42);  // G = 16, U = 1, S = 16
  REQUIRE(a.gradients == 64);
  REQUIRE(a.unique == 1);
  REQUIRE(a.max_same == 64);

  SECTION("GMU") {
    p.gmu = true;
    GradientMerger m(p);
    // RE 0 -> GMU 0, BP [100, 140], B = 4 batches.
    // start 100; ingest = max(100 + 4, 140) = 140; end = tree end = 140 + 11 = 151.
    const MergeTiming t = m.merge(req(0, 100, 140, a));
    CHECK(t.start == 100);
    CHECK(t.batches == 4);
    CHECK(t.ingest_end == 140);
    CHECK(t.end == 151);
    // RE 5 -> GMU 1 (independent), BP [120, 130], 1 batch: ingest max(121, 130) = 130, end 141.
    // (With stage.accumulate_cycles = 1 the drains, 111..112 and 131..132, end earlier.)
    const MergeTiming u = m.merge(req(5, 120, 130, b));
    CHECK(u.start == 120);
    CHECK(u.ingest_end == 130);
    CHECK(u.end == 141);
    CHECK(m.stats().merge_adds == 63 + 15);
    CHECK(m.stats().conflict_ops == 78);
    CHECK(m.stats().merged_outputs == 2);
    CHECK(m.stats().batches == 5);
    CHECK(m.stats().gmu_busy == std::vector<Cycles>{4, 1, 0, 0});
    CHECK(m.stats().atomic_ops == 0);
  }
  SECTION("atomics") {
    p.gmu = false;
    GradientMerger m(p);
    // T = max(ceil(64 / 16) = 4, S = 64) x 4 = 256: fully serialised on one address.
    // start 100, ingest max(356, 140) = 356, end max(356, 140 + 4) + 20 = 376.
    const MergeTiming t = m.merge(req(0, 100, 140, a));
    CHECK(t.service == 256);
    CHECK(t.ingest_end == 356);
    CHECK(t.end == 376);
    // One shared atomic resource: the second subtile waits until 356.
    // T = max(ceil(16 / 16) = 1, 16) x 4 = 64 -> ingest 420, end max(420, 134) + 20 = 440.
    const MergeTiming u = m.merge(req(5, 120, 130, b));
    CHECK(u.start == 356);
    CHECK(u.ingest_end == 420);
    CHECK(u.end == 440);
    CHECK(m.stats().atomic_ops == 80);
    CHECK(m.stats().conflict_ops == 78);
    CHECK(m.stats().queue_wait_cycles == 356 - 120);
  }
  SECTION("comparison on the same trace") {
    const MergeComparison c = compare_merge_latency(p, {req(0, 100, 140, a), req(5, 120, 130, b)});
    // service: GMU (4 + 11) + (1 + 11) = 27; atomics (256 + 20) + (64 + 20) = 360
    CHECK(c.gmu_service == 27);
    CHECK(c.atomic_service == 360);
    CHECK(c.service_reduction == Approx(1.0 - 27.0 / 360.0));
    // exposed: GMU (151-140) + (141-130) = 22; atomics (376-140) + (440-130) = 546
    CHECK(c.gmu_exposed == 22);
    CHECK(c.atomic_exposed == 546);
    CHECK(c.gmu_last_end == 151);
    CHECK(c.atomic_last_end == 440);
  }
}

TEST_CASE("timing: atomics to different addresses proceed in parallel", "[timing][gmu]") {
  MergeParams p = MergeParams::from_config(rtgs::Config{});
  p.gmu = false;
  p.atomic_units = 4;
  GradientMerger m(p);
  // 8 distinct Gaussians: T = max(ceil(8/4) = 2, 1) x 4 = 8.
  const MergeTiming t = m.merge(req(0, 0, 50, summarize_gradients({{1, 2, 3, 4}, {5, 6, 7, 8}})));
  CHECK(t.service == 8);
  CHECK(t.ingest_end == 50);
  CHECK(t.end == 50 + 4 + 20);
  // 4 x 4 = 16 distinct after the first (shared atomic timeline, free at 8):
  // T = max(ceil(16/4) = 4, 1) x 4 = 16; start max(0, 8) = 8, busy until 24.
  std::vector<std::vector<std::uint32_t>> sixteen(4);
  for (std::uint32_t i = 0; i < 16; ++i) sixteen[i % 4].push_back(10 + i);
  const MergeTiming u = m.merge(req(1, 0, 10, summarize_gradients(sixteen)));
  CHECK(u.start == 8);
  CHECK(u.service == 16);
  CHECK(u.ingest_end == 24);
  CHECK(u.end == 24 + 20);  // max(24, 10 + 4) + 20
}

TEST_CASE("timing: GMU stage queue back-pressure", "[timing][gmu]") {
  MergeParams p = MergeParams::from_config(rtgs::Config{});
  CHECK(p.accumulate_cycles == 0);  // default: the Stage Buffer keeps up
  p.accumulate_cycles = 1;          // one entry per cycle per GMU port
  GradientMerger m(p);
  std::vector<std::vector<std::uint32_t>> all_unique(16);
  for (std::uint32_t i = 0; i < 64; ++i) all_unique[i % 16].push_back(i);
  // G = U = 64 on GMU 0, BP [0, 10]: B = 4, ingest max(4, 10) = 10, tree end 21;
  // drain 11 .. 11 + 64 = 75; end = max(75, 21) = 75; GMU blocked until 75 - 32 = 43.
  const MergeTiming t = m.merge(req(0, 0, 10, summarize_gradients(all_unique)));
  CHECK(t.end == 75);
  // RE 1 (GMU 0), BP [20, 30], 16 unique: start max(20, 43) = 43, ingest max(44, 30) = 44,
  // tree end 55; drain max(43 + 11, 75) = 75 .. 75 + 16 = 91; end = max(91, 55) = 91.
  std::vector<std::vector<std::uint32_t>> sixteen(16);
  for (std::uint32_t i = 0; i < 16; ++i) sixteen[i].push_back(100 + i);
  const MergeTiming u = m.merge(req(1, 20, 30, summarize_gradients(sixteen)));
  CHECK(u.start == 43);
  CHECK(u.ingest_end == 44);
  CHECK(u.end == 91);
}

TEST_CASE("timing: a subtile without gradients merges nothing", "[timing][gmu]") {
  GradientMerger m(MergeParams::from_config(rtgs::Config{}));
  const MergeTiming t = m.merge(req(0, 10, 30, GradientStats{}));
  CHECK(t.start == 30);
  CHECK(t.ingest_end == 30);
  CHECK(t.end == 30);
  CHECK(m.stats().gradients == 0);
}
