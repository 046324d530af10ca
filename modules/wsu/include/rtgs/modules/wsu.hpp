// Workload Scheduling Unit (paper Sec. "Rendering Engine", WSU): records each pixel's
// completion order in an iteration (FIFO of 8 light, LIFO of 8 heavy pixels), forms heavy-light
// pairs in a configuration table and uses them for the same subtile in the next iteration.
// The tables and the pairing rule are timing::Wsu (rtgs_timing); this module carries the
// unit's statistics and waveform signal.
#pragma once

#include <cstdint>

#include <systemc>

namespace rtgs::modules {

class WorkloadSchedulingUnit : public sc_core::sc_module {
 public:
  sc_core::sc_signal<uint32_t> sig_tables;  ///< configuration tables written (pairing activity)

  explicit WorkloadSchedulingUnit(sc_core::sc_module_name name);
  void reset() {}

  struct Stats {
    uint64_t tables_written = 0, subtiles_with_table = 0, subtiles_default = 0;
  };
  Stats stats;
  void account(uint64_t tables, uint64_t served_table, uint64_t served_default);
};

}  // namespace rtgs::modules
