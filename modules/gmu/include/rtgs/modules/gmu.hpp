// Gradient Merging Unit (paper Sec. "Gradient Merging Unit"; Step 4 pixel -> tile-level
// gradient aggregation): a Benes network clusters the gradients of the same Gaussian coming
// from its 4 Rendering Engines, a reduction tree with bypass links sums each cluster, and a
// stage queue feeds the Stage Buffer. Its thread takes its REs' gradient queues round robin:
// a subtile's B = ceil(G / 16) gradient batches occupy the pipelined GMU for B cycles
// (gmu.batch_interval_cycles) in the thread, and its merged gradients (one per unique
// Gaussian) leave the tree 7 Benes stages + 4 adder levels later into the stage queue (a slot
// taken when the last batch enters, the packet visible when it leaves the tree). A full stage
// queue stalls the GMU, and so its REs. With tech.gmu off the REs' gradients went to the L2
// atomics: the GMU only passes the subtile's completion on to the Stage Buffer.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <systemc>

#include "rtgs/platform/timeline.hpp"

#include "rtgs/modules/activity.hpp"
#include "rtgs/modules/fifo.hpp"
#include "rtgs/modules/work.hpp"
#include "rtgs/timing/energy.hpp"

namespace rtgs::modules {

class GradientMergingUnit : public sc_core::sc_module {
 public:
  /// One input queue per RE it serves (the RE's 2D-gradient output queue, re.grad_queue_depth
  /// subtiles).
  std::vector<std::unique_ptr<Fifo<GradPacket>>> inputs;
  Fifo<MergedPacket> stage_queue;  ///< to the Stage Buffer

  GradientMergingUnit(sc_core::sc_module_name name, int index, int inputs_n, size_t in_depth, size_t out_depth,
                      const IterationBoard& board, const Clock& clock);
  int index() const { return index_; }

  struct Stats {
    uint64_t subtiles = 0, gradients_in = 0, merged_out = 0, batches = 0, busy_cycles = 0;
    uint64_t merge_adds = 0;       ///< gradients added into an earlier one of the same Gaussian (G - U)
    uint64_t passed_through = 0;   ///< tech.gmu off: subtiles merged by the L2 atomics
    uint64_t stall_cycles = 0;     ///< waiting for room in the stage queue
  };
  Stats stats;
  Activity activity;
  timing::UnitActions actions;
  /// Traced state: busy (1 while a subtile's batches occupy it), merged gradients emitted (low 32 bits).
  bool traced_busy = false;  ///< (VCD: 1 bit)
  uint32_t traced_merges = 0;

 private:
  void thread();
  platform::TrackRef tl_{"RTGS accelerator", "GMU", 300};
  platform::SliceBatch tl_batch_;
  int index_;
  const IterationBoard& board_;
  Clock clock_;
  sc_core::sc_event input_ev_;
  size_t rr_ = 0;
};

}  // namespace rtgs::modules
