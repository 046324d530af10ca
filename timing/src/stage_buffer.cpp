// Stage Buffer: Belady replacement over the tile-ordered access stream (see stage_buffer.hpp).
#include "rtgs/timing/stage_buffer.hpp"

#include <algorithm>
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

// Victim order as one integer: larger = evicted first (farther next use; on equal next use,
// i.e. both complete, the lower Gaussian id).
inline std::uint64_t victim_key(std::uint32_t next, std::uint32_t id) {
  return (std::uint64_t(next) << 32) | std::uint64_t(~id);
}

// Working arrays, kept between calls (one set per thread) to avoid reallocation.
struct Scratch {
  std::vector<std::uint32_t> dense_of, uniq, dense, next_use, last;
  std::vector<std::uint64_t> key, heap, pending;
  std::vector<char> resident, spilled;
  std::vector<Cycles> done_time;
  std::vector<std::uint32_t> completing;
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
  auto& key = sc.key;  // victim key of the resident entry (valid while resident)
  auto& done_time = sc.done_time;
  resident.assign(N, 0);
  spilled.assign(N, 0);
  key.assign(N, 0);
  done_time.assign(N, std::numeric_limits<Cycles>::min());
  // Victim heap (max key) with lazy deletion: an entry is current iff its Gaussian is resident
  // with that key (keys of one Gaussian differ across accesses: positions are unique; a
  // complete Gaussian is not accessed again). Pushes are batched in `pending` and only heaped
  // when a victim is needed, so a buffer that never fills pays no heap cost; the victim is the
  // same either way (the order among current entries is strict).
  auto& heap = sc.heap;
  auto& pending = sc.pending;
  heap.clear();
  pending.clear();
  auto dense_of_key = [&](std::uint64_t k) { return dense_of[~std::uint32_t(k)]; };
  auto current = [&](std::uint64_t k) {
    const std::uint32_t d = dense_of_key(k);
    return resident[d] && key[d] == k;
  };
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
    const Cycles completion = tiles[t].completion;
    const size_t end = pos + tiles[t].gaussians.size();
    for (; pos < end; ++pos) {
      const std::uint32_t d = dense[pos];
      done_time[d] = std::max(done_time[d], completion);
      if (resident[d]) {
        ++r.hits;
      } else {
        ++r.misses;
        if (spilled[d]) {
          spilled[d] = 0;
          ++r.refills;
          r.refill_bytes += p.entry_bytes;
        }
        if (!p.unlimited && occ >= p.capacity) {
          if (pending.size() > heap.size()) {  // rebuild, dropping stale entries
            heap.insert(heap.end(), pending.begin(), pending.end());
            pending.clear();
            heap.erase(std::remove_if(heap.begin(), heap.end(), [&](std::uint64_t k) { return !current(k); }),
                       heap.end());
            std::make_heap(heap.begin(), heap.end());
          } else {
            for (std::uint64_t k : pending) {
              heap.push_back(k);
              std::push_heap(heap.begin(), heap.end());
            }
            pending.clear();
          }
          for (;;) {
            std::pop_heap(heap.begin(), heap.end());
            const std::uint64_t k = heap.back();
            heap.pop_back();
            if (!current(k)) continue;  // stale
            const std::uint32_t v = dense_of_key(k);
            if ((k >> 32) == kNever) {
              evict_complete(v, tile);
            } else {
              resident[v] = 0;
              spilled[v] = 1;
              --occ;
              ++r.spills;
              r.spill_bytes += p.entry_bytes;
            }
            break;
          }
        }
        resident[d] = 1;
        ++occ;
        r.peak_occupancy = std::max(r.peak_occupancy, occ);
      }
      const std::uint32_t nu = next_use[pos];
      key[d] = victim_key(nu, uniq[d]);
      if (!p.unlimited) pending.push_back(key[d]);
      if (nu == kNever) completing.push_back(d);
    }
    r.occupancy_after_tile.push_back(occ);
    for (std::uint32_t d : completing)
      if (resident[d]) evict_complete(d, tile);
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
