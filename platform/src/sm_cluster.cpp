#include "rtgs/platform/sm_cluster.hpp"

#include "rtgs/common/log.hpp"
#include "rtgs/platform/sim_stats.hpp"
#include "rtgs/platform/timeline.hpp"

namespace rtgs::platform {

SmCluster::SmCluster(sc_core::sc_module_name name, const Config& cfg)
    : sc_module(name), bus(std::string(this->name()), kInitSm), cfg_(cfg) {
  SC_THREAD(thread);
}

void SmCluster::launch(Job job) {
  jobs_.push_back(std::move(job));
  job_ev_.notify(sc_core::SC_ZERO_TIME);
}

void SmCluster::compute(const std::string& kernel, double ns) {
  auto& k = kstats_[kernel];
  if (k.id == 0) k.id = uint32_t(kstats_.size());
  ++k.launches;
  k.busy_ns += ns;
  const sc_core::sc_time t0 = bus.now();
  traced_kernel.set(k.id, t0);
  bus.advance(sc_core::sc_time(ns, sc_core::SC_NS));
  traced_kernel.set(0, bus.now());
  if (Timeline* tl = timeline_recording()) tl->slice(tl_.id(*tl), tl->intern(kernel), t0, bus.now());
}

// The thread never returns, and SystemC frees its stack at the end without unwinding it: keep
// no owning locals across wait() here (a logger held here was reported as a leak by LSan).
void SmCluster::thread() {
  for (;;) {
    while (jobs_.empty()) sim_wait(job_ev_);
    Job j = std::move(jobs_.front());
    jobs_.pop_front();
    running_ = true;
    try {
      j(*this);
    } catch (const std::exception& e) {
      last_error_ = e.what();
      rtgs::log::get(name())->error("firmware job failed: {}", e.what());
    }
    bus.sync();
    running_ = false;
    if (jobs_.empty()) idle_ev_.notify(sc_core::SC_ZERO_TIME);
  }
}

}  // namespace rtgs::platform
