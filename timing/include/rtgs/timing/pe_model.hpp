// Preprocessing Engine (PE) array: Gaussian-level 2D gradients -> 3D / pose gradients
// (paper, Sec. "Preprocessing Engine"; keys in section `pe`, tech.re_pe_pipelining).
//
// Rules:
//  * pe.count (16) PEs, each a PBC processing pe.lanes (16) Gaussians in parallel.
//  * Gaussians arrive at their Stage Buffer eviction times (tech.re_pe_pipelining on) or all at
//    `rendering_end` (off: the PEs start after rendering/BP, i.e. after the last merge).
//  * Arrival order = ascending arrival time (stable: ties keep input order). Gaussian k of the
//    arrival order goes to PE k mod pe.count (round robin).
//  * A PE processes its Gaussians in batches of `lanes` in arrival order; a batch is ready when
//    its last Gaussian has arrived (the final, possibly partial, batch when the PE's last
//    Gaussian has arrived: no more will come) and starts when ready and the PE is free.
//  * Batch cost = pe.per_batch_cycles (5) [+ pe.adam_cycles (6) in mapping]. The first batch
//    of every PE additionally pays the pipeline fill once per iteration:
//        fill = sum of the 9 stage cycles (cyc_cov2d_to_cov3d ... cyc_sh_to_pos = 52)
//             + pe.fixed_cycles (2) = 54
//    (the authors' script: 52 + 2 + 5 x ceil(N/16) for one PE).
//  * Output: end of the last batch (makespan), busy cycles and batches per PE.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rtgs/timing/types.hpp"

namespace rtgs {
struct Config;
}

namespace rtgs::timing {

struct PeParams {
  int count = 16;
  int lanes = 16;
  Cycles fill_cycles = 54;  ///< sum of the stage cycles + fixed_cycles
  Cycles per_batch_cycles = 5;
  Cycles adam_cycles = 6;
  bool pipelining = true;  ///< tech.re_pe_pipelining
  static PeParams from_config(const Config& cfg);
};

struct PeResult {
  Cycles first_start = 0;  ///< start of the earliest batch (0 without Gaussians)
  Cycles end = 0;          ///< end of the last batch (0 without Gaussians)
  std::vector<Cycles> busy;                 ///< per PE (fill + batch cycles)
  std::vector<std::uint32_t> pe_batches;    ///< per PE
  std::vector<std::uint32_t> pe_gaussians;  ///< per PE
  std::uint64_t batches = 0;
  std::uint64_t gaussians = 0;
};

/// `arrivals`: per Gaussian, when its Gaussian-level gradient is available (eviction time).
PeResult simulate_pe_array(const PeParams& p, const std::vector<Cycles>& arrivals, bool mapping,
                           Cycles rendering_end);

}  // namespace rtgs::timing
