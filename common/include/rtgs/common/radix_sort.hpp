// Ascending sort of integer keys by LSD radix passes (the cache model's write-back victims, the
// PE model's gradient arrivals): the same order as std::sort, in O(n) passes for long lists.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace rtgs {

/// Sorts `v` ascending (std::sort below 1024 elements); `scratch` is reused storage. Only the
/// bits in which the keys differ are sorted on (keys relative to the smallest), so 11-bit passes
/// over a range of 2^26 take three.
template <class T>
void radix_sort(std::vector<T>& v, std::vector<T>& scratch) {
  static_assert(std::is_integral<T>::value && sizeof(T) <= 8, "radix_sort: integer keys");
  if (v.size() < 1024) {
    std::sort(v.begin(), v.end());
    return;
  }
  // Keys relative to the smallest: x - min as unsigned 64-bit is exact (two's complement) and
  // order-preserving for signed keys too.
  const auto mm = std::minmax_element(v.begin(), v.end());
  const uint64_t lo = uint64_t(*mm.first), span = uint64_t(*mm.second) - lo;
  auto key = [lo](T x) { return uint64_t(x) - lo; };
  scratch.resize(v.size());
  constexpr unsigned kBits = 11;
  constexpr size_t kBuckets = size_t(1) << kBits;
  for (unsigned shift = 0; shift < 64 && (span >> shift) != 0; shift += kBits) {
    size_t start[kBuckets + 1] = {};
    for (T x : v) ++start[((key(x) >> shift) & (kBuckets - 1)) + 1];
    for (size_t b = 1; b <= kBuckets; ++b) start[b] += start[b - 1];
    for (T x : v) scratch[start[(key(x) >> shift) & (kBuckets - 1)]++] = x;  // stable per pass
    v.swap(scratch);
  }
}

}  // namespace rtgs
