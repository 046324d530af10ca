// The authors' analytic rendering-latency estimate (see analytic.hpp).
#include "rtgs/timing/analytic.hpp"

#include <algorithm>
#include <queue>
#include <stdexcept>

#include "rtgs/common/config.hpp"

namespace rtgs::timing {

AnalyticParams AnalyticParams::from_config(const Config& cfg) {
  AnalyticParams p;
  p.fill_cycles = cfg.re.pipeline_fill_cycles;
  p.per_fragment_cycles = double(cfg.re.alpha_cycles) + double(cfg.re.cov_pos_grad_cycles);
  const int per_edge = cfg.tile.size / cfg.tile.subtile;
  p.per_tile_cycles = double(cfg.re.subtile_overhead_cycles) * per_edge * per_edge;
  p.tile_pixels = double(cfg.tile.size) * cfg.tile.size;
  p.re_count = cfg.re.count;
  p.wsu = cfg.tech.wsu_pairing;
  return p;
}

double analytic_subtile_cost(const std::vector<std::uint32_t>& counts, bool wsu) {
  if (counts.empty()) return 0;
  if (!wsu) return *std::max_element(counts.begin(), counts.end());
  // Pair the sorted counts smallest with largest (a subtile's pixels: a small stack buffer).
  std::uint32_t local[64];
  std::vector<std::uint32_t> heap;
  const size_t n = counts.size();
  std::uint32_t* s = local;
  if (n > 64) {
    heap.assign(counts.begin(), counts.end());
    s = heap.data();
  } else {
    std::copy(counts.begin(), counts.end(), local);
  }
  std::sort(s, s + n);
  double cost = 0;
  for (size_t i = 0; i < n / 2; ++i) cost = std::max(cost, (double(s[i]) + double(s[n - 1 - i])) / 2.0);
  if (n % 2 == 1) cost = std::max(cost, double(s[n / 2]));
  return cost;
}

namespace {

template <class Get>
AnalyticResult rendering_cycles(const AnalyticParams& p, size_t n, Get counts, int width, int height,
                                int downsample) {
  if (p.re_count < 1 || downsample < 1 || width < 0 || height < 0)
    throw std::invalid_argument("analytic_rendering_cycles: bad parameters");
  AnalyticResult r;
  r.re_load.assign(static_cast<size_t>(p.re_count), 0.0);
  using Item = std::pair<double, int>;  // (load, re): min-heap -> least loaded, lowest id
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  for (int i = 0; i < p.re_count; ++i) heap.push({0.0, i});
  for (size_t k = 0; k < n; ++k) {
    auto [load, re] = heap.top();
    heap.pop();
    load += analytic_subtile_cost(counts(k), p.wsu);
    r.re_load[static_cast<size_t>(re)] = load;
    heap.push({load, re});
  }
  r.max_re_load = *std::max_element(r.re_load.begin(), r.re_load.end());
  r.tiles = double(width) * double(height) / (double(downsample) * downsample * p.tile_pixels);
  r.cycles = p.fill_cycles + r.max_re_load * p.per_fragment_cycles + p.per_tile_cycles * r.tiles;
  return r;
}

}  // namespace

AnalyticResult analytic_rendering_cycles(const AnalyticParams& p,
                                         const std::vector<std::vector<std::uint32_t>>& subtiles, int width,
                                         int height, int downsample) {
  return rendering_cycles(
      p, subtiles.size(), [&](size_t k) -> const std::vector<std::uint32_t>& { return subtiles[k]; }, width, height,
      downsample);
}

AnalyticResult analytic_rendering_cycles(const AnalyticParams& p,
                                         const std::vector<const std::vector<std::uint32_t>*>& subtiles, int width,
                                         int height, int downsample) {
  return rendering_cycles(
      p, subtiles.size(), [&](size_t k) -> const std::vector<std::uint32_t>& { return *subtiles[k]; }, width,
      height, downsample);
}

}  // namespace rtgs::timing
