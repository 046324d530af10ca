// Rendering Engine (paper Sec. "Rendering Engine"; Steps 3 rendering and 4 rendering BP for
// one 4x4 subtile at a time): 8 Rendering Cores (alpha unit per pixel, blending unit per pixel
// pair, early termination), 8 Rendering-BP Cores, pixel buffer, 2D FIFO and the R&B Buffer.
// Its thread takes a subtile from its WSU, fetches the subtile's list entries and 2D Gaussian
// records (and the pixels' targets) through the Gaussian Sharing Cache, spends the subtile's
// forward cycles (timing::re_subtile_timing; with the footprint rule at least its footprint
// tests) keeping the T*alpha*C values in its R&B buffer or, when they do not fit, writing them
// to its R&B area, then the BP cycles reading them back; at the end of the BP its 2D
// gradients are all out: it hands the subtile to its GMU (a full 2D-gradient output queue
// stalls it) or, with tech.gmu off, has issued them as atomic adds to the L2 during the BP and
// waits for the last one. Then it reports the subtile done to its WSU. The arithmetic itself
// is the golden library's (functional-first).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <systemc>

#include "rtgs/common/config.hpp"
#include "rtgs/modules/activity.hpp"
#include "rtgs/modules/fifo.hpp"
#include "rtgs/modules/work.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/platform/timeline.hpp"
#include "rtgs/timing/energy.hpp"

namespace rtgs::modules {

/// A Rendering Engine's on-chip buffers (paper Table "architecture configurations": the totals over the REs).
struct ReBuffers {
  uint64_t rb_bytes = 1024;        ///< R&B buffer: a subtile's T*alpha*C values stay on chip when they fit
  uint64_t pixel_bytes = 1536;     ///< pixel buffer: pixels of a subtile per pass (pixel_state_bytes each)
  uint32_t pixel_state_bytes = 72;
  uint64_t fifo2d_records = 26;    ///< 2D buffer: 2D records in flight between fetch and the alpha units
  int64_t round_trip_cycles = 2;   ///< a 2D-buffer round's fetch (the GSC's hit latency)
  static ReBuffers from_config(const Config& cfg);
};

class RenderingEngine : public sc_core::sc_module {
 public:
  platform::BusMaster bus;  ///< to the Gaussian Sharing Cache
  // Bound by the accelerator before the simulation starts.
  Fifo<SubtileJob>* jobs = nullptr;   ///< from its WSU
  Fifo<SubtileDone>* done = nullptr;  ///< to its WSU
  Fifo<GradPacket>* grads = nullptr;  ///< to its GMU (2D-gradient output queue)

  using Buffers = ReBuffers;
  RenderingEngine(sc_core::sc_module_name name, int index, const IterationBoard& board, const Clock& clock,
                  const Buffers& buffers = {});
  int index() const { return index_; }

  struct Stats {
    uint64_t subtiles = 0, busy_cycles = 0;
    uint64_t fragments_visited = 0, fragments_blended = 0, bp_fragments = 0;
    uint64_t lane_busy_cycles = 0, lane_total_cycles = 0;  ///< inside subtiles (imbalance)
    uint64_t rb_values_written = 0, rb_values_read = 0;    ///< R&B values through the GSC (spilled: the subtile's did not fit)
    uint64_t rb_values_on_chip = 0;                        ///< R&B values kept in the R&B buffer
    uint64_t pixel_passes = 0;     ///< extra passes over a subtile whose pixels did not fit the pixel buffer
    uint64_t fifo2d_bound_cycles = 0;  ///< forward cycles added because the 2D buffer limited the fetch
    uint64_t memory_stall_cycles = 0;  ///< phases stretched because the data came later than the compute needed it
    uint64_t port_wait_cycles = 0;     ///< of them: requests waiting for a Gaussian Sharing Cache port to take them
    uint64_t merge_stall_cycles = 0;   ///< blocked on its GMU's full queue or waiting for its last atomic
  };
  Stats stats;
  Activity activity;
  timing::UnitActions actions;  ///< this RE's operations and buffer accesses (energy.hpp)
  /// When it last finished a subtile (absolute).
  sc_core::sc_time last_done;
  /// Traced state: busy (1 while a subtile is in the engine), its subtile id, phase (0 idle,
  /// 1 forward, 2 BP, 3 handing its gradients over).
  bool traced_busy = false;  ///< (VCD: 1 bit)
  uint32_t traced_subtile = 0, traced_phase = 0;

 private:
  void thread();
  void run_subtile(SubtileJob& job, bool first);
  /// One blocking gather of pieces_ at `base` (the atomic baseline's RMWs); returns its completion (a simulated time).
  sc_core::sc_time gather(tlm::tlm_command cmd, uint64_t base, bool atomic = false,
                          const platform::WalkMemoExtension* memo = nullptr);
  /// Counts the time since `since` the RE was held issuing requests (all its slots in flight) as a memory stall.
  void issue_wait(const sc_core::sc_time& since);
  /// One phase: busy for `compute`; it lasts until `after_data` past the arrival of the data
  /// posted for it (BusMaster::post) and until `also`, if later (a memory stall); returns its length.
  sc_core::sc_time awaited_phase(const sc_core::sc_time& compute, const sc_core::sc_time& after_data,
                                 const sc_core::sc_time& also = sc_core::SC_ZERO_TIME);

  void rb_pieces(uint64_t bytes);

  int index_;
  const IterationBoard& board_;
  Clock clock_;
  Buffers buf_;
  std::vector<platform::GatherPiece> pieces_, rb_;
  std::vector<uint32_t> ids_;  // atomics: the gradients' Gaussians in BP order
  platform::TrackRef tl_;
  platform::SliceBatch tl_batch_;
};

}  // namespace rtgs::modules
