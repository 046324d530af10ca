// Stage Buffer thread (see stage_buffer.hpp).
#include "rtgs/modules/stage_buffer.hpp"

#include <algorithm>
#include <string>

#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

using sc_core::sc_time;

StageBuffer::StageBuffer(sc_core::sc_module_name name, const Params& p, const IterationBoard& board,
                         const Clock& clock)
    : sc_module(name), bus(std::string(this->name()), platform::kInitRtgs, 300), p_(p), board_(board), clock_(clock) {
  bus.set_auto_sync(false);
  for (int i = 0; i < p.pes; ++i)
    to_pe.push_back(std::make_unique<Fifo<PeBatch>>(std::string(this->name()) + ".to_pe" + std::to_string(i), p.pe_depth));
  SC_THREAD(thread);
}

void StageBuffer::bind_input(Fifo<MergedPacket>& q) {
  q.set_reader_event(&input_ev_);
  inputs.push_back(&q);
}

void StageBuffer::begin() {
  const IterationWork& w = *board_.work;
  lists_.clear();
  for (const auto& t : *w.tile_gaussians) lists_.push_back(&t);
  StageParams mp = p_.model;
  mp.unlimited = !w.params->merge.gmu;  // the atomics accumulate in the L2
  model_.reset(mp, lists_);
  remaining_ = w.tile_subtiles;
  refilled_at_.assign(remaining_.size(), sc_time());
  completed_.resize(remaining_.size());
  stepped_ = emitted_ = 0;
  cur_.ids.clear();
  held_.clear();
  open_ = true;  // (the PE round robin continues from the last iteration)
  traced_busy = true;
}

void StageBuffer::step_through(size_t t) {
  const IterationWork& w = *board_.work;
  for (; stepped_ <= t && stepped_ < remaining_.size() && model_.next_tile() < model_.tiles(); ++stepped_) {
    model_.step(step_);
    ++stats.tiles;
    const uint64_t rec = w.addr.grad_record_bytes;
    const uint64_t entry = p_.model.entry_bytes;
    // Spills: the evicted partial sums to their Gaussians' records (posted: a write buffer).
    // Refills: the tile's spilled Gaussians back; its packets accumulate once they are in.
    // (a request waits for a free Gaussian Sharing Cache port: the Stage Buffer waits on memory)
    const sc_time issued = sc_core::sc_time_stamp();
    sc_time refilled_at = issued;
    for (int dir = 0; dir < 2; ++dir) {
      const auto& ids = dir == 0 ? step_.spilled : step_.refilled;
      if (ids.empty()) continue;
      pieces_.clear();
      for (uint32_t id : ids) platform::push_piece(pieces_, uint64_t(id) * rec, uint32_t(rec));
      ActivityScope mem(&activity, Activity::kMemory);
      bus.gather(dir == 0 ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND, w.addr.grad_records, pieces_);
      const sc_time done = sc_core::sc_time_stamp() + bus.take_local_time();
      if (dir == 1) refilled_at = done;
    }
    if (sc_core::sc_time_stamp() > issued) stats.port_wait_cycles += uint64_t(clock_.to_cycles(sc_core::sc_time_stamp() - issued));
    refilled_at_[stepped_] = refilled_at;
    if (platform::Timeline* tl = platform::timeline_recording())
      tl_batch_.add(*tl, tl_, "tiles (evict, spill, refill)", issued, std::max(refilled_at, sc_core::sc_time_stamp()),
                    int64_t(stats.tiles));
    stats.spills += step_.spilled.size();
    stats.refills += step_.refilled.size();
    stats.completions += step_.completed.size();
    stats.occupancy_sum += step_.occupancy_after;
    stats.max_occupancy = std::max<uint64_t>(stats.max_occupancy, model_.totals().peak_occupancy);
    actions.read(timing::kStageBuffer, (step_.completed.size() + step_.spilled.size()) * entry);
    actions.write(timing::kStageBuffer, step_.refilled.size() * entry);
    traced_occupancy = step_.occupancy_after;
    if (platform::Timeline* tl = platform::timeline_recording()) {
      const uint32_t id = tl_.id(*tl);
      tl_level_.sample(*tl, id, "stage buffer occupancy (entries)", sc_core::sc_time_stamp(), double(step_.occupancy_after));
    }
    traced_spills = uint32_t(stats.spills);
    traced_refills = uint32_t(stats.refills);
    completed_[stepped_].swap(step_.completed);
  }
}

void StageBuffer::emit_ready() {
  // A Gaussian's gradient is final when its last tile and every tile before it are in.
  const size_t lanes = size_t(board_.work->params->pe.lanes);
  for (; emitted_ < stepped_ && remaining_[emitted_] == 0; ++emitted_) {
    for (uint32_t id : completed_[emitted_]) {
      cur_.ids.push_back(id);
      if (cur_.ids.size() == lanes) {
        PeBatch b;
        b.ids.swap(cur_.ids);
        cur_.ids.reserve(lanes);
        emit(std::move(b));
      }
    }
    completed_[emitted_].clear();
  }
}

void StageBuffer::emit(PeBatch&& b) {
  ++stats.batches;
  if (!board_.work->params->pe.pipelining) {
    held_.push_back(std::move(b));  // the PEs start once rendering has ended
    return;
  }
  auto& q = *to_pe[rr_];
  rr_ = (rr_ + 1) % to_pe.size();
  const sc_time t0 = sc_core::sc_time_stamp();
  q.write(std::move(b), &activity);
  stats.stall_cycles += uint64_t(clock_.to_cycles(sc_core::sc_time_stamp() - t0));
}

void StageBuffer::finish() {
  // Rendering has ended: every tile has completed (each subtile sends one packet).
  step_through(remaining_.size());
  emit_ready();
  if (!cur_.ids.empty()) {
    PeBatch b;
    b.ids.swap(cur_.ids);
    emit(std::move(b));
  }
  // Without RE/PE pipelining the PEs start now (the last merge is in).
  for (auto& b : held_) {
    auto& q = *to_pe[rr_];
    rr_ = (rr_ + 1) % to_pe.size();
    q.write(std::move(b), &activity);
  }
  held_.clear();
  for (auto& q : to_pe) q->write(PeBatch{{}, true}, &activity);
  open_ = false;
  traced_busy = false;
}

void StageBuffer::thread() {
  size_t ends = 0;
  for (;;) {
    wait_any_ready(inputs, input_ev_, &activity);
    Fifo<MergedPacket>* pick = nullptr;
    for (size_t i = 0; i < inputs.size() && pick == nullptr; ++i) {
      const size_t j = (rr_in_ + i) % inputs.size();
      if (inputs[j]->ready()) {
        pick = inputs[j];
        rr_in_ = (j + 1) % inputs.size();
      }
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
    const IterationWork& w = *board_.work;
    const uint32_t t = w.geom[pkt.subtile].tile_index;
    step_through(t + 1);  // this tile's refills, and the next tile's ahead
    if (w.params->merge.gmu) {
      // The tile's spilled partial sums must be back before its gradients accumulate.
      const sc_time now = sc_core::sc_time_stamp();
      if (refilled_at_[t] > now) {
        activity.set(Activity::kMemory);
        platform::sim_wait(refilled_at_[t] - now);
        stats.refill_wait_cycles += uint64_t(clock_.to_cycles(refilled_at_[t] - now));
      }
      const uint32_t unique = (*w.grads)[pkt.subtile].unique;
      ++stats.accumulations;
      const uint64_t entry = p_.model.entry_bytes;
      actions.ops.add += uint64_t(unique) * w.params->ops.gradient_components;
      actions.read(timing::kStageBuffer, uint64_t(unique) * entry);
      actions.write(timing::kStageBuffer, uint64_t(unique) * entry);
      const int64_t cyc = (int64_t(unique) * p_.accumulate_cycles + p_.ports - 1) / std::max(p_.ports, 1);
      if (cyc > 0) {
        activity.set(Activity::kBusy);
        platform::sim_wait(clock_.cycles(cyc));
        stats.busy_cycles += uint64_t(cyc);
      }
      activity.set(Activity::kInput);
    }
    if (remaining_[t] > 0) --remaining_[t];
    emit_ready();
  }
}

}  // namespace rtgs::modules
