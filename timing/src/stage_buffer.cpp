// Stage Buffer: Belady replacement over the tile-ordered access stream (see stage_buffer.hpp).
#include "rtgs/timing/stage_buffer.hpp"

#include <algorithm>
#include <limits>
#include <queue>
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

  // Flatten and densify the ids.
  std::vector<std::uint32_t> ids;
  for (const auto& t : tiles) ids.insert(ids.end(), t.gaussians.begin(), t.gaussians.end());
  const size_t A = ids.size();
  std::vector<std::uint32_t> uniq = ids;
  std::sort(uniq.begin(), uniq.end());
  uniq.erase(std::unique(uniq.begin(), uniq.end()), uniq.end());
  std::vector<std::uint32_t> dense(A);
  for (size_t i = 0; i < A; ++i)
    dense[i] = static_cast<std::uint32_t>(std::lower_bound(uniq.begin(), uniq.end(), ids[i]) - uniq.begin());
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
  std::priority_queue<HeapEntry, std::vector<HeapEntry>, Before> heap;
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
          for (;;) {
            const HeapEntry v = heap.top();
            heap.pop();
            if (!resident[v.dense] || version[v.dense] != v.version) continue;  // stale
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
      if (!p.unlimited) heap.push({key[d], uniq[d], d, version[d]});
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
