// Preprocessing Engine with one Preprocessing-BP Core (paper Sec. "Preprocessing Engine";
// Step 5 preprocessing BP): 2D -> 3D Gaussian gradients for 16 Gaussians in parallel; in
// tracking the per-Gaussian pose gradient (to the Merging Tree), in mapping the
// Gaussian-parameter Adam update. Its thread takes batches from the Stage Buffer, reads the
// batch's 3D Gaussians from the store (and, in the atomic-add baseline, their merged 2D
// gradients from the L2) through the Gaussian Sharing Cache, spends the batch's cycles
// (pipeline fill once per iteration + per batch + Adam; the Adam step also reads and writes the
// batch's moments in the optimiser state block), writes the updated Gaussians (mapping) or the
// pruning scores (tracking frames that prune), and hands the batch's pose gradients to the
// Merging Tree. A batch's data are fetched when it starts; the batch's cycles run while they
// arrive (a memory stall when they come later than the pipeline needs them).
#pragma once

#include <cstdint>
#include <vector>

#include <systemc>

#include "rtgs/platform/timeline.hpp"

#include "rtgs/modules/activity.hpp"
#include "rtgs/modules/fifo.hpp"
#include "rtgs/modules/work.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/timing/energy.hpp"

namespace rtgs::modules {

class PreprocessingEngine : public sc_core::sc_module {
 public:
  platform::BusMaster bus;  ///< 3D Gaussians in, scores / updated Gaussians out (Gaussian Sharing Cache)
  Fifo<PeBatch>* in = nullptr;         ///< from the Stage Buffer (bound by the accelerator)
  Fifo<PosePartial>* tree = nullptr;   ///< to the Merging Tree

  /// Its buffers (paper Table "architecture configurations": totals over the PEs): a batch whose
  /// 3D data (or outputs) do not fit runs in passes, each fetched when the previous one is used.
  struct Buffers {
    uint64_t buffer3d_bytes = 640, output_bytes = 960;
  };
  PreprocessingEngine(sc_core::sc_module_name name, int index, const IterationBoard& board, const Clock& clock,
                      Buffers buffers);
  int index() const { return index_; }

  struct Stats {
    uint64_t gaussians = 0, batches = 0, busy_cycles = 0, memory_stall_cycles = 0;
    uint64_t extra_passes = 0;  ///< passes beyond one per batch (a batch larger than its 3D or output buffer)
  };
  Stats stats;
  Activity activity;
  timing::UnitActions actions;
  sc_core::sc_time last_done;  ///< when it last finished a batch (absolute)
  /// Traced state: busy, batches done (low 32 bits).
  bool traced_busy = false;  ///< (VCD: 1 bit)
  uint32_t traced_batches = 0;

 private:
  void thread();
  platform::TrackRef tl_{"RTGS accelerator", "PE", 500};
  platform::SliceBatch tl_batch_;
  /// pieces_ (offsets from base_): the ids' elements of the store arrays the step needs (tracking:
  /// position, scale, rotation and view-dependent colour; mapping: all) and, with `moments` and
  /// an optimiser block, of its moment arrays.
  void batch_pieces(const uint32_t* ids, size_t n, bool mapping, bool moments);
  Buffers buf_;
  uint64_t base_ = 0;
  int index_;
  const IterationBoard& board_;
  Clock clock_;
  std::vector<platform::GatherPiece> pieces_, grad_pieces_;
  platform::GatherSummary pieces_sum_;  // of pieces_ (read and written back with the same pieces)
};

}  // namespace rtgs::modules
