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
constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();

struct HeapEntry {
  std::uint64_t next;  // next use position (kNever: complete)
  std::uint32_t id;    // original Gaussian id (tie-break: lower first)
  std::uint32_t dense;
  std::uint32_t version;
};
struct Before {  // max-heap on next, then lower id on top
  bool operator()(const HeapEntry& x, const HeapEntry& y) const {
    if (x.next != y.next) return x.next < y.next;
    return x.id > y.id;
  }
};
}  // namespace

StageBufferResult simulate_stage_buffer(const StageParams& p, const std::vector<TileContribution>& tiles) {
  if (!p.unlimited && p.capacity == 0) throw std::invalid_argument("stage buffer: capacity must be >= 1");
  StageBufferResult r;

  // Flatten and densify the ids (dense index = order of first access).
  size_t A = 0;
  std::uint32_t max_id = 0;
  for (const auto& t : tiles) {
    A += t.gaussians.size();
    for (std::uint32_t id : t.gaussians) max_id = std::max(max_id, id);
  }
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> dense_of(A == 0 ? 0 : size_t(max_id) + 1, kNone);
  std::vector<std::uint32_t> uniq;  // dense index -> id
  std::vector<std::uint32_t> dense;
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

  // Next use of every access.
  std::vector<std::uint64_t> next_use(A, kNever);
  {
    std::vector<std::uint64_t> last(N, kNever);
    for (size_t i = A; i-- > 0;) {
      next_use[i] = last[dense[i]];
      last[dense[i]] = i;
    }
  }

  std::vector<char> resident(N, 0), spilled(N, 0);
  std::vector<std::uint64_t> key(N, kNever);
  std::vector<std::uint32_t> version(N, 0);
  std::vector<Cycles> done_time(N, std::numeric_limits<Cycles>::min());
  // Victim heap (max next use) with lazy deletion; pushes are batched in `pending` and only
  // heaped when a victim is needed, so a buffer that never fills pays no heap cost. The
  // victim is the same either way: among valid entries (one per resident Gaussian) the order
  // (next, id) is strict.
  std::vector<HeapEntry> heap, pending;
  const Before before;
  auto valid = [&](const HeapEntry& v) { return resident[v.dense] && version[v.dense] == v.version; };
  std::uint32_t occ = 0;
  r.evictions.reserve(N);
  r.occupancy_after_tile.reserve(tiles.size());

  auto evict_complete = [&](std::uint32_t d, std::uint32_t tile) {
    r.evictions.push_back({uniq[d], done_time[d], tile});
    resident[d] = 0;
    ++version[d];
    --occ;
  };

  std::vector<std::uint32_t> completing;
  size_t pos = 0;
  for (size_t t = 0; t < tiles.size(); ++t) {
    const auto tile = static_cast<std::uint32_t>(t);
    completing.clear();
    for (size_t k = 0; k < tiles[t].gaussians.size(); ++k, ++pos) {
      const std::uint32_t d = dense[pos];
      done_time[d] = std::max(done_time[d], tiles[t].completion);
      ++r.accesses;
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
            for (const auto& v : pending) heap.push_back(v);
            pending.clear();
            heap.erase(std::remove_if(heap.begin(), heap.end(), [&](const HeapEntry& v) { return !valid(v); }),
                       heap.end());
            std::make_heap(heap.begin(), heap.end(), before);
          } else {
            for (const auto& v : pending) {
              heap.push_back(v);
              std::push_heap(heap.begin(), heap.end(), before);
            }
            pending.clear();
          }
          for (;;) {
            std::pop_heap(heap.begin(), heap.end(), before);
            const HeapEntry v = heap.back();
            heap.pop_back();
            if (!valid(v)) continue;  // stale
            if (v.next == kNever) {
              evict_complete(v.dense, tile);
            } else {
              resident[v.dense] = 0;
              ++version[v.dense];
              spilled[v.dense] = 1;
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
      key[d] = next_use[pos];
      ++version[d];
      if (!p.unlimited) pending.push_back({key[d], uniq[d], d, version[d]});
      if (key[d] == kNever) completing.push_back(d);
    }
    r.occupancy_after_tile.push_back(occ);
    for (std::uint32_t d : completing)
      if (resident[d]) evict_complete(d, tile);
  }
  r.completions = r.evictions.size();
  if (!r.occupancy_after_tile.empty()) {
    long double s = 0;
    for (auto o : r.occupancy_after_tile) s += o;
    r.mean_occupancy = static_cast<double>(s / static_cast<long double>(r.occupancy_after_tile.size()));
  }
  return r;
}

}  // namespace rtgs::timing
