// Preprocessing Engine with one Preprocessing-BP Core (paper Sec. "Preprocessing Engine";
// Step 5 preprocessing BP): 2D -> 3D Gaussian gradients for 16 Gaussians in parallel; in
// tracking the per-Gaussian pose gradient, in mapping the Gaussian-parameter Adam update.
#pragma once

#include <cstdint>

#include <systemc>

#include "rtgs/platform/bus_master.hpp"

namespace rtgs::modules {

class PreprocessingEngine : public sc_core::sc_module {
 public:
  platform::BusMaster bus;  ///< 3D Gaussians in, gradients / updated Gaussians out
  sc_core::sc_signal<uint32_t> sig_busy, sig_batches;

  PreprocessingEngine(sc_core::sc_module_name name, int index);
  int index() const { return index_; }

  struct Stats {
    uint64_t gaussians = 0, batches = 0, busy_cycles = 0;
  };
  Stats stats;

 private:
  int index_;
};

}  // namespace rtgs::modules
