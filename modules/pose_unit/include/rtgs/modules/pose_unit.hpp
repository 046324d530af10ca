// Pose Computing Unit (paper Sec. "Architecture Overview", Step 5 pose update): takes the
// Merging Tree's dL/dP, runs Adam on (rho, theta) and exposure (a, b), applies
// T <- Exp(tau) T and tests convergence (pose.update_cycles), and reads / writes the pose block
// in shared memory through its own socket: read at frame start, written back after the SMs'
// pruning_done (tracking) or with a mapping view's gradients. Its thread ends every iteration:
// the accelerator waits for it. The update arithmetic is the golden library's.
#pragma once

#include <cstdint>
#include <exception>
#include <vector>

#include <systemc>

#include "rtgs/platform/timeline.hpp"

#include "rtgs/modules/activity.hpp"
#include "rtgs/modules/fifo.hpp"
#include "rtgs/modules/work.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/timing/energy.hpp"

namespace rtgs::modules {

/// Accelerator -> Pose Unit: move the pose block between the unit and shared memory.
struct PoseCommand {
  enum Kind { Load, Store } kind = Load;
  uint64_t addr = 0;
  void* data = nullptr;  ///< Load: filled; Store: written (size bytes)
  size_t size = 0;
  bool update = false;     ///< Store of a tracking update (the pose written back after pruning_done)
  bool converged = false;  ///< that update's convergence test (the golden arithmetic's answer)
};

class PoseUnit : public sc_core::sc_module {
 public:
  platform::BusMaster bus;  ///< pose block read / write-back
  Fifo<PoseTotal> totals;   ///< from the Merging Tree
  Fifo<PoseCommand> commands;

  PoseUnit(sc_core::sc_module_name name, const IterationBoard& board, const Clock& clock);

  /// Iterations ended / commands done so far, and the event notified on each.
  uint64_t iterations_done() const { return iterations_; }
  uint64_t commands_done() const { return commands_done_; }
  const sc_core::sc_event& done_event() const { return done_ev_; }
  /// The error of the last command (null: none); the accelerator rethrows it.
  std::exception_ptr error() const { return error_; }

  struct Stats {
    uint64_t updates = 0, converged_frames = 0, loads = 0, stores = 0;
  };
  Stats stats;
  /// busy: the update; stall_memory: its pose-block loads and stores.
  Activity activity;
  timing::UnitActions actions;
  bool traced_busy = false;  ///< (VCD: 1 bit)
  uint32_t traced_updates = 0;
  uint32_t traced_converged = 0;  ///< the last tracking update converged

 private:
  void thread();
  platform::TrackRef tl_{"RTGS accelerator", "pose unit", 700};
  const IterationBoard& board_;
  Clock clock_;
  sc_core::sc_event input_ev_, done_ev_;
  uint64_t iterations_ = 0, commands_done_ = 0;
  std::exception_ptr error_;
};

}  // namespace rtgs::modules
