// Merging Tree and Pose Computing Unit (paper Sec. "Architecture Overview", Step 5 pose
// update): the tree sums the PEs' per-Gaussian pose gradients; the unit runs Adam on
// (rho, theta) and exposure (a, b), applies T <- Exp(tau) T, tests convergence and writes the
// pose block back to shared memory.
#pragma once

#include <cstdint>

#include <systemc>

#include "rtgs/platform/bus_master.hpp"

namespace rtgs::modules {

class PoseUnit : public sc_core::sc_module {
 public:
  platform::BusMaster bus;  ///< pose block read / write-back
  sc_core::sc_signal<uint32_t> sig_updates, sig_converged;

  explicit PoseUnit(sc_core::sc_module_name name);

  struct Stats {
    uint64_t reductions = 0, updates = 0, converged_frames = 0, busy_cycles = 0;
  };
  Stats stats;
};

}  // namespace rtgs::modules
