// SM-side half of the RTGS frame protocol (firmware running on the SM stand-in): per
// iteration run preprocessing (+ sorting), set Input_done, wait gradient_ready, prune on
// non-keyframes and set pruning_done, then follow the device into the next iteration.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <systemc>

#include "rtgs/common/config.hpp"
#include "rtgs/platform/sm_cluster.hpp"

namespace rtgs::firmware {

struct FrameKernels {
  /// Step 1-2 for iteration `it` (projection, tile intersection, sorting when due).
  std::function<void(platform::SmCluster&, unsigned it)> preprocess;
  /// Pruning after gradient_ready on non-keyframes (reads the PEs' scores: the frame must not
  /// set FRAME_FLAGS bit 5, the driver's track_flags bit 0).
  std::function<void(platform::SmCluster&, unsigned it)> prune;
};

/// TECH register value for the technique switches of a configuration (bit order as in
/// memory_map.yaml: 0 RE/PE pipelining, 1 R&B reuse, 2 WSU pairing, 3 streaming, 4 GMU).
inline uint32_t tech_mask(const Config& c) {
  return (c.tech.re_pe_pipelining ? 1u : 0u) | (c.tech.rb_reuse ? 2u : 0u) | (c.tech.wsu_pairing ? 4u : 0u) |
         (c.tech.subtile_streaming ? 8u : 0u) | (c.tech.gmu ? 16u : 0u);
}

struct SmFrameResult {
  bool ok = false;
  unsigned iterations = 0;
  std::string error;  // what went wrong (timeout, device error)
};

struct SmFrameParams {
  /// The usual set-up: the generated map's REGS and FLAGS bases, the configured flag timeout
  /// and polling interval.
  static SmFrameParams make(const Config& cfg, uint32_t seq, uint32_t frame, bool keyframe);
  uint64_t regs_base = 0, flags_base = 0;
  uint32_t seq = 0, frame = 0;
  bool keyframe = false;     ///< no pruning handshake
  bool render_only = false;  ///< no pruning handshake, one iteration
  sc_core::sc_time timeout, poll, poll_max;
};

SmFrameResult sm_run_frame(platform::SmCluster& sm, const SmFrameParams& p, const FrameKernels& k);

}  // namespace rtgs::firmware
