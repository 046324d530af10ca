// Common vocabulary of the RTGS timing models (rtgs_timing): cycle counts at clock.freq_mhz and
// small helpers. Everything in rtgs_timing is SystemC-free, pure and deterministic: the same
// inputs always give the same cycles, independent of host, thread count or call history (apart
// from the explicit state objects Wsu, SubtileScheduler and GradientMerger).
#pragma once

#include <cstddef>
#include <cstdint>

namespace rtgs::timing {

/// A cycle count or a point in time, in accelerator cycles (clock.freq_mhz) since the start
/// of the modelled iteration. Signed so that differences are safe.
using Cycles = std::int64_t;

/// ceil(a / b) for a >= 0, b > 0.
constexpr std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return (a + b - 1) / b; }

/// ceil(log2(n)) for n >= 1 (0 for n = 1).
constexpr int ceil_log2(std::int64_t n) {
  int l = 0;
  while ((std::int64_t{1} << l) < n) ++l;
  return l;
}

/// Cycles -> seconds at `freq_mhz`.
constexpr double cycles_to_seconds(Cycles c, double freq_mhz) {
  return static_cast<double>(c) / (freq_mhz * 1e6);
}

}  // namespace rtgs::timing
