// The authors' analytic estimate on tiny hand cases.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <vector>

#include "rtgs/common/config.hpp"
#include "rtgs/timing/analytic.hpp"

using namespace rtgs::timing;

TEST_CASE("timing: analytic subtile cost with and without WSU", "[timing][analytic]") {
  std::vector<std::uint32_t> c(16);
  for (std::uint32_t i = 0; i < 16; ++i) c[i] = 16 - i;  // 16..1
  CHECK(analytic_subtile_cost(c, false) == 16.0);
  CHECK(analytic_subtile_cost(c, true) == 8.5);  // sorted pairs (1,16), (2,15), ... all mean 8.5
  CHECK(analytic_subtile_cost({0, 10, 2, 2}, true) == 5.0);  // pairs (0,10) -> 5, (2,2) -> 2
  CHECK(analytic_subtile_cost({1, 3, 9}, true) == 5.0);      // (1,9) -> 5; the median 3 alone -> 3
}

TEST_CASE("timing: analytic subtile cost of 16 pixels equals the sorted-pairs definition", "[timing][analytic]") {
  // A 4x4 subtile (the default) against the definition written out here (sort, pair smallest
  // with largest), on random counts with many ties and on wide ranges.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::uint32_t> c(16);
    const std::uint32_t range = trial % 2 ? 5u : 100000u;
    for (auto& x : c) x = std::uint32_t(rng() % range);
    auto s = c;
    std::sort(s.begin(), s.end());
    double want = 0;
    for (size_t i = 0; i < 8; ++i) want = std::max(want, (double(s[i]) + double(s[15 - i])) / 2.0);
    INFO("trial " << trial);
    CHECK(analytic_subtile_cost(c, true) == want);
  }
}

TEST_CASE("timing: analytic formula on a tiny hand case", "[timing][analytic]") {
  AnalyticParams p = AnalyticParams::from_config(rtgs::Config{});
  CHECK(p.fill_cycles == 18);
  CHECK(p.per_fragment_cycles == 20);
  CHECK(p.per_tile_cycles == 16);
  CHECK(p.tile_pixels == 256);
  p.re_count = 2;
  p.wsu = false;
  // costs (max count): 5, 3, 3, 2. Greedy: 5 -> RE0 (5); 3 -> RE1 (3); 3 -> RE1 (6); 2 -> RE0 (7).
  // max load 7; tiles = 32 x 32 / (2^2 x 256) = 1.  18 + 7 x 20 + 16 x 1 = 174
  const std::vector<std::vector<std::uint32_t>> st = {{5, 1, 0, 0}, {3, 3, 3, 3}, {0, 3, 1, 1}, {2, 2, 2, 2}};
  const AnalyticResult r = analytic_rendering_cycles(p, st, 32, 32, 2);
  CHECK(r.max_re_load == 7.0);
  CHECK(r.re_load == std::vector<double>{7.0, 6.0});
  CHECK(r.tiles == 1.0);
  CHECK(r.cycles == 174.0);
  // WSU: sorted pairs give costs max((0+5)/2, (0+1)/2) = 2.5; 3; max((0+3)/2, (1+1)/2) = 1.5;
  // 2. Greedy: 2.5 -> RE0; 3 -> RE1; 1.5 -> RE0 (4); 2 -> RE1 (5). 18 + 5 x 20 + 16 = 134
  p.wsu = true;
  CHECK(analytic_rendering_cycles(p, st, 32, 32, 2).cycles == 134.0);
}
