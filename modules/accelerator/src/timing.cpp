// Timing of one accelerator iteration: the functional pass's per-pixel workload (fragments
// visited / blended / walked by BP, per-pixel gradient lists) goes through the units' cycle
// models (rtgs_timing); the result is spread over the unit modules' statistics.
#include <algorithm>

#include "rtgs/modules/accelerator.hpp"
#include "rtgs/common/host_profile.hpp"
#include "rtgs/golden/parallel.hpp"
#include "rtgs/timing/analytic.hpp"
#include "rtgs/timing/iteration_model.hpp"

namespace rtgs::modules {

void Accelerator::workload(const FrameDescriptor& d, timing::IterationInput& in,
                           std::vector<timing::GradientStats>& stats, int threads) {
  in.mapping = d.keyframe;
  in.pose_gradient = d.keyframe && d.pose_grad;
  const int W = fwd_.width, H = fwd_.height, T = rs_.tile, ST = rs_.subtile;
  const int per_row = T / ST, per_tile = per_row * per_row;
  const auto& bins = block_.bins;
  // The subtiles with at least one pixel in the image, in dispatch order; tile_first[i] is the
  // first subtile of the i-th tile that has any. The layout (and the buffers' capacity) is kept
  // between iterations of the same image size.
  auto& tile_first = layout_tile_first_;
  const bool same_layout = layout_w_ == W && layout_h_ == H && layout_grid_x_ == bins.grid_x &&
                           layout_tiles_ == bins.num_tiles() && !tile_first.empty() &&
                           tile_first.back() == in.subtiles.size();
  if (!same_layout) {
    in.subtiles.clear();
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
      if (!any) tile_first.push_back(in.subtiles.size());
      any = true;
      timing::SubtileWorkload sw;
      sw.tile = uint32_t(t);
      sw.index_in_tile = uint32_t(s);
      sw.id = uint32_t(t * per_tile + s);
      in.subtiles.push_back(std::move(sw));
    }
  }
  if (!same_layout) tile_first.push_back(in.subtiles.size());
  const size_t tiles = tile_first.size() - 1;
  stats.assign(in.subtiles.size(), timing::GradientStats{});
  if (d.render_only) {
    in.tile_gaussians.clear();
  } else {
    in.tile_gaussians.resize(tiles);
    for (auto& v : in.tile_gaussians) v.clear();
  }
  const size_t n = size_t(ST) * size_t(ST);
  const size_t n_gauss_words = (block_.proj.radius.size() + 63) / 64;
  golden::parallel_for(threads, tiles, [&](size_t i, int) {
    const int t = int(in.subtiles[tile_first[i]].tile);
    const uint32_t* list = bins.gaussian.data() + bins.begin(t);
    // Coverage of the tile list by all of the tile's gradients (difference array), for the
    // tile's unique Gaussians (Stage Buffer input).
    thread_local std::vector<int32_t> cover;
    cover.assign(size_t(bins.end(t) - bins.begin(t)) + 1, 0);
    for (size_t k = tile_first[i]; k < tile_first[i + 1]; ++k) {
      auto& sw = in.subtiles[k];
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
        sw.work.visited[p] = fwd_.visited[pix];
        if (d.render_only) continue;  // forward pass only: no BP work, no gradients
        sw.work.blended[p] = fwd_.blended[pix];
        sw.work.n_contrib[p] = fwd_.n_contrib[pix];
        hi[p] = fwd_.n_contrib[pix];
        lo[p] = hi[p] > fwd_.blended[pix] ? hi[p] - fwd_.blended[pix] : 0;
        if (hi[p] > lo[p]) {
          ++cover[lo[p]];
          --cover[hi[p]];
        }
      }
      if (!d.render_only) stats[k] = timing::summarize_gradient_ranges(list, lo, hi, n, /*want_ids=*/false);
    }
    if (d.render_only) return;
    // The covered entries' Gaussians in ascending id order: marked in a bitmap over the ids
    // (each id at most once per tile list), then read out word by word (and cleared).
    auto& ids = in.tile_gaussians[i];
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

void Accelerator::iteration_workload(const FrameDescriptor& d, int threads) {
  if (!last_input_) last_input_ = std::make_unique<timing::IterationInput>();
  RTGS_HOST_SCOPE("timing.workload");
  workload(d, *last_input_, last_stats_, threads);
}

void Accelerator::model_iteration(const FrameDescriptor& d) {
  if (!params_ || params_tech_ != d.tech) {
    Config cfg = cfg_;
    // The technique switches in force are the TECH register's (the driver may override config).
    cfg.tech.re_pe_pipelining = d.tech & 1u;
    cfg.tech.rb_reuse = d.tech & 2u;
    cfg.tech.wsu_pairing = d.tech & 4u;
    cfg.tech.subtile_streaming = d.tech & 8u;
    cfg.tech.gmu = d.tech & 16u;
    params_ = std::make_unique<timing::TimingParams>(timing::TimingParams::from_config(cfg));
    params_tech_ = d.tech;
  }
  const auto& params = *params_;
  RTGS_HOST_SCOPE_CONCURRENT("timing.models");
  const auto& in = *last_input_;
  last_timing_ =
      std::make_unique<timing::IterationTiming>(timing::time_iteration(params, in, last_stats_, wsu_state_.get()));
  const auto& t = *last_timing_;
  last_energy_ = timing::iteration_energy(params, t);
  pending_checks_ = CrossChecks{};
  {
    // GMU vs atomics on this iteration's merge trace (the analytic estimate: analytic_check()).
    auto& ck = pending_checks_;
    ck.modelled_re_cycles = uint64_t(t.re_end);
    ck.iterations = 1;
    if (!d.render_only) {
      const auto m = timing::compare_merge_latency(params.merge, t.merge_requests);
      ck.gmu_service = uint64_t(m.gmu_service);
      ck.atomic_service = uint64_t(m.atomic_service);
      ck.gmu_exposed = uint64_t(m.gmu_exposed);
      ck.atomic_exposed = uint64_t(m.atomic_exposed);
    }
  }
  analytic_check(d);
}

void Accelerator::analytic_check(const FrameDescriptor& d) {
  // The authors' analytic estimate on the fragment counts this iteration saw (the render is
  // already at the tracking resolution: stride 1 on its own size). Part of model_iteration().
  const auto& in = *last_input_;
  auto& counts = analytic_counts_;
  counts.resize(in.subtiles.size());
  for (size_t k = 0; k < in.subtiles.size(); ++k) counts[k] = &in.subtiles[k].work.visited;
  auto ap = timing::AnalyticParams::from_config(cfg_);
  ap.wsu = d.tech & 4u;  // the TECH register's switch, as the cycle models
  pending_analytic_ = timing::analytic_rendering_cycles(ap, counts, fwd_.width, fwd_.height, 1).cycles;
}

UnitCycles Accelerator::iteration_timing(const FrameDescriptor& d) {
  iteration_workload(d, rs_.threads);
  model_iteration(d);
  return apply_iteration_timing(d);
}

UnitCycles Accelerator::apply_iteration_timing(const FrameDescriptor& d) {
  const bool gmu_on = d.tech & 16u;  // the TECH register's switch
  const auto& in = *last_input_;
  const auto& t = *last_timing_;
  {
    const auto& ck = pending_checks_;
    checks_.analytic_cycles += pending_analytic_;
    checks_.modelled_re_cycles += ck.modelled_re_cycles;
    checks_.iterations += ck.iterations;
    checks_.gmu_service += ck.gmu_service;
    checks_.atomic_service += ck.atomic_service;
    checks_.gmu_exposed += ck.gmu_exposed;
    checks_.atomic_exposed += ck.atomic_exposed;
    pending_checks_ = CrossChecks{};
  }

  // Spread over the unit modules.
  for (size_t i = 0; i < in.subtiles.size(); ++i) {
    const auto& sc = t.schedule[i];
    const auto& st = t.subtile_timing[i];
    if (sc.re < 0 || size_t(sc.re) >= re.size()) continue;
    re[size_t(sc.re)]->account_subtile(in.subtiles[i].id, uint64_t(st.cycles), st.alpha_ops, st.blend_ops, st.bp_steps,
                                       st.busy_lane_cycles(), st.total_lane_cycles(), st.rb_buffer_ops);
  }
  // WSU activity: the tables are shared by subtile id; attribute to the RE's WSU round-robin.
  if (!wsu.empty()) wsu[0]->account(t.wsu.tables_written, t.wsu.served_table, t.wsu.served_default);
  for (size_t g = 0; g < gmu.size() && g < t.merge.gmu_busy.size(); ++g)
    gmu[g]->account(0, 0, uint64_t(t.merge.gmu_busy[g]), 0, 0);
  if (!gmu.empty()) {
    auto& s0 = gmu[0]->stats;  // totals of the merge network (GMU or atomic baseline)
    s0.gradients_in += t.merge.gradients;
    s0.merged_out += t.merge.merged_outputs;
    s0.atomic_ops += t.merge.atomic_ops;
    s0.conflict_stalls_avoided += gmu_on ? t.merge.conflict_ops : 0;
  }
  stage->stats.accumulations += t.stage.accesses;
  stage->stats.evictions += t.stage.completions;
  stage->stats.spills += t.stage.spills;
  stage->stats.refills += t.stage.refills;
  stage->stats.max_occupancy = std::max<uint64_t>(stage->stats.max_occupancy, t.stage.peak_occupancy);
  stage->sig_occupancy.write(t.stage.peak_occupancy);
  for (size_t i = 0; i < pe.size() && i < t.pe_array.busy.size(); ++i) {
    pe[i]->stats.busy_cycles += uint64_t(t.pe_array.busy[i]);
    pe[i]->stats.batches += t.pe_array.pe_batches[i];
    pe[i]->stats.gaussians += t.pe_array.pe_gaussians[i];
    pe[i]->sig_batches.write(uint32_t(pe[i]->stats.batches));
  }
  energy_j_ += last_energy_.total_j;

  UnitCycles c;
  c.re = uint64_t(t.re_end);
  c.gmu = uint64_t(t.merge_end);
  c.pe = uint64_t(t.pe_end);
  c.pose = uint64_t(std::max<timing::Cycles>(0, t.pose_end - std::max(t.rendering_end, t.pe_end)));
  c.total = uint64_t(t.total) - (d.keyframe || d.render_only ? 0 : c.pose);  // pose time is spent in update()
  return c;
}

}  // namespace rtgs::modules
