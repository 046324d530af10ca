// Workload Scheduling Unit (WSU): per-subtile heavy-light pixel pairing learnt from the
// previous iteration (paper, Sec. "Rendering Engine", Workload Scheduling Unit).
//
// Rules:
//  * record(subtile, completion order) builds the configuration table used by the NEXT
//    iteration for that subtile: the first half of the pixels to complete (the light ones) are
//    pushed into a FIFO (wsu.fifo_depth = 8), the second half (the heavy ones) into a LIFO
//    (wsu.lifo_depth = 8), both in ascending completion time. Popping both together gives the
//    pairs (lightest, heaviest), (2nd lightest, 2nd heaviest), ..., i.e. for order c[0..15]:
//    (c0,c15), (c1,c14), ..., (c7,c8). With an odd pixel count the median pixel (first pushed
//    into the LIFO, popped last) stays unpaired. Half the pixel count must fit into each queue
//    (std::invalid_argument otherwise).
//  * Completion order = ascending forward finish time. This model uses ascending visited
//    count with ties broken by pixel id (completion_order(visited)); re_forward_finish() gives
//    finish times if a caller wants the order under the current pairing instead.
//  * pairs(subtile) returns the recorded table, or the default (2k, 2k+1) pairing while none
//    exists (first iteration of a frame). reset() at frame start forgets every table.
//  * Tables are keyed by the caller's subtile id (any 32-bit value); record() overwrites.
#pragma once

#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "rtgs/timing/re_model.hpp"

namespace rtgs {
struct Config;
}

namespace rtgs::timing {

struct WsuParams {
  int fifo_depth = 8;
  int lifo_depth = 8;
  static WsuParams from_config(const Config& cfg);
};

struct WsuCounters {
  std::uint64_t tables_written = 0;   ///< record() calls
  std::uint64_t pairs_used = 0;       ///< pairs handed out from recorded tables
  std::uint64_t served_table = 0;     ///< pairs() calls answered with a recorded table
  std::uint64_t served_default = 0;   ///< pairs() calls answered with the default pairing
};

/// Pixel ids 0..n-1 sorted by ascending key, ties by ascending id (stable, deterministic).
std::vector<int> completion_order(const std::vector<std::uint32_t>& key);
std::vector<int> completion_order(const std::vector<Cycles>& key);

/// FIFO/LIFO pairing of a completion order (the table record() stores).
Pairing pairing_from_completion_order(const std::vector<int>& order, const WsuParams& p = {});

class Wsu {
 public:
  explicit Wsu(const WsuParams& p = {}) : p_(p) {}

  /// Frame start: forget all tables (counters are kept; see reset_counters()).
  void reset() {
    std::fill(has_.begin(), has_.end(), 0);
    count_ = 0;
  }
  void reset_counters() { c_ = {}; }

  /// Build the table for the next iteration of `subtile` from this iteration's completion order
  /// (a permutation of 0..n-1). Throws std::invalid_argument for a non-permutation.
  void record(std::uint32_t subtile, const std::vector<int>& order);
  /// record(subtile, completion_order(key)) without the intermediate vectors.
  void record_completion(std::uint32_t subtile, const std::vector<std::uint32_t>& key);

  /// The pairing to use for `subtile` with n_pixels pixels (counts a table or default serve).
  /// A recorded table for a different pixel count is ignored (default served).
  const Pairing& pairs(std::uint32_t subtile, int n_pixels = 16);

  /// The recorded table, or nullptr (no counting).
  const Pairing* table(std::uint32_t subtile) const;

  const WsuCounters& counters() const { return c_; }
  std::size_t tables() const { return count_; }

 private:
  WsuParams p_;
  // Tables indexed by subtile id (ids are dense: tile * subtiles per tile + index); has_ marks
  // the recorded ones (storage kept across reset()).
  std::vector<Pairing> tables_;
  std::vector<std::uint8_t> has_;
  std::size_t count_ = 0;
  Pairing& slot(std::uint32_t subtile);
  Pairing default_;
  int default_n_ = -1;
  std::vector<int> order_;  // record_completion's scratch
  Pairing scratch_;         // the table being built (swapped in when valid)
  WsuCounters c_;
};

}  // namespace rtgs::timing
