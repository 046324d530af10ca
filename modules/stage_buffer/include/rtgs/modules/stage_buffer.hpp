// Stage Buffer (paper Sec. "Gradient Merging Unit", inter-tile aggregation): accumulates the
// GMUs' tile-level gradients into Gaussian-level ones and evicts a Gaussian to the PEs once
// all its contributions are in; when full, the entry used farthest in the future spills to
// memory (counted; its partial sum is refilled when the Gaussian reappears).
#pragma once

#include <cstdint>

#include <systemc>

#include "rtgs/platform/bus_master.hpp"

namespace rtgs::modules {

class StageBuffer : public sc_core::sc_module {
 public:
  platform::BusMaster bus;  ///< spills and refills
  sc_core::sc_signal<uint32_t> sig_occupancy;

  StageBuffer(sc_core::sc_module_name name, uint64_t capacity_entries);
  uint64_t capacity() const { return capacity_; }

  struct Stats {
    uint64_t accumulations = 0, evictions = 0, spills = 0, refills = 0, max_occupancy = 0;
    double mean_occupancy = 0;
  };
  Stats stats;

 private:
  uint64_t capacity_;
};

}  // namespace rtgs::modules
