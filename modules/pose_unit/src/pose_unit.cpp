// Pose Computing Unit thread (see pose_unit.hpp).
#include "rtgs/modules/pose_unit.hpp"

#include <string>

#include "rtgs/platform/sim_stats.hpp"

namespace rtgs::modules {

PoseUnit::PoseUnit(sc_core::sc_module_name name, const IterationBoard& board, const Clock& clock)
    : sc_module(name),
      bus(std::string(this->name()), platform::kInitRtgs, 200),
      totals(std::string(this->name()) + ".totals", 1),
      commands(std::string(this->name()) + ".commands", 1),
      board_(board),
      clock_(clock) {
  bus.set_auto_sync(false);
  totals.set_reader_event(&input_ev_);
  commands.set_reader_event(&input_ev_);
  SC_THREAD(thread);
}

void PoseUnit::thread() {
  const Fifo<PoseTotal>* tot = &totals;
  const Fifo<PoseCommand>* cmd = &commands;
  for (;;) {
    if (!tot->ready() && !cmd->ready()) {
      ActivityScope scope(&activity, Activity::kInput);
      while (!tot->ready() && !cmd->ready()) platform::sim_wait(input_ev_);
    }
    if (commands.ready()) {
      const PoseCommand c = commands.pop();
      error_ = nullptr;
      const sc_core::sc_time t0 = sc_core::sc_time_stamp();
      activity.set(Activity::kMemory);  // (a request may wait for a cache port)
      try {
        if (c.kind == PoseCommand::Load) {
          bus.read(c.addr, c.data, c.size);
          ++stats.loads;
        } else {
          bus.write(c.addr, c.data, c.size);
          ++stats.stores;
        }
      } catch (...) {
        error_ = std::current_exception();
      }
      if (c.update) {
        traced_converged = c.converged ? 1u : 0u;
        if (c.converged) ++stats.converged_frames;
      }
      const sc_core::sc_time t = bus.take_local_time();
      if (t > sc_core::SC_ZERO_TIME) platform::sim_wait(t);
      activity.set(Activity::kInput);
      if (platform::Timeline* tl = platform::timeline_recording())
        tl->slice(tl_.id(*tl), c.kind == PoseCommand::Load ? "load" : "store", t0, sc_core::sc_time_stamp());
      ++commands_done_;
      done_ev_.notify();
      continue;
    }
    totals.pop();
    const IterationWork& w = *board_.work;
    if (!w.mapping && !w.render_only) {
      // Adam on (rho, theta) and exposure, Exp map, convergence test (the golden arithmetic
      // runs on the host; its result reaches memory with the update's Store command).
      const timing::PoseParams& pp = w.params->pose;
      traced_busy = true;
      const sc_core::sc_time t0 = sc_core::sc_time_stamp();
      activity.set(Activity::kBusy);
      platform::sim_wait(clock_.cycles(pp.update_cycles));
      activity.set(Activity::kInput);
      if (platform::Timeline* tl = platform::timeline_recording())
        tl->slice(tl_.id(*tl), "pose update", t0, sc_core::sc_time_stamp());
      traced_busy = false;
      ++stats.updates;
      traced_updates = uint32_t(stats.updates);
      const timing::OpCost& o = w.params->ops.pose_update;
      actions.ops.add_ops(1, o.add, o.mul, o.exp, o.div);
    }
    ++iterations_;
    done_ev_.notify();
  }
}

}  // namespace rtgs::modules
