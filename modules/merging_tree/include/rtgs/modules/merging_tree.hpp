// Merging Tree (paper Sec. "Architecture Overview" and "Preprocessing Engine"; Step 5 pose
// gradient): sums the per-Gaussian pose gradients dL/dP_k the PEs produce into dL/dP for the
// Pose Computing Unit. It has one 16-lane input port per PE and accepts a batch's partial per
// cycle on each port (pipelined adder levels); when every PE has finished its batches, the sum
// needs ceil(log2(pe.count x pe.lanes)) adder levels more before it goes to the Pose Unit.
#pragma once

#include <cstdint>
#include <vector>

#include <systemc>

#include "rtgs/platform/timeline.hpp"

#include "rtgs/modules/activity.hpp"
#include "rtgs/modules/fifo.hpp"
#include "rtgs/modules/work.hpp"
#include "rtgs/timing/energy.hpp"

namespace rtgs::modules {

class MergingTree : public sc_core::sc_module {
 public:
  Fifo<PosePartial> in;             ///< from every PE
  Fifo<PoseTotal>* out = nullptr;   ///< to the Pose Unit (bound by the accelerator)

  MergingTree(sc_core::sc_module_name name, int pes, size_t depth, const IterationBoard& board, const Clock& clock);

  struct Stats {
    uint64_t partials = 0, gaussians = 0, reductions = 0;
  };
  Stats stats;
  Activity activity;
  timing::UnitActions actions;
  bool traced_busy = false;  ///< (VCD: 1 bit)
  uint32_t traced_partials = 0;

 private:
  void thread();
  platform::TrackRef tl_{"RTGS accelerator", "merging tree", 600};
  int pes_;
  const IterationBoard& board_;
  Clock clock_;
};

}  // namespace rtgs::modules
