// Rendering Engine thread (see rendering_engine.hpp).
#include "rtgs/modules/rendering_engine.hpp"

#include <algorithm>

#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

using sc_core::sc_time;

ReBuffers ReBuffers::from_config(const Config& cfg) {
  ReBuffers b;
  const uint64_t n = uint64_t(std::max(1, cfg.re.count));
  b.rb_bytes = uint64_t(cfg.re.rb_buffer_kb) * 1024 / n;
  b.pixel_bytes = uint64_t(cfg.re.pixel_buffer_kb) * 1024 / n;
  b.pixel_state_bytes = uint32_t(cfg.re.pixel_state_bytes);
  b.fifo2d_records = uint64_t(cfg.re.fifo2d_kb) * 1024 / n / 48;  // 48 B 2D records (firmware::kProjRecordBytes)
  b.round_trip_cycles = cfg.gcache.hit_cycles;
  return b;
}

RenderingEngine::RenderingEngine(sc_core::sc_module_name name, int index, const IterationBoard& board,
                                 const Clock& clock, const Buffers& buffers)
    : sc_module(name),
      bus(std::string(this->name()), platform::kInitRtgs, index),
      index_(index),
      board_(board),
      clock_(clock),
      buf_(buffers),
      tl_("RTGS accelerator", "RE " + std::to_string(index), 200 + index) {
  bus.set_auto_sync(false);  // transactions annotate their completion; the thread waits per phase
  SC_THREAD(thread);
}

sc_time RenderingEngine::gather(tlm::tlm_command cmd, uint64_t base, bool atomic,
                                const platform::WalkMemoExtension* memo) {
  bus.gather(cmd, base, pieces_, atomic, memo);
  return sc_core::sc_time_stamp() + bus.take_local_time();  // (the cache may have kept us waiting for a port)
}

void RenderingEngine::issue_wait(const sc_time& since) {
  const sc_time now = sc_core::sc_time_stamp();
  if (now <= since) return;
  stats.memory_stall_cycles += uint64_t(clock_.to_cycles(now - since));
  stats.port_wait_cycles += uint64_t(clock_.to_cycles(now - since));
}

sc_time RenderingEngine::awaited_phase(const sc_time& compute, const sc_time& after_data, const sc_time& also) {
  // Busy for `compute`; the phase also lasts until `after_data` past the arrival of the data
  // posted for it, and until `also` (an RMW still in flight): the rest is a memory stall.
  const sc_time start = sc_core::sc_time_stamp();
  activity.set(Activity::kBusy);
  bus.await(std::max(compute, also), after_data);
  const sc_time len = sc_core::sc_time_stamp() - start;
  if (len > compute) {
    activity.set_at(Activity::kMemory, start + compute);
    stats.memory_stall_cycles += uint64_t(clock_.to_cycles(len - compute));
  }
  stats.busy_cycles += uint64_t(clock_.to_cycles(compute));
  activity.set(Activity::kBusy);
  return len;
}

void RenderingEngine::rb_pieces(uint64_t bytes) {
  // The subtile's T*alpha*C values go to the RE's own scratch area in the gradient buffer,
  // from its start each subtile (the previous subtile's values are dead once its BP is done);
  // values beyond the area's size wrap around onto it.
  const IterationWork& w = *board_.work;
  const uint64_t area = w.addr.rb_ring_bytes;
  rb_.clear();
  const uint64_t first = std::min(bytes, area);
  rb_.push_back({uint64_t(index_) * area, uint32_t(first)});
  for (uint64_t done = first; done < bytes; done += area) rb_.push_back({uint64_t(index_) * area, uint32_t(std::min(area, bytes - done))});
}

void RenderingEngine::thread() {
  bool first = true;  // the RE's first subtile of the iteration pays the pipeline fill
  for (;;) {
    SubtileJob job = jobs->read(&activity);
    if (job.end) {
      tl_batch_.flush(tl_);
      grads->write(GradPacket{0, false, true}, &activity);
      first = true;
      continue;
    }
    run_subtile(job, first);
    first = false;
  }
}

void RenderingEngine::run_subtile(SubtileJob& job, bool first) {
  // Forward: the fetches are issued at the subtile's start and the forward compute runs while
  // they arrive; BP: the R&B reads (or, without reuse, the records again) at the BP start.
  const IterationWork& w = *board_.work;
  const timing::TimingParams& P = *w.params;
  const uint32_t k = job.subtile;
  const auto& s = w.subtile(k);
  const SubtileGeom& g = w.geom[k];
  const int px = s.work.pixels();
  const timing::SubtileTiming t = timing::re_subtile_timing(P.re, s.work, job.pairs, /*pairs_valid=*/true);
  timing::count_re_ops(P.ops, P.re.rb_reuse, t, px, actions);
  const sc_time start = sc_core::sc_time_stamp();
  traced_busy = true;
  traced_subtile = s.id;
  traced_phase = 1;

  // Forward: the tile-list entries the subtile walks and their 2D records (a prefix of its
  // tile's fetch stream, which the tile's other subtiles read too), and the pixels' targets.
  const uint64_t base = w.addr.records;
  const auto& stream = (*w.tile_pieces)[g.stream];
  const auto& stream_end = (*w.tile_piece_end)[g.stream];
  const platform::GatherSummary* stream_sum =
      w.tile_piece_sum != nullptr ? (*w.tile_piece_sum)[g.stream].data() : nullptr;
  auto prefix_sum = [&](uint32_t entries) { return stream_sum != nullptr ? stream_sum + (entries - 1) : nullptr; };
  platform::WalkMemoExtension memo;
  memo.key = g.stream;
  memo.generation = w.generation;
  // The requests leave at the subtile's start as split transactions: the cache serves them in
  // its own process while the forward pass runs; the phase waits for the data it needs.
  activity.set(Activity::kMemory);  // (post() holds the RE only when all its request slots are in flight)
  // The pixel buffer holds `passes` subtile's pixels at a time: a subtile that does not fit is
  // rendered in passes, each walking the list again (its records fetched again).
  const uint64_t px_bytes = uint64_t(px) * buf_.pixel_state_bytes;
  const uint64_t passes = std::max<uint64_t>(1, (px_bytes + buf_.pixel_bytes - 1) / std::max<uint64_t>(1, buf_.pixel_bytes));
  stats.pixel_passes += passes - 1;
  // The cache memoises a stream's walk only where it is walked again this iteration (another
  // subtile of its tile, another pass, the BP without R&B reuse): recording costs host time.
  const bool replayed = w.shared_streams || passes > 1 || (!P.re.rb_reuse && g.bp_entries > 0);
  const platform::WalkMemoExtension* memo_p = replayed ? &memo : nullptr;
  for (uint64_t pass = 0; pass < passes && g.fetch_entries > 0; ++pass) {
    bus.post(tlm::TLM_READ_COMMAND, base, stream.data(), stream_end[g.fetch_entries - 1], /*need=*/true,
             /*persistent=*/true, memo_p, prefix_sum(g.fetch_entries));
  }
  actions.write(timing::kBuffer2d, uint64_t(g.fetch_entries) * passes * w.addr.record_bytes);  // the records arrive
  if (!w.render_only && w.addr.obs_planes_n > 0) {  // the subtile's rows of every plane (built per layout)
    const ObsGathers& og = *w.obs;
    const platform::SampledWalk ow = w.obs_walk->walk(k, w.gsc_sampling);
    bus.post(tlm::TLM_READ_COMMAND, w.addr.obs_planes[0], og.pieces.data() + og.begin[k], og.begin[k + 1] - og.begin[k],
             /*need=*/true, /*persistent=*/true, nullptr, &og.sum[k], &ow);
  }
  const uint64_t rb_bytes = uint64_t(g.rb_values) * uint64_t(w.addr.rb_value_bytes);
  if (w.render_only) {
    // Colour (3 planes) and depth of the subtile into the gradient buffer (posted).
    pieces_.clear();
    const uint64_t plane = uint64_t(w.addr.width) * w.addr.height;
    for (int pl = 0; pl < 4; ++pl)
      for (int y = 0; y < g.h; ++y)
        platform::push_piece(pieces_, 4 * (uint64_t(pl) * plane + uint64_t(g.y0 + y) * w.addr.width + g.x0), 4u * g.w);
    bus.post(tlm::TLM_WRITE_COMMAND, w.addr.grad, pieces_, /*need=*/false);
  }
  // The R&B buffer keeps a subtile's values on chip when they fit; otherwise they go through the
  // Gaussian Sharing Cache and come back chunk by chunk in BP (the paper's double-buffered
  // design), all of them.
  const bool rb_spill = P.re.rb_reuse && rb_bytes > buf_.rb_bytes && !w.render_only;
  if (rb_spill) {
    rb_pieces(rb_bytes);
    bus.post(tlm::TLM_WRITE_COMMAND, w.addr.rb_rings, rb_, /*need=*/false);  // posted: its traffic occupies the memory system
    stats.rb_values_written += g.rb_values;
  } else if (P.re.rb_reuse && !w.render_only) {
    stats.rb_values_on_chip += g.rb_values;
  }
  const timing::Cycles fill = first ? P.re_fill : 0;
  // Footprint rule: the subtile-list entries pass the footprint test one per
  // re.footprint_test_cycles; the alpha units cannot run ahead of it.
  timing::Cycles fwd_compute = t.bp_start;
  if (P.re.fragments == timing::ReParams::Fragments::kFootprint) {
    fwd_compute = std::max(fwd_compute, t.bp_start - t.fwd_phase +
                                            timing::Cycles(g.fetch_entries * passes) * P.re.footprint_test_cycles);
    const timing::OpCost& ft = P.ops.footprint_test;
    actions.ops.add_ops(g.footprint_tests * passes, ft.add, ft.mul, ft.exp, ft.div);
  }
  // The 2D buffer holds fifo2d_records records between their fetch and the alpha units: the
  // walk needs at least one fetch round trip per that many entries.
  if (buf_.fifo2d_records > 0 && g.fetch_entries > 0) {
    const auto rounds = timing::Cycles((uint64_t(g.fetch_entries) * passes + buf_.fifo2d_records - 1) / buf_.fifo2d_records);
    const timing::Cycles bound = t.bp_start - t.fwd_phase + rounds * buf_.round_trip_cycles;
    if (bound > fwd_compute) {
      stats.fifo2d_bound_cycles += uint64_t(bound - fwd_compute);
      fwd_compute = bound;
    }
  }
  // overhead + forward + drain + loss; the data must be in before the drain and the loss.
  issue_wait(start);
  awaited_phase(clock_.cycles(fill + fwd_compute), clock_.cycles(fill + t.fwd_drain + P.re.loss_cycles));
  const sc_time bp_start_at = sc_core::sc_time_stamp();  // the report's schedule: forward end / BP start
  sc_time bp_end_at = bp_start_at;
  if (!w.render_only) {
    // BP: the R&B values back (or, without reuse, the records again to recompute alpha).
    traced_phase = 2;
    // (data the BP phase does not wait for when it has no steps)
    const sc_time bp_issue = sc_core::sc_time_stamp();
    activity.set(Activity::kMemory);
    const bool need_bp = t.bp_phase > 0;
    if (P.re.rb_reuse) {
      if (rb_spill) {
        bus.post(tlm::TLM_READ_COMMAND, w.addr.rb_rings, rb_, need_bp);
        stats.rb_values_read += g.rb_values;
      }
    } else if (g.bp_entries > 0) {
      bus.post(tlm::TLM_READ_COMMAND, base, stream.data(), stream_end[g.bp_entries - 1], need_bp, /*persistent=*/true,
               memo_p, prefix_sum(g.bp_entries));
    }
    issue_wait(bp_issue);
    const sc_time bp = clock_.cycles(t.bp_phase + t.bp_drain);
    if (P.merge.gmu) {
      awaited_phase(bp, clock_.cycles(t.bp_drain));
      bp_end_at = sc_core::sc_time_stamp();
      // Every gradient of the subtile is out of the BP cores: the subtile's gradient stream
      // waits in the 2D-gradient output queue for its GMU (a full queue stalls the RE).
      traced_phase = 3;
      const sc_time t0 = sc_core::sc_time_stamp();
      grads->write(GradPacket{k, false, false}, &activity);
      stats.merge_stall_cycles += uint64_t(clock_.to_cycles(sc_core::sc_time_stamp() - t0));
    } else {
      // Atomic-add baseline: each gradient is an RMW of its Gaussian's record at the L2; the
      // lanes emit a batch of up to 16 per BP step, spread over the BP phase (issued with their
      // offsets in it, loosely timed); the subtile is done when the last RMW is.
      const uint32_t lanes = uint32_t(P.merge.lanes);
      ids_.clear();
      const uint32_t n = uint32_t(px);
      uint32_t maxc = 0;
      for (uint32_t p = 0; p < n; ++p) maxc = std::max(maxc, s.work.blended[p]);
      for (uint32_t j = 0; j < maxc; ++j)
        for (uint32_t p = 0; p < n; ++p)
          if (j < s.work.blended[p]) ids_.push_back(w.list[g.list_begin + s.work.n_contrib[p] - 1 - j]);
      // Each batch is issued when the BP cores have produced it (the thread waits until then:
      // busy); a batch that finds no free cache port holds the BP cores (a memory stall).
      const uint64_t batches = (ids_.size() + lanes - 1) / lanes;
      const sc_time b0 = sc_core::sc_time_stamp();
      activity.set(Activity::kBusy);
      sc_time last = b0;
      for (uint64_t b = 0; b < batches; ++b) {
        pieces_.clear();
        for (size_t i = size_t(b) * lanes, e = std::min(ids_.size(), size_t(b + 1) * lanes); i < e; ++i)
          platform::push_piece(pieces_, uint64_t(ids_[i]) * w.addr.grad_record_bytes, w.addr.grad_record_bytes);
        const sc_time issue = b0 + sc_time::from_value(bp.value() * (b + 1) / batches);  // inside the BP phase
        if (issue > sc_core::sc_time_stamp()) bus.advance(issue - sc_core::sc_time_stamp());
        last = std::max(last, gather(tlm::TLM_WRITE_COMMAND, w.addr.grad_records, /*atomic=*/true));
      }
      // The BP compute that is left, and the data and RMWs still in flight.
      const sc_time now = sc_core::sc_time_stamp(), spent = now - b0;
      if (spent > bp) {  // ports kept the batches waiting beyond the BP phase
        activity.transfer(Activity::kBusy, Activity::kMemory, (spent - bp).value());
        stats.memory_stall_cycles += uint64_t(clock_.to_cycles(spent - bp));
        stats.port_wait_cycles += uint64_t(clock_.to_cycles(spent - bp));
      }
      stats.busy_cycles += uint64_t(clock_.to_cycles(std::min(spent, bp)));
      const sc_time left = spent < bp ? bp - spent : sc_core::SC_ZERO_TIME;
      // The rest of the BP compute, the last RMW, and the BP data (posted before the batches).
      const sc_time rmw = last > now ? last - now : sc_core::SC_ZERO_TIME;
      awaited_phase(left, clock_.cycles(t.bp_drain), rmw);
      bp_end_at = std::max(b0 + bp, now);
      if (sc_core::sc_time_stamp() > bp_end_at)
        stats.merge_stall_cycles += uint64_t(clock_.to_cycles(sc_core::sc_time_stamp() - bp_end_at));
      grads->write(GradPacket{k, true, false}, &activity);
    }
  }
  // Statistics of the subtile.
  uint64_t v = 0, b = 0;
  for (int p = 0; p < px; ++p) {
    v += s.work.visited[size_t(p)];
    b += s.work.blended[size_t(p)];
  }
  ++stats.subtiles;
  stats.fragments_visited += v;
  stats.fragments_blended += b;
  stats.bp_fragments += t.bp_steps;
  stats.lane_busy_cycles += t.busy_lane_cycles();
  stats.lane_total_cycles += t.total_lane_cycles();
  traced_busy = false;
  traced_phase = 0;
  last_done = sc_core::sc_time_stamp();
  if (platform::Timeline* tl = platform::timeline_recording()) {
    const uint32_t id = tl_.id(*tl);
    const sc_time now = sc_core::sc_time_stamp();
    if (tl->batch() > 1) {
      tl_batch_.add(*tl, tl_, "subtiles", start, now, s.id);
    } else {
      tl->slice(id, "subtile", start, now, s.id);
      tl->slice(id, "forward", start, bp_start_at);
      if (bp_end_at > bp_start_at) tl->slice(id, "BP", bp_start_at, bp_end_at);
      if (now > bp_end_at) tl->slice(id, "merge wait", bp_end_at, now);
    }
  }
  if (IterationSnapshot* snap = board_.snapshot) {
    const auto ns = [&](const sc_time& at) { return (at - board_.start).to_seconds() * 1e9; };
    snap->schedule.push_back({uint32_t(index_), s.id, ns(start), ns(bp_start_at), ns(bp_end_at), ns(sc_core::sc_time_stamp())});
  }
  done->write(SubtileDone{k, std::move(job.pairs)}, &activity);
}

}  // namespace rtgs::modules
