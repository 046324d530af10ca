// PE array timing (see pe_model.hpp).
#include "rtgs/timing/pe_model.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "rtgs/common/config.hpp"
#include "rtgs/common/radix_sort.hpp"

namespace rtgs::timing {

PeParams PeParams::from_config(const Config& cfg) {
  PeParams p;
  p.count = cfg.pe.count;
  p.lanes = cfg.pe.lanes;
  const auto& e = cfg.pe;
  p.fill_cycles = Cycles{e.cyc_cov2d_to_cov3d} + e.cyc_cov3d_to_r + e.cyc_r_to_q + e.cyc_cov2d_to_t + e.cyc_t_to_j +
                  e.cyc_j_to_3d + e.cyc_color_to_sh + e.cyc_pos2d_to_3d + e.cyc_sh_to_pos + e.fixed_cycles;
  p.per_batch_cycles = e.per_batch_cycles;
  p.adam_cycles = e.adam_cycles;
  p.pipelining = cfg.tech.re_pe_pipelining;
  return p;
}

PeResult simulate_pe_array(const PeParams& p, const std::vector<Cycles>& arrivals_in, bool mapping,
                           Cycles rendering_end) {
  if (p.count < 1 || p.lanes < 1) throw std::invalid_argument("simulate_pe_array: count and lanes must be >= 1");
  PeResult r;
  const auto P = static_cast<size_t>(p.count);
  const auto L = static_cast<size_t>(p.lanes);
  r.busy.assign(P, 0);
  r.pe_batches.assign(P, 0);
  r.pe_gaussians.assign(P, 0);
  const size_t n = arrivals_in.size();
  r.gaussians = n;
  if (n == 0) return r;

  thread_local std::vector<Cycles> arr, scratch;
  arr.assign(arrivals_in.begin(), arrivals_in.end());
  if (p.pipelining) {
    radix_sort(arr, scratch);  // plain values: any correct sort gives the same
  } else {
    const Cycles t = std::max(rendering_end, *std::max_element(arr.begin(), arr.end()));
    std::fill(arr.begin(), arr.end(), t);
  }
  const Cycles batch = p.per_batch_cycles + (mapping ? p.adam_cycles : 0);
  r.first_start = std::numeric_limits<Cycles>::max();
  for (size_t pe = 0; pe < P && pe < n; ++pe) {
    const size_t mine = (n - pe + P - 1) / P;  // Gaussians pe, pe+P, ...
    r.pe_gaussians[pe] = static_cast<std::uint32_t>(mine);
    Cycles free = 0;
    for (size_t b = 0; b * L < mine; ++b) {
      const size_t last = std::min(mine, (b + 1) * L) - 1;  // index among this PE's Gaussians
      const Cycles ready = arr[pe + last * P];
      const Cycles start = std::max(ready, free);
      const Cycles cost = batch + (b == 0 ? p.fill_cycles : 0);
      free = start + cost;
      r.busy[pe] += cost;
      ++r.pe_batches[pe];
      ++r.batches;
      r.first_start = std::min(r.first_start, start);
    }
    r.end = std::max(r.end, free);
  }
  return r;
}

}  // namespace rtgs::timing
