#include "rtgs/firmware/protocol.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "rtgs/platform/flags.hpp"
#include "rtgs/rtgs_regs.h"

namespace rtgs::firmware {

using platform::FlagWait;

SmFrameParams SmFrameParams::make(const Config& cfg, uint32_t seq, uint32_t frame, bool keyframe) {
  SmFrameParams p;
  p.regs_base = RTGS_REGS_BASE;
  p.flags_base = RTGS_FLAGS_BASE;
  p.seq = seq;
  p.frame = frame;
  p.keyframe = keyframe;
  p.timeout = sc_core::sc_time(cfg.sim.flag_timeout_us, sc_core::SC_US);
  p.poll = sc_core::sc_time(cfg.sim.poll_interval_ns, sc_core::SC_NS);
  p.poll_max = sc_core::sc_time(cfg.sim.poll_max_interval_ns, sc_core::SC_NS);
  return p;
}

SmFrameResult sm_run_frame(platform::SmCluster& sm, const SmFrameParams& p, const FrameKernels& k) {
  SmFrameResult r;
  auto& bus = sm.bus;
  for (unsigned it = 0;; ++it) {
    if (k.preprocess) k.preprocess(sm, it);
    platform::write_flag(bus, p.flags_base, RTGS_FLAG_INPUT_DONE, {p.seq, p.frame, it, 1});
    auto g = platform::poll_flag(bus, p.flags_base, RTGS_FLAG_GRADIENT_READY, p.seq, p.frame, it, p.timeout, p.poll, p.poll_max);
    if (g.result != FlagWait::Ok) {
      r.error = fmt::format("gradient_ready for frame {} iteration {} {}", p.frame, it,
                            g.result == FlagWait::Timeout ? "never came" : "carried another frame id");
      return r;
    }
    if (!p.keyframe && !p.render_only) {
      if (k.prune) k.prune(sm, it);
      platform::write_flag(bus, p.flags_base, RTGS_FLAG_PRUNING_DONE, {p.seq, p.frame, it, 1});
    }
    r.iterations = it + 1;
    // Follow the device: next iteration (CUR_ITER moves past `it`) or frame end.
    const sc_core::sc_time deadline = bus.now() + p.timeout;
    sc_core::sc_time step = p.poll;  // doubles while nothing changes, up to p.poll_max
    uint32_t last_cur = ~0u, last_st = ~0u;
    for (;;) {
      // CUR_ITER first, then STATUS: the device publishes the final CUR_ITER together with
      // IDLE, so a CUR_ITER past `it` followed by EXECUTING really is the next iteration (the
      // other order could pair a stale EXECUTING with the final CUR_ITER).
      const uint32_t cur = bus.read32(p.regs_base + RTGS_REG_CUR_ITER);
      const uint32_t st = bus.read32(p.regs_base + RTGS_REG_STATUS);
      if (st == RTGS_STATE_ERROR) {
        r.error = fmt::format("device reported ERROR (code {})", bus.read32(p.regs_base + RTGS_REG_ERROR_CODE));
        return r;
      }
      if (st == RTGS_STATE_IDLE) {
        r.ok = true;
        return r;
      }
      if (cur > it && st == RTGS_STATE_EXECUTING) break;
      if (bus.now() >= deadline) {
        r.error = fmt::format("device did not continue after iteration {} of frame {}", it, p.frame);
        return r;
      }
      step = (cur != last_cur || st != last_st) ? p.poll : std::min(step + step, std::max(p.poll, p.poll_max));
      last_cur = cur;
      last_st = st;
      bus.advance(std::min(step, deadline - bus.now()));
      bus.sync();
    }
  }
}

}  // namespace rtgs::firmware
