// Tile-Gaussian intersection list, (tile, depth) sort and per-tile ranges (Step 2 sorting,
// math doc §4: GD duplicateWithKeys / radix sort / identifyTileRanges).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <stdexcept>

#include "rtgs/golden/parallel.hpp"
#include "rtgs/golden/rasterizer.hpp"

namespace rtgs::golden {

size_t TileBins::max_tile_count() const {
  size_t m = 0;
  for (int t = 0; t < num_tiles(); ++t) m = std::max<size_t>(m, count(t));
  return m;
}

namespace {

/// Unsigned key with the same order as the floating-point value (total order, -0 < +0).
inline uint32_t order_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}
inline uint64_t order_bits(double d) {
  uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return (u & 0x8000000000000000ull) ? ~u : (u | 0x8000000000000000ull);
}

/// Stable LSD radix sort of (key, value) pairs, 8 bits per pass; passes where every key has
/// the same digit are skipped.
template <class K> void radix_sort_pairs(std::vector<K>& key, std::vector<uint32_t>& val) {
  const size_t n = key.size();
  std::vector<K> k2(n);
  std::vector<uint32_t> v2(n);
  for (unsigned shift = 0; shift < 8 * sizeof(K); shift += 8) {
    size_t hist[256] = {0};
    for (size_t i = 0; i < n; ++i) ++hist[(key[i] >> shift) & 0xffu];
    bool trivial = false;
    for (size_t b = 0; b < 256; ++b)
      if (hist[b] == n) trivial = true;
    if (trivial) continue;
    size_t sum = 0;
    for (size_t b = 0; b < 256; ++b) { const size_t c = hist[b]; hist[b] = sum; sum += c; }
    for (size_t i = 0; i < n; ++i) {
      const size_t d = hist[(key[i] >> shift) & 0xffu]++;
      k2[d] = key[i];
      v2[d] = val[i];
    }
    key.swap(k2);
    val.swap(v2);
  }
}

template <class S> void check_grid(const Projected<S>& p, const Camera<S>& cam, const RasterSettings& s) {
  s.validate();
  if (p.width != cam.width || p.height != cam.height || p.tile != s.tile ||
      p.grid_x != (cam.width + s.tile - 1) / s.tile || p.grid_y != (cam.height + s.tile - 1) / s.tile)
    throw std::invalid_argument("bin: projected data does not match camera / settings");
}

}  // namespace

template <class S> TileKeys emit_tile_keys(const Projected<S>& p) {
  const size_t n = p.size();
  TileKeys out;
  const uint64_t total = p.num_intersections();
  out.key.resize(total);
  out.value.resize(total);
  size_t off = 0;
  for (size_t i = 0; i < n; ++i) {
    if (p.radius[i] <= 0 || p.tiles_touched[i] == 0) continue;
    const float df = float(p.depth[i]);
    uint32_t bits;
    std::memcpy(&bits, &df, sizeof bits);
    const int* r = &p.rect[4 * i];
    for (int ty = r[1]; ty < r[3]; ++ty)
      for (int tx = r[0]; tx < r[2]; ++tx) {
        out.key[off] = (uint64_t(uint32_t(ty * p.grid_x + tx)) << 32) | uint64_t(bits);
        out.value[off] = uint32_t(i);
        ++off;
      }
  }
  return out;
}

TileBins bins_from_sorted_keys(const TileKeys& sorted, int grid_x, int grid_y, int tile) {
  TileBins b;
  b.tile = tile;
  b.grid_x = grid_x;
  b.grid_y = grid_y;
  b.gaussian = sorted.value;
  b.range.assign(2 * size_t(grid_x) * size_t(grid_y), 0);
  const size_t L = sorted.key.size();
  for (size_t idx = 0; idx < L; ++idx) {
    const uint32_t cur = uint32_t(sorted.key[idx] >> 32);
    if (cur >= uint32_t(grid_x * grid_y)) throw std::invalid_argument("bins_from_sorted_keys: tile id out of range");
    if (idx == 0) {
      b.range[2 * size_t(cur)] = 0;
    } else {
      const uint32_t prev = uint32_t(sorted.key[idx - 1] >> 32);
      if (cur != prev) {
        b.range[2 * size_t(prev) + 1] = uint32_t(idx);
        b.range[2 * size_t(cur)] = uint32_t(idx);
      }
    }
    if (idx == L - 1) b.range[2 * size_t(cur) + 1] = uint32_t(L);
  }
  return b;
}

template <class S> TileBins bin(const Projected<S>& p, const Camera<S>& cam, const RasterSettings& s) {
  check_grid(p, cam, s);
  const size_t n = p.size();
  TileBins b;
  b.tile = p.tile;
  b.grid_x = p.grid_x;
  b.grid_y = p.grid_y;
  const size_t ntiles = size_t(b.num_tiles());

  // Visible Gaussians sorted by depth; LSD radix sort is stable and the input is in ascending
  // id order, so equal depths keep ascending Gaussian id (GD's tie order).
  using Key = std::conditional_t<sizeof(S) == 4, uint32_t, uint64_t>;
  std::vector<uint32_t> order;
  std::vector<Key> key;
  order.reserve(n);
  key.reserve(n);
  std::vector<uint32_t> cnt(ntiles + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    if (p.radius[i] <= 0 || p.tiles_touched[i] == 0) continue;
    order.push_back(uint32_t(i));
    key.push_back(Key(order_bits(p.depth[i])));
    const int* r = &p.rect[4 * i];
    for (int ty = r[1]; ty < r[3]; ++ty)
      for (int tx = r[0]; tx < r[2]; ++tx) ++cnt[size_t(ty) * size_t(b.grid_x) + size_t(tx)];
  }
  radix_sort_pairs(key, order);

  // Counting sort by tile of the depth-ordered emission: every tile list comes out in
  // (depth, id) order, i.e. the stable (tile, depth) order of GD's radix sort.
  std::vector<uint64_t> start(ntiles + 1, 0);
  for (size_t t = 0; t < ntiles; ++t) start[t + 1] = start[t] + cnt[t];
  const uint64_t total = start[ntiles];
  if (total > uint64_t(UINT32_MAX)) throw std::length_error("bin: too many tile-Gaussian intersections");
  b.gaussian.resize(size_t(total));
  std::vector<uint32_t> pos(ntiles);
  for (size_t t = 0; t < ntiles; ++t) pos[t] = uint32_t(start[t]);
  for (uint32_t g : order) {
    const int* r = &p.rect[4 * size_t(g)];
    for (int ty = r[1]; ty < r[3]; ++ty)
      for (int tx = r[0]; tx < r[2]; ++tx) b.gaussian[pos[size_t(ty) * size_t(b.grid_x) + size_t(tx)]++] = g;
  }
  b.range.assign(2 * ntiles, 0);
  for (size_t t = 0; t < ntiles; ++t)
    if (cnt[t]) {
      b.range[2 * t] = uint32_t(start[t]);
      b.range[2 * t + 1] = uint32_t(start[t + 1]);
    }
  return b;
}

template <class S> SubtileBins bin_subtiles(const Projected<S>& p, const TileBins& b, const RasterSettings& s) {
  s.validate();
  std::vector<PackedSplat<S>> packed;
  pack_splats(p, s, packed);
  const int T = b.tile, ST = s.subtile, per = T / ST, spt = per * per;
  const size_t ntiles = size_t(b.num_tiles());
  if (per > 64) throw std::invalid_argument("bin_subtiles: more than 64 subtiles per tile edge");
  SubtileBins sb;
  sb.per_tile = spt;
  // Per tile (in parallel): the exact box test is separable, so each entry gets a mask of the
  // subtile columns and one of the rows its box overlaps, and goes to the lists of their
  // product, in list order. Then concatenated in (tile, subtile) order.
  std::vector<std::vector<uint32_t>> lists(ntiles);
  std::vector<uint32_t> counts(ntiles * size_t(spt), 0);
  parallel_for(std::max(1, s.threads), ntiles, [&](size_t t, int) {
    thread_local std::vector<std::vector<uint32_t>> per_sub;
    per_sub.resize(size_t(spt));
    for (auto& l : per_sub) l.clear();
    const int tx0 = int(t % size_t(b.grid_x)) * T, ty0 = int(t / size_t(b.grid_x)) * T;
    // Each column's (row's) pixel range inside the image; columns past the edge have none.
    S cx0[64], cx1[64], cy0[64], cy1[64];  // per <= 64 (checked above)
    int ncol = 0, nrow = 0;
    for (int k = 0; k < per && tx0 + k * ST < p.width; ++k, ++ncol) {
      cx0[k] = S(tx0 + k * ST);
      cx1[k] = S(std::min(tx0 + (k + 1) * ST, p.width) - 1);
    }
    for (int k = 0; k < per && ty0 + k * ST < p.height; ++k, ++nrow) {
      cy0[k] = S(ty0 + k * ST);
      cy1[k] = S(std::min(ty0 + (k + 1) * ST, p.height) - 1);
    }
    for (uint32_t k = b.begin(int(t)); k < b.end(int(t)); ++k) {
      const PackedSplat<S>& e = packed[b.gaussian[k]];
      if (!(e.ex >= S(0)) || !(e.ey >= S(0))) continue;  // never reaches alpha_min (or NaN)
      const S xl = e.u - e.ex, xh = e.u + e.ex, yl = e.v - e.ey, yh = e.v + e.ey;
      uint64_t cols = 0, rows = 0;
      for (int c = 0; c < ncol; ++c) cols |= uint64_t((xh >= cx0[c]) & (xl <= cx1[c])) << c;
      for (int r = 0; r < nrow; ++r) rows |= uint64_t((yh >= cy0[r]) & (yl <= cy1[r])) << r;
      if (cols == 0) continue;
      for (uint64_t rb = rows; rb; rb &= rb - 1) {
        const int r = __builtin_ctzll(rb);
        for (uint64_t cb = cols; cb; cb &= cb - 1) per_sub[size_t(r * per + __builtin_ctzll(cb))].push_back(b.gaussian[k]);
      }
    }
    auto& out = lists[t];
    out.clear();
    for (int st = 0; st < spt; ++st) {
      out.insert(out.end(), per_sub[size_t(st)].begin(), per_sub[size_t(st)].end());
      counts[t * size_t(spt) + size_t(st)] = uint32_t(per_sub[size_t(st)].size());
    }
  });
  sb.range.assign(ntiles * size_t(spt) + 1, 0);
  uint64_t total = 0;
  for (size_t t = 0; t < ntiles; ++t) {
    for (int st = 0; st < spt; ++st) {
      sb.range[t * size_t(spt) + size_t(st)] = uint32_t(total);
      total += counts[t * size_t(spt) + size_t(st)];
    }
    sb.tests += b.count(int(t));
  }
  if (total > uint64_t(UINT32_MAX)) throw std::length_error("bin_subtiles: too many subtile-Gaussian intersections");
  sb.range.back() = uint32_t(total);
  sb.gaussian.reserve(size_t(total));
  for (auto& l : lists) sb.gaussian.insert(sb.gaussian.end(), l.begin(), l.end());
  return sb;
}

#define RTGS_BIN_INSTANTIATE(S)                               \
  template TileKeys emit_tile_keys<S>(const Projected<S>&);   \
  template TileBins bin<S>(const Projected<S>&, const Camera<S>&, const RasterSettings&); \
  template SubtileBins bin_subtiles<S>(const Projected<S>&, const TileBins&, const RasterSettings&);
RTGS_BIN_INSTANTIATE(float)
RTGS_BIN_INSTANTIATE(double)
#undef RTGS_BIN_INSTANTIATE

}  // namespace rtgs::golden
