// Stage Buffer (paper Sec. "Gradient Merging Unit", inter-tile aggregation): accumulates the
// GMUs' merged (tile-level) gradients into Gaussian-level ones in its 16 KB of entries and
// sends a Gaussian to the PEs once all its contributions are in. Its thread takes the GMUs'
// stage queues as their packets arrive; when a tile's first packet comes it steps the
// replacement model (stage_model.hpp: 409 entries of 40 B, Belady on the known tile order) for
// that tile and the next: entries that must make room spill to their Gaussian's gradient
// record in memory (posted writes) and spilled Gaussians that occur again are refilled (reads
// through its own socket, one tile ahead); a packet's gradients accumulate only once its
// tile's refills are in (a memory stall otherwise), at stage.accumulate_cycles per merged
// gradient on stage.ports ports. When a tile and every tile before it are accumulated, its
// complete Gaussians leave in batches of pe.lanes, round robin over the PEs (a full PE queue
// stalls the Stage Buffer). Without RE/PE pipelining the batches are held until rendering ends.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <systemc>

#include "rtgs/platform/timeline.hpp"

#include "rtgs/modules/activity.hpp"
#include "rtgs/modules/fifo.hpp"
#include "rtgs/modules/stage_model.hpp"
#include "rtgs/modules/work.hpp"
#include "rtgs/platform/bus_master.hpp"
#include "rtgs/timing/energy.hpp"

namespace rtgs::modules {

class StageBuffer : public sc_core::sc_module {
 public:
  platform::BusMaster bus;  ///< spills and refills (Gaussian Sharing Cache)
  std::vector<Fifo<MergedPacket>*> inputs;          ///< the GMUs' stage queues (bound by the accelerator)
  std::vector<std::unique_ptr<Fifo<PeBatch>>> to_pe;  ///< one queue per PE

  struct Params {
    StageParams model;         ///< capacity in entries, entry bytes (unlimited: set per iteration from tech.gmu)
    int accumulate_cycles = 1; ///< stage.accumulate_cycles per merged gradient and port
    int ports = 4;             ///< stage.ports
    int pes = 16;
    size_t pe_depth = 2;
  };
  StageBuffer(sc_core::sc_module_name name, const Params& p, const IterationBoard& board, const Clock& clock);
  uint64_t capacity() const { return p_.model.capacity; }
  /// Attach a GMU queue (it wakes this unit).
  void bind_input(Fifo<MergedPacket>& q);

  struct Stats {
    uint64_t accumulations = 0, completions = 0, spills = 0, refills = 0, max_occupancy = 0;
    uint64_t batches = 0, tiles = 0;
    uint64_t occupancy_sum = 0;    ///< occupancy sampled after each tile (mean = sum / tiles)
    uint64_t stall_cycles = 0;     ///< blocked on a full PE queue
    uint64_t busy_cycles = 0;      ///< accumulating
    uint64_t refill_wait_cycles = 0;  ///< a packet waited for its tile's refills
    uint64_t port_wait_cycles = 0;    ///< a spill or refill request waited for a GSC port to take it
  };
  Stats stats;
  Activity activity;
  timing::UnitActions actions;
  /// Traced state: occupancy (entries), spills and refills so far (low 32 bits), busy (1 from
  /// the iteration's first merged subtile until its last batch has left).
  uint32_t traced_occupancy = 0, traced_spills = 0, traced_refills = 0;
  bool traced_busy = false;  ///< (VCD: 1 bit)

 private:
  void thread();
  platform::TrackRef tl_{"RTGS accelerator", "stage buffer", 400};
  platform::LevelSampler tl_level_;
  platform::SliceBatch tl_batch_;
  void begin();
  /// Steps the replacement model through tile `t` (spills, refills, completions recorded).
  void step_through(size_t t);
  /// Emits the completions of every fully accumulated tile, in order.
  void emit_ready();
  void emit(PeBatch&& b);
  void finish();

  Params p_;
  const IterationBoard& board_;
  Clock clock_;
  sc_core::sc_event input_ev_;
  StageBufferModel model_;
  StageStep step_;
  std::vector<const std::vector<uint32_t>*> lists_;
  std::vector<uint32_t> remaining_;  // per tile: subtiles not yet accumulated
  std::vector<sc_core::sc_time> refilled_at_;  // per stepped tile: when its refills are in (absolute)
  std::vector<std::vector<uint32_t>> completed_;  // per stepped tile: its complete Gaussians
  size_t stepped_ = 0, emitted_ = 0, rr_in_ = 0;
  bool open_ = false;
  PeBatch cur_;
  size_t rr_ = 0;
  std::vector<PeBatch> held_;
  std::vector<platform::GatherPiece> pieces_;
};

}  // namespace rtgs::modules
