// Timing of one accelerator iteration: the functional pass's per-pixel workload (fragments
// visited / blended / walked by BP, per-pixel gradient lists) goes through the units' cycle
// models (rtgs_timing); the result is spread over the unit modules' statistics.
#include <algorithm>

#include "rtgs/modules/accelerator.hpp"
#include "rtgs/timing/iteration_model.hpp"

namespace rtgs::modules {

timing::IterationInput Accelerator::workload(const FrameDescriptor& d) const {
  timing::IterationInput in;
  in.mapping = d.keyframe;
  const int W = fwd_.width, H = fwd_.height, T = rs_.tile, ST = rs_.subtile;
  const int per_row = T / ST, per_tile = per_row * per_row;
  const auto& bins = block_.bins;
  for (int t = 0; t < bins.num_tiles(); ++t) {
    const int tx0 = (t % bins.grid_x) * T, ty0 = (t / bins.grid_x) * T;
    const uint32_t begin = bins.begin(t);
    for (int s = 0; s < per_tile; ++s) {
      const int sx0 = tx0 + (s % per_row) * ST, sy0 = ty0 + (s / per_row) * ST;
      if (sx0 >= W || sy0 >= H) continue;  // no pixel of this subtile in the image
      timing::SubtileWorkload sw;
      sw.tile = uint32_t(t);
      sw.index_in_tile = uint32_t(s);
      sw.id = uint32_t(t * per_tile + s);
      const int n = ST * ST;
      sw.work.visited.assign(size_t(n), 0);
      sw.work.blended.assign(size_t(n), 0);
      sw.work.n_contrib.assign(size_t(n), 0);
      if (!d.render_only) sw.gradients.resize(size_t(n));
      for (int p = 0; p < n; ++p) {
        const int x = sx0 + p % ST, y = sy0 + p / ST;
        if (x >= W || y >= H) continue;
        const size_t pix = size_t(y) * size_t(W) + size_t(x);
        sw.work.visited[size_t(p)] = fwd_.visited[pix];
        if (d.render_only) continue;  // forward pass only: no BP work, no gradients
        sw.work.blended[size_t(p)] = fwd_.blended[pix];
        sw.work.n_contrib[size_t(p)] = fwd_.n_contrib[pix];
        // One gradient per blended fragment, in BP order (back to front). The functional pass
        // records how many fragments each pixel blended, not which: the ids are taken from the
        // pixel's walked entries [0, n_contrib), nearest the back first (docs/units.md).
        auto& g = sw.gradients[size_t(p)];
        const uint32_t nb = fwd_.blended[pix];
        g.reserve(nb);
        for (uint32_t k = fwd_.n_contrib[pix]; k-- > 0 && g.size() < nb;) g.push_back(bins.gaussian[begin + k]);
      }
      in.subtiles.push_back(std::move(sw));
    }
  }
  return in;
}

UnitCycles Accelerator::iteration_timing(const FrameDescriptor& d) {
  Config cfg = cfg_;
  // The technique switches in force are the TECH register's (the driver may override config).
  cfg.tech.re_pe_pipelining = d.tech & 1u;
  cfg.tech.rb_reuse = d.tech & 2u;
  cfg.tech.wsu_pairing = d.tech & 4u;
  cfg.tech.subtile_streaming = d.tech & 8u;
  cfg.tech.gmu = d.tech & 16u;
  const auto params = timing::TimingParams::from_config(cfg);
  last_input_ = std::make_unique<timing::IterationInput>(workload(d));
  const auto& in = *last_input_;
  last_timing_ = std::make_unique<timing::IterationTiming>(timing::time_iteration(params, in, wsu_state_.get()));
  const auto& t = *last_timing_;
  last_energy_ = timing::iteration_energy(params, t);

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
    s0.conflict_stalls_avoided += cfg.tech.gmu ? t.merge.conflict_ops : 0;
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
