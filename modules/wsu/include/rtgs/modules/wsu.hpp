// Workload Scheduling Unit (paper Sec. "Rendering Engine", WSU): records each pixel's
// completion order in an iteration (FIFO of 8 light, LIFO of 8 heavy pixels), forms heavy-light
// pairs in a configuration table and uses them for the same subtile in the next iteration.
#pragma once

#include <array>
#include <cstdint>
#include <unordered_map>

#include <systemc>

namespace rtgs::modules {

class WorkloadSchedulingUnit : public sc_core::sc_module {
 public:
  using Pairs = std::array<std::array<uint8_t, 2>, 8>;
  sc_core::sc_signal<uint32_t> sig_tables;  ///< configuration tables written (pairing activity)

  explicit WorkloadSchedulingUnit(sc_core::sc_module_name name);

  /// Pairs for `subtile` this iteration: the table recorded last iteration, else (2k, 2k+1).
  Pairs pairs(uint32_t subtile) const;
  /// Record the completion order (pixel ids, earliest first) of `subtile` for the next iteration.
  void record(uint32_t subtile, const std::array<uint8_t, 16>& completion_order);
  void reset() { tables_.clear(); }

  struct Stats {
    uint64_t tables_written = 0, subtiles_with_table = 0, subtiles_default = 0;
  };
  mutable Stats stats;

 private:
  std::unordered_map<uint32_t, Pairs> tables_;
};

}  // namespace rtgs::modules
