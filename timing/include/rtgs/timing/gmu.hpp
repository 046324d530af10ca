// Gradient merging: GMUs (tech.gmu on) versus the atomic-add baseline (tech.gmu off).
// Paper, Sec. "Gradient Merging Unit".
//
// Input per subtile: the per-pixel lists of Gaussian ids of the BP fragments (one gradient per
// pixel per BP fragment), summarised by summarize_gradients() into G (gradients), U (unique
// Gaussians) and S (largest number of gradients to one Gaussian).
//
// GMU rules (keys in section `gmu`, `stage`, `re`):
//  * gmu.count (4) GMUs; RE r is served by GMU r / gmu.res_per_gmu (4).
//  * Gradients leave the RE's 2D-gradient output queue in batches of up to `lanes` = 2 x
//    re.rbc_per_re = 16 (one per lane per BP step); the queue packs them, so B = ceil(G / 16).
//  * A batch passes a Benes network of 2*log2(lanes) - 1 = 7 stages (the Benes definition for
//    16 inputs) of gmu.benes_cycles (1) each, then a reduction tree of log2(lanes) = 4 levels
//    of gmu.adder_cycles (1): pipeline depth D = 7 + 4 = 11 cycles. The GMU is pipelined with
//    an initiation interval of gmu.batch_interval_cycles (1) per batch.
//  * Each GMU is a resource with a free-at time. Requests are handled in BP-start time order
//    (the scheduler hook guarantees it). A subtile's merge
//        start      = max(bp_start, gmu_free)
//        gmu_free   = start + B * ii                       (throughput reservation)
//        ingest_end = max(start + B * ii, bp_end)          (last batch accepted; the RE may
//                                                           retire the subtile from then on)
//        tree_end   = ingest_end + D
//  * The subtile's merged gradients are in the Stage Buffer at end = tree_end.
//  * Optional stage-queue drain (stage.accumulate_cycles > 0; default 0 = the Stage Buffer
//    keeps up, as the paper implies): the Stage Buffer accumulates the U merged gradients at
//    accumulate_cycles per entry, one port per GMU. The drain work is booked on a per-GMU
//    timeline from the first output on (one depth after the merge start):
//        drain_start = max(start + D, drain_free);  drain_end = drain_start + U * acc
//        drain_free  = drain_end;   end = max(drain_end, tree_end)
//    and the GMU is back-pressured while more than gmu.stage_queue_depth (32) entries wait:
//        gmu_free = max(gmu_free, drain_end - depth * acc).
//    With a drain this slow the GMU path can lose to the atomics on subtiles whose gradients
//    barely merge (U close to G).
//  * Counts: adds = G - U (each of 10 gradient components, see energy.hpp), merged outputs U.
// Atomic baseline:
//  * Every gradient is an L2 read-modify-write of the Gaussian's gradient record occupying
//    gmu.atomic_rmw_cycles (4); different addresses proceed in parallel on gmu.atomic_units (16)
//    L2 atomic units shared by ALL REs, RMWs to the same address serialise:
//        T = max(ceil(G / atomic_units), S) * rmw
//    One shared resource (time order as above):
//        start = max(bp_start, atomic_free);  atomic_free = start + T
//        ingest_end = max(start + T, bp_end)      (the RE holds its output queue until issued)
//        end = max(start + T, bp_end + rmw) + l2.hit_cycles (20, the L2 round trip of the last RMW)
//  * conflict ops = G - U: RMWs that serialise behind an earlier RMW to the same address (the
//    GMU merges them instead: "conflict stalls avoided").
//  * A subtile without gradients: start = ingest_end = end = bp_end, no resource used.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rtgs/timing/types.hpp"

namespace rtgs {
struct Config;
}

namespace rtgs::timing {

struct GradientStats {
  std::uint32_t gradients = 0;  ///< G
  std::uint32_t unique = 0;     ///< U
  std::uint32_t max_same = 0;   ///< S
  std::vector<std::uint32_t> unique_ids;  ///< sorted ascending
};

/// G, U, S and the sorted unique ids of a subtile's per-pixel gradient lists. O(G log G).
GradientStats summarize_gradients(const std::vector<std::vector<std::uint32_t>>& per_pixel);

/// The same statistics from the compact form a subtile's BP sees: its pixels share one
/// depth-ordered tile list `list` (each Gaussian at most once) and pixel p's gradients are for
/// the entries [lo[p], hi[p]). Equal to summarize_gradients() of the expanded lists; O(G + L)
/// for a list prefix of length L, no per-pixel allocation. With want_ids = false the
/// unique_ids are left empty (callers that form the tile-level union themselves).
GradientStats summarize_gradient_ranges(const std::uint32_t* list, const std::uint32_t* lo, const std::uint32_t* hi,
                                        size_t pixels, bool want_ids = true);

struct MergeParams {
  bool gmu = true;  ///< tech.gmu
  int gmu_count = 4;
  int res_per_gmu = 4;
  int lanes = 16;  ///< gradients per batch = 2 x re.rbc_per_re
  int benes_cycles = 1;
  int adder_cycles = 1;
  int batch_interval_cycles = 1;
  int stage_queue_depth = 32;
  int accumulate_cycles = 0;  ///< stage.accumulate_cycles (0: drain not modelled)
  int atomic_rmw_cycles = 4;
  int atomic_units = 16;
  int atomic_latency_cycles = 20;
  static MergeParams from_config(const Config& cfg);

  int benes_stages() const;  ///< 2 log2(lanes) - 1
  int tree_levels() const;   ///< log2(lanes)
  Cycles gmu_depth() const;  ///< benes_stages * benes_cycles + tree_levels * adder_cycles
  int gmu_of(int re) const { return (re / res_per_gmu) % gmu_count; }
  std::uint32_t batches(std::uint32_t gradients) const;
  /// Standalone merge time of one subtile: GMU B*ii + D; atomics T + atomic latency.
  Cycles service_cycles(std::uint32_t gradients, std::uint32_t unique, std::uint32_t max_same) const;
};

struct MergeRequest {
  int re = 0;
  Cycles bp_start = 0;
  Cycles bp_end = 0;  ///< the last gradient leaves the RE
  std::uint32_t gradients = 0, unique = 0, max_same = 0;
};

struct MergeTiming {
  Cycles start = 0;
  Cycles ingest_end = 0;
  Cycles end = 0;  ///< gradients merged into the Stage Buffer (GMU) / L2 (atomics)
  std::uint32_t batches = 0;
  Cycles service = 0;  ///< resource occupancy: B*ii (GMU) or T (atomics)
};

struct MergeStats {
  std::uint64_t subtiles = 0;
  std::uint64_t gradients = 0;          ///< sum G
  std::uint64_t merged_outputs = 0;     ///< sum U (GMU: stage-queue writes)
  std::uint64_t merge_adds = 0;         ///< sum (G - U), GMU only
  std::uint64_t batches = 0;            ///< GMU only
  std::uint64_t atomic_ops = 0;         ///< atomics only: sum G
  std::uint64_t conflict_ops = 0;       ///< sum (G - U): serialised on atomics / avoided by the GMU
  std::uint64_t unique_gaussians = 0;   ///< sum U
  Cycles queue_wait_cycles = 0;         ///< sum (start - bp_start)
  Cycles exposed_cycles = 0;            ///< sum (end - bp_end): merge time not hidden behind BP
  Cycles service_cycles = 0;            ///< sum of standalone merge times (service_cycles())
  std::vector<Cycles> gmu_busy;         ///< per GMU: sum B*ii
  Cycles atomic_busy = 0;               ///< sum T
  Cycles last_end = 0;
};

/// Stateful merge model for one iteration: call merge() in BP-start time order.
class GradientMerger {
 public:
  explicit GradientMerger(const MergeParams& p);
  MergeTiming merge(const MergeRequest& r);
  const MergeStats& stats() const { return s_; }
  const MergeParams& params() const { return p_; }

 private:
  MergeParams p_;
  std::vector<Cycles> gmu_free_, queue_free_;
  Cycles atomic_free_ = 0;
  MergeStats s_;
};

struct MergeComparison {
  Cycles gmu_service = 0, atomic_service = 0;  ///< sum of standalone merge times
  Cycles gmu_exposed = 0, atomic_exposed = 0;  ///< sum (end - bp_end) replaying the trace
  Cycles gmu_last_end = 0, atomic_last_end = 0;
  double service_reduction = 0;  ///< 1 - gmu_service / atomic_service (paper: 68.04 %)
  double exposed_reduction = 0;  ///< 1 - gmu_exposed / atomic_exposed
};

/// Replays the same trace (fixed BP windows, sorted by bp_start then input order) through
/// both models. `p.gmu` is ignored.
MergeComparison compare_merge_latency(const MergeParams& p, const std::vector<MergeRequest>& trace);

}  // namespace rtgs::timing
