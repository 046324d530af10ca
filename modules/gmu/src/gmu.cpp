// Gradient Merging Unit thread (see gmu.hpp).
#include "rtgs/modules/gmu.hpp"

#include <string>

#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

using sc_core::sc_time;

GradientMergingUnit::GradientMergingUnit(sc_core::sc_module_name name, int index, int inputs_n, size_t in_depth,
                                         size_t out_depth, const IterationBoard& board, const Clock& clock)
    : sc_module(name),
      stage_queue(std::string(this->name()) + ".stage_queue", out_depth),
      index_(index),
      board_(board),
      clock_(clock) {
  tl_ = platform::TrackRef("RTGS accelerator", "GMU " + std::to_string(index), 300 + index);
  for (int i = 0; i < inputs_n; ++i) {
    inputs.push_back(std::make_unique<Fifo<GradPacket>>(std::string(this->name()) + ".in" + std::to_string(i), in_depth));
    inputs.back()->set_reader_event(&input_ev_);
  }
  SC_THREAD(thread);
}

void GradientMergingUnit::thread() {
  size_t ends = 0;
  for (;;) {
    wait_any_ready(inputs, input_ev_, &activity);
    // Round robin over the REs' queues.
    size_t pick = inputs.size();
    for (size_t i = 0; i < inputs.size() && pick == inputs.size(); ++i) {
      const size_t j = (rr_ + i) % inputs.size();
      if (inputs[j]->ready()) pick = j;
    }
    rr_ = (pick + 1) % inputs.size();
    const GradPacket pkt = inputs[pick]->pop();
    if (pkt.end) {
      if (++ends == inputs.size()) {
        ends = 0;
        tl_batch_.flush(tl_);
        stage_queue.write(MergedPacket{0, true}, &activity);
      }
      continue;
    }
    const IterationWork& w = *board_.work;
    if (pkt.atomic) {  // merged in the L2 already: the subtile's completion only
      ++stats.passed_through;
      stage_queue.write(MergedPacket{pkt.subtile, false}, &activity);
      continue;
    }
    const timing::MergeParams& mp = w.params->merge;
    const timing::GradientStats& gs = (*w.grads)[pkt.subtile];
    const uint32_t batches = mp.batches(gs.gradients);
    const sc_time start = sc_core::sc_time_stamp();
    if (batches > 0) {
      // The subtile's batches through the Benes network and the first adder level, one per
      // initiation interval.
      traced_busy = true;
      activity.set(Activity::kBusy);
      platform::sim_wait(clock_.cycles(int64_t(batches) * mp.batch_interval_cycles));
      activity.set(Activity::kInput);
      traced_busy = false;
    }
    if (platform::Timeline* tl = platform::timeline_recording())
      tl_batch_.add(*tl, tl_, "merge", start, sc_core::sc_time_stamp(), pkt.subtile);
    // The merged gradients leave the tree gmu_depth() cycles after the last batch went in.
    const sc_time t0 = sc_core::sc_time_stamp();
    stage_queue.write_delayed(MergedPacket{pkt.subtile, false}, clock_.cycles(mp.gmu_depth()), &activity);
    stats.stall_cycles += uint64_t(clock_.to_cycles(sc_core::sc_time_stamp() - t0));
    ++stats.subtiles;
    stats.gradients_in += gs.gradients;
    stats.merged_out += gs.unique;
    stats.batches += batches;
    stats.merge_adds += gs.gradients - gs.unique;
    stats.busy_cycles += uint64_t(batches) * uint64_t(mp.batch_interval_cycles);
    actions.ops.add += uint64_t(gs.gradients - gs.unique) * w.params->ops.gradient_components;
    traced_merges = uint32_t(stats.merged_out);
  }
}

}  // namespace rtgs::modules
