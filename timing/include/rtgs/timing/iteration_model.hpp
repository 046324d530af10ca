// Iteration roll-up: one tracking or mapping iteration of Steps 3-5 on the RTGS plug-in, from
// per-subtile workload statistics to cycles, utilisation, imbalance and energy counters.
//
// Composition (all rules in the unit headers):
//  1. every subtile: pairing = WSU table (tech.wsu_pairing and a Wsu given) or the default;
//     cycles from re_subtile_timing(); gradient statistics from summarize_gradients(). After
//     all look-ups the WSU records every subtile's completion order (ascending visited) for
//     the next iteration.
//  2. scheduler (streaming/static, REs first free at re.pipeline_fill_cycles); at each
//     subtile's BP start the hook merges its gradients (GradientMerger: GMU or atomics, in
//     time order); the RE retires the subtile at max(compute end, merge ingest end).
//  3. tile completion = latest merge end of its subtiles; tile contribution = union of its
//     subtiles' unique Gaussians; simulate_stage_buffer() gives per-Gaussian eviction times.
//  4. PE array on those arrival times (or all at rendering_end without RE/PE pipelining),
//     rendering_end = max(last RE retire, last merge end).
//  5. tracking: + merging tree and pose update after max(rendering_end, PE end).
//     total = that (tracking) or max(rendering_end, PE end) (mapping).
//  Utilisation of a unit = busy / (units x total). Workload imbalance: lane-idle fraction
//  inside subtiles = 1 - sum busy lane-cycles / sum total lane-cycles, and RE load spread =
//  (max - mean) / max of per-RE busy cycles.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rtgs/timing/energy.hpp"
#include "rtgs/timing/gmu.hpp"
#include "rtgs/timing/pe_model.hpp"
#include "rtgs/timing/pose_model.hpp"
#include "rtgs/timing/re_model.hpp"
#include "rtgs/timing/scheduler.hpp"
#include "rtgs/timing/stage_buffer.hpp"
#include "rtgs/timing/types.hpp"
#include "rtgs/timing/wsu.hpp"

namespace rtgs {
struct Config;
}

namespace rtgs::timing {

struct SubtileWorkload {
  std::uint32_t id = 0;             ///< global subtile id (WSU table key)
  std::uint32_t tile = 0;           ///< tile id (a tile's subtiles are consecutive)
  std::uint32_t index_in_tile = 0;  ///< row-major index inside the tile
  SubtileWork work;
  /// Per pixel, the Gaussian ids of its BP fragments (one gradient each), in BP order.
  std::vector<std::vector<std::uint32_t>> gradients;
};

struct IterationInput {
  std::vector<SubtileWorkload> subtiles;  ///< dispatch order: tiles ascending, subtiles row-major
  bool mapping = false;                   ///< mapping (Adam in the PEs, no pose) vs tracking
  /// Mapping view whose pose gradient the PEs also compute and the Merging Tree sums (keyframe
  /// pose refinement, FRAME_FLAGS bit 4); no pose update on the accelerator.
  bool pose_gradient = false;
  /// Optional: per tile of `subtiles` (in order), the sorted unique Gaussian ids of its merged
  /// gradients. Empty: formed as the union of the subtiles' GradientStats::unique_ids.
  std::vector<std::vector<std::uint32_t>> tile_gaussians;
};

struct TimingParams {
  ReParams re;
  WsuParams wsu;
  SchedulerParams sched;
  MergeParams merge;
  StageParams stage;
  PeParams pe;
  PoseParams pose;
  EnergyParams energy;
  OpTable ops;
  static TimingParams from_config(const Config& cfg);
};

struct UnitUtilisation {
  std::uint64_t busy = 0;      ///< unit-cycles
  std::uint64_t capacity = 0;  ///< units x total cycles
  std::uint64_t idle() const { return capacity > busy ? capacity - busy : 0; }
  double utilisation() const { return capacity == 0 ? 0.0 : double(busy) / double(capacity); }
};

struct IterationTiming {
  // Phase ends (cycles from the iteration start).
  Cycles re_pipeline_fill = 0;  ///< REs start here
  Cycles re_end = 0;            ///< last RE retire
  Cycles merge_end = 0;         ///< last merged gradient in the Stage Buffer / L2
  Cycles rendering_end = 0;     ///< max(re_end, merge_end)
  Cycles pe_start = 0, pe_end = 0;
  Cycles pose_end = 0;  ///< tracking only (= PE side end in mapping)
  Cycles total = 0;

  UnitUtilisation re, gmu, atomic, pe;
  std::uint64_t busy_lane_cycles = 0, total_lane_cycles = 0;
  double lane_idle_fraction = 0;  ///< 1 - busy/total lane-cycles inside subtiles
  double re_load_spread = 0;      ///< (max - mean) / max RE busy
  Cycles re_retire_stall_cycles = 0;

  std::uint64_t subtiles = 0, tiles = 0;
  WsuCounters wsu;  ///< this iteration's WSU activity
  MergeStats merge;
  StageBufferResult stage;
  PeResult pe_array;
  EnergyCounters energy;

  std::vector<SubtileTiming> subtile_timing;  ///< per input subtile
  std::vector<ScheduledSubtile> schedule;     ///< per input subtile
  std::vector<MergeTiming> merges;            ///< per input subtile
  std::vector<MergeRequest> merge_requests;   ///< per input subtile: the trace the merger saw
};

/// Times one iteration. `wsu` (optional) carries the pairing tables across iterations of a
/// frame; it is read and then updated (tables for the next iteration).
IterationTiming time_iteration(const TimingParams& p, const IterationInput& in, Wsu* wsu = nullptr);

/// summarize_gradients() of every subtile (independent of the configuration).
std::vector<GradientStats> gradient_stats(const IterationInput& in);
/// As above with precomputed gradient_stats(in) (`in.subtiles[k].gradients` is then unused),
/// for callers that time the same workload under several configurations.
IterationTiming time_iteration(const TimingParams& p, const IterationInput& in,
                               const std::vector<GradientStats>& stats, Wsu* wsu = nullptr);

/// The RE's operation counts of one subtile (the energy table in energy.hpp) added to `e`.
void count_re_energy(const TimingParams& p, const SubtileTiming& t, int pixels, OpCounts& e);

/// Joules of an iteration (energy counters with energy.*, static power over `total`).
EnergyReport iteration_energy(const TimingParams& p, const IterationTiming& t);

}  // namespace rtgs::timing
