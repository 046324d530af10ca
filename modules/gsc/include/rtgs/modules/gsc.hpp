// Gaussian Sharing Cache (paper Sec. "Architecture Overview", Fig. "Overall design"; 80 KB):
// the accelerator's cache in front of the L2 it shares with the SMs, through which every unit
// with a memory port (REs, Stage Buffer, PEs, Pose Unit) reaches 2D/3D Gaussian attributes,
// pixels, R&B spills and gradients. A running unit: requests wait in its request queue and
// its port process hands the oldest one to the earliest-free of gcache.ports ports, which
// walks the tags (platform::Cache: LRU, write-back, set sampling), issues the fills and
// write-backs to the L2 and answers the requester. See docs/units.md.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "rtgs/common/config.hpp"
#include "rtgs/platform/cache.hpp"

namespace rtgs::modules {

class GaussianSharingCache : public platform::Cache {
 public:
  GaussianSharingCache(sc_core::sc_module_name name, const Config& cfg);

  /// Line accesses (reads, writes), fills and write-backs so far, estimated over every line
  /// (a set-sampled cache counts its sampled lines; these are scaled by the sample factor).
  struct Actions {
    uint64_t line_accesses = 0, fills = 0, writebacks = 0;
  };
  Actions actions() const;
  /// Port time used so far over the ports' capacity since `since` (0..1): its utilisation.
  double port_utilisation(const sc_core::sc_time& span) const;

  struct QueueStats {
    uint64_t requests = 0;       ///< requests that entered the queue
    uint64_t waited = 0;         ///< of them, those that found no free port
    uint64_t max_depth = 0;      ///< most requests waiting at once
  };
  const QueueStats& queue_stats() const { return qstats_; }
  /// Requests waiting in the queue now (for the VCD).
  const uint32_t& traced_queue() const { return traced_queue_; }

 protected:
  /// A requester's thread: synchronise to the request's time, queue it, wait until a port has
  /// served it; `delay` comes back as its completion offset from then.
  void b_transport(int id, tlm::tlm_generic_payload& tx, sc_core::sc_time& delay) override;
  /// A split request (BusMaster::post): queued now (END_REQ on the return path); answered with
  /// BEGIN_RESP when a port has served it.
  tlm::tlm_sync_enum nb_transport_fw(int id, tlm::tlm_generic_payload& tx, tlm::tlm_phase& phase,
                                     sc_core::sc_time& delay) override;

 private:
  struct Blocked {  // a blocking requester's answer: its service start and data arrival
    sc_core::sc_time start, done;
    bool served = false;
  };
  struct Request {
    int id;
    tlm::tlm_generic_payload* tx;
    sc_core::sc_time arrival;
    Blocked* blocked;  // nullptr: a split request
  };
  void end_of_elaboration() override;
  void enqueue(const Request& r);
  /// The ports' process (an SC_METHOD): the waiting requests to the free ports, in order.
  void serve();

  // Requests wait here in arrival order: at most one per blocking requester, and as many as a
  // split requester has slots (BusMaster::kSlots).
  std::deque<Request> queue_;
  sc_core::sc_event queued_;
  std::vector<std::unique_ptr<sc_core::sc_event>> served_;  // per requester (socket index)
  std::vector<sc_core::sc_time> free_at_;                   // per port: end of its occupancy
  bool unlimited_ = false;      // gcache.ports = 0: every waiting request is served at once
  sc_core::sc_time lookahead_;  // sim.gsc_lookahead_cycles
  QueueStats qstats_;
  uint32_t traced_queue_ = 0;
};

}  // namespace rtgs::modules
