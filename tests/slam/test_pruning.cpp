// PruningPolicy: interval length adaptation, cap, fraction, re-sort cadence, commit rules.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include "rtgs/slam/pruning.hpp"

using rtgs::slam::PruningParams;
using rtgs::slam::PruningPolicy;

namespace {

PruningParams params(int k0 = 4, double thr = 0.05, double fraction = 0.1, double cap = 0.5) {
  PruningParams p;
  p.enabled = true;
  p.k0 = k0;
  p.change_threshold = thr;
  p.fraction = fraction;
  p.cap = cap;
  return p;
}

// Runs one iteration with scores = index (so the lowest indices are the least important).
bool step(PruningPolicy& pol, const std::vector<float>& scores, uint64_t isect, bool* resort = nullptr) {
  const bool r = pol.begin_iteration();
  if (resort) *resort = r;
  return pol.end_iteration(scores.data(), nullptr, isect);
}

std::vector<float> iota_scores(size_t n) {
  std::vector<float> s(n);
  std::iota(s.begin(), s.end(), 0.0f);
  return s;
}

}  // namespace

TEST_CASE("PruningPolicy: K halves on a large intersection change and doubles otherwise", "[pruning]") {
  const size_t n = 100;
  PruningPolicy pol(params(4, 0.05, 0.0, 0.5), n);
  const auto s = iota_scores(n);
  // Interval 1 (K = 4): 1000 -> 1100 (10 % > 5 %): K -> 2.
  const uint64_t a[] = {1000, 1020, 1050, 1100};
  for (int i = 0; i < 4; ++i) CHECK(step(pol, s, a[i]) == (i == 3));
  REQUIRE(pol.intervals().size() == 1);
  CHECK(pol.intervals()[0].change == Approx(0.1));
  CHECK(pol.interval_length() == 2);
  // Interval 2 (K = 2): 1100 -> 1130 (2.7 %): K -> 4.
  CHECK_FALSE(step(pol, s, 1100));
  CHECK(step(pol, s, 1130));
  CHECK(pol.interval_length() == 4);
  // Interval 3 (K = 4): 1000 -> 1050 (exactly 5 %: not > threshold): K -> 8.
  for (uint64_t x : {1000u, 1200u, 900u}) CHECK_FALSE(step(pol, s, x));
  CHECK(step(pol, s, 1050));
  CHECK(pol.interval_length() == 8);
  // Interval 4 (K = 8): big change: K -> 4; then K = 4 -> 2 -> 1 -> 1.
  for (int i = 0; i < 7; ++i) CHECK_FALSE(step(pol, s, 1000));
  CHECK(step(pol, s, 2000));
  CHECK(pol.interval_length() == 4);
  for (int i = 0; i < 3; ++i) step(pol, s, 1000);
  CHECK(step(pol, s, 500));
  CHECK(pol.interval_length() == 2);
  step(pol, s, 1000);
  CHECK(step(pol, s, 500));
  CHECK(pol.interval_length() == 1);
  CHECK(step(pol, s, 1000));  // K = 1: every iteration closes an interval; 1000 vs 1000: double
  CHECK(pol.interval_length() == 2);
  CHECK(pol.intersections().size() == 4 + 2 + 4 + 8 + 4 + 2 + 1);
}

TEST_CASE("PruningPolicy: re-sort only at interval starts", "[pruning]") {
  const size_t n = 10;
  PruningPolicy pol(params(3, 0.05, 0.1, 0.5), n);
  const auto s = iota_scores(n);
  std::vector<bool> resorts;
  for (int i = 0; i < 3 + 6 + 2; ++i) {  // K: 3, then 6 (no change)
    bool r = false;
    step(pol, s, 100, &r);
    resorts.push_back(r);
  }
  const std::vector<bool> expect = {true, false, false, true, false, false, false, false, false, true, false};
  CHECK(resorts == expect);
}

TEST_CASE("PruningPolicy: fraction of the unmasked working set, lowest scores, committed next iteration",
          "[pruning]") {
  const size_t n = 100;
  PruningPolicy pol(params(2, 0.05, 0.1, 0.5), n);
  std::vector<float> s(n);
  for (size_t i = 0; i < n; ++i) s[i] = float((i * 37) % 100);  // a permutation of 0..99
  step(pol, s, 100);
  CHECK(step(pol, s, 100));  // interval closed: 10 selected
  CHECK(pol.pending() == 10);
  CHECK(pol.masked() == 0);
  // Not yet excluded from rendering.
  size_t rendered = 0;
  for (uint8_t m : pol.render_mask()) rendered += m;
  CHECK(rendered == n);
  pol.begin_iteration();
  CHECK(pol.masked() == 10);
  const auto removed = pol.removed();
  REQUIRE(removed.size() == 10);
  for (uint32_t g : removed) CHECK(s[g] < 10.0f);  // the 10 lowest scores
  for (uint32_t g : removed) CHECK(pol.render_mask()[g] == 0);
  pol.end_iteration(s.data(), nullptr, 100);
  // Next interval (K = 4): 10 % of the 90 unmasked = 9.
  for (int i = 0; i < 3; ++i) step(pol, s, 100);
  CHECK(pol.pending() == 9);
  pol.begin_iteration();
  CHECK(pol.masked() == 19);
  for (uint32_t g : pol.removed()) CHECK(s[g] < 19.0f);
}

TEST_CASE("PruningPolicy: the cap of the frame's initial active count is never exceeded", "[pruning]") {
  const size_t n = 200;
  std::vector<uint8_t> active(n, 1);
  for (size_t i = 0; i < 50; ++i) active[i] = 0;  // pruned on an earlier frame: 150 offered
  PruningPolicy pol(params(1, 1.0, 0.3, 0.4), n, active.data());
  const auto s = iota_scores(n);
  for (int i = 0; i < 40; ++i) step(pol, s, 100);
  CHECK(pol.initial_active() == 150);
  CHECK(pol.cap_count() == 60);
  CHECK(pol.masked() == 60);
  for (uint32_t g : pol.removed()) CHECK(g >= 50);   // never outside the working set
  std::vector<uint8_t> a = active;
  pol.apply_removed(a);
  size_t left = 0;
  for (uint8_t x : a) left += x;
  CHECK(left == 90);
}

TEST_CASE("PruningPolicy: invisible Gaussians are outside the working set; a selection after the last "
          "iteration is not removed", "[pruning]") {
  const size_t n = 20;
  PruningPolicy pol(params(2, 0.05, 0.5, 1.0), n);
  std::vector<int32_t> radius(n, 3);
  for (size_t i = 0; i < 10; ++i) radius[i] = 0;  // out of view
  std::vector<float> s(n, 0.0f);
  for (size_t i = 10; i < n; ++i) s[i] = float(i);
  pol.begin_iteration();
  pol.end_iteration(s.data(), radius.data(), 50);
  CHECK(pol.initial_active() == 10);
  pol.begin_iteration();
  CHECK(pol.end_iteration(s.data(), radius.data(), 50));
  CHECK(pol.pending() == 5);
  // The frame ends here: nothing committed.
  CHECK(pol.masked() == 0);
  CHECK(pol.removed().empty());
  pol.begin_iteration();
  const auto r = pol.removed();
  CHECK(r == std::vector<uint32_t>{10, 11, 12, 13, 14});
}

TEST_CASE("PruningPolicy: ties broken by index, NaN scores kept", "[pruning]") {
  const size_t n = 10;
  PruningPolicy pol(params(1, 0.05, 0.3, 1.0), n);
  std::vector<float> s(n, 1.0f);
  s[0] = std::numeric_limits<float>::quiet_NaN();
  s[1] = std::numeric_limits<float>::quiet_NaN();
  step(pol, s, 10);
  pol.begin_iteration();
  CHECK(pol.removed() == std::vector<uint32_t>{2, 3, 4});
}

TEST_CASE("PruningPolicy::compute_scores", "[pruning]") {
  const auto s = PruningPolicy::compute_scores({1.0f, 0.0f, 2.0f}, {0.5f, 1.0f, 0.0f}, 0.8);
  CHECK(s[0] == Approx(1.4f));
  CHECK(s[1] == Approx(0.8f));
  CHECK(s[2] == Approx(2.0f));
}
