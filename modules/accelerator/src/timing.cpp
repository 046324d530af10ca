// The units' work description of an iteration: the functional forward pass's per-pixel
// workload (fragments visited / blended / walked by BP, per-pixel gradient ranges), where each
// subtile's data lives, and the sampled cross-checks against the whole-iteration estimate.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "rtgs/modules/accelerator.hpp"

#include "rtgs/firmware/device_blocks.hpp"
#include "rtgs/common/host_profile.hpp"
#include "rtgs/golden/parallel.hpp"
#include "rtgs/timing/analytic.hpp"

namespace rtgs::modules {

namespace {
uint64_t align64(uint64_t a) { return (a + 63) & ~uint64_t(63); }
}  // namespace

void Accelerator::workload(const FrameDescriptor& d, const timing::TimingParams& P, int threads) {
  using Rule = timing::ReParams::Fragments;
  const Rule rule = P.re.fragments;
  const bool sub_lists = rule != Rule::kTileList;
  if (sub_lists && (block_.sub.empty() || fwd_.sub_visited.size() != fwd_.visited.size()))
    throw std::runtime_error(fmt::format("re.fragment_rule {} needs the SMs' subtile lists in the projected block (none there)",
                                         cfg_.re.fragment_rule));
  std::vector<SubtileWorkload>& subs = subtiles_;
  std::vector<timing::GradientStats>& stats = last_stats_;
  const int W = fwd_.width, H = fwd_.height, T = rs_.tile, ST = rs_.subtile;
  const int per_row = T / ST, per_tile = per_row * per_row;
  const auto& bins = block_.bins;
  // The subtiles with at least one pixel in the image, in dispatch order; tile_first[i] is the
  // first subtile of the i-th tile that has any. The layout (and the buffers' capacity) is kept
  // between iterations of the same image size.
  auto& tile_first = layout_tile_first_;
  const bool same_layout = layout_w_ == W && layout_h_ == H && layout_grid_x_ == bins.grid_x &&
                           layout_tiles_ == bins.num_tiles() && !tile_first.empty() &&
                           tile_first.back() == subs.size();
  if (!same_layout) {
    subs.clear();
    tile_first.clear();
    layout_w_ = W;
    layout_h_ = H;
    layout_grid_x_ = bins.grid_x;
    layout_tiles_ = bins.num_tiles();
  }
  for (int t = 0; t < bins.num_tiles() && !same_layout; ++t) {
    const int tx0 = (t % bins.grid_x) * T, ty0 = (t / bins.grid_x) * T;
    bool any = false;
    for (int s = 0; s < per_tile; ++s) {
      const int sx0 = tx0 + (s % per_row) * ST, sy0 = ty0 + (s / per_row) * ST;
      if (sx0 >= W || sy0 >= H) continue;
      if (!any) tile_first.push_back(subs.size());
      any = true;
      SubtileWorkload sw;
      sw.tile = uint32_t(t);
      sw.index_in_tile = uint32_t(s);
      sw.id = uint32_t(t * per_tile + s);
      subs.push_back(std::move(sw));
    }
  }
  if (!same_layout) {
    tile_first.push_back(subs.size());
    ++obs_layout_;  // (the observation reads' pieces follow the layout)
  }
  const size_t tiles = tile_first.size() - 1;
  stats.assign(subs.size(), timing::GradientStats{});
  if (d.render_only) {
    tile_gaussians_.clear();
  } else {
    tile_gaussians_.resize(tiles);
    for (auto& v : tile_gaussians_) v.clear();
  }
  const size_t n = size_t(ST) * size_t(ST);
  const size_t n_gauss_words = (block_.proj.radius.size() + 63) / 64;
  const auto lay = firmware::projected_layout(block_.proj.radius.size(), bins.gaussian.size(), size_t(bins.num_tiles()),
                                              block_.sub.range.size(), block_.sub.gaussian.size());
  const uint64_t records_addr = d.gauss_addr + lay.records, list_addr = d.gauss_addr + lay.list;
  const uint64_t sub_list_addr = d.gauss_addr + lay.sub_list;
  const uint64_t line_bytes = uint64_t(cfg_.gcache.line_bytes);
  const uint32_t record_bytes = firmware::kProjRecordBytes;
  // One fetch stream per tile (its subtiles walk prefixes of its list) or per subtile (its own list).
  const size_t streams = sub_lists ? subs.size() : tiles;
  tile_pieces_.resize(streams);
  tile_piece_end_.resize(streams);
  tile_piece_sum_.resize(streams);
  sub_walk_.assign(subs.size(), 0);
  footprint_tests_.assign(subs.size(), 0);
  golden::parallel_for(threads, tiles, [&](size_t i, int) {
    const int t = int(subs[tile_first[i]].tile);
    const uint32_t* list = bins.gaussian.data() + bins.begin(t);
    // Coverage of the tile list by all of the tile's gradients (difference array), for the
    // tile's unique Gaussians (Stage Buffer input).
    thread_local std::vector<int32_t> cover;
    cover.assign(size_t(bins.end(t) - bins.begin(t)) + 1, 0);
    for (size_t k = tile_first[i]; k < tile_first[i + 1]; ++k) {
      auto& sw = subs[k];
      const int s = int(sw.index_in_tile);
      const int sx0 = (t % bins.grid_x) * T + (s % per_row) * ST, sy0 = (t / bins.grid_x) * T + (s / per_row) * ST;
      sw.work.visited.assign(n, 0);
      sw.work.blended.assign(n, 0);
      sw.work.n_contrib.assign(n, 0);
      // One gradient per blended fragment. The functional pass records how many fragments each
      // pixel blended, not which: they are taken as the last ones the pixel walked, i.e. the
      // tile-list entries [n_contrib - blended, n_contrib) (docs/units.md).
      uint32_t lo[256], hi[256];  // tile.subtile <= 16 (config range)
      for (size_t p = 0; p < n; ++p) {
        lo[p] = hi[p] = 0;
        const int x = sx0 + int(p) % ST, y = sy0 + int(p) / ST;
        if (x >= W || y >= H) continue;
        const size_t pix = size_t(y) * size_t(W) + size_t(x);
        // The fragments that reach the pixel's alpha unit (re.fragment_rule) and the entries its
        // BP walks without R&B reuse.
        uint32_t fwd = fwd_.visited[pix], bp = fwd_.n_contrib[pix];
        if (sub_lists) {
          const uint32_t walk = fwd_.sub_visited[pix];
          sub_walk_[k] = std::max(sub_walk_[k], walk);
          if (rule == Rule::kSubtileList) {
            fwd = bp = walk;
          } else {  // footprint: the covering ones (alpha >= 1/255), the terminating one included
            const bool terminated = fwd_.visited[pix] < uint32_t(bins.end(t) - bins.begin(t));
            fwd = fwd_.blended[pix] + (terminated ? 1u : 0u);
            bp = fwd_.blended[pix];
            footprint_tests_[k] += walk;
          }
        }
        sw.work.visited[p] = fwd;
        if (d.render_only) continue;  // forward pass only: no BP work, no gradients
        sw.work.blended[p] = fwd_.blended[pix];
        sw.work.n_contrib[p] = bp;
        hi[p] = fwd_.n_contrib[pix];
        lo[p] = hi[p] > fwd_.blended[pix] ? hi[p] - fwd_.blended[pix] : 0;
        if (hi[p] > lo[p]) {
          ++cover[lo[p]];
          --cover[hi[p]];
        }
      }
      if (!d.render_only) stats[k] = timing::summarize_gradient_ranges(list, lo, hi, n, /*want_ids=*/false);
    }
    if (sub_lists) {
      // Each subtile's stream: its subtile list up to where its last pixel terminated.
      const auto& sb = block_.sub;
      for (size_t k = tile_first[i]; k < tile_first[i + 1]; ++k) {
        const int st = int(subs[k].index_in_tile);
        const uint32_t b0 = sb.begin(t, st), b1 = sb.end(t, st);
        build_fetch_stream(sb.gaussian.data() + b0, std::min(sub_walk_[k], b1 - b0), sub_list_addr + 4 * uint64_t(b0),
                           sub_list_addr + 4 * uint64_t(b1), records_addr, line_bytes, record_bytes, tile_pieces_[k],
                           tile_piece_end_[k], &tile_piece_sum_[k]);
      }
    } else {
      // The tile's fetch stream (the longest prefix any of its subtiles walks).
      uint32_t need = 0;
      for (size_t k = tile_first[i]; k < tile_first[i + 1]; ++k)
        for (size_t p = 0; p < n; ++p)
          need = std::max({need, subs[k].work.visited[p], subs[k].work.n_contrib[p]});
      build_fetch_stream(list, need, list_addr + 4 * uint64_t(bins.begin(t)), list_addr + 4 * uint64_t(bins.end(t)),
                         records_addr, line_bytes, record_bytes, tile_pieces_[i], tile_piece_end_[i], &tile_piece_sum_[i]);
    }
    if (d.render_only) return;
    // The covered entries' Gaussians in ascending id order: marked in a bitmap over the ids
    // (each id at most once per tile list), then read out word by word (and cleared).
    auto& ids = tile_gaussians_[i];
    thread_local std::vector<uint64_t> mark;
    if (mark.size() < n_gauss_words) mark.assign(n_gauss_words, 0);
    size_t w_lo = SIZE_MAX, w_hi = 0;
    int32_t c = 0;
    for (size_t k = 0; k + 1 < cover.size(); ++k)
      if ((c += cover[k]) > 0) {
        const uint32_t id = list[k];
        mark[id >> 6] |= uint64_t{1} << (id & 63);
        w_lo = std::min<size_t>(w_lo, id >> 6);
        w_hi = std::max<size_t>(w_hi, id >> 6);
      }
    for (size_t w = w_lo; w <= w_hi && w_lo != SIZE_MAX; ++w)
      for (uint64_t bits = mark[w]; bits; bits &= bits - 1)
        ids.push_back(uint32_t(w * 64 + size_t(__builtin_ctzll(bits))));
    if (w_lo != SIZE_MAX) std::fill(mark.begin() + long(w_lo), mark.begin() + long(w_hi) + 1, 0);
  });
}

void Accelerator::build_work(const FrameDescriptor& d) {
  IterationWork& w = work_;
  w.mapping = d.keyframe && !d.render_only;
  w.render_only = d.render_only;
  w.pose_needed = !d.render_only && (!d.keyframe || d.pose_grad);
  w.scores = !d.render_only && !d.keyframe && d.prune_scores;
  w.adam_step = !d.render_only && d.keyframe && !d.accumulate;
  if (!simulate_units_) {
    // Fast-forward: no unit runs the work; only the early-termination count the statistics
    // record reports (the same pixels as the per-subtile count below).
    const auto& bins = block_.bins;
    const int W = fwd_.width, H = fwd_.height, T = rs_.tile;
    uint64_t early = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const int t = (y / T) * bins.grid_x + x / T;
        early += fwd_.visited[size_t(y) * size_t(W) + size_t(x)] < uint32_t(bins.end(t) - bins.begin(t));
      }
    early_terminated_ = early;
    pending_.sampled = false;
    return;
  }
  const timing::TimingParams& P = params_for(d.tech);
  {
    RTGS_HOST_SCOPE("timing.workload");
    workload(d, P, rs_.threads);
  }
  const bool sub_lists = P.re.fragments != timing::ReParams::Fragments::kTileList;
  const auto& subs = subtiles_;
  w.params = &P;
  w.shared_streams = !sub_lists;
  w.subtiles = &subtiles_;
  w.tile_gaussians = &tile_gaussians_;
  w.grads = &last_stats_;
  w.list = block_.bins.gaussian.data();
  w.tile_pieces = &tile_pieces_;
  w.tile_piece_end = &tile_piece_end_;
  w.tile_piece_sum = &tile_piece_sum_;
  w.gsc_sampling = gsc.line_sampling();
  w.gaussians = uint32_t(block_.proj.radius.size());
  // Where each subtile's data is and how much of it the RE walks.
  const auto& bins = block_.bins;
  const int W = fwd_.width, H = fwd_.height, T = rs_.tile, ST = rs_.subtile, per_row = T / ST;
  w.geom.resize(subs.size());
  w.tile_subtiles.clear();
  uint64_t early = 0;
  for (size_t k = 0; k < subs.size(); ++k) {
    const auto& s = subs[k];
    SubtileGeom& g = w.geom[k];
    if (k == 0 || s.tile != subs[k - 1].tile) w.tile_subtiles.push_back(0);
    ++w.tile_subtiles.back();
    g.tile_index = uint32_t(w.tile_subtiles.size() - 1);
    const int x0 = int(s.tile % uint32_t(bins.grid_x)) * T + int(s.index_in_tile % uint32_t(per_row)) * ST;
    const int y0 = int(s.tile / uint32_t(bins.grid_x)) * T + int(s.index_in_tile / uint32_t(per_row)) * ST;
    g.x0 = uint16_t(x0);
    g.y0 = uint16_t(y0);
    g.w = uint8_t(std::min(ST, W - x0));
    g.h = uint8_t(std::min(ST, H - y0));
    g.list_begin = uint32_t(bins.begin(int(s.tile)));
    g.list_end = uint32_t(bins.end(int(s.tile)));
    uint32_t fv = 0, fb = 0, rb = 0;
    const uint32_t list_len = uint32_t(bins.end(int(s.tile)) - bins.begin(int(s.tile)));
    double sum = 0, sum2 = 0;
    int inside_px = 0;
    for (size_t p = 0; p < s.work.visited.size(); ++p) {
      fv = std::max(fv, s.work.visited[p]);
      fb = std::max(fb, s.work.n_contrib[p]);
      rb += s.work.blended[p];
      // Stopped before the end of its tile list (pixels of the image only, not the padding).
      const bool inside = int(p % size_t(ST)) < g.w && int(p / size_t(ST)) < g.h;
      if (!inside) continue;
      early += fwd_.visited[size_t(y0 + int(p / size_t(ST))) * size_t(W) + size_t(x0 + int(p % size_t(ST)))] < list_len;
      const double v = s.work.visited[p];
      sum += v;
      sum2 += v * v;
      ++inside_px;
    }
    // The per-pixel forward work inside the subtile (the WSU's premise).
    if (inside_px > 0 && fv > 0 && !d.render_only) {
      const double mean = sum / inside_px;
      imbalance_.subtiles += 1;
      imbalance_.cv_sum += std::sqrt(std::max(0.0, sum2 / inside_px - mean * mean)) / mean;
      imbalance_.max_over_mean_sum += double(fv) / mean;
    }
    g.stream = sub_lists ? uint32_t(k) : g.tile_index;
    g.fetch_entries = sub_lists ? sub_walk_[k] : fv;
    g.bp_entries = sub_lists ? sub_walk_[k] : fb;
    g.footprint_tests = footprint_tests_[k];
    g.rb_values = rb;
  }
  early_terminated_ = early;
  // Shared-memory addresses.
  UnitAddresses& a = w.addr;
  const auto lay = firmware::projected_layout(block_.proj.radius.size(), bins.gaussian.size());
  a.records = d.gauss_addr + lay.records;
  a.list = d.gauss_addr + lay.list;
  a.record_bytes = firmware::kProjRecordBytes;
  a.line_bytes = uint32_t(cfg_.gcache.line_bytes);
  a.width = uint32_t(W);
  a.height = uint32_t(H);
  const uint64_t plane = uint64_t(W) * uint64_t(H) * 4;
  a.obs_planes_n = 0;
  if (!d.render_only) {
    const uint64_t base = obs_addr_ + 16;  // observation header (magic, w, h, flags)
    for (int c = 0; c < 3; ++c) a.obs_planes[a.obs_planes_n++] = base + uint64_t(c) * plane;
    uint64_t off = base + 3 * plane;
    if (!obs_.depth.empty()) a.obs_planes[a.obs_planes_n++] = off, off += plane;
    if (!obs_.edge.empty() && !d.keyframe) a.obs_planes[a.obs_planes_n++] = off;
  }
  const uint64_t n = w.gaussians;
  a.grad = d.grad_addr;
  a.scores = d.grad_addr;
  a.grad_record_bytes = uint32_t(cfg_.stage.entry_bytes);
  a.grad_records = align64(d.grad_addr + 4 * n);
  a.rb_rings = align64(a.grad_records + uint64_t(a.grad_record_bytes) * n);
  a.rb_ring_bytes = uint32_t(cfg_.re.rb_ring_kb) * 1024;
  a.rb_value_bytes = uint32_t(cfg_.re.rb_value_bytes);
  const uint64_t need = a.rb_rings + uint64_t(a.rb_ring_bytes) * re.size() - d.grad_addr;
  if (!d.render_only && need > d.grad_size)
    throw std::runtime_error(fmt::format("gradient buffer of {} bytes cannot hold the scores, 2D gradient records and "
                                         "R&B rings of {} Gaussians ({} bytes needed)",
                                         d.grad_size, n, need));
  const auto sl = firmware::store_layout(map_.size(), map_.sh_degree, map_.isotropic);
  a.store_arrays.resize(sl.arrays.size());
  for (size_t g = 0; g < sl.arrays.size(); ++g) a.store_arrays[g] = block_.store_addr + sl.arrays[g];
  a.store_elem_bytes = sl.elem_bytes;
  a.opt_m_arrays.clear();
  a.opt_v_arrays.clear();
  if (w.adam_step && d.opt_addr != 0) {
    const auto ol = firmware::optimizer_layout(map_.size(), map_.sh_degree, map_.isotropic);
    for (size_t g = 0; g < ol.m_arrays.size(); ++g) {
      a.opt_m_arrays.push_back(d.opt_addr + ol.m_arrays[g]);
      a.opt_v_arrays.push_back(d.opt_addr + ol.v_arrays[g]);
    }
  }
  a.pose = d.pose_addr;
  build_obs_gathers(w);
  // Cross-check sample.
  const int every = cfg_.sim.cross_check_every;
  pending_.sampled = !d.render_only && every > 0 && checks_.iterations % uint64_t(every) == 0;
}

void Accelerator::build_obs_gathers(IterationWork& w) {
  const UnitAddresses& a = w.addr;
  w.obs = nullptr;
  w.obs_walk = nullptr;
  if (a.obs_planes_n == 0) return;
  const size_t n = w.geom.size();
  const uint64_t obase = a.obs_planes[0];
  // The pieces: per subtile, its rows of each plane (plane offsets from the first plane are
  // fixed by the image size, so the key is the layout and the plane count).
  if (obs_gathers_key_[0] != obs_layout_ || obs_gathers_key_[1] != uint64_t(a.obs_planes_n)) {
    ObsGathers& og = obs_gathers_;
    og.pieces.clear();
    og.begin.assign(1, 0);
    og.sum.clear();
    for (size_t k = 0; k < n; ++k) {
      const SubtileGeom& g = w.geom[k];
      platform::GatherSummary sum;
      for (int pl = 0; pl < a.obs_planes_n; ++pl)
        for (int y = 0; y < g.h; ++y) {
          platform::push_piece(og.pieces, a.obs_planes[pl] - obase + 4 * (uint64_t(g.y0 + y) * a.width + g.x0), 4u * g.w);
          sum.add(og.pieces.back());
        }
      og.begin.push_back(uint32_t(og.pieces.size()));
      og.sum.push_back(sum);
    }
    obs_gathers_key_[0] = obs_layout_;
    obs_gathers_key_[1] = uint64_t(a.obs_planes_n);
    obs_views_.clear();  // (their lines follow the pieces; the capacity stays)
  }
  w.obs = &obs_gathers_;
  // The walk for this observation's address: kept per view, rebuilt for a new one.
  const platform::LineSampling s = w.gsc_sampling;
  ObsView* view = nullptr;
  for (auto& v : obs_views_)
    if (v.walks.base == obase) view = &v;
  if (view == nullptr) {
    obs_views_.reserve(kObsViews);  // (no reallocation: the units hold pointers into the entries)
    if (obs_views_.size() < kObsViews) obs_views_.emplace_back();
    view = &obs_views_.front();
    for (auto& v : obs_views_)
      if (v.used < view->used) view = &v;  // an unused entry (0) or the least recently used
    ObsWalks& ow = view->walks;
    ow.base = obase;
    ow.lines.clear();
    ow.begin.assign(1, 0);
    ow.all.clear();
    ow.rep.clear();
    const ObsGathers& og = obs_gathers_;
    platform::SampledLines sl;  // (per subtile: its whole gather)
    for (size_t k = 0; k < n; ++k) {
      sl.clear();
      if (s.line_bytes != 0)
        for (uint32_t i = og.begin[k]; i < og.begin[k + 1]; ++i) sl.add(obase + og.pieces[i].offset, og.pieces[i].len, s);
      ow.lines.insert(ow.lines.end(), sl.lines.begin(), sl.lines.begin() + long(sl.n));
      ow.begin.push_back(uint32_t(ow.lines.size()));
      ow.all.push_back(sl.all);
      ow.rep.push_back(sl.rep);
    }
  }
  view->used = ++obs_uses_;
  w.obs_walk = &view->walks;
}

void Accelerator::cross_check(const FrameDescriptor& d) {
  // (host thread, beside the units: reads only what build_work() prepared)
  RTGS_HOST_SCOPE_CONCURRENT("timing.cross_check");
  const timing::TimingParams& P = *work_.params;
  const auto& subs = subtiles_;
  // The paper's "latency of gradient merging alone" on this iteration's subtiles: each
  // subtile's merge standalone, on the GMU and on the atomics (per-item costs only).
  uint64_t gmu = 0, atomic = 0;
  for (const auto& gs : last_stats_) {
    const timing::MergeLatency m = timing::standalone_merge_latency(P.merge, gs);
    gmu += uint64_t(m.gmu);
    atomic += uint64_t(m.atomic);
  }
  pending_.gmu_latency = gmu;
  pending_.atomic_latency = atomic;
  // What ideal heavy-light pairing makes of this iteration's per-pixel forward work: without
  // pairing a pixel pair takes its heavier pixel, with the pairs of the subtile's own
  // completion order ceil((a + b) / 2) (the WSU factor on this workload, beside the modelled one).
  double unpaired = 0, paired = 0;
  timing::ReParams on = P.re, off = P.re;
  on.wsu_pairing = true;
  off.wsu_pairing = false;
  for (const auto& sw : subs) {
    uint32_t mx = 0;
    for (uint32_t v : sw.work.visited) mx = std::max(mx, v);
    if (mx == 0) continue;
    const timing::Pairing ideal = timing::pairing_from_completion_order(timing::completion_order(sw.work.visited), P.wsu);
    unpaired += double(timing::re_subtile_timing(off, sw.work, ideal, true).fwd_phase);
    paired += double(timing::re_subtile_timing(on, sw.work, ideal, true).fwd_phase);
  }
  pending_.fwd_unpaired = unpaired;
  pending_.fwd_paired = paired;
  // The authors' analytic estimate on the fragment counts this iteration saw (the render is
  // already at the tracking resolution: stride 1 on its own size).
  auto& counts = analytic_counts_;
  counts.resize(subs.size());
  for (size_t k = 0; k < subs.size(); ++k) counts[k] = &subs[k].work.visited;
  auto ap = timing::AnalyticParams::from_config(cfg_);
  ap.wsu = d.tech & 4u;  // the TECH register's switch, as the units
  pending_.analytic = timing::analytic_rendering_cycles(ap, counts, fwd_.width, fwd_.height, 1).cycles;
}

}  // namespace rtgs::modules
