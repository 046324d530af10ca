// Stage Buffer thread (see stage_buffer.hpp).
#include "rtgs/modules/stage_buffer.hpp"

#include <string>

#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

using sc_core::sc_time;

StageBuffer::StageBuffer(sc_core::sc_module_name name, uint64_t capacity_entries, int pes, size_t pe_depth,
                         UnitContext& ctx)
    : sc_module(name), bus(std::string(this->name()), platform::kInitRtgs, 300), capacity_(capacity_entries), ctx_(ctx) {
  bus.set_auto_sync(false);
  for (int i = 0; i < pes; ++i)
    to_pe.push_back(std::make_unique<Fifo<PeBatch>>(std::string(this->name()) + ".to_pe" + std::to_string(i), pe_depth));
  SC_THREAD(thread);
}

void StageBuffer::bind_input(Fifo<MergedPacket>& q) {
  q.set_reader_event(&input_ev_);
  inputs.push_back(&q);
}

void StageBuffer::begin() {
  const IterationWork& w = *ctx_.work;
  lists_.clear();
  for (const auto& t : w.in->tile_gaussians) lists_.push_back(&t);
  model_.reset(w.params->stage, lists_);
  remaining_ = w.tile_subtiles;
  tile_done_.assign(remaining_.size(), sc_time());
  done_so_far_ = sc_time();
  port_free_ = sc_time();
  next_tile_ = 0;
  cur_.ids.clear();
  held_.clear();
  open_ = true;  // (the PE round robin continues from the last iteration)
  traced_busy = 1;
}

void StageBuffer::emit(PeBatch&& b) {
  ++stats.batches;
  if (!ctx_.work->params->pe.pipelining) {
    held_.push_back(std::move(b));  // the PEs start once rendering has ended
    return;
  }
  auto& q = *to_pe[rr_];
  rr_ = (rr_ + 1) % to_pe.size();
  const sc_time t0 = sc_core::sc_time_stamp();
  q.write(std::move(b));
  stats.stall_cycles += uint64_t(ctx_.to_cycles(sc_core::sc_time_stamp() - t0));
}

void StageBuffer::process_tile() {
  const IterationWork& w = *ctx_.work;
  // Tiles are stepped in processing order: a Gaussian's gradient is final when its last tile
  // and every tile before it are in.
  if (next_tile_ < tile_done_.size()) done_so_far_ = std::max(done_so_far_, tile_done_[next_tile_]);
  model_.step(step_);
  ++stats.tiles;
  const uint64_t rec = w.addr.grad_record_bytes;
  const uint64_t entry = timing::sram_groups(w.params->stage.entry_bytes);
  // Spills and refills: the entries' partial sums to / from their Gaussians' records (posted:
  // the order is known, so refills are prefetched; the traffic occupies the memory system).
  sc_time traffic;  // the later of the spill / refill completions (posted)
  for (int dir = 0; dir < 2; ++dir) {
    const auto& ids = dir == 0 ? step_.spilled : step_.refilled;
    if (ids.empty()) continue;
    pieces_.clear();
    for (uint32_t id : ids) platform::push_piece(pieces_, uint64_t(id) * rec, uint32_t(rec));
    bus.gather(dir == 0 ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND, w.addr.grad_records, pieces_);
    traffic = std::max(traffic, bus.take_local_time());
  }
  if (platform::Timeline* tl = platform::timeline_recording())
    tl_batch_.add(*tl, tl_, "tiles (evict, spill, refill)", sc_core::sc_time_stamp(), sc_core::sc_time_stamp() + traffic,
                  int64_t(stats.tiles));
  stats.spills += step_.spilled.size();
  stats.refills += step_.refilled.size();
  stats.completions += step_.completed.size();
  stats.occupancy_sum += step_.occupancy_after;
  stats.max_occupancy = std::max<uint64_t>(stats.max_occupancy, model_.totals().peak_occupancy);
  auto& e = ctx_.energy.stage;
  e.sram_read += (step_.completed.size() + step_.spilled.size()) * entry;
  e.sram_write += step_.refilled.size() * entry;
  traced_occupancy = step_.occupancy_after;
  if (platform::Timeline* tl = platform::timeline_recording()) {
    const uint32_t id = tl_.id(*tl);
    tl_level_.sample(*tl, id, "stage buffer occupancy (entries)", sc_core::sc_time_stamp(), double(step_.occupancy_after));
  }
  traced_spills = uint32_t(stats.spills);
  traced_refills = uint32_t(stats.refills);
  const size_t lanes = size_t(w.params->pe.lanes);
  for (uint32_t id : step_.completed) {
    cur_.ids.push_back(id);
    cur_.ready = done_so_far_;
    if (cur_.ids.size() == lanes) {
      PeBatch b;
      b.ids.swap(cur_.ids);
      b.ready = cur_.ready;
      cur_.ids.reserve(lanes);
      emit(std::move(b));
    }
  }
}

void StageBuffer::finish() {
  // Rendering has ended: every tile has completed (each subtile sends one packet).
  while (next_tile_ < remaining_.size() && model_.next_tile() < model_.tiles()) {  // (none normally left)
    process_tile();
    ++next_tile_;
  }
  if (!cur_.ids.empty()) {
    PeBatch b;
    b.ids.swap(cur_.ids);
    b.ready = cur_.ready;
    emit(std::move(b));
  }
  // Without RE/PE pipelining the PEs start once rendering has ended (the last merge is in).
  for (auto& b : held_) b.ready = std::max(b.ready, done_so_far_);
  for (auto& b : held_) {
    auto& q = *to_pe[rr_];
    rr_ = (rr_ + 1) % to_pe.size();
    q.write(std::move(b));
  }
  held_.clear();
  for (auto& q : to_pe) q->write(PeBatch{{}, true, {}});
  open_ = false;
  traced_busy = 0;
}

void StageBuffer::thread() {
  size_t ends = 0;
  for (;;) {
    // The packet that is ready first among the queues' heads.
    Fifo<MergedPacket>* pick = nullptr;
    for (auto* q : inputs)
      if (!q->empty() && (pick == nullptr || q->front().end < pick->front().end ||
                          (q->front().end == pick->front().end && q->front().ready < pick->front().ready)))
        pick = q;
    if (pick == nullptr) {
      platform::sim_wait(input_ev_);
      continue;
    }
    const MergedPacket pkt = pick->pop();
    if (pkt.end) {
      if (++ends == inputs.size()) {
        ends = 0;
        if (!open_) begin();
        finish();
        tl_batch_.flush(tl_);
      }
      continue;
    }
    if (!open_) begin();
    const IterationWork& w = *ctx_.work;
    const uint32_t unique = (*w.grads)[pkt.subtile].unique;
    if (w.params->merge.gmu) {
      ++stats.accumulations;
      auto& e = ctx_.energy.stage;
      const uint64_t entry = timing::sram_groups(w.params->stage.entry_bytes);
      e.add += uint64_t(unique) * w.params->ops.gradient_components;
      e.sram_read += uint64_t(unique) * entry;
      e.sram_write += uint64_t(unique) * entry;
    }
    // Accumulation: the subtile's merged gradients are in at `ready`, or later when the port is
    // busy with earlier ones (stage.accumulate_cycles per merged gradient; 0: keeps up).
    sc_time done = pkt.ready;
    if (const int acc = w.params->merge.accumulate_cycles; acc > 0 && unique > 0) {
      const sc_time s0 = std::max(pkt.ready, port_free_);
      port_free_ = s0 + ctx_.cycles(int64_t(unique) * acc);
      done = port_free_;
      stats.busy_cycles += uint64_t(unique) * uint64_t(acc);
    }
    const uint32_t t = w.geom[pkt.subtile].tile_index;
    tile_done_[t] = std::max(tile_done_[t], done);
    if (remaining_[t] > 0) --remaining_[t];
    while (next_tile_ < remaining_.size() && remaining_[next_tile_] == 0 && model_.next_tile() < model_.tiles()) {
      process_tile();
      ++next_tile_;
    }
  }
}

}  // namespace rtgs::modules
