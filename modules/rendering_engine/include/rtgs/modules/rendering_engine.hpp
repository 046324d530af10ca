// Rendering Engine (paper Sec. "Rendering Engine"; Steps 3 rendering and 4 rendering BP for
// one 4x4 subtile at a time): 8 Rendering Cores (alpha unit per pixel, blending unit per pixel
// pair, early termination), 8 Rendering-BP Cores, pixel buffer, 2D FIFO and the R&B Buffer.
// The per-fragment arithmetic is the golden library's; this module holds the engine's memory
// port, its schedule and statistics, and its waveform signals.
#pragma once

#include <cstdint>
#include <string>

#include <systemc>

#include "rtgs/platform/bus_master.hpp"

namespace rtgs::modules {

class RenderingEngine : public sc_core::sc_module {
 public:
  platform::BusMaster bus;  ///< to the Gaussian Sharing Cache
  sc_core::sc_signal<uint32_t> sig_busy, sig_subtile;

  RenderingEngine(sc_core::sc_module_name name, int index);
  int index() const { return index_; }

  struct Stats {
    uint64_t subtiles = 0, busy_cycles = 0;
    uint64_t fragments_visited = 0, fragments_blended = 0, bp_fragments = 0;
    uint64_t lane_busy_cycles = 0, lane_total_cycles = 0;  ///< inside subtiles (imbalance)
    uint64_t rb_chunk_writes = 0, rb_chunk_reads = 0;      ///< R&B buffer traffic (chunks)
  };
  Stats stats;
  /// Account one subtile run on this engine (cycles from the timing model).
  void account_subtile(uint32_t subtile_id, uint64_t cycles, uint64_t visited, uint64_t blended, uint64_t bp,
                       uint64_t lane_busy, uint64_t lane_total, uint64_t rb_chunks);
  double utilisation(uint64_t window_cycles) const {
    return window_cycles ? double(stats.busy_cycles) / double(window_cycles) : 0.0;
  }

 private:
  int index_;
};

}  // namespace rtgs::modules
