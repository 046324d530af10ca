// Merging Tree thread (see merging_tree.hpp).
#include "rtgs/modules/merging_tree.hpp"

#include <algorithm>
#include <string>

#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

using sc_core::sc_time;

MergingTree::MergingTree(sc_core::sc_module_name name, int pes, size_t depth, const IterationBoard& board,
                         const Clock& clock)
    : sc_module(name), in(std::string(this->name()) + ".in", depth), pes_(pes), board_(board), clock_(clock) {
  SC_THREAD(thread);
}

void MergingTree::thread() {
  int ends = 0;
  uint64_t partials = 0;
  // Accepting a partial occupies its PE's port for one cycle: the union of those cycles is the
  // tree's busy time while the PEs run (the ports work in parallel; no thread wait per partial,
  // a port is free again before its PE's next batch is done).
  const sc_time cyc = clock_.cycles(1);
  uint64_t busy_ps = 0;
  sc_time covered;  // end of the union of accept cycles so far (absolute)
  for (;;) {
    const PosePartial p = in.read(&activity);
    const sc_time now = sc_core::sc_time_stamp();
    if (!p.end) {
      ++partials;
      ++stats.partials;
      stats.gaussians += p.gaussians;
      const sc_time from = std::max(now, covered);
      if (now + cyc > from) busy_ps += (now + cyc - from).value();
      covered = std::max(covered, now + cyc);
      traced_partials = uint32_t(stats.partials);
      continue;
    }
    if (++ends < pes_) continue;
    ends = 0;
    const IterationWork& w = *board_.work;
    if (w.pose_needed) {
      // The accept cycles so far were busy, not starved; then the last accept and the levels.
      const uint64_t before_now = covered > now ? busy_ps - (covered - now).value() : busy_ps;
      activity.transfer(Activity::kInput, Activity::kBusy, before_now);
      const timing::PoseParams& pp = w.params->pose;
      traced_busy = true;
      const sc_time t0 = now;
      activity.set(Activity::kBusy);
      platform::sim_wait((covered > now ? covered - now : sc_core::SC_ZERO_TIME) + clock_.cycles(pp.tree_cycles()));
      activity.set(Activity::kInput);
      if (platform::Timeline* tl = platform::timeline_recording())
        tl->slice(tl_.id(*tl), "pose-gradient reduction", t0, sc_core::sc_time_stamp(), int64_t(partials));
      traced_busy = false;
      ++stats.reductions;
      const uint64_t lanes = uint64_t(pp.pe_count) * uint64_t(pp.pe_lanes);
      actions.ops.add += (lanes > 0 ? lanes - 1 : 0) * w.params->ops.pose_tree_components;
    }
    busy_ps = 0;
    covered = sc_time();
    out->write(PoseTotal{partials}, &activity);
    partials = 0;
  }
}

}  // namespace rtgs::modules
