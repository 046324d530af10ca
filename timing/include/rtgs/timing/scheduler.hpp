// Subtile scheduler: assigns the subtiles of an iteration (dispatch order = tiles in ascending
// id, subtiles row-major inside a tile) to the re.count Rendering Engines.
//
// Rules:
//  * tech.subtile_streaming on: each subtile goes to the earliest-free RE (ties -> lowest RE
//    id) and starts when that RE is free. No barriers.
//  * off (static): subtile s (index inside its tile) of a tile goes to RE (s mod re.count); each
//    RE runs its subtiles of the tile in dispatch order; the next tile starts on all REs only
//    when every RE has retired the current tile (a per-tile barrier).
//  * Every RE is first free at `start_time` (the iteration model passes
//    re.pipeline_fill_cycles, added once per iteration).
//  * A subtile occupies its RE for `cost` cycles. Optionally a hook is called, in simulated-
//    time order (ties: earlier hook events first, then lower RE id), at start + hook_offset
//    (e.g. the BP start) and returns the time the RE may retire the subtile (>= start + cost),
//    e.g. when the GMU has ingested its last gradient batch. Without a hook retire = start+cost.
//  * Discrete-event implementation with at most one pending event per RE: O(n log R).
//  * RE busy cycles = sum of the costs of its subtiles (retire stalls are not busy);
//    makespan = last retire; load spread = (max busy - mean busy) / max busy.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "rtgs/timing/types.hpp"

namespace rtgs {
struct Config;
}

namespace rtgs::timing {

struct SchedulerParams {
  int re_count = 16;
  bool streaming = true;  ///< tech.subtile_streaming
  Cycles start_time = 0;  ///< when every RE is first free
  /// start_time = re.pipeline_fill_cycles.
  static SchedulerParams from_config(const Config& cfg);
};

struct SubtileTask {
  std::uint32_t tile = 0;           ///< tile id (consecutive equal ids form one tile)
  std::uint32_t index_in_tile = 0;  ///< row-major subtile index inside the tile (static mapping)
  Cycles cost = 0;                  ///< RE cycles of the subtile
  Cycles hook_offset = 0;           ///< when the hook fires, relative to the start (<= cost)
};

struct ScheduledSubtile {
  int re = -1;
  Cycles start = 0;
  Cycles end = 0;     ///< start + cost
  Cycles retire = 0;  ///< when the RE became free again (>= end)
};

struct ScheduleResult {
  std::vector<ScheduledSubtile> subtiles;  ///< per task, in input order
  std::vector<Cycles> re_busy;             ///< per RE: sum of costs
  std::vector<std::uint32_t> re_subtiles;  ///< per RE: subtiles run
  Cycles makespan = 0;                     ///< last retire (start_time when there is no task)
  Cycles retire_stall_cycles = 0;          ///< sum over subtiles of (retire - end)
  double load_spread = 0.0;                ///< (max - mean) / max of re_busy (0 if all idle)
};

/// hook(task index, re, start, now = start + hook_offset) -> retire time (clamped to >= end).
using RetireHook = std::function<Cycles(std::size_t task, int re, Cycles start, Cycles now)>;

ScheduleResult schedule_subtiles(const SchedulerParams& p, const std::vector<SubtileTask>& tasks,
                                 const RetireHook& hook = {});

/// (max - mean) / max of a load vector (0 when max == 0).
double load_spread(const std::vector<Cycles>& load);

}  // namespace rtgs::timing
