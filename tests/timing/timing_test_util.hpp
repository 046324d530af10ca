// Helpers shared by the rtgs_timing tests.
#pragma once

#include <cstdint>
#include <vector>

#include "rtgs/timing/re_model.hpp"

namespace rtgs::timing::test {

/// visited = blended = n_contrib = v (+ extra for n_contrib).
inline SubtileWork work_from(const std::vector<std::uint32_t>& v, std::uint32_t contrib_extra = 0) {
  SubtileWork w;
  w.visited = v;
  w.blended = v;
  w.n_contrib = v;
  for (auto& c : w.n_contrib) c += contrib_extra;
  return w;
}

/// Pixels visiting 1..16 fragments (pixel p visits p + 1).
inline std::vector<std::uint32_t> one_to_sixteen() {
  std::vector<std::uint32_t> v(16);
  for (std::uint32_t p = 0; p < 16; ++p) v[p] = p + 1;
  return v;
}

}  // namespace rtgs::timing::test
