// Platform smoke run: a DMA-like initiator streams a buffer into the modelled memory and
// reads it back through TLM-2.0 b_transport with annotated delay and temporal decoupling.
// Proves that the SystemC kernel, the sockets and the timing annotations work end to end.
#pragma once

#include <cstdint>

#include "rtgs/common/config.hpp"

namespace rtgs::platform {

struct SmokeResult {
  uint64_t bytes = 0;          // bytes written, then read back
  uint64_t transactions = 0;   // b_transport calls
  double sim_seconds = 0;      // simulated time at the end
  double achieved_gbps = 0;    // bytes moved (both directions) / simulated time
  bool data_ok = false;        // read-back equals what was written
};

/// Elaborates a tiny system, runs it to completion, returns what it measured.
/// Must be called at most once per process (SystemC elaborates once).
SmokeResult run_smoke(const Config& cfg, uint64_t bytes, unsigned burst_bytes);

}  // namespace rtgs::platform
