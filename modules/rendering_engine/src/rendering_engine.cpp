#include "rtgs/modules/rendering_engine.hpp"

namespace rtgs::modules {

RenderingEngine::RenderingEngine(sc_core::sc_module_name name, int index)
    : sc_module(name), bus(std::string(this->name()), platform::kInitRtgs, index), sig_busy("busy"),
      sig_subtile("subtile"), index_(index) {}

void RenderingEngine::account_subtile(uint32_t subtile_id, uint64_t cycles, uint64_t visited, uint64_t blended,
                                      uint64_t bp, uint64_t lane_busy, uint64_t lane_total, uint64_t rb_chunks) {
  ++stats.subtiles;
  stats.busy_cycles += cycles;
  stats.fragments_visited += visited;
  stats.fragments_blended += blended;
  stats.bp_fragments += bp;
  stats.lane_busy_cycles += lane_busy;
  stats.lane_total_cycles += lane_total;
  stats.rb_chunk_writes += rb_chunks;
  stats.rb_chunk_reads += rb_chunks;
  sig_subtile.write(subtile_id);
}

}  // namespace rtgs::modules
