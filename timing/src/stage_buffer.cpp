// Stage Buffer: Belady replacement over the tile-ordered access stream (see stage_buffer.hpp).
#include "rtgs/timing/stage_buffer.hpp"

#include <algorithm>
#include <functional>
#include <limits>
#include <stdexcept>

#include "rtgs/common/config.hpp"

namespace rtgs::timing {

StageParams StageParams::from_config(const Config& cfg) {
  StageParams p;
  p.entry_bytes = static_cast<std::uint32_t>(cfg.stage.entry_bytes);
  p.capacity = static_cast<std::uint32_t>(std::int64_t{cfg.stage.size_kb} * 1024 / cfg.stage.entry_bytes);
  p.unlimited = !cfg.tech.gmu;
  return p;
}

namespace {
constexpr std::uint32_t kNever = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Set of access positions with find-max: 64-ary levels of bit words (level 0: one bit per
// position), a word's bit in the level above set iff the word is non-zero.
class PositionSet {
 public:
  void reset(size_t n) {  // reuses the levels' storage between calls
    size_t words = (n + 63) / 64, used = 0;
    do {
      if (levels_.size() <= used) levels_.emplace_back();
      levels_[used].assign(std::max<size_t>(words, 1), 0);
      words = (words + 63) / 64;
    } while (levels_[used++].size() > 1);
    levels_.resize(used);
  }
  void insert(size_t i) {
    for (auto& lv : levels_) {
      const bool was_empty = lv[i / 64] == 0;
      lv[i / 64] |= std::uint64_t{1} << (i % 64);
      if (!was_empty) return;
      i /= 64;
    }
  }
  void erase(size_t i) {
    for (auto& lv : levels_) {
      lv[i / 64] &= ~(std::uint64_t{1} << (i % 64));
      if (lv[i / 64] != 0) return;
      i /= 64;
    }
  }
  /// Largest member (the set must not be empty).
  size_t max() const {
    size_t i = 0;
    for (size_t l = levels_.size(); l-- > 0;) i = i * 64 + size_t(63 - __builtin_clzll(levels_[l][i]));
    return i;
  }
  bool empty() const { return levels_.back()[0] == 0; }

 private:
  std::vector<std::vector<std::uint64_t>> levels_;
};

// Working arrays, kept between calls (one set per thread) to avoid reallocation.
struct Scratch {
  std::vector<std::uint32_t> dense_of, uniq, dense, next_use, last;
  std::vector<char> resident, spilled;
  std::vector<Cycles> done_time;
  std::vector<std::uint32_t> completing;
  std::vector<std::uint32_t> complete_heap;  // resident complete entries of the current tile
  PositionSet future;                        // next-use positions of the other resident entries
};
}  // namespace

StageBufferResult simulate_stage_buffer(const StageParams& p, const std::vector<TileContribution>& tiles) {
  if (!p.unlimited && p.capacity == 0) throw std::invalid_argument("stage buffer: capacity must be >= 1");
  StageBufferResult r;
  thread_local Scratch sc;

  // Flatten and densify the ids (dense index = order of first access).
  size_t A = 0;
  std::uint32_t max_id = 0;
  for (const auto& t : tiles) {
    A += t.gaussians.size();
    for (std::uint32_t id : t.gaussians) max_id = std::max(max_id, id);
  }
  if (A >= kNever) throw std::invalid_argument("stage buffer: too many accesses");
  auto& dense_of = sc.dense_of;
  auto& uniq = sc.uniq;
  auto& dense = sc.dense;
  dense_of.assign(A == 0 ? 0 : size_t(max_id) + 1, kNone);
  uniq.clear();
  dense.clear();
  dense.reserve(A);
  for (const auto& t : tiles)
    for (std::uint32_t id : t.gaussians) {
      if (dense_of[id] == kNone) {
        dense_of[id] = static_cast<std::uint32_t>(uniq.size());
        uniq.push_back(id);
      }
      dense.push_back(dense_of[id]);
    }
  const size_t N = uniq.size();

  // Next use (access position) of every access.
  auto& next_use = sc.next_use;
  next_use.assign(A, kNever);
  {
    auto& last = sc.last;
    last.assign(N, kNever);
    for (size_t i = A; i-- > 0;) {
      next_use[i] = last[dense[i]];
      last[dense[i]] = static_cast<std::uint32_t>(i);
    }
  }

  auto& resident = sc.resident;
  auto& spilled = sc.spilled;
  auto& done_time = sc.done_time;
  resident.assign(N, 0);
  spilled.assign(N, 0);
  done_time.assign(N, std::numeric_limits<Cycles>::min());
  // Victim choice (Belady): a resident entry is either complete in the current tile (no next
  // use; these go first, the lowest Gaussian id first: a min-heap on the id) or waits for its
  // next use position (`future`; the farthest is the largest member). Positions are unique,
  // and a position's Gaussian is dense[position], so the set needs no payload.
  auto& heap = sc.complete_heap;
  heap.clear();
  auto& future = sc.future;
  if (!p.unlimited) future.reset(A);
  const auto heap_after = [&](std::uint32_t a, std::uint32_t b) { return uniq[a] > uniq[b]; };
  std::uint32_t occ = 0;
  r.evictions.reserve(N);
  r.occupancy_after_tile.reserve(tiles.size());

  auto evict_complete = [&](std::uint32_t d, std::uint32_t tile) {
    r.evictions.push_back({uniq[d], done_time[d], tile});
    resident[d] = 0;
    --occ;
  };

  auto& completing = sc.completing;
  size_t pos = 0;
  for (size_t t = 0; t < tiles.size(); ++t) {
    const auto tile = static_cast<std::uint32_t>(t);
    completing.clear();
    // A tile list in ascending id order (the usual input) completes its entries in ascending id
    // order, so the lowest-id complete entry is the oldest one still there: a FIFO (head index
    // into `heap`) instead of the heap.
    const auto& g = tiles[t].gaussians;
    const bool fifo = std::adjacent_find(g.begin(), g.end(), std::greater_equal<std::uint32_t>()) == g.end();
    size_t head = 0;
    const Cycles completion = tiles[t].completion;
    const size_t end = pos + tiles[t].gaussians.size();
    for (; pos < end; ++pos) {
      const std::uint32_t d = dense[pos];
      done_time[d] = std::max(done_time[d], completion);
      if (resident[d]) {
        ++r.hits;
        if (!p.unlimited) future.erase(pos);  // its key was this position
      } else {
        ++r.misses;
        if (spilled[d]) {
          spilled[d] = 0;
          ++r.refills;
          r.refill_bytes += p.entry_bytes;
        }
        if (!p.unlimited && occ >= p.capacity) {
          if (fifo && head < heap.size()) {
            evict_complete(heap[head++], tile);
          } else if (!fifo && !heap.empty()) {
            std::pop_heap(heap.begin(), heap.end(), heap_after);
            const std::uint32_t v = heap.back();
            heap.pop_back();
            evict_complete(v, tile);
          } else {
            const size_t at = future.max();
            future.erase(at);
            const std::uint32_t v = dense[at];
            resident[v] = 0;
            spilled[v] = 1;
            --occ;
            ++r.spills;
            r.spill_bytes += p.entry_bytes;
          }
        }
        resident[d] = 1;
        ++occ;
        r.peak_occupancy = std::max(r.peak_occupancy, occ);
      }
      const std::uint32_t nu = next_use[pos];
      if (nu == kNever) {
        completing.push_back(d);
        if (!p.unlimited) {
          heap.push_back(d);
          if (!fifo) std::push_heap(heap.begin(), heap.end(), heap_after);
        }
      } else if (!p.unlimited) {
        future.insert(nu);
      }
    }
    r.occupancy_after_tile.push_back(occ);
    for (std::uint32_t d : completing)
      if (resident[d]) evict_complete(d, tile);
    heap.clear();  // every complete entry of the tile has left
  }
  r.accesses = A;
  r.completions = r.evictions.size();
  if (!r.occupancy_after_tile.empty()) {
    long double s = 0;
    for (auto o : r.occupancy_after_tile) s += o;
    r.mean_occupancy = static_cast<double>(s / static_cast<long double>(r.occupancy_after_tile.size()));
  }
  return r;
}

}  // namespace rtgs::timing
