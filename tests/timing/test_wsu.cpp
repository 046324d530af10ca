// WSU: completion order and FIFO/LIFO pairing tables.
#include <catch2/catch.hpp>

#include <stdexcept>

#include "rtgs/common/config.hpp"
#include "rtgs/timing/wsu.hpp"

using namespace rtgs::timing;

TEST_CASE("timing: completion order: ascending visited, ties by pixel id", "[timing][wsu]") {
  const std::vector<std::uint32_t> visited = {7, 3, 9, 3, 0, 12, 5, 5, 1, 20, 2, 8, 6, 4, 11, 10};
  // 0:p4 1:p8 2:p10 3:p1 3:p3 4:p13 5:p6 5:p7 6:p12 7:p0 8:p11 9:p2 10:p15 11:p14 12:p5 20:p9
  const std::vector<int> expect = {4, 8, 10, 1, 3, 13, 6, 7, 12, 0, 11, 2, 15, 14, 5, 9};
  CHECK(completion_order(visited) == expect);
  const std::vector<Cycles> finish = {5, 5, 1};
  CHECK(completion_order(finish) == std::vector<int>{2, 0, 1});
}

TEST_CASE("timing: WSU table from a completion order", "[timing][wsu]") {
  const std::vector<int> order = {4, 8, 10, 1, 3, 13, 6, 7, 12, 0, 11, 2, 15, 14, 5, 9};
  // FIFO <- 4 8 10 1 3 13 6 7 (pops in that order); LIFO <- 12 0 11 2 15 14 5 9 (pops 9 5 14 15
  // 2 11 0 12). Popped together: (4,9) (8,5) (10,14) (1,15) (3,2) (13,11) (6,0) (7,12).
  const Pairing expect = {{4, 9}, {8, 5}, {10, 14}, {1, 15}, {3, 2}, {13, 11}, {6, 0}, {7, 12}};
  CHECK(pairing_from_completion_order(order, WsuParams::from_config(rtgs::Config{})) == expect);

  Wsu wsu(WsuParams::from_config(rtgs::Config{}));
  SECTION("default pairing until a table is recorded, then the table; reset forgets") {
    CHECK(wsu.pairs(11) == default_pairing(16));
    CHECK(wsu.table(11) == nullptr);
    wsu.record(11, order);
    CHECK(wsu.pairs(11) == expect);
    CHECK(wsu.pairs(12) == default_pairing(16));  // another subtile: still default
    CHECK(wsu.counters().tables_written == 1);
    CHECK(wsu.counters().served_table == 1);
    CHECK(wsu.counters().served_default == 2);
    CHECK(wsu.counters().pairs_used == 8);
    wsu.reset();
    CHECK(wsu.pairs(11) == default_pairing(16));
    CHECK(wsu.tables() == 0);
  }
  SECTION("a table for another pixel count is not used") {
    wsu.record(11, order);
    CHECK(wsu.pairs(11, 4) == default_pairing(4));
  }
  SECTION("record overwrites") {
    wsu.record(11, order);
    std::vector<int> ident(16);
    for (int i = 0; i < 16; ++i) ident[static_cast<size_t>(i)] = i;
    wsu.record(11, ident);
    CHECK(wsu.pairs(11)[0] == PixelPair{0, 15});
  }
  SECTION("bad orders are rejected") {
    CHECK_THROWS_AS(wsu.record(1, {0, 1, 2, 2}), std::invalid_argument);
    std::vector<int> big(20);
    for (int i = 0; i < 20; ++i) big[static_cast<size_t>(i)] = i;
    CHECK_THROWS_AS(wsu.record(1, big), std::invalid_argument);  // 10 > FIFO depth 8
  }
  SECTION("record_completion(key) equals record(completion_order(key)), ties by pixel id") {
    std::uint32_t state = 12345;
    for (int trial = 0; trial < 200; ++trial) {
      const size_t n = 1 + size_t(trial % 16);
      std::vector<std::uint32_t> key(n);
      for (auto& k : key) k = (state = state * 1664525u + 1013904223u) >> 29;  // 0..7: many ties
      Wsu a(WsuParams::from_config(rtgs::Config{})), b(WsuParams::from_config(rtgs::Config{}));
      a.record(5, completion_order(key));
      b.record_completion(5, key);
      REQUIRE(*a.table(5) == *b.table(5));
    }
  }
  SECTION("a rejected record keeps the previous table") {
    wsu.record(11, order);
    CHECK_THROWS_AS(wsu.record(11, {0, 1, 2, 2}), std::invalid_argument);
    CHECK(*wsu.table(11) == expect);
  }
  SECTION("odd pixel count: the median stays unpaired") {
    const Pairing p = pairing_from_completion_order({2, 0, 1});
    CHECK(p == Pairing{{2, 1}, {0, kNoPixel}});
  }
}
