// radix_sort: the same order as std::sort for unsigned and signed keys, short and long lists.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "rtgs/common/radix_sort.hpp"

template <class T>
void check_against_std(std::mt19937_64& rng, size_t n, uint64_t range, int64_t offset) {
  std::vector<T> v(n), scratch;
  for (auto& x : v) x = T((range ? rng() % range : rng()) + uint64_t(offset));  // wraps, no overflow
  auto want = v;
  std::sort(want.begin(), want.end());
  rtgs::radix_sort(v, scratch);
  INFO("n " << n << ", range " << range << ", offset " << offset);
  CHECK(v == want);
}

TEST_CASE("radix_sort equals std::sort", "[unit]") {
  std::mt19937_64 rng(7);
  // Lengths below and above the radix threshold; ranges from a few values (duplicates) to all
  // 64 bits; signed keys around zero and far from it.
  for (size_t n : {size_t(0), size_t(1), size_t(5), size_t(1023), size_t(1024), size_t(5000), size_t(40000)})
    for (uint64_t range : {uint64_t(50), uint64_t(1) << 26, uint64_t(0)}) {
      check_against_std<uint64_t>(rng, n, range, 0);
      check_against_std<int64_t>(rng, n, range, 0);
      check_against_std<int64_t>(rng, n, range, -int64_t(range / 2));
      check_against_std<int64_t>(rng, n, range, int64_t(1) << 40);
      check_against_std<uint32_t>(rng, n, range, 0);
    }
}
