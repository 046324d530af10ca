// Iteration roll-up (see iteration_model.hpp).
#include "rtgs/timing/iteration_model.hpp"

#include <algorithm>
#include <iterator>
#include <stdexcept>

#include "rtgs/common/config.hpp"

namespace rtgs::timing {

TimingParams TimingParams::from_config(const Config& cfg) {
  TimingParams p;
  p.re = ReParams::from_config(cfg);
  p.wsu = WsuParams::from_config(cfg);
  p.sched = SchedulerParams::from_config(cfg);
  p.merge = MergeParams::from_config(cfg);
  p.stage = StageParams::from_config(cfg);
  p.pe = PeParams::from_config(cfg);
  p.pose = PoseParams::from_config(cfg);
  p.energy = EnergyParams::from_config(cfg);
  return p;
}

void count_re_energy(const TimingParams& p, const SubtileTiming& t, int pixels, OpCounts& e) {
  const OpTable& o = p.ops;
  e.add_ops(t.alpha_ops, o.alpha.add, o.alpha.mul, o.alpha.exp, o.alpha.div);
  e.sram_read += t.alpha_ops;  // 2D FIFO read per examined fragment
  e.add_ops(t.blend_ops, o.blend.add, o.blend.mul, o.blend.exp, o.blend.div);
  e.add_ops(static_cast<std::uint64_t>(pixels), o.loss.add, o.loss.mul, o.loss.exp, o.loss.div);
  e.sram_read += static_cast<std::uint64_t>(pixels);  // pixel buffer: target
  e.sram_write += static_cast<std::uint64_t>(pixels);  // pixel buffer: rendered value
  if (p.re.rb_reuse) {
    e.sram_write += t.rb_buffer_ops;  // R&B values written in forward
    e.sram_read += t.rb_buffer_ops;   // and read back in BP
    const auto& c = o.alpha_grad_reuse;
    e.add_ops(t.alpha_grad_ops, c.add, c.mul, c.exp, c.div);
  } else {
    const auto& c = o.alpha_grad_noreuse;
    e.add_ops(t.alpha_grad_ops, c.add, c.mul, c.exp, c.div);
    e.add_ops(t.alpha_recompute_ops, o.alpha.add, o.alpha.mul, o.alpha.exp, o.alpha.div);
    e.sram_read += t.alpha_recompute_ops;
  }
  e.add_ops(t.cov_pos_grad_ops, o.cov_pos_grad.add, o.cov_pos_grad.mul, o.cov_pos_grad.exp, o.cov_pos_grad.div);
  e.sram_write += t.cov_pos_grad_ops;  // 2D-gradient output queue
}

namespace {

/// Union of sorted unique vectors into `acc` (sorted unique).
void merge_sorted(std::vector<std::uint32_t>& acc, const std::vector<std::uint32_t>& add,
                  std::vector<std::uint32_t>& scratch) {
  scratch.clear();
  std::set_union(acc.begin(), acc.end(), add.begin(), add.end(), std::back_inserter(scratch));
  acc.swap(scratch);
}

}  // namespace

std::vector<GradientStats> gradient_stats(const IterationInput& in) {
  std::vector<GradientStats> g;
  g.reserve(in.subtiles.size());
  for (const auto& s : in.subtiles) g.push_back(summarize_gradients(s.gradients));
  return g;
}

IterationTiming time_iteration(const TimingParams& p, const IterationInput& in, Wsu* wsu) {
  return time_iteration(p, in, gradient_stats(in), wsu);
}

IterationTiming time_iteration(const TimingParams& p, const IterationInput& in,
                               const std::vector<GradientStats>& grads, Wsu* wsu) {
  IterationTiming r;
  const size_t n = in.subtiles.size();
  if (grads.size() != n) throw std::invalid_argument("time_iteration: one GradientStats per subtile expected");
  r.subtiles = n;
  r.re_pipeline_fill = p.sched.start_time;
  const WsuCounters wsu_before = wsu ? wsu->counters() : WsuCounters{};
  const bool use_wsu = wsu != nullptr && p.re.wsu_pairing;

  // 1. RE cost and gradient statistics per subtile.
  r.subtile_timing.resize(n);
  thread_local std::vector<SubtileTask> tasks;  // scratch, capacity kept between calls
  tasks.resize(n);
  Pairing fixed;
  int fixed_n = -1;
  for (size_t k = 0; k < n; ++k) {
    const auto& s = in.subtiles[k];
    const int px = s.work.pixels();
    const Pairing* pairs;
    if (use_wsu) {
      pairs = &wsu->pairs(s.id, px);
    } else {
      if (fixed_n != px) {
        fixed = default_pairing(px);
        fixed_n = px;
      }
      pairs = &fixed;
    }
    // (Wsu::pairs() and default_pairing() hand out valid pairings for px pixels)
    const SubtileTiming& t = r.subtile_timing[k] = re_subtile_timing(p.re, s.work, *pairs, /*pairs_valid=*/true);
    tasks[k] = {s.tile, s.index_in_tile, t.cycles, t.bp_start};
    r.busy_lane_cycles += t.busy_lane_cycles();
    r.total_lane_cycles += t.total_lane_cycles();
    count_re_energy(p, t, px, r.energy.re);
  }
  if (use_wsu)
    for (const auto& s : in.subtiles) wsu->record_completion(s.id, s.work.visited);

  // 2. Schedule with gradient merging at each BP start.
  GradientMerger merger(p.merge);
  r.merges.resize(n);
  r.merge_requests.resize(n);
  const ScheduleResult sch = schedule_subtiles(p.sched, tasks, [&](size_t k, int re, Cycles start, Cycles now) {
    MergeRequest q;
    q.re = re;
    q.bp_start = now;
    q.bp_end = start + tasks[k].cost;
    q.gradients = grads[k].gradients;
    q.unique = grads[k].unique;
    q.max_same = grads[k].max_same;
    r.merge_requests[k] = q;
    r.merges[k] = merger.merge(q);
    return r.merges[k].ingest_end;
  });
  r.schedule = sch.subtiles;
  r.merge = merger.stats();
  r.re_end = sch.makespan;
  r.re_load_spread = sch.load_spread;
  r.re_retire_stall_cycles = sch.retire_stall_cycles;
  r.merge_end = std::max(r.merge.last_end, r.re_pipeline_fill);
  r.rendering_end = std::max(r.re_end, r.merge_end);

  // 3. Tiles -> Stage Buffer.
  thread_local std::vector<TileContribution> tiles;  // scratch: the lists' capacity is kept
  thread_local std::vector<std::uint32_t> scratch;
  size_t n_tiles = 0;
  const bool given = !in.tile_gaussians.empty();
  for (size_t k = 0; k < n;) {
    if (tiles.size() <= n_tiles) tiles.emplace_back();
    TileContribution& tc = tiles[n_tiles];
    tc.gaussians.clear();
    tc.completion = r.merges[k].end;
    size_t j = k;
    for (; j < n && in.subtiles[j].tile == in.subtiles[k].tile; ++j) {
      if (!given) merge_sorted(tc.gaussians, grads[j].unique_ids, scratch);
      tc.completion = std::max(tc.completion, r.merges[j].end);
    }
    if (given) {
      if (n_tiles >= in.tile_gaussians.size())
        throw std::invalid_argument("time_iteration: fewer tile_gaussians than tiles");
      tc.gaussians = in.tile_gaussians[n_tiles];
    }
    ++n_tiles;
    k = j;
  }
  if (given && n_tiles != in.tile_gaussians.size())
    throw std::invalid_argument("time_iteration: one tile_gaussians entry per tile expected");
  r.tiles = n_tiles;
  tiles.resize(n_tiles);  // (the elements past it are dropped: each call rebuilds its tiles)
  r.stage = simulate_stage_buffer(p.stage, tiles);

  // 4. PE array.
  std::vector<Cycles> arrivals;
  arrivals.reserve(r.stage.evictions.size());
  for (const auto& e : r.stage.evictions) arrivals.push_back(e.time);
  r.pe_array = simulate_pe_array(p.pe, arrivals, in.mapping, r.rendering_end);
  r.pe_start = r.pe_array.first_start;
  r.pe_end = r.pe_array.end;

  // 5. Pose / total.
  const Cycles side_end = std::max(r.rendering_end, r.pe_end);
  r.pose_end = side_end + pose_cycles(p.pose, in.mapping, in.pose_gradient);
  r.total = r.pose_end;

  // Utilisation and imbalance.
  const auto total = static_cast<std::uint64_t>(r.total);
  for (Cycles b : sch.re_busy) r.re.busy += static_cast<std::uint64_t>(b);
  r.re.capacity = static_cast<std::uint64_t>(p.sched.re_count) * total;
  for (Cycles b : r.merge.gmu_busy) r.gmu.busy += static_cast<std::uint64_t>(b);
  r.gmu.capacity = p.merge.gmu ? static_cast<std::uint64_t>(p.merge.gmu_count) * total : 0;
  r.atomic.busy = static_cast<std::uint64_t>(r.merge.atomic_busy);
  r.atomic.capacity = p.merge.gmu ? 0 : total;
  for (Cycles b : r.pe_array.busy) r.pe.busy += static_cast<std::uint64_t>(b);
  r.pe.capacity = static_cast<std::uint64_t>(p.pe.count) * total;
  r.lane_idle_fraction =
      r.total_lane_cycles == 0 ? 0.0 : 1.0 - double(r.busy_lane_cycles) / double(r.total_lane_cycles);

  if (wsu) {
    const WsuCounters& a = wsu->counters();
    r.wsu.tables_written = a.tables_written - wsu_before.tables_written;
    r.wsu.pairs_used = a.pairs_used - wsu_before.pairs_used;
    r.wsu.served_table = a.served_table - wsu_before.served_table;
    r.wsu.served_default = a.served_default - wsu_before.served_default;
  }

  // Energy counters of the other units.
  const OpTable& o = p.ops;
  const std::uint64_t entry = sram_groups(p.stage.entry_bytes);
  if (p.merge.gmu) {
    r.energy.gmu.add += r.merge.merge_adds * o.gradient_components;
    r.energy.stage.add += r.merge.merged_outputs * o.gradient_components;
    r.energy.stage.sram_read += r.merge.merged_outputs * entry + r.stage.completions * entry + r.stage.spills * entry;
    r.energy.stage.sram_write += r.merge.merged_outputs * entry + r.stage.refills * entry;
    r.energy.dram_bits += (r.stage.spill_bytes + r.stage.refill_bytes) * 8;
  } else {
    r.energy.l2_atomic.add += r.merge.atomic_ops * o.gradient_components;
    r.energy.l2_atomic.sram_read += r.merge.atomic_ops * entry;
    r.energy.l2_atomic.sram_write += r.merge.atomic_ops * entry;
  }
  const std::uint64_t g = r.pe_array.gaussians;
  r.energy.pe.add_ops(g, o.pe_preprocess.add, o.pe_preprocess.mul, o.pe_preprocess.exp, o.pe_preprocess.div);
  const OpCost& extra = in.mapping ? o.pe_adam : o.pe_pose;
  r.energy.pe.add_ops(g, extra.add, extra.mul, extra.exp, extra.div);
  if (in.mapping && in.pose_gradient)
    r.energy.pe.add_ops(g, o.pe_pose.add, o.pe_pose.mul, o.pe_pose.exp, o.pe_pose.div);
  r.energy.pe.sram_read += g * o.pe_sram_read;
  r.energy.pe.sram_write += g * o.pe_sram_write;
  if (!in.mapping || in.pose_gradient) {
    const std::uint64_t lanes = static_cast<std::uint64_t>(p.pose.pe_count) * static_cast<std::uint64_t>(p.pose.pe_lanes);
    r.energy.pose.add += (lanes > 0 ? lanes - 1 : 0) * o.pose_tree_components;
    if (!in.mapping)
      r.energy.pose.add_ops(1, o.pose_update.add, o.pose_update.mul, o.pose_update.exp, o.pose_update.div);
  }
  return r;
}

EnergyReport iteration_energy(const TimingParams& p, const IterationTiming& t) {
  return energy_joules(t.energy, p.energy, t.total);
}

}  // namespace rtgs::timing
